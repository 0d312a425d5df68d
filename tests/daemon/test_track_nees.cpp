// Is a TRACK's covariance right? Monte Carlo through the real solver and the real live path: each
// run draws a station, control marks, sightings, an encoder stream and a target; the station is solved
// from the sightings, the stream goes into a LivePath with that solution, and one POSE of the target
// comes out as a TRACK. Over the runs, the normalized estimation error squared
// NEES = eᵀ Σ⁻¹ e of the TRACK positions must average 3 (χ²₃), within the 95 % band of the mean of N
// independent χ²₃, and the whitened error's components must lie within ±1 68.3 % of the time.
//
// One TRACK per run: tracks from one calibration share its error, so only runs are independent.
// The geometries and noise levels are drawn from seeds that were never used while the model and this
// test were being written (those were 1..4); the bands are not tuned to them.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <random>

#include "fieldtrack/calib/solve.hpp"
#include "fieldtrack/transforms/angles.hpp"
#include "live_path.hpp"

namespace fieldtrack::daemon {
namespace {

using transforms::arcsec_to_rad;
using transforms::deg_to_rad;

constexpr std::int64_t kT0 = 1'765'620'000'000'000'000;

struct Regime {
  const char* name;
  std::uint64_t seed;
  bool tilted;               // the station is off level and has an index error; solved with auto
  double sample_rate_hz;     // 1000: the stream protocol; 20: a polled head
  double quantum_deg;        // the encoder's count
  double max_noise_arcsec;   // reading noise drawn in [0, this]
  double max_rate_deg_s;     // slew rate drawn in ±this (0: a head standing still)
  double max_time_error_us;  // time stamps off by one common δ, uniform within ±u, u drawn in [0, this]
  bool pose_covariance;      // half the POSEs bring their own covariance
  // Whether the errors are Gaussian, so that 68.3 % of the whitened components lie within ±1. A still
  // head's rounding error is uniform, and a uniform error lies within its σ 57.7 % of the time.
  bool gaussian = true;
};

// The χ² quantile by Wilson and Hilferty, good to 0.1 % at these degrees of freedom; independent of
// the solver's statistics module.
double chi2_quantile(double p_z, double k) {
  const double h = 2.0 / (9.0 * k);
  return k * std::pow(1.0 - h + p_z * std::sqrt(h), 3.0);
}

struct Run {
  double nees = 0.0;
  int within_sigma = 0;  // of 3 axes
  bool used = false;
};

double uniform(std::mt19937_64& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

Run one_run(const Regime& regime, std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  // The station: either side of a runway along +Y, heading anywhere.
  transforms::StationPose truth;
  truth.position_m = {uniform(rng, 40, 150) * (uniform(rng, 0, 1) < 0.5 ? -1 : 1), uniform(rng, -100, 1500),
                      uniform(rng, 1, 6)};
  truth.heading_rad = uniform(rng, -M_PI, M_PI);
  if (regime.tilted) {
    truth.tilt_x_rad = deg_to_rad(uniform(rng, -0.1, 0.1));
    truth.tilt_y_rad = deg_to_rad(uniform(rng, -0.1, 0.1));
    truth.elevation_index_rad = deg_to_rad(uniform(rng, -0.05, 0.05));
  }

  // 6 to 10 marks on and beside the runway, 50 m to 3 km away, each sighted once.
  calib::Problem problem;
  problem.model = regime.tilted ? calib::Model::automatic : calib::Model::level;
  problem.sigma_rad = arcsec_to_rad(uniform(rng, 5, 30));
  const int marks = 6 + static_cast<int>(uniform(rng, 0, 4.999));
  while (static_cast<int>(problem.control_points.size()) < marks) {
    const Eigen::Vector3d p(uniform(rng, -40, 40), uniform(rng, -300, 3000), uniform(rng, -1, 12));
    if ((p - truth.position_m).norm() < 50.0) continue;
    const std::string id = "M" + std::to_string(problem.control_points.size());
    problem.control_points.push_back({id, p});
    transforms::AzEl seen = transforms::observe(truth, p);
    seen.azimuth_rad += problem.sigma_rad * normal(rng);
    seen.elevation_rad += problem.sigma_rad * normal(rng);
    problem.sightings.push_back({id, seen});
  }
  const auto solved = calib::solve(problem);
  // A solution the daemon would not take on its own (a misfit needs `force`) is not a live
  // calibration. Dropping it does not bias the station's error: in least squares the estimate is
  // independent of the residuals the global test judges.
  if (!solved || solved.value().model_misfit()) return {};
  // Where the marks cannot determine the tilt at all (the tilt model has no solution, or nothing to
  // test it with), auto solves level and says why: the TRACK covariance then assumes the turntable is
  // as level as the operator made it, which this test cannot check (docs/geometry.md, "Uncertainty of
  // a TRACK", what it leaves out). The tilt regime judges the solutions auto could choose.
  const std::string& choice = solved.value().model_choice;
  if (regime.tilted && choice.rfind("level: tilting", 0) != 0 && choice.rfind("tilt:", 0) != 0) return {};

  // The target, and a head pointed near it, turning at a constant rate (and a slow weave, so the
  // samples bend a little).
  Eigen::Vector3d target;
  do {
    target = {uniform(rng, -300, 300), uniform(rng, 200, 3500), uniform(rng, 0, 300)};
  } while ((target - truth.position_m).norm() < 200.0);
  const transforms::AzEl aim = transforms::observe(truth, target);
  const double a0 = aim.azimuth_rad + deg_to_rad(uniform(rng, -0.4, 0.4));
  const double b0 = aim.elevation_rad + deg_to_rad(uniform(rng, -0.2, 0.2));
  const double rate_a = deg_to_rad(uniform(rng, -regime.max_rate_deg_s, regime.max_rate_deg_s));
  const double rate_b = deg_to_rad(uniform(rng, -regime.max_rate_deg_s, regime.max_rate_deg_s)) / 4;
  const double weave = regime.max_rate_deg_s > 0 ? deg_to_rad(uniform(rng, 0, 0.3)) : 0.0;
  const double pose_at_s = 0.5;
  // Encoder angles at time t (seconds from the start), index error included.
  const auto head = [&](double t) {
    const double s = t - pose_at_s;  // near the POSE, so the target stays in view
    return transforms::AzEl{a0 + rate_a * s + weave * std::sin(2 * M_PI * 0.3 * s),
                            b0 + rate_b * s + truth.elevation_index_rad};
  };

  LivePathConfig config;
  const double noise_rad = arcsec_to_rad(uniform(rng, 0, regime.max_noise_arcsec));
  config.errors.encoder_sigma_rad = noise_rad;
  LivePath live(config);
  const double q = deg_to_rad(regime.quantum_deg);
  live.set_encoder_quantum(q);
  live.set_calibration(make_live_station("cal", solved.value()));
  const double u_s = uniform(rng, 0, regime.max_time_error_us) * 1e-6;
  const double delta_s = uniform(rng, -u_s, u_s);
  live.set_time_uncertainty(std::chrono::nanoseconds(std::llround(u_s * 1e9)));
  const double period_s = 1.0 / regime.sample_rate_hz;
  const double phase_s = uniform(rng, 0, period_s);
  for (double t = phase_s; t < 0.8; t += period_s) {
    const transforms::AzEl a = head(t + delta_s);  // stamped t, latched at t + δ
    const auto read = [&](double angle) { return std::round((angle + noise_rad * normal(rng)) / q) * q; };
    live.on_sample({transforms::UnixTime(std::chrono::nanoseconds(kT0 + std::llround(t * 1e9))),
                    {read(a.azimuth_rad), read(a.elevation_rad)}});
  }

  // What the camera sees at the exposure time, with the vision system's noise.
  transforms::FieldChain chain;
  chain.station = truth;
  chain.refresh();
  const transforms::AzEl at_pose = head(pose_at_s);
  const Eigen::Vector3d p_C = chain.T_G_P(at_pose, transforms::RigidTransform{}).inverse().apply(target);
  const double range = p_C.norm();
  PoseMessage pose;
  pose.target = "T";
  pose.t_ns = kT0 + std::llround(pose_at_s * 1e9);
  Eigen::Vector3d sigma_C = Eigen::Vector3d(30e-6 * range, 30e-6 * range, 0.001 * range);  // the defaults
  if (regime.pose_covariance && uniform(rng, 0, 1) < 0.5) {
    sigma_C = Eigen::Vector3d(uniform(rng, 10, 200) * 1e-6 * range, uniform(rng, 10, 200) * 1e-6 * range,
                              uniform(rng, 0.0005, 0.01) * range);
    pose.position_cov_m2 = std::array<double, 6>{sigma_C.x() * sigma_C.x(), 0, 0,
                                                 sigma_C.y() * sigma_C.y(), 0, sigma_C.z() * sigma_C.z()};
  }
  for (int i = 0; i < 3; ++i)
    pose.position_m[static_cast<std::size_t>(i)] = p_C(i) + sigma_C(i) * normal(rng);

  const TrackMessage track = live.convert(pose);
  EXPECT_TRUE(track.position_cov_m2.has_value());
  const Eigen::Matrix3d c = transforms::unpack(track.position_cov_m2.value_or(std::array<double, 6>{}));
  const Eigen::Vector3d e =
      Eigen::Vector3d(track.position_m[0], track.position_m[1], track.position_m[2]) - target;
  Run run;
  run.used = true;
  run.nees = e.dot(c.ldlt().solve(e));
  // Whitened, the three components of the error are independent N(0, 1) when Σ is right (per axis of G
  // they are not: a depth error moves all three together).
  const Eigen::Vector3d z = c.llt().matrixL().solve(e);
  for (int i = 0; i < 3; ++i) run.within_sigma += std::abs(z(i)) <= 1.0 ? 1 : 0;
  return run;
}

void expect_consistent(const Regime& regime, int runs) {
  SCOPED_TRACE(regime.name);
  std::mt19937_64 rng(regime.seed);
  double nees_sum = 0.0;
  int used = 0, within = 0;
  for (int i = 0; i < runs; ++i) {
    const Run r = one_run(regime, rng);
    if (!r.used) continue;
    ++used;
    nees_sum += r.nees;
    within += r.within_sigma;
  }
  ASSERT_GT(used, runs * 8 / 10) << "too many runs without a usable calibration";
  const double mean = nees_sum / used;
  const double lo = chi2_quantile(-1.959964, 3.0 * used) / used;
  const double hi = chi2_quantile(1.959964, 3.0 * used) / used;
  const double coverage = static_cast<double>(within) / (3.0 * used);
  std::printf("%s: %d runs, mean NEES %.3f (95 %% band %.3f..%.3f), 1σ coverage %.1f %%\n", regime.name, used,
              mean, lo, hi, 100 * coverage);
  EXPECT_GE(mean, lo);
  EXPECT_LE(mean, hi);
  if (regime.gaussian) {
    EXPECT_NEAR(coverage, 0.683, 0.04);
  } else {
    EXPECT_GE(coverage, 0.577 - 0.04);
    EXPECT_LE(coverage, 0.683 + 0.04);
  }
}

TEST(TrackNees, StreamProtocolOnALevelStation) {
  expect_consistent({"stream, 1 kHz, level, slewing", 1867, false, 1000.0, 0.0001, 20.0, 10.0, 200.0, true},
                    400);
}

TEST(TrackNees, PolledPelcoHeadStandingStill) {
  // The count of 0.01° is the whole encoder error, and a still head never averages it down.
  expect_consistent(
      {"Pelco-D, 20 Hz, 0.01° counts, still", 2741, false, 20.0, 0.01, 0.0, 0.0, 0.0, false, false}, 400);
}

TEST(TrackNees, PolledHeadSlewing) {
  expect_consistent({"polled, 20 Hz, 0.01° counts, slewing", 3907, false, 20.0, 0.01, 3.0, 5.0, 0.0, true},
                    400);
}

TEST(TrackNees, TiltedStationSolvedWithAuto) {
  expect_consistent({"stream, 1 kHz, tilted, auto", 4513, true, 1000.0, 0.0001, 20.0, 10.0, 200.0, true},
                    400);
}

}  // namespace
}  // namespace fieldtrack::daemon
