// The guided calibration session over synthetic encoder streams: a known station, the angles of each
// control point from transforms::observe, seeded Gaussian noise of 20″ per sample and a slew before
// the turntable settles, at 200 Hz and 1 kHz. Every expectation is derived from the truth the test
// generated (station, angles, σ/√n), never from a number the code printed.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "fieldtrack/calib/observation_model.hpp"
#include "fieldtrack/calib/predictor.hpp"
#include "fieldtrack/calib/solve.hpp"
#include "fieldtrack/session/calibration_session.hpp"
#include "fieldtrack/transforms/angles.hpp"
#include "fieldtrack/transforms/station.hpp"

namespace fieldtrack::daemon {
namespace {

using namespace std::chrono_literals;
using std::chrono::nanoseconds;
using transforms::arcsec_to_rad;
using transforms::AzEl;
using transforms::deg_to_rad;
using transforms::rad_to_arcsec;
using transforms::wrap_pi;

constexpr double kNoiseArcsec = 20.0;
const UnixTime kT0{std::chrono::seconds(1'765'620'000)};

// docs/geometry.md, "Accuracy facts": 66 m from the centerline, 4.5 m above it.
transforms::StationPose runway_station() {
  transforms::StationPose s;
  s.position_m = {-66.0, 3.0, 4.5};
  s.heading_rad = deg_to_rad(-84.0);
  return s;
}

// P1..P6 on the centerline at -50, -30, -10, 10, 30, 50 m.
std::vector<calib::ControlPoint> runway_points() {
  std::vector<calib::ControlPoint> out;
  const double y[] = {-50, -30, -10, 10, 30, 50};
  for (int i = 0; i < 6; ++i) out.push_back({"P" + std::to_string(i + 1), {0.0, y[i], 0.0}});
  return out;
}

Eigen::Vector3d position_of(const std::vector<calib::ControlPoint>& points, const std::string& id) {
  for (const auto& p : points) {
    if (p.id == id) return p.position_m;
  }
  ADD_FAILURE() << "no point " << id;
  return Eigen::Vector3d::Zero();
}

// What the turntable does from the start of a sight: a linear slew (azimuth the shorter way round)
// from `from` to `to` lasting `slew`, then still at `to`. A non-zero creep keeps it drifting in azimuth.
struct Motion {
  AzEl from, to;
  nanoseconds slew{0};
  double creep_arcsec_per_s = 0.0;

  AzEl at(nanoseconds since_start) const {
    AzEl out = to;
    if (since_start < slew) {
      const double f = std::chrono::duration<double>(since_start) / std::chrono::duration<double>(slew);
      out.azimuth_rad = from.azimuth_rad + f * wrap_pi(to.azimuth_rad - from.azimuth_rad);
      out.elevation_rad = from.elevation_rad + f * (to.elevation_rad - from.elevation_rad);
    }
    out.azimuth_rad += arcsec_to_rad(creep_arcsec_per_s) * std::chrono::duration<double>(since_start).count();
    out.azimuth_rad = wrap_pi(out.azimuth_rad);
    return out;
  }
};

// Samples at a fixed rate with seeded Gaussian noise on both axes.
class SampleStream {
 public:
  SampleStream(double rate_hz, std::uint64_t seed, double noise_arcsec = kNoiseArcsec)
      : period_(static_cast<std::int64_t>(std::llround(1e9 / rate_hz))),
        noise_rad_(arcsec_to_rad(noise_arcsec)),
        rng_(seed) {}

  nanoseconds period() const { return period_; }

  /// The next sample of \p motion, which began at \p start; time advances one period per call.
  transforms::TimedAngles next(const Motion& motion, UnixTime start) {
    if (time_ < start) time_ = start;
    time_ += period_;
    AzEl a = motion.at(time_ - start);
    a.azimuth_rad = wrap_pi(a.azimuth_rad + noise_rad_ * normal_(rng_));
    a.elevation_rad += noise_rad_ * normal_(rng_);
    return {time_, a};
  }
  UnixTime time() const { return time_; }

 private:
  nanoseconds period_;
  double noise_rad_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  UnixTime time_ = kT0;
};

// Feeds \p motion until the sight ends or \p limit has passed.
std::optional<SightOutcome> feed(CalibrationSession& session, SampleStream& stream, const Motion& motion,
                                 UnixTime start, nanoseconds limit = 120s) {
  while (stream.time() < start + limit) {
    if (auto outcome = session.on_sample(stream.next(motion, start))) return outcome;
  }
  return std::nullopt;
}

// Starts a sight of \p id now, slews onto its true angles from \p from over \p slew, and returns how
// it ended.
std::optional<SightOutcome> sight_point(CalibrationSession& session, SampleStream& stream,
                                        const transforms::StationPose& station,
                                        const std::vector<calib::ControlPoint>& points, const std::string& id,
                                        AzEl from, nanoseconds slew = 1300ms) {
  const UnixTime start = stream.time();
  const auto begun = session.begin_sight(id, std::nullopt, start);
  if (!begun) {
    ADD_FAILURE() << begun.error().reason;
    return std::nullopt;
  }
  const Motion motion{from, transforms::observe(station, position_of(points, id)), slew};
  return feed(session, stream, motion, start);
}

SightingRecorded recorded(const std::optional<SightOutcome>& outcome) {
  const SightingRecorded kNone{};
  if (!outcome) {
    ADD_FAILURE() << "the sight did not end";
    return kNone;
  }
  if (const auto* failed = std::get_if<SightFailed>(&*outcome)) {
    ADD_FAILURE() << "the sight failed: " << failed->reason;
    return kNone;
  }
  if (!std::holds_alternative<SightingRecorded>(*outcome)) {
    ADD_FAILURE() << "not a sighting";
    return kNone;
  }
  return std::get<SightingRecorded>(*outcome);
}

SightFailed failed(const std::optional<SightOutcome>& outcome) {
  const SightFailed kNone{};
  if (!outcome || !std::holds_alternative<SightFailed>(*outcome)) {
    ADD_FAILURE() << "expected the sight to fail";
    return kNone;
  }
  return std::get<SightFailed>(*outcome);
}

// A session started on two dummy points, for the tests of the sight machinery itself.
CalibrationSession started_session(SessionConfig config = {}) {
  CalibrationSession session(config);
  const auto started = session.start({{"A", {0.0, 100.0, 0.0}}, {"B", {0.0, 200.0, 0.0}}});
  EXPECT_TRUE(started) << started.error().reason;
  return session;
}

std::string rate_name(const ::testing::TestParamInfo<double>& rate) {
  return std::to_string(static_cast<int>(rate.param)) + "Hz";
}

double seconds_between(UnixTime a, UnixTime b) {
  return std::chrono::duration<double>(b - a).count();
}

// ---------------------------------------------------------------------------------------------
// Stationarity and averaging

class Stationarity : public ::testing::TestWithParam<double> {};

TEST_P(Stationarity, WaitsForTheSlewToEndThenAveragesWithinSigmaOverRootN) {
  const double rate_hz = GetParam();
  CalibrationSession session = started_session();
  SampleStream stream(rate_hz, 7);
  const AzEl truth{deg_to_rad(-98.0), deg_to_rad(-3.4)};
  // The slew ends 2.1 s into the sight, mid-block, at 5°/s.
  const Motion motion{
      {truth.azimuth_rad + deg_to_rad(10.5), truth.elevation_rad + deg_to_rad(1.0)}, truth, 2100ms};
  ASSERT_TRUE(session.begin_sight("A", std::nullopt, kT0));
  const SightingRecorded r = recorded(feed(session, stream, motion, kT0));
  const AveragedAngles& a = r.averaged;

  const UnixTime slew_end = kT0 + motion.slew;
  const auto stationary_time = session.config().stationary_time;
  EXPECT_GE(a.settled_at, slew_end + stationary_time);
  EXPECT_LE(a.settled_at,
            slew_end + stationary_time + stationary_time / 2);  // at most two 0.25 s blocks late
  EXPECT_GE(a.first_sample, slew_end + stationary_time);
  EXPECT_GE(a.first_sample, a.settled_at);

  const int n = session.config().average_samples;
  ASSERT_EQ(a.sample_count, n);
  EXPECT_NEAR(seconds_between(a.first_sample, a.last_sample), (n - 1) / rate_hz, 1e-6);
  const double sigma_of_mean = kNoiseArcsec / std::sqrt(n);
  EXPECT_LE(std::abs(rad_to_arcsec(wrap_pi(a.angles.azimuth_rad - truth.azimuth_rad))), 4 * sigma_of_mean);
  EXPECT_LE(std::abs(rad_to_arcsec(a.angles.elevation_rad - truth.elevation_rad)), 4 * sigma_of_mean);
  // The sample standard deviation of n normals has 1σ of about σ/sqrt(2n).
  const double spread_tolerance = 4 * kNoiseArcsec / std::sqrt(2.0 * n);
  EXPECT_NEAR(a.azimuth_spread_arcsec, kNoiseArcsec, spread_tolerance);
  EXPECT_NEAR(a.elevation_spread_arcsec, kNoiseArcsec, spread_tolerance);
  EXPECT_EQ(a.restarts, 0);
}

TEST_P(Stationarity, AveragesAcrossTheAzimuthWrap) {
  CalibrationSession session = started_session();
  SampleStream stream(GetParam(), 11);
  // 5″ short of +180°: with 20″ noise the samples straddle ±180°; the slew crosses it too.
  const AzEl truth{transforms::kPi - arcsec_to_rad(5.0), deg_to_rad(-2.5)};
  const Motion motion{{deg_to_rad(-172.0), deg_to_rad(-2.5)}, truth, 1100ms};
  ASSERT_TRUE(session.begin_sight("A", std::nullopt, kT0));
  const AveragedAngles a = recorded(feed(session, stream, motion, kT0)).averaged;

  const int n = session.config().average_samples;
  EXPECT_LE(std::abs(rad_to_arcsec(wrap_pi(a.angles.azimuth_rad - truth.azimuth_rad))),
            4 * kNoiseArcsec / std::sqrt(n));
  EXPECT_GT(a.angles.azimuth_rad, -transforms::kPi);
  EXPECT_LE(a.angles.azimuth_rad, transforms::kPi);
  EXPECT_NEAR(a.azimuth_spread_arcsec, kNoiseArcsec, 4 * kNoiseArcsec / std::sqrt(2.0 * n));
  EXPECT_GE(a.settled_at, kT0 + motion.slew + session.config().stationary_time);
}

INSTANTIATE_TEST_SUITE_P(Rates, Stationarity, ::testing::Values(200.0, 1000.0), rate_name);

TEST(StationarityTimeout, ACreepingTurntableTimesOutNamingItsMotion) {
  CalibrationSession session = started_session();
  SampleStream stream(200.0, 3);
  // 36″/s of creep: the four 0.25 s block means of the last second span 36 × 0.75 = 27″.
  const Motion creep{{0.1, -0.05}, {0.1, -0.05}, 0ns, 36.0};
  ASSERT_TRUE(session.begin_sight("B", std::nullopt, kT0));
  ASSERT_FALSE(feed(session, stream, creep, kT0, 30s));
  const auto progress = session.progress();
  ASSERT_TRUE(progress && progress->azimuth_motion_arcsec && progress->elevation_motion_arcsec);
  EXPECT_EQ(progress->phase, SightPhase::settling);
  EXPECT_LT(progress->stationary_for, progress->stationary_required);
  EXPECT_NEAR(*progress->azimuth_motion_arcsec, 27.0, 4 * kNoiseArcsec / std::sqrt(50.0));
  EXPECT_LT(*progress->elevation_motion_arcsec, 10.0);
  EXPECT_EQ(progress->elapsed, 30s);
  const SightFailed f = failed(feed(session, stream, creep, kT0));
  EXPECT_EQ(f.code, SightFailureCode::timeout);
  EXPECT_EQ(f.point_id, "B");
  EXPECT_GT(stream.time(), kT0 + 60s);
  EXPECT_LE(stream.time(), kT0 + 60s + stream.period());
  const std::string prefix = "turntable not stationary within 60 s: azimuth moved ";
  ASSERT_EQ(f.reason.rfind(prefix, 0), 0u) << f.reason;
  const double moved = std::strtod(f.reason.c_str() + prefix.size(), nullptr);
  EXPECT_NEAR(moved, 27.0, 4 * kNoiseArcsec / std::sqrt(50.0));  // block means of 50 samples
  EXPECT_NE(f.reason.find("″ in the last 1.0 s (span of its 0.25 s means; tolerance 10.0″)"),
            std::string::npos)
      << f.reason;
  EXPECT_FALSE(session.sight_in_progress());
  EXPECT_TRUE(session.status().sightings.empty());
}

TEST(StationarityTimeout, NotEnoughSamplesToAverageNamesTheCount) {
  SessionConfig config;
  config.average_samples = 100000;
  CalibrationSession session = started_session(config);
  SampleStream stream(200.0, 5);
  const Motion still{{0.2, -0.06}, {0.2, -0.06}};
  ASSERT_TRUE(session.begin_sight("A", 3s, kT0));
  const SightFailed f = failed(feed(session, stream, still, kT0));
  EXPECT_EQ(f.code, SightFailureCode::timeout);
  EXPECT_EQ(f.reason.rfind("sight not finished within 3 s: ", 0), 0u) << f.reason;
  EXPECT_NE(f.reason.find(" of 100000 samples averaged"), std::string::npos) << f.reason;
}

TEST(StationarityTimeout, NoSamplesGivesTheReason) {
  CalibrationSession session = started_session();
  ASSERT_TRUE(session.begin_sight("A", std::nullopt, kT0));
  EXPECT_FALSE(session.poll(kT0 + 1999ms));
  const SightFailed f = failed(session.poll(kT0 + 2s));
  EXPECT_EQ(f.code, SightFailureCode::no_samples);
  EXPECT_EQ(f.reason, "no encoder samples for 2.0 s: device disconnected?");

  // Samples that stop: the gap counts from the last one.
  SampleStream stream(1000.0, 9);
  const Motion still{{0.2, -0.06}, {0.2, -0.06}};
  const UnixTime start = kT0 + 10s;
  ASSERT_TRUE(session.begin_sight("A", std::nullopt, start));
  for (int i = 0; i < 500; ++i) ASSERT_FALSE(session.on_sample(stream.next(still, start)));
  const UnixTime last = stream.time();
  EXPECT_FALSE(session.poll(last + 1999ms));
  const auto progress = session.progress();
  ASSERT_TRUE(progress);
  EXPECT_EQ(progress->phase, SightPhase::settling);
  EXPECT_EQ(progress->elapsed, std::chrono::duration_cast<std::chrono::milliseconds>(last + 1999ms - start));
  EXPECT_EQ(failed(session.poll(last + 2500ms)).reason, "no encoder samples for 2.5 s: device disconnected?");
}

TEST(StationarityRestart, MovingWhileAveragingStartsSettlingOver) {
  CalibrationSession session = started_session();
  SampleStream stream(200.0, 13);
  const AzEl first{0.3, -0.07};
  const AzEl second{0.3 + arcsec_to_rad(60.0), -0.07};
  ASSERT_TRUE(session.begin_sight("A", std::nullopt, kT0));
  // Still for 1.6 s (settled after about 1 s, averaging under way), then nudged by 60″ and still again.
  std::optional<SightOutcome> outcome;
  while (!outcome && stream.time() < kT0 + 1600ms)
    outcome = session.on_sample(stream.next({first, first}, kT0));
  ASSERT_FALSE(outcome);
  const auto progress = session.progress();
  ASSERT_TRUE(progress);
  EXPECT_EQ(progress->phase, SightPhase::averaging);
  EXPECT_GT(progress->samples_averaged, 0);
  const UnixTime nudge = stream.time();
  const AveragedAngles a = recorded(feed(session, stream, {first, second, 50ms}, nudge)).averaged;
  EXPECT_GE(a.restarts, 1);
  EXPECT_GE(a.settled_at, nudge + 50ms + session.config().stationary_time);
  EXPECT_LE(std::abs(rad_to_arcsec(wrap_pi(a.angles.azimuth_rad - second.azimuth_rad))),
            4 * kNoiseArcsec / std::sqrt(a.sample_count));
}

// ---------------------------------------------------------------------------------------------
// The session

class CalibrationSessionFlow : public ::testing::TestWithParam<double> {};

TEST_P(CalibrationSessionFlow, StartSightThreePointsSolveCommitRecoversTheStation) {
  const transforms::StationPose truth = runway_station();
  const std::vector<calib::ControlPoint> points = runway_points();
  CalibrationSession session{SessionConfig{}};
  ASSERT_TRUE(session.start(points));
  SampleStream stream(GetParam(), 21);

  AzEl pointing{0.0, 0.0};
  for (const std::string id : {"P1", "P6", "P3"}) {
    const SightingRecorded r = recorded(sight_point(session, stream, truth, points, id, pointing));
    EXPECT_EQ(r.point_id, id);
    pointing = r.averaged.angles;
  }
  EXPECT_EQ(session.state(), SessionState::collecting);
  const auto solved = session.solve();
  ASSERT_TRUE(solved) << solved.error().reason;
  EXPECT_EQ(session.state(), SessionState::solved);
  const calib::Solution& s = solved.value();
  EXPECT_EQ(s.method, calib::Method::least_squares);
  EXPECT_LE(std::abs(s.station.position_m.x() - truth.position_m.x()), 3 * s.sigma.x_m);
  EXPECT_LE(std::abs(s.station.position_m.y() - truth.position_m.y()), 3 * s.sigma.y_m);
  EXPECT_LE(std::abs(s.station.position_m.z() - truth.position_m.z()), 3 * s.sigma.z_m);
  EXPECT_LE(std::abs(wrap_pi(s.station.heading_rad - truth.heading_rad)), 3 * s.sigma.heading_rad);

  // The advice after the third sighting predicted the heading 1σ the solution reports.
  const auto advice = session.status().advice;
  ASSERT_TRUE(advice && advice->predicted);
  EXPECT_NEAR(advice->heading_sigma_rad, s.sigma.heading_rad, 0.05 * s.sigma.heading_rad);

  const UnixTime now = stream.time() + 1s;
  std::optional<CommitCandidate> installed;
  const auto committed = session.commit(now, [&](const CommitCandidate& c) -> std::optional<std::string> {
    installed = c;
    return std::nullopt;
  });
  ASSERT_TRUE(committed) << committed.error().reason;
  ASSERT_TRUE(installed);
  EXPECT_EQ(session.state(), SessionState::idle);
  EXPECT_FALSE(session.status().solution);
  const CommitCandidate& c = committed.value();
  EXPECT_EQ(c.committed_at, now);
  ASSERT_EQ(c.problem.sightings.size(), 3u);
  EXPECT_EQ(c.problem.sightings[1].point_id, "P6");
  EXPECT_EQ(c.problem.control_points.size(), points.size());
  EXPECT_EQ(c.sightings.size(), 3u);
  EXPECT_EQ(c.solution.station.position_m, s.station.position_m);
  EXPECT_EQ(c.solution.station.heading_rad, s.station.heading_rad);
  EXPECT_EQ(installed->solution.station.heading_rad, s.station.heading_rad);
  // Each sighting's σ from the model with its own N (no count known here): sqrt(aim² + encoder²/N).
  const double aim = session.config().aim_sigma_arcsec, encoder = session.config().encoder_sigma_arcsec;
  for (std::size_t i = 0; i < c.problem.sightings.size(); ++i) {
    const double n = c.sightings[i].sample_count;
    EXPECT_NEAR(rad_to_arcsec(c.problem.sightings[i].sigma_rad), std::sqrt(aim * aim + encoder * encoder / n),
                1e-9);
    EXPECT_DOUBLE_EQ(c.solution.residuals[i].sigma_rad, c.problem.sightings[i].sigma_rad);
  }
}

INSTANTIATE_TEST_SUITE_P(Rates, CalibrationSessionFlow, ::testing::Values(200.0, 1000.0), rate_name);

bool contains(const std::vector<std::string>& warnings, const std::string& part) {
  for (const std::string& w : warnings) {
    if (w.find(part) != std::string::npos) return true;
  }
  return false;
}

TEST(CalibrationSession, AdviceNamesTheNextPointAndTheRequirementFlagsFlip) {
  const transforms::StationPose truth = runway_station();
  const std::vector<calib::ControlPoint> points = runway_points();
  SessionConfig config;  // a sighting σ of exactly 20″: all aim, no encoder noise, no count known
  config.aim_sigma_arcsec = 20.0;
  config.encoder_sigma_arcsec = 0.0;
  CalibrationSession session{config};
  const auto first = session.start(points);
  ASSERT_TRUE(first);
  ASSERT_TRUE(first.value().next);
  EXPECT_EQ(first.value().next->point_id, "P1");
  EXPECT_EQ(first.value().summary, "sight a first point, e.g. P1");
  SampleStream stream(1000.0, 31);

  // One point: no station yet; the farthest from P3 (at -10 m) is P6 (at +50 m).
  Advice a = recorded(sight_point(session, stream, truth, points, "P3", {})).advice;
  EXPECT_FALSE(a.predicted);
  EXPECT_EQ(a.distinct_points, 1);
  ASSERT_TRUE(a.next);
  EXPECT_EQ(a.next->point_id, "P6");
  EXPECT_EQ(a.summary, "sight another point: two are needed; P6 is the farthest from P3 (60.0 m)");
  EXPECT_TRUE(a.another_point_helps);
  EXPECT_TRUE(contains(a.warnings, "no redundancy"));

  // Two close points (±10 m): predicted, but the heading misses 0.1° (docs/geometry.md: Y comes from the
  // ratio of two small elevations); the azimuth spread is about 17°.
  a = recorded(sight_point(session, stream, truth, points, "P4", {})).advice;
  ASSERT_TRUE(a.predicted) << a.summary;
  std::vector<calib::PlannedPoint> plan;
  for (const auto& p : points) plan.push_back({p.position_m, p.id == "P3" || p.id == "P4" ? 1 : 0});
  const auto at_truth = calib::predict(truth, calib::Model::level, plan, arcsec_to_rad(20.0));
  ASSERT_TRUE(at_truth);
  EXPECT_NEAR(a.heading_sigma_rad, at_truth.value().heading_sigma_rad,
              0.02 * at_truth.value().heading_sigma_rad);
  EXPECT_GT(a.heading_sigma_rad, calib::kHeadingRequirementRad);
  EXPECT_FALSE(a.meets_heading);
  EXPECT_FALSE(a.meets_requirement);
  EXPECT_TRUE(a.another_point_helps);
  ASSERT_TRUE(a.next);
  EXPECT_EQ(a.summary.rfind("sight " + a.next->point_id + " next: heading 1σ ", 0), 0u) << a.summary;
  EXPECT_LT(a.next->heading_sigma_rad, a.heading_sigma_rad);
  EXPECT_TRUE(contains(a.warnings, "azimuth spread"));
  EXPECT_TRUE(contains(a.warnings, "no redundancy"));
  EXPECT_EQ(a.sightings_per_point[2].sightings, 1);
  EXPECT_EQ(a.sightings_per_point[0].sightings, 0);

  // Follow the advice: the third point meets the requirement.
  const std::string third = a.next->point_id;
  a = recorded(sight_point(session, stream, truth, points, third, {})).advice;
  EXPECT_TRUE(a.meets_heading);
  EXPECT_TRUE(a.meets_distance);
  EXPECT_TRUE(a.meets_requirement);
  EXPECT_LE(a.heading_sigma_rad, calib::kHeadingRequirementRad);
  EXPECT_FALSE(contains(a.warnings, "no redundancy"));

  // Keep following it until another point no longer helps; that has to happen within the six points.
  for (int i = 0; i < 6 && a.another_point_helps; ++i) {
    ASSERT_TRUE(a.next);
    a = recorded(sight_point(session, stream, truth, points, a.next->point_id, {})).advice;
  }
  EXPECT_FALSE(a.another_point_helps);
  EXPECT_EQ(a.summary.rfind("requirement met (heading 1σ ", 0), 0u) << a.summary;
}

TEST(CalibrationSession, AdviceWarnsAboutALowElevationBeforeASolution) {
  const transforms::StationPose truth = runway_station();
  std::vector<calib::ControlPoint> points = runway_points();
  points.push_back({"FAR", {0.0, 200.0, 0.0}});  // 1.24° below the horizon
  CalibrationSession session{SessionConfig{}};
  ASSERT_TRUE(session.start(points));
  SampleStream stream(1000.0, 41);
  const Advice a = recorded(sight_point(session, stream, truth, points, "FAR", {})).advice;
  EXPECT_TRUE(contains(a.warnings, "point FAR: |elevation| 1."));
  EXPECT_TRUE(contains(a.warnings, "below the recommended 2°"));
  ASSERT_TRUE(a.next);
  EXPECT_EQ(a.next->point_id, "P1");  // the farthest from FAR
}

// ---------------------------------------------------------------------------------------------
// Commands per state

LiveCalibration live_calibration(const transforms::StationPose& station,
                                 const std::vector<calib::ControlPoint>& points) {
  LiveCalibration live;
  live.station = station;
  live.covariance = Eigen::MatrixXd::Identity(4, 4) * 1e-8;
  live.sigma_rad = arcsec_to_rad(20.0);
  live.control_points = points;
  return live;
}

enum class Setup { idle, started, with_sightings, solved, sighting, checking };
enum class Command { start, sight, cancel, solve, commit, check };

struct Row {
  Setup setup;
  Command command;
  std::optional<SessionErrorCode> expected;  // nullopt: accepted
};

const char* name(Setup s) {
  static const char* kNames[] = {"idle", "started", "with_sightings", "solved", "sighting", "checking"};
  return kNames[static_cast<int>(s)];
}
const char* name(Command c) {
  static const char* kNames[] = {"start", "sight", "cancel", "solve", "commit", "check"};
  return kNames[static_cast<int>(c)];
}

// A session in \p setup; sightings are exact (noise-free) so that set-up never depends on luck.
CalibrationSession make(Setup setup, SampleStream& stream) {
  const transforms::StationPose truth = runway_station();
  const std::vector<calib::ControlPoint> points = runway_points();
  CalibrationSession session{SessionConfig{}};
  if (setup == Setup::checking) {
    EXPECT_TRUE(session.begin_check("P1", live_calibration(truth, points), std::nullopt, stream.time()));
    return session;
  }
  if (setup == Setup::idle) return session;
  EXPECT_TRUE(session.start(points));
  if (setup == Setup::started) return session;
  if (setup == Setup::sighting) {
    EXPECT_TRUE(session.begin_sight("P2", std::nullopt, stream.time()));
    return session;
  }
  for (const std::string id : {"P1", "P6", "P3"})
    recorded(sight_point(session, stream, truth, points, id, {}));
  if (setup == Setup::solved) {
    EXPECT_TRUE(session.solve());
  }
  return session;
}

std::optional<SessionErrorCode> run(CalibrationSession& session, Command command, UnixTime now) {
  const auto code = [](const auto& result) -> std::optional<SessionErrorCode> {
    if (result) return std::nullopt;
    return result.error().code;
  };
  switch (command) {
    case Command::start:
      return code(session.start(runway_points()));
    case Command::sight:
      return code(session.begin_sight("P2", std::nullopt, now));
    case Command::cancel:
      return code(session.cancel_sight());
    case Command::solve:
      return code(session.solve());
    case Command::commit:
      return code(session.commit(now, [](const CommitCandidate&) { return std::optional<std::string>{}; }));
    case Command::check:
      return code(
          session.begin_check("P2", live_calibration(runway_station(), runway_points()), std::nullopt, now));
  }
  return std::nullopt;
}

TEST(CalibrationSession, EachCommandInEachStateIsAcceptedOrRefusedAsDocumented) {
  using E = SessionErrorCode;
  const std::optional<E> ok;
  const Row rows[] = {
      {Setup::idle, Command::start, ok},
      {Setup::idle, Command::sight, E::wrong_state},
      {Setup::idle, Command::cancel, E::wrong_state},
      {Setup::idle, Command::solve, E::wrong_state},
      {Setup::idle, Command::commit, E::wrong_state},
      {Setup::idle, Command::check, ok},
      {Setup::started, Command::start, E::wrong_state},
      {Setup::started, Command::sight, ok},
      {Setup::started, Command::cancel, E::wrong_state},
      {Setup::started, Command::solve, E::not_solvable},  // no sightings: calib refuses
      {Setup::started, Command::commit, E::wrong_state},
      {Setup::started, Command::check, ok},
      {Setup::with_sightings, Command::start, E::wrong_state},
      {Setup::with_sightings, Command::sight, ok},
      {Setup::with_sightings, Command::cancel, E::wrong_state},
      {Setup::with_sightings, Command::solve, ok},
      {Setup::with_sightings, Command::commit, E::wrong_state},  // not solved
      {Setup::with_sightings, Command::check, ok},
      {Setup::solved, Command::start, E::wrong_state},
      {Setup::solved, Command::sight, ok},
      {Setup::solved, Command::cancel, E::wrong_state},
      {Setup::solved, Command::solve, ok},
      {Setup::solved, Command::commit, ok},
      {Setup::solved, Command::check, ok},
      {Setup::sighting, Command::start, E::busy},
      {Setup::sighting, Command::sight, E::busy},
      {Setup::sighting, Command::cancel, ok},
      {Setup::sighting, Command::solve, E::busy},
      {Setup::sighting, Command::commit, E::busy},
      {Setup::sighting, Command::check, E::busy},
      {Setup::checking, Command::start, E::busy},
      {Setup::checking, Command::sight, E::busy},
      {Setup::checking, Command::cancel, ok},
      {Setup::checking, Command::solve, E::busy},
      {Setup::checking, Command::commit, E::busy},
      {Setup::checking, Command::check, E::busy},
  };
  for (const Row& row : rows) {
    SampleStream stream(1000.0, 51);
    CalibrationSession session = make(row.setup, stream);
    const SessionState before = session.state();
    const auto got = run(session, row.command, stream.time());
    EXPECT_EQ(got, row.expected) << name(row.command) << " in " << name(row.setup) << ": got "
                                 << (got ? to_string(*got) : "ok");
    if (row.expected) {
      EXPECT_EQ(session.state(), before) << "a refused command changed the state";
    }
  }
}

TEST(CalibrationSession, RefusalsSayWhy) {
  CalibrationSession session{SessionConfig{}};
  const auto solve = session.solve();
  ASSERT_FALSE(solve);
  EXPECT_EQ(solve.error().reason,
            "solve: wrong state: no calibration session (start one with calib start --points FILE)");
  ASSERT_TRUE(session.start(runway_points()));
  const auto unknown = session.begin_sight("P9", std::nullopt, kT0);
  ASSERT_FALSE(unknown);
  EXPECT_EQ(unknown.error().code, SessionErrorCode::bad_input);
  EXPECT_EQ(unknown.error().reason, "sight: unknown point \"P9\" (points: P1, P2, P3, P4, P5, P6)");
  const auto zero = session.begin_sight("P1", 0ms, kT0);
  ASSERT_FALSE(zero);
  EXPECT_EQ(zero.error().reason, "timeout: expected 1..3600000 ms, got 0 ms");
  ASSERT_TRUE(session.begin_sight("P1", std::nullopt, kT0));
  const auto second = session.begin_sight("P2", std::nullopt, kT0);
  ASSERT_FALSE(second);
  EXPECT_EQ(second.error().reason, "sight: busy: a sight of P1 is in progress (cancel it or wait)");
  ASSERT_TRUE(session.cancel_sight());
  const auto not_solvable = session.solve();
  ASSERT_FALSE(not_solvable);
  EXPECT_EQ(not_solvable.error().code, SessionErrorCode::not_solvable);
  EXPECT_EQ(not_solvable.error().calib_code, calib::ErrorCode::degenerate);
  EXPECT_EQ(session.state(), SessionState::collecting);
}

TEST(CalibrationSession, CommitNeedsAFreshSolveAndSurvivesAFailedInstall) {
  SampleStream stream(1000.0, 61);
  CalibrationSession session = make(Setup::solved, stream);
  const auto no_install = [](const CommitCandidate&) { return std::optional<std::string>{}; };

  // A sight started and cancelled in solved adds nothing: the solve stays fresh.
  ASSERT_TRUE(session.begin_sight("P4", std::nullopt, stream.time()));
  ASSERT_TRUE(session.cancel_sight());
  EXPECT_EQ(session.state(), SessionState::solved);

  // A recorded sighting makes it stale.
  recorded(sight_point(session, stream, runway_station(), runway_points(), "P4", {}));
  EXPECT_EQ(session.state(), SessionState::collecting);
  const auto stale = session.commit(stream.time(), no_install);
  ASSERT_FALSE(stale);
  EXPECT_EQ(stale.error().code, SessionErrorCode::wrong_state);
  EXPECT_EQ(stale.error().reason,
            "commit: wrong state: sightings were added since the last solve; solve again");

  ASSERT_TRUE(session.solve());
  const auto refused =
      session.commit(stream.time(), [](const CommitCandidate& c) -> std::optional<std::string> {
        EXPECT_EQ(c.problem.sightings.size(), 4u);
        return "store: disk full";
      });
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code, SessionErrorCode::install_failed);
  EXPECT_EQ(refused.error().reason, "commit: store: disk full");
  EXPECT_EQ(session.state(), SessionState::solved);
  EXPECT_EQ(session.status().sightings.size(), 4u);

  const auto committed = session.commit(stream.time(), no_install);
  ASSERT_TRUE(committed);
  EXPECT_EQ(committed.value().problem.sightings.size(), 4u);
  EXPECT_EQ(session.state(), SessionState::idle);
  EXPECT_TRUE(session.status().sightings.empty());
}

// A station 0.05°/−0.03° off level with a 0.02° index error, solved as level: the global test calls it a
// misfit, and commit refuses to install it unless forced; with the auto model the same sightings solve as
// tilt and commit.
TEST(CalibrationSession, AMisfitSolutionIsCommittedOnlyWhenForced) {
  transforms::StationPose truth = runway_station();
  truth.tilt_x_rad = transforms::deg_to_rad(0.05);
  truth.tilt_y_rad = transforms::deg_to_rad(-0.03);
  truth.elevation_index_rad = transforms::deg_to_rad(0.02);
  const auto no_install = [](const CommitCandidate&) { return std::optional<std::string>{}; };
  // Marks on both sides of the centerline and at several heights: tilt is only separable from height
  // and heading with such a spread.
  const std::vector<calib::ControlPoint> marks = {
      {"P1", {0, -150, 0}},   {"P2", {0, -40, 0}},   {"P3", {0, 60, 0}},     {"P4", {0, 400, 0}},
      {"P5", {22, -80, 0.2}}, {"P6", {22, 20, 0.1}}, {"P7", {22, 150, 0.3}}, {"P8", {-30, 250, 0.4}}};
  for (const calib::Model model : {calib::Model::level, calib::Model::automatic}) {
    SessionConfig config;
    config.model = model;
    CalibrationSession session{config};
    ASSERT_TRUE(session.start(marks));
    SampleStream stream(200.0, 71);
    AzEl pointing{0.0, 0.0};
    for (const std::string id : {"P1", "P2", "P3", "P4", "P5", "P6", "P7", "P8"})
      pointing = recorded(sight_point(session, stream, truth, marks, id, pointing)).averaged.angles;
    const auto solved = session.solve();
    ASSERT_TRUE(solved) << solved.error().reason;
    if (model == calib::Model::automatic) {
      EXPECT_EQ(solved.value().model, calib::Model::tilt) << solved.value().model_choice;
      EXPECT_FALSE(solved.value().model_misfit());
      EXPECT_TRUE(session.commit(stream.time(), no_install));
      continue;
    }
    ASSERT_TRUE(solved.value().model_misfit()) << solved.value().global_test.chi2;
    const auto refused = session.commit(stream.time(), no_install);
    ASSERT_FALSE(refused);
    EXPECT_EQ(refused.error().code, SessionErrorCode::wrong_state);
    EXPECT_EQ(refused.error().reason.rfind("commit: refused: the solution is a model misfit", 0), 0u)
        << refused.error().reason;
    EXPECT_EQ(session.state(), SessionState::solved) << "the sightings are kept";
    const auto forced = session.commit(stream.time(), no_install, true);
    ASSERT_TRUE(forced) << forced.error().reason;
    EXPECT_TRUE(forced.value().solution.model_misfit());
  }
}

// The default model is auto: with 3 points the advice is the level model's (tilt needs 4), and once the
// sightings show the tilt, the advice predicts the tilt model the solve takes, never a level fiction.
TEST(CalibrationSession, TheDefaultAutoModelAdvisesWithTheModelTheSolveTakes) {
  ASSERT_EQ(SessionConfig{}.model, calib::Model::automatic);
  transforms::StationPose truth = runway_station();
  truth.tilt_x_rad = transforms::deg_to_rad(0.05);
  truth.tilt_y_rad = transforms::deg_to_rad(-0.03);
  truth.elevation_index_rad = transforms::deg_to_rad(0.02);
  const std::vector<calib::ControlPoint> marks = {
      {"P1", {0, -150, 0}},   {"P2", {0, -40, 0}},   {"P3", {0, 60, 0}},     {"P4", {0, 400, 0}},
      {"P5", {22, -80, 0.2}}, {"P6", {22, 20, 0.1}}, {"P7", {22, 150, 0.3}}, {"P8", {-30, 250, 0.4}}};
  CalibrationSession session{SessionConfig{}};
  ASSERT_TRUE(session.start(marks));
  SampleStream stream(200.0, 73);
  AzEl pointing{0.0, 0.0};
  const auto expected_heading_sigma = [&](calib::Model model) {
    calib::Problem p;  // the session's problem, as the advice solves it
    p.control_points = marks;
    p.sightings = session.status().sightings;
    p.sigma_rad = session.sighting_sigma().of_average(session.config().average_samples);
    p.model = calib::Model::automatic;
    const calib::Solution provisional = calib::solve(p).value();
    EXPECT_EQ(provisional.model, model) << provisional.model_choice;
    std::vector<calib::PlannedPoint> plan;
    for (const auto& m : marks) {
      int n = 0;
      for (const auto& r : provisional.residuals) n += r.point_id == m.id && !r.outlier ? 1 : 0;
      plan.push_back({m.position_m, n});
    }
    const double sigma = session.sighting_sigma().of_average(session.config().average_samples);
    return calib::predict(provisional.station, model, plan, sigma).value().heading_sigma_rad;
  };
  Advice advice;
  for (const std::string id : {"P1", "P4", "P5"}) {
    const SightingRecorded r = recorded(sight_point(session, stream, truth, marks, id, pointing));
    pointing = r.averaged.angles;
    advice = r.advice;
  }
  ASSERT_TRUE(advice.predicted) << advice.summary;
  EXPECT_NEAR(advice.heading_sigma_rad, expected_heading_sigma(calib::Model::level),
              1e-6 * advice.heading_sigma_rad);
  for (const std::string id : {"P2", "P3", "P6", "P7", "P8"}) {
    const SightingRecorded r = recorded(sight_point(session, stream, truth, marks, id, pointing));
    pointing = r.averaged.angles;
    advice = r.advice;
  }
  ASSERT_TRUE(advice.predicted) << advice.summary;
  EXPECT_NEAR(advice.heading_sigma_rad, expected_heading_sigma(calib::Model::tilt),
              1e-6 * advice.heading_sigma_rad);
  const auto solved = session.solve();
  ASSERT_TRUE(solved) << solved.error().reason;
  EXPECT_EQ(solved.value().model, calib::Model::tilt);
  EXPECT_FALSE(solved.value().model_misfit());
}

TEST(CalibrationSession, AbortEndsTheSessionAndTheSight) {
  SampleStream stream(1000.0, 71);
  CalibrationSession session = make(Setup::with_sightings, stream);
  ASSERT_TRUE(session.begin_sight("P2", std::nullopt, stream.time()));
  const Aborted a = session.abort();
  EXPECT_TRUE(a.ended_session);
  EXPECT_TRUE(a.cancelled_sight);
  EXPECT_EQ(session.state(), SessionState::idle);
  EXPECT_FALSE(session.sight_in_progress());
  EXPECT_FALSE(session.on_sample(stream.next({}, stream.time())));
  EXPECT_TRUE(session.status().sightings.empty());
  const Aborted again = session.abort();
  EXPECT_FALSE(again.ended_session);
  EXPECT_FALSE(again.cancelled_sight);
}

TEST(CalibrationSession, StartRefusesBadPointsWithTheReason) {
  struct Case {
    std::vector<calib::ControlPoint> points;
    const char* reason;
  };
  const double nan = std::nan("");
  const Case cases[] = {
      {{{"P1", {0, 0, 0}}}, "control_points: need at least 2 points, got 1"},
      {{{"P1", {0, 0, 0}}, {"P1", {0, 10, 0}}},
       "control_points[1]: duplicate id \"P1\" (first at control_points[0])"},
      {{{"P1", {0, 0, 0}}, {"P2", {0, nan, 0}}}, "control_points[1].y: must be finite, got nan"},
      {{{"", {0, 0, 0}}, {"P2", {0, 1, 0}}}, "control_points[0].id: must not be empty"},
  };
  for (const Case& c : cases) {
    CalibrationSession session{SessionConfig{}};
    const auto started = session.start(c.points);
    ASSERT_FALSE(started) << c.reason;
    EXPECT_EQ(started.error().code, SessionErrorCode::bad_input);
    EXPECT_EQ(started.error().reason, c.reason);
    EXPECT_EQ(session.state(), SessionState::idle);
  }
}

TEST(CalibrationSession, ConfigErrorsNameTheKey) {
  EXPECT_EQ(SessionConfig{}.validate(), std::nullopt);
  SessionConfig c;
  c.average_samples = 0;
  EXPECT_EQ(c.validate(), "calibration.average_samples: expected 1..100000, got 0");
  c = {};
  c.stationary_tolerance_arcsec = -1;
  EXPECT_EQ(c.validate(), "calibration.stationary_tolerance_arcsec: expected > 0 and <= 3600, got -1");
  c = {};
  c.sight_timeout = std::chrono::seconds(0);
  EXPECT_EQ(c.validate(), "calibration.sight_timeout_s: expected 1..3600, got 0");
  c = {};
  c.aim_sigma_arcsec = std::nan("");
  EXPECT_EQ(c.validate(), "calibration.aim_sigma_arcsec: expected 0..3600, got nan");
  c = {};
  c.encoder_sigma_arcsec = -1;
  EXPECT_EQ(c.validate(), "device.encoder_sigma_arcsec: expected 0..3600, got -1");
  c = {};
  c.aim_sigma_arcsec = c.encoder_sigma_arcsec = 0;
  EXPECT_EQ(c.validate(),
            "calibration.aim_sigma_arcsec and device.encoder_sigma_arcsec: both 0; a sighting needs a σ > 0");
  c = {};
  c.average_samples = 0;
  EXPECT_THROW(CalibrationSession{c}, std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Drift check

TEST(CalibrationSession, CheckAcceptsTheTrueCalibrationAndFlagsAHeadingShiftedBy02Degrees) {
  const transforms::StationPose truth = runway_station();
  const std::vector<calib::ControlPoint> points = runway_points();
  // A good live calibration: six points, 20″ noise per sighting, solved by calib.
  calib::Problem problem;
  problem.control_points = points;
  std::mt19937_64 rng(81);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (const auto& p : points) {
    AzEl a = transforms::observe(truth, p.position_m);
    a.azimuth_rad += arcsec_to_rad(20.0) * normal(rng);
    a.elevation_rad += arcsec_to_rad(20.0) * normal(rng);
    problem.sightings.push_back({p.id, a});
  }
  const auto solved = calib::solve(problem);
  ASSERT_TRUE(solved) << solved.error().reason;
  LiveCalibration good{solved.value().station, solved.value().covariance, problem.sigma_rad, points};
  LiveCalibration shifted = good;
  shifted.station.heading_rad += deg_to_rad(0.2);

  SampleStream stream(1000.0, 83);
  CalibrationSession session{SessionConfig{}};
  const auto check = [&](const LiveCalibration& live) {
    const UnixTime start = stream.time();
    EXPECT_TRUE(session.begin_check("P2", live, std::nullopt, start));
    const AzEl on_point = transforms::observe(truth, points[1].position_m);
    const auto outcome =
        feed(session, stream, {{on_point.azimuth_rad + 0.2, on_point.elevation_rad}, on_point, 1s}, start);
    EXPECT_TRUE(outcome && std::holds_alternative<CheckCompleted>(*outcome));
    return outcome ? std::get<CheckCompleted>(*outcome) : CheckCompleted{};
  };

  const CheckCompleted ok = check(good);
  const int n = session.config().average_samples;
  EXPECT_EQ(ok.point_id, "P2");
  EXPECT_EQ(ok.averaged.sample_count, n);
  const double aim = session.config().aim_sigma_arcsec;  // no count known: sqrt(aim² + 20²/n)
  EXPECT_NEAR(ok.check.sighting_sigma_arcsec, std::sqrt(aim * aim + 400.0 / n), 1e-9);
  // The predicted σ is the calibration's own, propagated, combined with the sighting's.
  const auto predicted = calib::predict_angles(good.station, calib::Model::level, points[1].position_m);
  const double from_calibration =
      std::sqrt((predicted.J_angles_state * good.covariance * predicted.J_angles_state.transpose())(0, 0));
  EXPECT_NEAR(ok.check.azimuth_calibration_sigma_arcsec, rad_to_arcsec(from_calibration), 1e-6);
  EXPECT_NEAR(ok.check.azimuth_sigma_arcsec,
              std::hypot(rad_to_arcsec(from_calibration), ok.check.sighting_sigma_arcsec), 1e-6);
  EXPECT_TRUE(ok.check.within_3_sigma)
      << ok.check.azimuth_residual_arcsec << "″ vs σ " << ok.check.azimuth_sigma_arcsec;
  EXPECT_LE(ok.check.normalized, 3.0);

  const CheckCompleted bad = check(shifted);
  EXPECT_FALSE(bad.check.within_3_sigma);
  // A heading larger by 0.2° predicts azimuths smaller by 0.2°: the residual is +720″.
  EXPECT_NEAR(bad.check.azimuth_residual_arcsec, 720.0 + ok.check.azimuth_residual_arcsec,
              4 * ok.check.sighting_sigma_arcsec);
  EXPECT_GT(bad.check.normalized, 3.0);
  EXPECT_NEAR(bad.check.elevation_residual_arcsec, ok.check.elevation_residual_arcsec,
              4 * ok.check.sighting_sigma_arcsec);

  // A check records nothing and leaves the state alone.
  EXPECT_EQ(session.state(), SessionState::idle);
  EXPECT_TRUE(session.status().sightings.empty());
}

// A still Pelco-D head: every reading is the same 0.01° count, so a check's averaged sight is rounded
// by up to ±18″ whatever N is. The session's σ for it is the sighting model's (aim, encoder/N, q²/12)
// with the count the driver reports, combined with the calibration's own covariance.
struct PelcoCheckRun {
  int checks = 0;
  int passed = 0;                       // within 3σ on both axes
  double mean_z2 = 0.0;                 // mean of (residual/σ)² over both axes
  int failed_at_sigma_over_root_n = 0;  // the same residuals against the old σ/√N (20″, N readings)
  double worst_normalized = 0.0;
};

// Draws \p count marks 40..500 m from the station in any direction, 0..3 m high.
std::vector<calib::ControlPoint> random_marks(std::mt19937_64& rng, int count) {
  std::uniform_real_distribution<double> range(40.0, 500.0), bearing(-transforms::kPi, transforms::kPi),
      height(0.0, 3.0);
  std::vector<calib::ControlPoint> out;
  const Eigen::Vector3d foot = runway_station().position_m;
  for (int i = 0; i < count; ++i) {
    const double r = range(rng), b = bearing(rng);
    out.push_back(
        {"M" + std::to_string(i + 1), {foot.x() + r * std::sin(b), foot.y() + r * std::cos(b), height(rng)}});
  }
  return out;
}

// \p calibrations good calibrations (the truth moved by a draw from the covariance they report), each
// checked at \p marks_each marks drawn afresh; the operator's aim misses by \p aim_arcsec (1σ) or, with
// 0, is exact. Seeds here were chosen once and never tuned against the outcome.
PelcoCheckRun run_pelco_checks(int calibrations, int marks_each, double aim_arcsec, std::uint64_t seed) {
  constexpr double kQuantumRad = 0.01 * transforms::kRadPerDeg;
  constexpr double kRateHz = 50.0;  // a Pelco-D head polled at 9600 Bd
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  SessionConfig config;
  config.aim_sigma_arcsec = aim_arcsec;
  config.encoder_sigma_arcsec = 0.0;  // a still head's counts do not scatter: only the aim and the rounding
  if (aim_arcsec == 0.0) config.encoder_sigma_arcsec = 0.5;  // the model needs some σ > 0
  CalibrationSession session{config};
  session.set_encoder_quantum(kQuantumRad);
  const double sighting_rad = session.sighting_sigma().of_average(config.average_samples);
  const transforms::StationPose truth = runway_station();
  PelcoCheckRun out;
  UnixTime now = kT0;
  for (int c = 0; c < calibrations; ++c) {
    // The calibration: 8 marks sighted with this same σ; its station is the truth moved by a draw
    // from the covariance the predictor gives for them, which is what it reports.
    const std::vector<calib::ControlPoint> surveyed = random_marks(rng, 8);
    std::vector<calib::PlannedPoint> plan;
    for (const auto& m : surveyed) plan.push_back({m.position_m, 1});
    const auto predicted = calib::predict(truth, calib::Model::level, plan, sighting_rad);
    if (!predicted) {
      ADD_FAILURE() << predicted.error().reason;
      return out;
    }
    const Eigen::MatrixXd cov = predicted.value().covariance;
    const Eigen::MatrixXd L = Eigen::LLT<Eigen::MatrixXd>(cov).matrixL();
    Eigen::Vector4d draw;
    for (int k = 0; k < 4; ++k) draw[k] = normal(rng);
    const Eigen::Vector4d delta = L * draw;
    LiveCalibration live;
    live.station = truth;
    live.station.position_m += delta.head<3>();
    live.station.heading_rad += delta[3];
    live.covariance = cov;
    live.sigma_rad = sighting_rad;
    live.control_points = random_marks(rng, marks_each);
    for (const auto& mark : live.control_points) {
      AzEl aim = transforms::observe(truth, mark.position_m);
      aim.azimuth_rad += arcsec_to_rad(aim_arcsec) * normal(rng);
      aim.elevation_rad += arcsec_to_rad(aim_arcsec) * normal(rng);
      const AzEl reading{wrap_pi(std::round(aim.azimuth_rad / kQuantumRad) * kQuantumRad),
                         std::round(aim.elevation_rad / kQuantumRad) * kQuantumRad};
      if (!session.begin_check(mark.id, live, std::nullopt, now)) {
        ADD_FAILURE() << "check of " << mark.id << " refused";
        return out;
      }
      std::optional<SightOutcome> outcome;
      for (int k = 0; k < 100000 && !outcome; ++k) {
        now += nanoseconds(static_cast<std::int64_t>(1e9 / kRateHz));
        outcome = session.on_sample({now, reading});
      }
      if (!outcome || !std::holds_alternative<CheckCompleted>(*outcome)) {
        ADD_FAILURE() << "check of " << mark.id << " did not complete";
        return out;
      }
      if (std::get<CheckCompleted>(*outcome).averaged.sample_count != config.average_samples) {
        ADD_FAILURE() << "check of " << mark.id << " averaged "
                      << std::get<CheckCompleted>(*outcome).averaged.sample_count << " samples";
        return out;
      }
      const CheckResult& r = std::get<CheckCompleted>(*outcome).check;
      ++out.checks;
      out.passed += r.within_3_sigma ? 1 : 0;
      const double za = r.azimuth_residual_arcsec / r.azimuth_sigma_arcsec;
      const double ze = r.elevation_residual_arcsec / r.elevation_sigma_arcsec;
      out.mean_z2 += za * za + ze * ze;
      out.worst_normalized = std::max(out.worst_normalized, r.normalized);
      // What the check said before: 20″/√N for the sighting, the same calibration part.
      const double old_sighting = 20.0 / std::sqrt(static_cast<double>(config.average_samples));
      const double old_az = std::hypot(old_sighting, r.azimuth_calibration_sigma_arcsec);
      const double old_el = std::hypot(old_sighting, r.elevation_calibration_sigma_arcsec);
      if (std::abs(r.azimuth_residual_arcsec) > 3 * old_az ||
          std::abs(r.elevation_residual_arcsec) > 3 * old_el)
        ++out.failed_at_sigma_over_root_n;
    }
  }
  out.mean_z2 /= 2.0 * out.checks;
  return out;
}

TEST(CalibrationSession, PelcoCheckOnAGoodCalibrationPassesAtTheRateItsSigmaPromises) {
  // 40 calibrations × 25 marks, the operator's aim 5″ (1σ). If the residuals were normal, both axes
  // within 3σ would happen 0.9973² = 99.46 % of the time; the rounding is uniform (lighter tails), so the
  // rate can only be higher. Allowed: 99.46 % − 0.5 % (4.7 binomial σ at 1000 checks). The σ must not be
  // inflated to get there either: the mean (r/σ)² per axis is 1 ± 0.1 (about 4 of its standard errors).
  const PelcoCheckRun run = run_pelco_checks(40, 25, 5.0, 0x5e1c'0001);
  ASSERT_EQ(run.checks, 1000);
  const double rate = static_cast<double>(run.passed) / run.checks;
  std::printf(
      "Pelco-D still head, aim 5″: %d checks, %.2f %% within 3σ (normal: 99.46 %%), mean (r/σ)² %.3f, "
      "worst %.2fσ; with σ/√N %.1f %% would have failed\n",
      run.checks, 100.0 * rate, run.mean_z2, run.worst_normalized,
      100.0 * run.failed_at_sigma_over_root_n / run.checks);
  EXPECT_GE(rate, 0.9946 - 0.005);
  EXPECT_NEAR(run.mean_z2, 1.0, 0.1);
}

TEST(CalibrationSession, PelcoCheckWithTheHeadExactlyOnTheMarkNoLongerCriesWolf) {
  // issue 11's measured case: a good calibration, the head exactly on each mark, so the residual is the
  // rounding (≤ 18″) plus the calibration's error. σ/√N called some 1 in 5 of these a drift.
  const PelcoCheckRun run = run_pelco_checks(20, 25, 0.0, 0x5e1c'0002);
  ASSERT_EQ(run.checks, 500);
  std::printf("Pelco-D still head, exact aim: %d checks, %d within 3σ, worst %.2fσ; with σ/√N %d failed\n",
              run.checks, run.passed, run.worst_normalized, run.failed_at_sigma_over_root_n);
  EXPECT_EQ(run.passed, run.checks);
  EXPECT_LT(run.worst_normalized, 3.0);
  EXPECT_GT(run.failed_at_sigma_over_root_n, run.checks / 10);  // the old σ did cry wolf on these
}

TEST(CalibrationSession, CheckRefusesAnUnknownPointAndABadCovariance) {
  CalibrationSession session{SessionConfig{}};
  LiveCalibration live = live_calibration(runway_station(), runway_points());
  const auto unknown = session.begin_check("X", live, std::nullopt, kT0);
  ASSERT_FALSE(unknown);
  EXPECT_EQ(unknown.error().reason,
            "check: unknown point \"X\" (points of the live calibration: P1, P2, P3, P4, P5, P6)");
  live.covariance = Eigen::MatrixXd::Identity(3, 3);
  const auto bad = session.begin_check("P1", live, std::nullopt, kT0);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, SessionErrorCode::bad_input);
  EXPECT_FALSE(session.sight_in_progress());
}

}  // namespace
}  // namespace fieldtrack::daemon
