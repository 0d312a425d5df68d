// The TRACK covariance's terms, each against a value worked out by hand.
#include <gtest/gtest.h>

#include "fieldtrack/transforms/angles.hpp"
#include "fieldtrack/transforms/track_covariance.hpp"

namespace fieldtrack::transforms {
namespace {

using std::chrono::milliseconds;
using std::chrono::nanoseconds;

HistoryLookup between(double fraction, milliseconds span, AzEl rate) {
  HistoryLookup l;
  l.status = HistoryStatus::interpolated;
  l.span = span;
  l.fraction = fraction;
  l.rate = rate;
  return l;
}

TEST(AngleCovariance, ReadingNoiseAveragesDownBetweenTwoSamples) {
  TrackErrorModel m;
  m.encoder_sigma_rad = 1e-4;
  // Half-way between two readings with independent errors: (0.5² + 0.5²)·σ².
  const Eigen::Matrix2d c =
      angle_covariance(m, between(0.5, milliseconds(1), {0.1, 0.1}), {}, nanoseconds(0));
  EXPECT_NEAR(c(0, 0), 0.5e-8, 1e-22);
  EXPECT_NEAR(c(1, 1), 0.5e-8, 1e-22);
  EXPECT_EQ(c(0, 1), 0.0);
  // On a sample, or with only one sample: σ².
  EXPECT_NEAR(angle_covariance(m, between(0.0, milliseconds(1), {0.1, 0.1}), {}, nanoseconds(0))(0, 0), 1e-8,
              1e-22);
  EXPECT_NEAR(angle_covariance(m, HistoryLookup{}, {}, nanoseconds(0))(0, 0), 1e-8, 1e-22);
}

TEST(AngleCovariance, TheCountDoesNotAverageDownOnAStillHead) {
  TrackErrorModel m;
  m.quantum_rad = deg_to_rad(0.01);  // Pelco-D
  const double count = m.quantum_rad * m.quantum_rad / 12.0;
  // Still: both readings round to the same count, the rounding error is one and the same.
  const Eigen::Matrix2d still =
      angle_covariance(m, between(0.5, milliseconds(50), {0, 0}), {}, nanoseconds(0));
  EXPECT_NEAR(still(0, 0), count, count * 1e-12);
  // Azimuth turning 1 °/s, 0.05° per 50 ms sample, five counts: the two rounding errors are
  // independent and halve; elevation still.
  const Eigen::Matrix2d moving =
      angle_covariance(m, between(0.5, milliseconds(50), {deg_to_rad(1.0), 0}), {}, nanoseconds(0));
  EXPECT_NEAR(moving(0, 0), 0.5 * count, count * 1e-12);
  EXPECT_NEAR(moving(1, 1), count, count * 1e-12);
}

TEST(AngleCovariance, TheBendBetweenTwoSamplesIsWhatTheNeighboursShowCappedByTheHead) {
  TrackErrorModel m;
  m.max_acceleration_rad_s2 = 2.0;
  // The neighbours show 1 rad/s² in azimuth and 5 in elevation (more than the head can: 2).
  // δ = α·f(1 − f)·Δt²/2 at the middle of a 100 ms span: 1.25e-3 and 2.5e-3 rad; variance δ²/3.
  HistoryLookup l = between(0.5, milliseconds(100), {0, 0});
  l.acceleration = {1.0, 5.0};
  const Eigen::Matrix2d c = angle_covariance(m, l, {}, nanoseconds(0));
  EXPECT_NEAR(c(0, 0), 1.25e-3 * 1.25e-3 / 3.0, 1e-15);
  EXPECT_NEAR(c(1, 1), 2.5e-3 * 2.5e-3 / 3.0, 1e-15);
  // Extrapolated half a span past the newest: f = 1.5, |f(1 − f)| = 0.75.
  l.fraction = 1.5;
  EXPECT_NEAR(angle_covariance(m, l, {}, nanoseconds(0))(1, 1), 7.5e-3 * 7.5e-3 / 3.0, 1e-15);
  // Samples that show no bend: none.
  EXPECT_EQ(angle_covariance(m, between(0.5, milliseconds(100), {0, 0}), {}, nanoseconds(0))(0, 0), 0.0);
}

TEST(AngleCovariance, TimeErrorMovesBothAxesTogether) {
  const TrackErrorModel m;
  // Turning 0.2 rad/s in azimuth, −0.1 rad/s in elevation, 1 ms of timing 1σ: the angle errors are
  // the rates times one and the same time error, fully correlated. (The two samples' own rate is
  // noise-prone and plays no part.)
  const Eigen::Matrix2d c =
      angle_covariance(m, between(0.3, milliseconds(1), {5.0, 5.0}), {0.2, -0.1}, milliseconds(1));
  EXPECT_NEAR(c(0, 0), 4e-8, 1e-20);
  EXPECT_NEAR(c(1, 1), 1e-8, 1e-20);
  EXPECT_NEAR(c(0, 1), -2e-8, 1e-20);
  EXPECT_NEAR(c(1, 0), -2e-8, 1e-20);
}

TEST(AngleCovariance, AStaleLookupCarriesTheMotionSinceTheNewestSample) {
  const TrackErrorModel m;
  HistoryLookup l = between(1.0, milliseconds(1), {0.5, 0});
  l.status = HistoryStatus::stale;
  l.age = milliseconds(100);
  // Held at the newest sample for 100 ms while turning 0.5 rad/s: 0.05 rad.
  EXPECT_NEAR(angle_covariance(m, l, {0.5, 0}, nanoseconds(0))(0, 0), 0.05 * 0.05, 1e-15);
  // The one reading held, not an extrapolation 100 spans out: σ², not ((1 − f)² + f²)·σ², and no bend.
  TrackErrorModel noisy;
  noisy.encoder_sigma_rad = 1e-4;
  noisy.max_acceleration_rad_s2 = 10.0;
  l.fraction = 101.0;
  l.acceleration = {10.0, 10.0};
  EXPECT_NEAR(angle_covariance(noisy, l, {0.0, 0.0}, nanoseconds(0))(1, 1), 1e-8, 1e-20);
}

TEST(PoseCovariance, LateralAsAnAngleDepthAsAFractionOfRange) {
  TrackErrorModel m;
  m.pose_lateral_sigma_rad = 30e-6;
  m.pose_depth_sigma_fraction = 0.001;
  const Eigen::Matrix3d c = pose_covariance(m, {0, 600, 800});  // range 1000 m
  EXPECT_NEAR(c(0, 0), 0.03 * 0.03, 1e-15);
  EXPECT_NEAR(c(1, 1), 0.03 * 0.03, 1e-15);
  EXPECT_NEAR(c(2, 2), 1.0, 1e-12);
  EXPECT_EQ(c(0, 1), 0.0);
}

TEST(PositionCovariance, HeadingAloneSwingsThePointSideways) {
  // Station at the origin looking along +Y at a point 1 km ahead; only the heading is uncertain,
  // 1e-4 rad: the point moves 0.1 m (1σ) along X and not at all along Y or Z.
  FieldChain chain;
  chain.refresh();
  const PointJacobians j = point_jacobians(chain, {0, 0}, {0, 0, 1000});
  Eigen::Matrix<double, kStationParams, kStationParams> s = Eigen::Matrix<double, 7, 7>::Zero();
  s(3, 3) = 1e-8;
  const Eigen::Matrix3d c = position_covariance(j, s, Eigen::Matrix2d::Zero(), Eigen::Matrix3d::Zero());
  EXPECT_NEAR(c(0, 0), 0.01, 1e-12);
  EXPECT_NEAR(c(1, 1), 0.0, 1e-12);
  EXPECT_NEAR(c(2, 2), 0.0, 1e-12);
  // Depth 1σ of 2 m along the optical axis is 2 m along +Y.
  const Eigen::Matrix3d d = position_covariance(
      j, Eigen::Matrix<double, 7, 7>::Zero(), Eigen::Matrix2d::Zero(), Eigen::Vector3d(0, 0, 4).asDiagonal());
  EXPECT_NEAR(d(1, 1), 4.0, 1e-12);
  EXPECT_NEAR(d(0, 0), 0.0, 1e-12);
}

TEST(PackedCovariance, RoundTripsAndSymmetrises) {
  Eigen::Matrix3d m;
  m << 4, 1, 2, 1.5, 9, 3, 2, 3, 16;
  const PackedCovariance p = pack(m);
  EXPECT_EQ(p, (PackedCovariance{4, 1.25, 2, 9, 3, 16}));
  const Eigen::Matrix3d back = unpack(p);
  EXPECT_EQ(back(1, 0), 1.25);
  EXPECT_EQ(back(0, 1), 1.25);
  EXPECT_EQ(back(2, 2), 16);
}

}  // namespace
}  // namespace fieldtrack::transforms
