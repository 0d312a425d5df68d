// POSE -> TRACK on the live path: field positions against an independently placed target, time
// alignment on a slewing turntable, the status of every degraded case, calibration swaps.
#include <gtest/gtest.h>

#include "fieldtrack/transforms/angles.hpp"
#include "live_path.hpp"

namespace fieldtrack::daemon {
namespace {

using namespace std::chrono_literals;
using transforms::deg_to_rad;

constexpr std::int64_t kT0 = 1'765'620'000'000'000'000;

transforms::UnixTime at_ns(std::int64_t offset_ns) {
  return transforms::UnixTime(std::chrono::nanoseconds(kT0 + offset_ns));
}

std::shared_ptr<const LiveStation> calibration(const char* id, double heading_deg) {
  auto c = std::make_shared<LiveStation>();
  c->id = id;
  c->station.position_m = {-66.0, 300.0, 4.5};
  c->station.heading_rad = deg_to_rad(heading_deg);
  return c;
}

PoseMessage pose_on_axis(std::int64_t offset_ns, double range_m) {
  PoseMessage pose;
  pose.target = "A1";
  pose.seq = 7;
  pose.t_ns = kT0 + offset_ns;
  pose.position_m = {0.0, 0.0, range_m};
  return pose;
}

TEST(LivePath, TargetOnTheOpticalAxisLandsWhereItIs) {
  LivePath live({});
  const auto cal = calibration("cal-1", -35.0);
  live.set_calibration(cal);
  const Eigen::Vector3d target_G(12.0, 845.0, 41.7);
  const auto angles = transforms::observe(cal->station, target_G);
  live.on_sample({at_ns(0), angles});
  live.on_sample({at_ns(1'000'000), angles});
  const double range = (target_G - cal->station.position_m).norm();
  const TrackMessage track = live.convert(pose_on_axis(500'000, range));
  EXPECT_EQ(track.status, TrackStatus::ok);
  EXPECT_EQ(track.calibration, "cal-1");
  EXPECT_EQ(track.target, "A1");
  EXPECT_EQ(track.source_seq, 7u);
  EXPECT_NEAR(track.position_m[0], 12.0, 1e-9);
  EXPECT_NEAR(track.position_m[1], 845.0, 1e-9);
  EXPECT_NEAR(track.position_m[2], 41.7, 1e-9);
  EXPECT_NEAR(track.azimuth_deg, transforms::rad_to_deg(angles.azimuth_rad), 1e-12);
  EXPECT_NEAR(track.encoder_age_ms, 0.5, 1e-9);
  EXPECT_FALSE(track.orientation_wxyz.has_value());
}

TEST(LivePath, InterpolationFollowsASlewAndLatestSampleDoesNot) {
  // 20 deg/s in azimuth, 1 kHz encoder; frames 0.7 ms after a sample, converted after the next
  // sample arrived (the usual case: the frame is processed a few ms after exposure).
  LivePath live({});
  live.set_calibration(calibration("cal-1", 0.0));
  const auto azimuth_at = [](std::int64_t ns) { return deg_to_rad(20.0) * static_cast<double>(ns) * 1e-9; };
  double worst_interpolated = 0.0, worst_latest = 0.0;
  for (int i = 0; i < 200; ++i) {
    const std::int64_t t = i * 1'000'000;
    live.on_sample({at_ns(t), {azimuth_at(t), deg_to_rad(3.0)}});
    if (i < 2) continue;
    const std::int64_t frame = t - 1'300'000;  // between samples i-2 and i-1
    const TrackMessage track = live.convert(pose_on_axis(frame, 1000.0));
    const double true_az = azimuth_at(frame);
    worst_interpolated = std::max(worst_interpolated, std::abs(deg_to_rad(track.azimuth_deg) - true_az));
    worst_latest = std::max(worst_latest, std::abs(live.history().newest().angles.azimuth_rad - true_az));
  }
  EXPECT_LT(transforms::rad_to_deg(worst_interpolated), 1e-9);
  // 1.3 ms at 20 deg/s is 0.026 deg: the latest sample misses by that much.
  EXPECT_NEAR(transforms::rad_to_deg(worst_latest), 0.026, 1e-6);
}

TEST(LivePath, StatusOfEveryDegradedCase) {
  LivePathConfig config;
  config.limits = {20ms, 250ms};
  LivePath live(config);
  EXPECT_EQ(live.convert(pose_on_axis(0, 10)).status, TrackStatus::no_encoder);

  live.on_sample({at_ns(0), {0.0, 0.0}});
  live.on_sample({at_ns(10'000'000), {0.0, 0.0}});
  const TrackMessage uncal = live.convert(pose_on_axis(5'000'000, 10));
  EXPECT_EQ(uncal.status, TrackStatus::uncalibrated);
  EXPECT_EQ(uncal.calibration, "");
  // Uncalibrated positions are in R: at zero angles the optical axis is +Y_R.
  EXPECT_NEAR(uncal.position_m[1], 10.0, 1e-12);

  live.set_calibration(calibration("cal-1", 0.0));
  EXPECT_EQ(live.convert(pose_on_axis(5'000'000, 10)).status, TrackStatus::ok);
  EXPECT_EQ(live.convert(pose_on_axis(25'000'000, 10)).status, TrackStatus::extrapolated);
  EXPECT_EQ(live.convert(pose_on_axis(31'000'000, 10)).status, TrackStatus::stale_encoder);
  EXPECT_EQ(live.convert(pose_on_axis(-1, 10)).status, TrackStatus::stale_encoder);

  live.on_sample({at_ns(2'000'000'000), {0.0, 0.0}});  // the device was away for two seconds
  EXPECT_EQ(live.convert(pose_on_axis(1'000'000'000, 10)).status, TrackStatus::stale_encoder);

  live.on_sample({at_ns(1'000'000'000), {0.0, 0.0}});  // out of order: ignored, counted
  EXPECT_EQ(live.counters().samples_out_of_order, 1u);
  EXPECT_EQ(live.counters().samples, 3u);
  EXPECT_EQ(live.counters().tracks, 7u);
  EXPECT_EQ(live.counters().tracks_by_status[static_cast<int>(TrackStatus::stale_encoder)], 3u);
}

// A 20 deg/s azimuth slew sampled at 1 kHz for 200 ms, each sample stamped with \p uncertainty.
void slew_with_uncertainty(LivePath& live, std::chrono::nanoseconds uncertainty, double rate_deg_s = 20.0) {
  live.set_time_uncertainty(uncertainty);
  for (int i = 0; i <= 200; ++i) {
    const std::int64_t t = i * 1'000'000;
    live.on_sample({at_ns(t), {deg_to_rad(rate_deg_s) * static_cast<double>(t) * 1e-9, deg_to_rad(3.0)}});
  }
}

TEST(LivePath, TimeUncertainWhenTheUncertaintyCostsMoreThanTheAngleBound) {
  // At 20 deg/s the 0.005 deg bound is 0.25 ms: 0.24 ms passes, 0.26 ms does not.
  for (const auto& [uncertainty, expected] :
       {std::pair{240us, TrackStatus::ok}, std::pair{260us, TrackStatus::time_uncertain}}) {
    LivePath live({});
    live.set_calibration(calibration("cal-1", 0.0));
    slew_with_uncertainty(live, uncertainty);
    EXPECT_EQ(live.convert(pose_on_axis(150'500'000, 1000.0)).status, expected) << uncertainty.count();
    // Beyond the newest sample, an extrapolation is judged by the same rule.
    const TrackStatus past = expected == TrackStatus::ok ? TrackStatus::extrapolated : expected;
    EXPECT_EQ(live.convert(pose_on_axis(205'000'000, 1000.0)).status, past) << uncertainty.count();
  }
  // Without a calibration the frame is the first thing to know.
  LivePath uncalibrated({});
  slew_with_uncertainty(uncalibrated, 1ms);
  EXPECT_EQ(uncalibrated.convert(pose_on_axis(150'500'000, 1000.0)).status, TrackStatus::uncalibrated);
}

TEST(LivePath, TimeUncertainPastThePlainBoundEvenStandingStill) {
  for (const auto& [uncertainty, expected] :
       {std::pair{1900us, TrackStatus::ok}, std::pair{2100us, TrackStatus::time_uncertain}}) {
    LivePath live({});
    live.set_calibration(calibration("cal-1", 0.0));
    slew_with_uncertainty(live, uncertainty, 0.0);
    EXPECT_EQ(live.convert(pose_on_axis(150'500'000, 1000.0)).status, expected) << uncertainty.count();
  }
  LivePathConfig config;
  config.max_time_uncertainty = 5ms;
  LivePath looser(config);
  looser.set_calibration(calibration("cal-1", 0.0));
  slew_with_uncertainty(looser, 4ms, 0.0);
  EXPECT_EQ(looser.convert(pose_on_axis(150'500'000, 1000.0)).status, TrackStatus::ok);
}

TEST(LivePath, TheUncertaintyIsThatOfTheSamplesAroundTheFrame) {
  // Samples up to 100 ms were stamped with 1 ms of doubt (a stall), those after with 10 us.
  LivePath live({});
  live.set_calibration(calibration("cal-1", 0.0));
  for (int i = 0; i <= 200; ++i) {
    const std::int64_t t = i * 1'000'000;
    live.set_time_uncertainty(i <= 100 ? std::optional(std::chrono::nanoseconds(1ms)) : 10us);
    live.on_sample({at_ns(t), {deg_to_rad(20.0) * static_cast<double>(t) * 1e-9, 0.0}});
  }
  EXPECT_EQ(live.convert(pose_on_axis(99'500'000, 1000.0)).status, TrackStatus::time_uncertain);
  EXPECT_EQ(live.convert(pose_on_axis(100'500'000, 1000.0)).status, TrackStatus::time_uncertain);
  EXPECT_EQ(live.convert(pose_on_axis(101'500'000, 1000.0)).status, TrackStatus::ok);
  // A driver that cannot say leaves only the alignment to judge.
  live.set_time_uncertainty(std::nullopt);
  live.on_sample({at_ns(201'000'000), {deg_to_rad(20.0) * 0.201, 0.0}});
  EXPECT_EQ(live.convert(pose_on_axis(200'500'000, 1000.0)).status, TrackStatus::ok);
  EXPECT_EQ(live.counters().tracks_by_status[static_cast<int>(TrackStatus::time_uncertain)], 2u);
}

TEST(LivePath, LatestAlignmentIsTimeUncertainOnAMovingTurntable) {
  // The newest sample is 1.3 ms after the frame: at 20 deg/s that is 0.026 deg, over the bound;
  // standing still it costs nothing.
  LivePathConfig config;
  config.alignment = TimeAlignment::latest;
  for (const auto& [rate, expected] :
       {std::pair{20.0, TrackStatus::time_uncertain}, std::pair{0.0, TrackStatus::ok}}) {
    LivePath live(config);
    live.set_calibration(calibration("cal-1", 0.0));
    slew_with_uncertainty(live, 0us, rate);
    EXPECT_EQ(live.convert(pose_on_axis(198'700'000, 1000.0)).status, expected) << rate;
  }
}

// A live path whose only error is the one a test names.
LivePathConfig without_errors() {
  LivePathConfig config;
  config.errors = {};
  return config;
}

Eigen::Matrix3d covariance_of(const TrackMessage& track) {
  EXPECT_TRUE(track.position_cov_m2.has_value());
  return transforms::unpack(track.position_cov_m2.value_or(std::array<double, 6>{}));
}

TEST(TrackCovariance, TheCalibrationsHeadingSwingsATrackAcrossTheLineOfSight) {
  // Station at (-66, 300, 4.5) with heading 0, head at zero angles: the optical axis is +Y. A heading
  // σ of 1e-4 rad swings a target 1000 m out by 0.1 m along X; X, Y, Z position σ of 0.01, 0.02,
  // 0.03 m pass straight through.
  LivePath live(without_errors());
  calib::Solution solution;
  solution.station.position_m = {-66.0, 300.0, 4.5};
  solution.covariance = Eigen::Vector4d(1e-4, 4e-4, 9e-4, 1e-8).asDiagonal();  // a level solution
  live.set_calibration(make_live_station("cal-1", solution));
  live.on_sample({at_ns(0), {0.0, 0.0}});
  live.on_sample({at_ns(1'000'000), {0.0, 0.0}});
  const TrackMessage track = live.convert(pose_on_axis(500'000, 1000.0));
  const Eigen::Matrix3d c = covariance_of(track);
  EXPECT_NEAR(c(0, 0), 1e-4 + 0.01, 1e-12);
  EXPECT_NEAR(c(1, 1), 4e-4, 1e-12);
  EXPECT_NEAR(c(2, 2), 9e-4, 1e-12);
  EXPECT_NEAR(c(0, 1), 0.0, 1e-12);
  ASSERT_TRUE(track.position_sigma_m.has_value());
  EXPECT_NEAR((*track.position_sigma_m)[0], std::sqrt(0.0101), 1e-12);
  EXPECT_NEAR((*track.position_sigma_m)[2], 0.03, 1e-12);
}

TEST(TrackCovariance, APoseCovarianceIsRotatedIntoTheField) {
  // At zero angles and heading 0: x_C is +X, y_C is −Z, z_C is +Y. So xx, yy, zz of 1, 4, 9 in C
  // are 1, 9, 4 in G, and a C correlation of x with y (0.5) is one of X with −Z.
  LivePath live(without_errors());
  live.set_calibration(calibration("cal-1", 0.0));
  live.on_sample({at_ns(0), {0.0, 0.0}});
  live.on_sample({at_ns(1'000'000), {0.0, 0.0}});
  PoseMessage pose = pose_on_axis(500'000, 200.0);
  pose.position_cov_m2 = std::array<double, 6>{1, 0.5, 0, 4, 0, 9};
  const Eigen::Matrix3d c = covariance_of(live.convert(pose));
  EXPECT_NEAR(c(0, 0), 1.0, 1e-12);
  EXPECT_NEAR(c(1, 1), 9.0, 1e-12);
  EXPECT_NEAR(c(2, 2), 4.0, 1e-12);
  EXPECT_NEAR(c(0, 2), -0.5, 1e-12);
  // Without one, the configured model: 30 µrad across, 0.1 % of range along the axis.
  LivePathConfig config = without_errors();
  config.errors.pose_lateral_sigma_rad = 30e-6;
  config.errors.pose_depth_sigma_fraction = 0.001;
  LivePath modelled(config);
  modelled.set_calibration(calibration("cal-1", 0.0));
  modelled.on_sample({at_ns(0), {0.0, 0.0}});
  modelled.on_sample({at_ns(1'000'000), {0.0, 0.0}});
  const Eigen::Matrix3d m = covariance_of(modelled.convert(pose_on_axis(500'000, 2000.0)));
  EXPECT_NEAR(m(0, 0), 0.06 * 0.06, 1e-12);
  EXPECT_NEAR(m(2, 2), 0.06 * 0.06, 1e-12);
  EXPECT_NEAR(m(1, 1), 4.0, 1e-12);
}

TEST(TrackCovariance, EncoderNoiseTimeAndCountEnterThroughTheAngles) {
  // 10 arcsec of reading noise, half-way between two samples: (0.5² + 0.5²)·σ² per axis; at 1000 m
  // an azimuth error moves the target along X, an elevation error along Z.
  LivePathConfig config = without_errors();
  config.errors.encoder_sigma_rad = transforms::arcsec_to_rad(10.0);
  LivePath live(config);
  live.set_calibration(calibration("cal-1", 0.0));
  live.on_sample({at_ns(0), {0.0, 0.0}});
  live.on_sample({at_ns(1'000'000), {0.0, 0.0}});
  const double sigma_m = 1000.0 * transforms::arcsec_to_rad(10.0);
  const Eigen::Matrix3d c = covariance_of(live.convert(pose_on_axis(500'000, 1000.0)));
  EXPECT_NEAR(c(0, 0), 0.5 * sigma_m * sigma_m, 1e-12);
  EXPECT_NEAR(c(2, 2), 0.5 * sigma_m * sigma_m, 1e-12);
  EXPECT_NEAR(c(1, 1), 0.0, 1e-12);

  // A Pelco-D count of 0.01° on a head standing still: q²/12 whatever the interpolation.
  LivePath pelco(without_errors());
  pelco.set_encoder_quantum(deg_to_rad(0.01));
  pelco.set_calibration(calibration("cal-1", 0.0));
  pelco.on_sample({at_ns(0), {0.0, 0.0}});
  pelco.on_sample({at_ns(50'000'000), {0.0, 0.0}});
  const double q_m = 1000.0 * deg_to_rad(0.01);
  EXPECT_NEAR(covariance_of(pelco.convert(pose_on_axis(25'000'000, 1000.0)))(0, 0), q_m * q_m / 12.0, 1e-12);

  // A time stamp good to ±u (uniform: σ = u/√3) on a 20°/s azimuth slew.
  LivePath timed(without_errors());
  timed.set_calibration(calibration("cal-1", 0.0));
  slew_with_uncertainty(timed, 100us);
  const TrackMessage track = timed.convert(pose_on_axis(150'500'000, 1000.0));
  // An azimuth turn moves the target by its horizontal distance, 1000 m × cos(3°) at elevation 3°.
  const double along_m = 1000.0 * std::cos(deg_to_rad(3.0)) * deg_to_rad(20.0) * 100e-6 / std::sqrt(3.0);
  const Eigen::Matrix3d t = covariance_of(track);
  EXPECT_NEAR(t(0, 0) + t(1, 1) + t(2, 2), along_m * along_m, along_m * along_m * 1e-6);
}

TEST(TrackCovariance, APoseBeyondAnyRangeStillGivesATrackWithoutOne) {
  LivePath live({});
  live.set_calibration(calibration("cal-1", 0.0));
  live.on_sample({at_ns(0), {0.0, 0.0}});
  live.on_sample({at_ns(1'000'000), {0.0, 0.0}});
  const TrackMessage far = live.convert(pose_on_axis(500'000, 1e300));  // r² overflows
  EXPECT_FALSE(far.position_cov_m2.has_value());
  EXPECT_FALSE(far.position_sigma_m.has_value());
  EXPECT_TRUE(encode_track(far)) << "published, not dropped";
  EXPECT_TRUE(live.convert(pose_on_axis(500'000, 1e3)).position_cov_m2.has_value());
}

TEST(TrackCovariance, NoEncoderNoCovarianceAndALevelSolutionHasNoTiltTerms) {
  LivePath live({});
  EXPECT_FALSE(live.convert(pose_on_axis(0, 10)).position_cov_m2.has_value());

  calib::Solution level;
  level.covariance = Eigen::Matrix4d::Identity() * 2.0;
  const auto station = make_live_station("cal-1", level);
  const Eigen::Matrix4d level_part = station->covariance.topLeftCorner<4, 4>();
  EXPECT_TRUE(level_part.isApprox(Eigen::Matrix4d::Identity() * 2.0));
  EXPECT_EQ(station->covariance.bottomRows<3>().cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(station->covariance.rightCols<3>().cwiseAbs().maxCoeff(), 0.0);
  calib::Solution tilt;
  tilt.model = calib::Model::tilt;
  tilt.covariance = Eigen::MatrixXd::Identity(7, 7) * 3.0;
  EXPECT_EQ(make_live_station("cal-2", tilt)->covariance(6, 6), 3.0);
  // Level chosen by auto: the tilt the sightings could not rule out rides along.
  level.unresolved_tilt_covariance = Eigen::Matrix3d::Identity() * 5.0;
  const auto with_bound = make_live_station("cal-3", level);
  EXPECT_EQ(with_bound->covariance(4, 4), 5.0);
  EXPECT_EQ(with_bound->covariance(6, 6), 5.0);
  EXPECT_EQ(with_bound->covariance(3, 4), 0.0);
}

TEST(LivePath, AWallClockStepOfTwoSecondsEitherWayIsFollowedAtTheNextSample) {
  for (const std::int64_t step_ns : {2'000'000'000LL, -2'000'000'000LL}) {
    LivePath live({});
    live.set_calibration(calibration("cal-1", 0.0));
    for (int i = 0; i <= 100; ++i) live.on_sample({at_ns(i * 1'000'000), {0.0, 0.0}});
    // The host clock steps: the samples that follow, and the POSEs, are in the new time scale.
    live.time_scale_changed();
    const std::int64_t after = 101'000'000 + step_ns;
    live.on_sample({at_ns(after), {0.0, 0.0}});
    live.on_sample({at_ns(after + 1'000'000), {0.0, 0.0}});
    EXPECT_EQ(live.counters().samples_out_of_order, 0u) << step_ns;
    EXPECT_EQ(live.counters().time_scale_changes, 1u);
    EXPECT_EQ(live.convert(pose_on_axis(after + 500'000, 10)).status, TrackStatus::ok) << step_ns;
    // A POSE still in the old scale is not bridged to the new samples.
    EXPECT_EQ(live.convert(pose_on_axis(50'000'000, 10)).status, TrackStatus::stale_encoder) << step_ns;
  }
}

TEST(LivePath, CalibrationSwapAppliesFromTheNextTrack) {
  LivePath live({});
  live.on_sample({at_ns(0), {0.0, 0.0}});
  live.on_sample({at_ns(1'000'000), {0.0, 0.0}});
  live.set_calibration(calibration("old", 0.0));
  const TrackMessage before = live.convert(pose_on_axis(500'000, 100));
  live.set_calibration(calibration("new", 90.0));
  const TrackMessage after = live.convert(pose_on_axis(500'000, 100));
  EXPECT_EQ(before.calibration, "old");
  EXPECT_NEAR(before.position_m[0], -66.0, 1e-9);  // straight along +Y of G
  EXPECT_NEAR(before.position_m[1], 400.0, 1e-9);
  EXPECT_EQ(after.calibration, "new");
  EXPECT_NEAR(after.position_m[0], -166.0, 1e-9);  // heading 90: along -X of G
  EXPECT_NEAR(after.position_m[1], 300.0, 1e-9);
}

TEST(LivePath, OrientationIsComposedThroughTheChain) {
  LivePath live({});
  live.set_calibration(calibration("cal", 90.0));
  live.on_sample({at_ns(0), {0.0, 0.0}});
  live.on_sample({at_ns(1'000'000), {0.0, 0.0}});
  PoseMessage pose = pose_on_axis(500'000, 50);
  pose.orientation_wxyz = std::array<double, 4>{1.0, 0.0, 0.0, 0.0};
  const TrackMessage track = live.convert(pose);
  ASSERT_TRUE(track.orientation_wxyz.has_value());
  const auto& q = *track.orientation_wxyz;
  const Eigen::Matrix3d R = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).toRotationMatrix();
  // The target's z axis (aligned with the optical axis) points along the line of sight: -X of G.
  EXPECT_LT((R * Eigen::Vector3d::UnitZ() - Eigen::Vector3d(-1, 0, 0)).norm(), 1e-12);
  // Its y axis (image down) points down in G.
  EXPECT_LT((R * Eigen::Vector3d::UnitY() - Eigen::Vector3d(0, 0, -1)).norm(), 1e-12);
  EXPECT_GE(q[0], 0.0);
}

}  // namespace
}  // namespace fieldtrack::daemon
