// The solver's judgement of its own fit: the χ² and F quantiles against published tables, the global
// test passing at the rate it promises on good data, data snooping bounded so that a wrong model is
// called a misfit rather than a list of blunders, and Model::automatic taking tilt only where the data
// show it (docs/solve.md, "The global test" and "Choosing the model").
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <random>

#include "fieldtrack/calib/solve.hpp"
#include "fieldtrack/transforms/angles.hpp"
#include "statistics.hpp"
#include "synthetic.hpp"

namespace fieldtrack::calib {
namespace {

using transforms::deg_to_rad;

int flagged(const Solution& s) {
  return static_cast<int>(
      std::count_if(s.residuals.begin(), s.residuals.end(), [](const Residual& r) { return r.outlier; }));
}

// Eight marks beside a runway, seen from a station 66 m off the centerline: the centerline from 150 m
// behind to 400 m ahead, and four edge marks across it. A wide azimuth spread, as operator.md asks.
std::vector<Eigen::Vector3d> runway_marks() {
  return {{0, -150, 0},   {0, -40, 0},   {0, 60, 0},     {0, 400, 0},
          {22, -80, 0.2}, {22, 20, 0.1}, {22, 150, 0.3}, {-30, 250, 0.4}};
}

// The case that once ran away: 0.05° / −0.03° off level with a 0.02° index error, exact sightings.
transforms::StationPose tilted_station() {
  transforms::StationPose s = synthetic::runway_station();
  s.tilt_x_rad = deg_to_rad(0.05);
  s.tilt_y_rad = deg_to_rad(-0.03);
  s.elevation_index_rad = deg_to_rad(0.02);
  return s;
}

TEST(Statistics, QuantilesMatchPublishedTables) {
  // χ² and F tables (e.g. NIST/SEMATECH e-Handbook, 1.3.6.7.4 and 1.3.6.7.3), upper 5 % points.
  EXPECT_NEAR(detail::chi2_quantile(0.95, 1), 3.841, 1e-3);
  EXPECT_NEAR(detail::chi2_quantile(0.95, 2), 5.991, 1e-3);
  EXPECT_NEAR(detail::chi2_quantile(0.95, 8), 15.507, 1e-3);
  EXPECT_NEAR(detail::chi2_quantile(0.95, 10), 18.307, 1e-3);
  EXPECT_NEAR(detail::chi2_quantile(0.95, 30), 43.773, 1e-3);
  EXPECT_NEAR(detail::chi2_quantile(0.05, 10), 3.940, 1e-3);
  EXPECT_NEAR(detail::f_quantile(0.95, 3, 5), 5.409, 1e-3);
  EXPECT_NEAR(detail::f_quantile(0.95, 3, 10), 3.708, 1e-3);
  EXPECT_NEAR(detail::f_quantile(0.95, 3, 20), 3.098, 1e-3);
  EXPECT_NEAR(detail::f_quantile(0.95, 3, 1), 215.707, 1e-2);
  EXPECT_NEAR(detail::regularized_gamma_p(1.0, 2.0), 1.0 - std::exp(-2.0), 1e-14);
  EXPECT_NEAR(detail::regularized_beta(1.0, 1.0, 0.3), 0.3, 1e-14);  // the uniform distribution
}

TEST(GlobalTest, OnGoodDataTheVarianceFactorIsOneAndTheTestPassesNineteenTimesInTwenty) {
  const transforms::StationPose truth = synthetic::runway_station();
  const double sigma = transforms::arcsec_to_rad(20.0);
  std::mt19937_64 rng(4242);
  const int trials = 1000;
  int passed = 0;
  double factor_sum = 0.0;
  for (int t = 0; t < trials; ++t) {
    const Solution s = solve(synthetic::make_problem(truth, runway_marks(), sigma, &rng)).value();
    ASSERT_EQ(s.global_test.redundancy, 2 * 8 - kLevelParams - 2 * flagged(s));
    passed += s.global_test.passed() ? 1 : 0;
    factor_sum += s.global_test.variance_factor;
    EXPECT_LE(flagged(s), 1);
  }
  // Snooping removes the occasional 3σ reading before the test, so the pass rate is at least the
  // test's 95 % (binomial 2σ over 1000 trials: ±1.4 %) and the mean factor a little under 1.
  EXPECT_GE(passed, 936);
  EXPECT_NEAR(factor_sum / trials, 1.0, 0.08);
}

TEST(GlobalTest, ATiltedStationSolvedAsLevelIsAMisfitWithTheTiltHintNotSixBlunders) {
  const Problem p = synthetic::make_problem(tilted_station(), runway_marks());
  const Solution s = solve(p).value();
  EXPECT_TRUE(s.model_misfit());
  EXPECT_FALSE(s.global_test.passed());
  EXPECT_GT(s.global_test.variance_factor, 10.0);
  EXPECT_LE(flagged(s), 1) << "at most 20 % of 8 sightings";
  ASSERT_FALSE(s.warnings.empty());
  EXPECT_EQ(s.warnings.front().rfind("model misfit: the sightings do not fit the level model", 0), 0u)
      << s.warnings.front();
  EXPECT_NE(s.warnings.front().find("follow the azimuth like a sine"), std::string::npos)
      << s.warnings.front();
  EXPECT_NE(s.warnings.front().find("Solve with `model: tilt`"), std::string::npos) << s.warnings.front();
}

TEST(GlobalTest, WithThreeMarksTheHintAsksForAFourth) {
  // Three marks sighted twice each, tilted 0.1°: tilt cannot be solved from three points.
  transforms::StationPose station = tilted_station();
  station.tilt_x_rad = deg_to_rad(0.1);
  const std::vector<Eigen::Vector3d> marks = {{0, -150, 0}, {0, 60, 0}, {22, 150, 0.3}};
  const Solution s = solve(synthetic::make_problem(station, marks, 0.0, nullptr, 2)).value();
  ASSERT_TRUE(s.model_misfit()) << s.global_test.chi2;
  EXPECT_NE(s.warnings.front().find("Sight at least 4 distinct marks"), std::string::npos)
      << s.warnings.front();
}

TEST(AutomaticModel, SolvesTheTiltedStationExactlyAndSaysWhy) {
  Problem p = synthetic::make_problem(tilted_station(), runway_marks());
  p.model = Model::automatic;
  const Solution s = solve(p).value();
  EXPECT_EQ(s.model, Model::tilt);
  EXPECT_EQ(s.model_requested, Model::automatic);
  EXPECT_EQ(s.model_choice.rfind("tilt: the sightings show the turntable is not level (F = ", 0), 0u)
      << s.model_choice;
  EXPECT_FALSE(s.model_misfit());
  EXPECT_EQ(flagged(s), 0);
  EXPECT_NEAR((s.station.position_m - tilted_station().position_m).norm(), 0.0, 1e-6);
  EXPECT_NEAR(transforms::rad_to_deg(s.station.tilt_x_rad), 0.05, 1e-6);
  EXPECT_NEAR(transforms::rad_to_deg(s.station.tilt_y_rad), -0.03, 1e-6);
  EXPECT_NEAR(transforms::rad_to_deg(s.station.elevation_index_rad), 0.02, 1e-6);
}

TEST(AutomaticModel, KeepsLevelOnLevelDataNineteenTimesInTwentyAndTiltWhereItShows) {
  const double sigma = transforms::arcsec_to_rad(20.0);
  std::mt19937_64 rng(99);
  const int trials = 400;
  int level = 0, tilt_found = 0;
  for (int t = 0; t < trials; ++t) {
    Problem p = synthetic::make_problem(synthetic::runway_station(), runway_marks(), sigma, &rng);
    p.model = Model::automatic;
    level += solve(p).value().model == Model::level ? 1 : 0;
    Problem q = synthetic::make_problem(tilted_station(), runway_marks(), sigma, &rng);
    q.model = Model::automatic;
    const Solution s = solve(q).value();
    tilt_found += s.model == Model::tilt && !s.model_misfit() ? 1 : 0;
  }
  // The F-test at 5 %: level kept in 95 % of level cases (2σ binomial over 400: ±2.2 %). A 0.05° tilt is
  // 180″ against 20″ readings: found, with a passing global test, in nine cases in ten at least (the
  // test of the tilt fit itself fails about one time in twenty).
  std::printf("auto over %d trials: level kept on level data %d, tilt found on tilted data %d\n", trials,
              level, tilt_found);
  EXPECT_GE(level, 371);
  EXPECT_GE(tilt_found, trials * 9 / 10);
}

TEST(AutomaticModel, ExactLevelSightingsStayLevel) {
  // Both models fit exact sightings to rounding; rounding is no evidence of tilt.
  Problem p = synthetic::make_problem(synthetic::runway_station(), runway_marks());
  p.model = Model::automatic;
  const Solution s = solve(p).value();
  EXPECT_EQ(s.model, Model::level) << s.model_choice;
  EXPECT_EQ(
      s.model_choice.rfind("level: tilting the turntable does not explain the sightings better (F = 0 ", 0),
      0u)
      << s.model_choice;
}

TEST(AutomaticModel, FewerThanFourMarksMeansLevelAndSaysWhy) {
  Problem p =
      synthetic::make_problem(synthetic::runway_station(), synthetic::centerline_points({-30, 10, 50}));
  p.model = Model::automatic;
  const Solution s = solve(p).value();
  EXPECT_EQ(s.model, Model::level);
  EXPECT_EQ(s.model_choice, "level: the tilt model needs 4 distinct sighted points, 3 were sighted");
}

TEST(Snooping, OneRealBlunderAmongEightNoisySightingsIsStillFound) {
  const double sigma = transforms::arcsec_to_rad(20.0);
  std::mt19937_64 rng(7);
  const int trials = 200;
  int found = 0, misfits = 0;
  for (int t = 0; t < trials; ++t) {
    Problem p = synthetic::make_problem(synthetic::runway_station(), runway_marks(), sigma, &rng);
    const std::size_t wrong = static_cast<std::size_t>(t % 8);
    p.sightings[wrong].encoder.elevation_rad += deg_to_rad(0.1);  // 18σ
    const Solution s = solve(p).value();
    found += s.residuals[wrong].outlier && flagged(s) == 1 ? 1 : 0;
    misfits += s.model_misfit() ? 1 : 0;
  }
  EXPECT_EQ(found, trials);
  EXPECT_LE(misfits, trials / 10) << "the global test after the blunder is out: about 5 % by chance";
}

}  // namespace
}  // namespace fieldtrack::calib
