// Monte Carlo with 20" encoder noise on docs/geometry.md's real geometry (station 66 m from the centerline,
// 4.5 m up): the least-squares solver reaches the Cramér-Rao bound of the predictor, its reported σ
// matches the observed scatter, and docs/geometry.md's heading figures (≈340" from two points 100 m apart,
// ≈47" from six at ±10, ±30, ±50 m) hold.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <random>

#include "fieldtrack/calib/predictor.hpp"
#include "fieldtrack/calib/solve.hpp"
#include "fieldtrack/transforms/angles.hpp"
#include "synthetic.hpp"

namespace fieldtrack::calib {
namespace {

using transforms::rad_to_arcsec;

constexpr double kSigmaRad = 20.0 * transforms::kRadPerArcsec;

std::vector<PlannedPoint> plan_of(const std::vector<Eigen::Vector3d>& points) {
  std::vector<PlannedPoint> plan;
  for (const auto& p : points) plan.push_back({p, 1});
  return plan;
}

struct Scatter {
  std::array<double, kTiltParams> rms{};            // observed RMS error per parameter
  std::array<double, kTiltParams> mean_reported{};  // mean reported 1σ per parameter
  double max_relative_range_rms = 0.0;              // over the points, RMS of (range error / range)
  int trials = 0;
};

std::array<double, kTiltParams> parameters(const transforms::StationPose& s) {
  return {s.position_m.x(), s.position_m.y(), s.position_m.z(),     s.heading_rad,
          s.tilt_x_rad,     s.tilt_y_rad,     s.elevation_index_rad};
}

std::array<double, kTiltParams> sigmas(const StationSigma& s) {
  return {s.x_m, s.y_m, s.z_m, s.heading_rad, s.tilt_x_rad, s.tilt_y_rad, s.elevation_index_rad};
}

Scatter run_monte_carlo(const transforms::StationPose& truth, const std::vector<Eigen::Vector3d>& points,
                        Model model, int trials, uint64_t seed) {
  std::mt19937_64 rng(seed);
  Scatter out;
  std::vector<double> range_sq(points.size(), 0.0);
  const std::array<double, kTiltParams> true_params = parameters(truth);
  for (int t = 0; t < trials; ++t) {
    const Problem p = synthetic::make_problem(truth, points, kSigmaRad, &rng, 1, model);
    const Result<Solution> r = solve(p);
    EXPECT_TRUE(r.ok()) << r.error().reason;
    if (!r.ok()) continue;
    const Solution& s = r.value();
    std::array<double, kTiltParams> est = parameters(s.station);
    est[kHeading] = true_params[kHeading] + synthetic::heading_error_rad(s.station, truth);
    const std::array<double, kTiltParams> reported = sigmas(s.sigma);
    for (int k = 0; k < kTiltParams; ++k) {
      out.rms[k] += (est[k] - true_params[k]) * (est[k] - true_params[k]);
      out.mean_reported[k] += reported[k];
    }
    for (size_t i = 0; i < points.size(); ++i) {
      const double true_range = (points[i] - truth.position_m).head<2>().norm();
      const double range = (points[i] - s.station.position_m).head<2>().norm();
      range_sq[i] += (range - true_range) * (range - true_range) / (true_range * true_range);
    }
    ++out.trials;
  }
  for (int k = 0; k < kTiltParams; ++k) {
    out.rms[k] = std::sqrt(out.rms[k] / out.trials);
    out.mean_reported[k] /= out.trials;
  }
  for (const double sq : range_sq)
    out.max_relative_range_rms = std::max(out.max_relative_range_rms, std::sqrt(sq / out.trials));
  return out;
}

void expect_at_the_bound(const Scatter& scatter, const Prediction& bound, int params, const char* name) {
  static constexpr const char* kNames[kTiltParams] = {"x m",       "y m",       "z m",     "heading \"",
                                                      "tilt_x \"", "tilt_y \"", "index \""};
  const std::array<double, kTiltParams> b = sigmas(bound.sigma);
  std::printf("%s, %d trials: parameter, bound, RMS, mean reported 1σ\n", name, scatter.trials);
  for (int k = 0; k < params; ++k) {
    const double unit = k >= kHeading ? rad_to_arcsec(1.0) : 1.0;
    std::printf("  %-10s %10.5f %10.5f %10.5f\n", kNames[k], b[k] * unit, scatter.rms[k] * unit,
                scatter.mean_reported[k] * unit);
  }
  std::printf("  relative distance: bound %.4f%%, RMS %.4f%%\n", 100.0 * bound.relative_distance_sigma,
              100.0 * scatter.max_relative_range_rms);
  for (int k = 0; k < params; ++k) {
    EXPECT_NEAR(scatter.rms[k] / b[k], 1.0, 0.10)
        << name << ": parameter " << k << " rms " << scatter.rms[k] << " bound " << b[k];
    EXPECT_NEAR(scatter.mean_reported[k] / scatter.rms[k], 1.0, 0.10)
        << name << ": parameter " << k << " reported " << scatter.mean_reported[k] << " rms "
        << scatter.rms[k];
  }
  EXPECT_NEAR(scatter.max_relative_range_rms / bound.relative_distance_sigma, 1.0, 0.10) << name;
}

TEST(MonteCarlo, SixPointsLeastSquaresReachTheCramerRaoBound) {
  const transforms::StationPose truth = synthetic::runway_station();
  const auto points = synthetic::centerline_points({-50, -30, -10, 10, 30, 50});
  const Prediction bound = predict(truth, Model::level, plan_of(points), kSigmaRad).value();
  const Scatter scatter = run_monte_carlo(truth, points, Model::level, 2000, 11);
  ASSERT_EQ(scatter.trials, 2000);
  expect_at_the_bound(scatter, bound, kLevelParams, "six points");
}

TEST(MonteCarlo, TwoPointsClosedFormReachesTheBound) {
  const transforms::StationPose truth = synthetic::runway_station();
  const auto points = synthetic::centerline_points({-50, 50});
  const Prediction bound = predict(truth, Model::level, plan_of(points), kSigmaRad).value();
  const Scatter scatter = run_monte_carlo(truth, points, Model::level, 2000, 12);
  ASSERT_EQ(scatter.trials, 2000);
  expect_at_the_bound(scatter, bound, kLevelParams, "two points");
}

TEST(MonteCarlo, TiltModelReachesTheBound) {
  transforms::StationPose truth = synthetic::level_station({5.0, -10.0, 4.5}, 30.0);
  truth.tilt_x_rad = transforms::deg_to_rad(0.05);
  truth.tilt_y_rad = transforms::deg_to_rad(-0.03);
  truth.elevation_index_rad = transforms::deg_to_rad(0.02);
  std::vector<Eigen::Vector3d> points;
  for (int k = 0; k < 8; ++k) {
    const double a = 2.0 * transforms::kPi * k / 8.0, r = 40.0 + 10.0 * k;
    points.emplace_back(5.0 + r * std::cos(a), -10.0 + r * std::sin(a), 0.0);
  }
  const Prediction bound = predict(truth, Model::tilt, plan_of(points), kSigmaRad).value();
  const Scatter scatter = run_monte_carlo(truth, points, Model::tilt, 1000, 13);
  ASSERT_EQ(scatter.trials, 1000);
  expect_at_the_bound(scatter, bound, kTiltParams, "tilt, eight points around");
}

TEST(MonteCarlo, GeometryMdHeadingFigures) {
  // Station opposite the middle of the points, 66 m from the centerline and 4.5 m up.
  const transforms::StationPose station = synthetic::level_station({-66.0, 0.0, 4.5}, -90.0);
  const Prediction two =
      predict(station, Model::level, plan_of(synthetic::centerline_points({-50, 50})), kSigmaRad).value();
  const Prediction six =
      predict(station, Model::level, plan_of(synthetic::centerline_points({-50, -30, -10, 10, 30, 50})),
              kSigmaRad)
          .value();
  std::printf("heading 1 sigma, 20\" noise: two points 100 m apart %.1f\", six points %.1f\"\n",
              rad_to_arcsec(two.heading_sigma_rad), rad_to_arcsec(six.heading_sigma_rad));
  EXPECT_NEAR(rad_to_arcsec(two.heading_sigma_rad), 340.0, 0.03 * 340.0);  // computed: 344.8"
  EXPECT_NEAR(rad_to_arcsec(six.heading_sigma_rad), 47.0, 0.03 * 47.0);    // computed: 47.6"
  EXPECT_TRUE(two.meets_heading);                                          // 0.096° < 0.1°, barely
  EXPECT_TRUE(six.meets_requirement());
}

// ---------------------------------------------------------------------------------------------
// Coverage over geometries and noise the solver was never tuned on (issue 11, item 5): each run draws a
// station, 5 to 10 marks, a noise level and a σ per sighting from a seeded RNG. The seeds below
// (0xc0fe'2026'0001 and ...0002) were chosen for this test and used nowhere while the solver, its
// snooping or its model choice were developed; they have not been changed since the first run. A 1σ
// that tells the truth holds the error within ±1σ in 68.3 % of the runs, per parameter; allowed ±4 %
// (with 1500 runs that is 3.3 binomial standard errors).

struct CoverageRun {
  std::array<int, kTiltParams> within{};  // runs with |error| <= reported 1σ, per parameter
  std::array<int, kTiltParams> solved{};  // runs that solved that parameter
  int failures = 0;                       // solve refused
  int misfits = 0;                        // global test failed
  int tilt_chosen = 0;                    // Model::automatic took tilt
};

struct RandomCalibration {
  transforms::StationPose truth;
  Problem problem;
};

// A station anywhere within 200 m of the origin, 2 to 6 m up, any heading; 5 to 10 marks 30 to 400 m
// away in any direction, 0 to 3 m high; the sighting σ of the run log-uniform in 3..40″ and each
// sighting's own σ 0.5 to 2 times that (the noise drawn with it). \p tilt_deg > 0 tilts the station
// by up to that on each axis and gives it an index error of up to half of it.
RandomCalibration random_calibration(std::mt19937_64& rng, double tilt_deg) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  const auto between = [&](double a, double b) { return a + (b - a) * unit(rng); };
  RandomCalibration out;
  out.truth =
      synthetic::level_station({between(-200, 200), between(-200, 200), between(2, 6)}, between(-180, 180));
  if (tilt_deg > 0.0) {
    out.truth.tilt_x_rad = transforms::deg_to_rad(between(-tilt_deg, tilt_deg));
    out.truth.tilt_y_rad = transforms::deg_to_rad(between(-tilt_deg, tilt_deg));
    out.truth.elevation_index_rad = transforms::deg_to_rad(between(-tilt_deg, tilt_deg) / 2.0);
  }
  const double sigma_rad = transforms::arcsec_to_rad(3.0 * std::pow(40.0 / 3.0, unit(rng)));
  out.problem.sigma_rad = sigma_rad;
  const int marks = 5 + static_cast<int>(unit(rng) * 6.0);
  for (int i = 0; i < marks; ++i) {
    const double r = between(30, 400), b = between(-transforms::kPi, transforms::kPi);
    const Eigen::Vector3d mark(out.truth.position_m.x() + r * std::sin(b),
                               out.truth.position_m.y() + r * std::cos(b), between(0, 3));
    out.problem.control_points.push_back({synthetic::point_name(static_cast<size_t>(i)), mark});
    const double own = sigma_rad * between(0.5, 2.0);
    transforms::AzEl a = transforms::observe(out.truth, mark);
    a.azimuth_rad += own * normal(rng);
    a.elevation_rad += own * normal(rng);
    out.problem.sightings.push_back({synthetic::point_name(static_cast<size_t>(i)), a, own});
  }
  return out;
}

CoverageRun run_coverage(int runs, Model model, double tilt_deg, uint64_t seed) {
  std::mt19937_64 rng(seed);
  CoverageRun out;
  for (int t = 0; t < runs; ++t) {
    RandomCalibration c = random_calibration(rng, tilt_deg);
    c.problem.model = model;
    const Result<Solution> r = solve(c.problem);
    if (!r) {
      ++out.failures;
      continue;
    }
    const Solution& s = r.value();
    out.misfits += s.model_misfit() ? 1 : 0;
    out.tilt_chosen += s.model == Model::tilt ? 1 : 0;
    const std::array<double, kTiltParams> truth = parameters(c.truth);
    std::array<double, kTiltParams> est = parameters(s.station);
    est[kHeading] = truth[kHeading] + synthetic::heading_error_rad(s.station, c.truth);
    const std::array<double, kTiltParams> sigma = sigmas(s.sigma);
    for (int k = 0; k < parameter_count(s.model); ++k) {
      ++out.solved[k];
      out.within[k] += std::abs(est[k] - truth[k]) <= sigma[k] ? 1 : 0;
    }
  }
  return out;
}

void expect_coverage(const CoverageRun& run, int params, const char* name) {
  static constexpr const char* kNames[kTiltParams] = {"x", "y", "z", "heading", "tilt_x", "tilt_y", "index"};
  std::printf("%s: %d refused, %d misfits, tilt chosen %d; share within 1σ:", name, run.failures, run.misfits,
              run.tilt_chosen);
  for (int k = 0; k < params; ++k) {
    std::printf(" %s %.1f %% (%d)", kNames[k], 100.0 * run.within[k] / std::max(run.solved[k], 1),
                run.solved[k]);
  }
  std::printf("\n");
  for (int k = 0; k < params; ++k) {
    ASSERT_GT(run.solved[k], 1000) << name << ": " << kNames[k];
    EXPECT_NEAR(static_cast<double>(run.within[k]) / run.solved[k], 0.683, 0.04) << name << ": " << kNames[k];
  }
}

TEST(Coverage, LevelStationsOverUnseenGeometriesAndNoiseHoldTheirOneSigma) {
  const CoverageRun run = run_coverage(1500, Model::level, 0.0, 0xc0fe'2026'0001);
  EXPECT_LE(run.failures, 15);  // a draw can put two marks in line with the station: at most 1 %
  expect_coverage(run, kLevelParams, "level, 1500 random calibrations");
}

TEST(Coverage, TiltedStationsSolvedWithAutoHoldTheirOneSigma) {
  // Tilts up to 0.1° on each axis, index up to 0.05°: auto must take tilt where it shows, and then
  // the seven parameters' 1σ must hold as well.
  const CoverageRun run = run_coverage(1500, Model::automatic, 0.1, 0xc0fe'2026'0002);
  EXPECT_LE(run.failures, 15);
  expect_coverage(run, kTiltParams, "tilted, auto, 1500 random calibrations");
}

TEST(Coverage, OneRealBlunderAmongEightSightingsOfMixedSigmaIsFound) {
  // Random geometries as above with exactly 8 marks drawn until there are 8, one sighting 20σ (its own σ)
  // off in azimuth or elevation: snooping must flag that one and only that one, in at least 97 % of the
  // runs (a geometry can tie two sightings together, or noise make another look as bad).
  std::mt19937_64 rng(0xc0fe'2026'0003);
  int trials = 0, found = 0;
  while (trials < 300) {
    RandomCalibration c = random_calibration(rng, 0.0);
    if (c.problem.sightings.size() < 8) continue;
    c.problem.sightings.resize(8);
    const std::size_t wrong = static_cast<std::size_t>(trials % 8);
    Sighting& w = c.problem.sightings[wrong];
    (trials % 2 == 0 ? w.encoder.azimuth_rad : w.encoder.elevation_rad) += 20.0 * w.sigma_rad;
    ++trials;
    const Result<Solution> r = solve(c.problem);
    if (!r) continue;
    const Solution& s = r.value();
    const long flags =
        std::count_if(s.residuals.begin(), s.residuals.end(), [](const Residual& x) { return x.outlier; });
    found += s.residuals[wrong].outlier && flags == 1 ? 1 : 0;
  }
  std::printf("one 20σ blunder among 8 sightings of mixed σ: found alone in %d of %d\n", found, trials);
  EXPECT_GE(found, trials * 97 / 100);
}

}  // namespace
}  // namespace fieldtrack::calib
