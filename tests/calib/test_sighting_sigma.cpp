// The sighting σ: the model σ² = σ_aim² + σ_encoder²/N + q²/12 worked by hand, and the solver weighting
// each sighting by its own σ (calib::Sighting::sigma_rad): a sighting of σ/√2 counts as two of σ, a
// uniform scale of every σ scales the covariance and leaves the station alone, a loud sighting with a
// σ to match is not a blunder, and a σ that is not a number is refused naming the sighting.
#include <gtest/gtest.h>

#include <random>

#include "fieldtrack/calib/sighting_sigma.hpp"
#include "fieldtrack/calib/solve.hpp"
#include "fieldtrack/transforms/angles.hpp"
#include "synthetic.hpp"

namespace fieldtrack::calib {
namespace {

using transforms::arcsec_to_rad;
using transforms::rad_to_arcsec;

constexpr double kSigmaRad = 20.0 * transforms::kRadPerArcsec;

std::vector<Eigen::Vector3d> marks() {
  return {{0, -150, 0}, {0, -40, 0}, {0, 60, 0}, {0, 400, 0}, {22, -80, 0.2}, {22, 150, 0.3}};
}

Problem noisy_problem(uint64_t seed) {
  std::mt19937_64 rng(seed);
  return synthetic::make_problem(synthetic::runway_station(), marks(), kSigmaRad, &rng);
}

TEST(SightingSigma, TheModelWorkedByHand) {
  // Pelco-D: q = 0.01° = 36″; aim 5″, encoder 20″, 200 readings:
  // σ² = 25 + 400/200 + 1296/12 = 25 + 2 + 108 = 135 (″²), σ = 11.619″.
  const SightingSigma pelco{arcsec_to_rad(5.0), arcsec_to_rad(20.0), arcsec_to_rad(36.0)};
  EXPECT_NEAR(rad_to_arcsec(pelco.of_average(200)), std::sqrt(135.0), 1e-9);
  // One reading, no aim: 400 + 108 = 508, 22.539″.
  EXPECT_NEAR(rad_to_arcsec(pelco.of_reading()), std::sqrt(508.0), 1e-9);
  // One averaged reading carries the whole encoder noise: 25 + 400 + 108 = 533; n < 1 counts as 1.
  EXPECT_NEAR(rad_to_arcsec(pelco.of_average(1)), std::sqrt(533.0), 1e-9);
  EXPECT_NEAR(rad_to_arcsec(pelco.of_average(0)), std::sqrt(533.0), 1e-9);
  // No count known and no aim: the old σ/√N.
  const SightingSigma plain{0.0, arcsec_to_rad(20.0), 0.0};
  EXPECT_NEAR(rad_to_arcsec(plain.of_average(200)), 20.0 / std::sqrt(200.0), 1e-12);
}

TEST(PerSightingSigma, EqualToTheProblemsChangesNothing) {
  const Problem base = noisy_problem(401);
  Problem same = base;
  for (Sighting& s : same.sightings) s.sigma_rad = base.sigma_rad;
  const Solution a = solve(base).value(), b = solve(same).value();
  EXPECT_LT((a.station.position_m - b.station.position_m).norm(), 1e-9);
  EXPECT_NEAR(a.global_test.chi2, b.global_test.chi2, 1e-9);
  EXPECT_LT((a.covariance - b.covariance).norm(), 1e-12 * a.covariance.norm());
  for (const Residual& r : b.residuals) EXPECT_DOUBLE_EQ(r.sigma_rad, base.sigma_rad);
}

TEST(PerSightingSigma, ScalingEverySigmaScalesTheCovarianceNotTheStation) {
  const Problem base = noisy_problem(402);
  Problem doubled = base;
  for (Sighting& s : doubled.sightings) s.sigma_rad = 2.0 * base.sigma_rad;
  const Solution a = solve(base).value(), b = solve(doubled).value();
  EXPECT_LT((a.station.position_m - b.station.position_m).norm(), 1e-7);
  EXPECT_NEAR(b.global_test.chi2, a.global_test.chi2 / 4.0, 1e-9 * a.global_test.chi2);
  EXPECT_LT((b.covariance - 4.0 * a.covariance).norm(), 1e-6 * b.covariance.norm());
  EXPECT_NEAR(b.sigma.heading_rad, 2.0 * a.sigma.heading_rad, 1e-6 * b.sigma.heading_rad);
  for (size_t i = 0; i < a.residuals.size(); ++i) {
    EXPECT_DOUBLE_EQ(b.residuals[i].sigma_rad, 2.0 * base.sigma_rad);
    EXPECT_NEAR(b.residuals[i].normalized, a.residuals[i].normalized / 2.0, 1e-6);
  }
}

TEST(PerSightingSigma, ASightingOfSigmaOverRootTwoCountsAsTwoOfSigma) {
  // Weighted least squares: weight 2 on one sighting gives the same normal equations, and so the same
  // station, covariance and χ², as that sighting taken twice at weight 1.
  const Problem base = noisy_problem(403);
  Problem weighted = base;
  weighted.sightings[2].sigma_rad = base.sigma_rad / std::sqrt(2.0);
  Problem repeated = base;
  repeated.sightings.push_back(base.sightings[2]);
  const Solution w = solve(weighted).value(), r = solve(repeated).value();
  EXPECT_LT((w.station.position_m - r.station.position_m).norm(), 1e-7);
  EXPECT_NEAR(synthetic::heading_error_rad(w.station, r.station), 0.0, 1e-10);
  EXPECT_LT((w.covariance - r.covariance).norm(), 1e-6 * r.covariance.norm());
  EXPECT_NEAR(w.global_test.chi2, r.global_test.chi2, 1e-6 * r.global_test.chi2);
  EXPECT_EQ(w.global_test.redundancy + 2, r.global_test.redundancy);
  EXPECT_NEAR(w.residuals[2].sigma_rad, base.sigma_rad / std::sqrt(2.0), 1e-18);
}

TEST(PerSightingSigma, ALoudSightingWithASigmaToMatchIsNoBlunder) {
  // 150″ off on one sighting: 7.5σ for the problem's 20″, a blunder; 1.5σ for its own 100″.
  Problem loud = synthetic::make_problem(synthetic::runway_station(), marks());
  loud.sightings[1].encoder.azimuth_rad += arcsec_to_rad(150.0);
  const Solution flagged = solve(loud).value();
  EXPECT_TRUE(flagged.residuals[1].outlier);
  loud.sightings[1].sigma_rad = arcsec_to_rad(100.0);
  const Solution kept = solve(loud).value();
  EXPECT_FALSE(kept.residuals[1].outlier);
  EXPECT_TRUE(kept.global_test.passed()) << kept.global_test.chi2 << " > " << kept.global_test.critical;
  EXPECT_FALSE(kept.model_misfit());
  EXPECT_DOUBLE_EQ(kept.residuals[1].sigma_rad, arcsec_to_rad(100.0));
}

TEST(PerSightingSigma, ASigmaThatIsNotANumberIsRefusedNamingTheSighting) {
  for (const double bad : {-1.0 * kSigmaRad, std::nan(""), std::numeric_limits<double>::infinity()}) {
    Problem p = noisy_problem(404);
    p.sightings[3].sigma_rad = bad;
    const Result<Solution> r = solve(p);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, ErrorCode::bad_input);
    EXPECT_EQ(r.error().reason.rfind("sightings[3].sigma_arcsec: ", 0), 0u) << r.error().reason;
  }
}

}  // namespace
}  // namespace fieldtrack::calib
