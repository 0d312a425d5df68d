// POSE -> TRACK: T_G_P = T_G_R * T_R_E(angles at t_ns) * T_E_C * T_C_P.
#include "live_path.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "fieldtrack/transforms/angles.hpp"
#include "fieldtrack/transforms/track_covariance.hpp"

namespace fieldtrack::daemon {

namespace {

// nullopt when lo <= value <= hi (so never for NaN), else `<key>: expected lo..hi, got value`.
std::optional<std::string> check_range(const std::string& key, double value, double lo, double hi) {
  if (value >= lo && value <= hi) return std::nullopt;
  std::ostringstream s;
  s << key << ": expected " << lo << ".." << hi << ", got " << value;
  return s.str();
}

// A duration the config gives in (possibly fractional) milliseconds.
std::optional<std::string> check_ms(const char* key, std::chrono::nanoseconds value, double lo_ms,
                                    double hi_ms) {
  return check_range(key, static_cast<double>(value.count()) / 1e6, lo_ms, hi_ms);
}

TrackStatus status_of(transforms::HistoryStatus history, bool calibrated, bool time_uncertain) {
  switch (history) {
    case transforms::HistoryStatus::empty:
      return TrackStatus::no_encoder;
    case transforms::HistoryStatus::stale:
    case transforms::HistoryStatus::gap:
    case transforms::HistoryStatus::too_old:
      return TrackStatus::stale_encoder;
    case transforms::HistoryStatus::extrapolated:
      if (!calibrated) return TrackStatus::uncalibrated;
      return time_uncertain ? TrackStatus::time_uncertain : TrackStatus::extrapolated;
    case transforms::HistoryStatus::interpolated:
      break;
  }
  if (!calibrated) return TrackStatus::uncalibrated;
  return time_uncertain ? TrackStatus::time_uncertain : TrackStatus::ok;
}

// The turntable's angular rate at t in rad/s per axis, from the angles at t (\p now) and 50 ms before (long
// enough that encoder noise does not pass for motion). Zero when the history cannot say (then only
// the plain time bound judges the time, and no motion enters the covariance).
transforms::AzEl turning_rate(const transforms::EncoderHistory& history, transforms::UnixTime t,
                              const transforms::HistoryLookup& now, const transforms::HistoryLimits& limits) {
  constexpr auto kSpan = std::chrono::milliseconds(50);
  const auto usable = [](const transforms::HistoryLookup& l) {
    return l.status == transforms::HistoryStatus::interpolated ||
           l.status == transforms::HistoryStatus::extrapolated;
  };
  const transforms::HistoryLookup before = history.at(t - kSpan, limits);
  if (!usable(before) || !usable(now)) return {};
  const double span_s = std::chrono::duration<double>(kSpan).count();
  return {transforms::wrap_pi(now.angles.azimuth_rad - before.angles.azimuth_rad) / span_s,
          (now.angles.elevation_rad - before.angles.elevation_rad) / span_s};
}

// Small turns of the azimuth and elevation axes, which are perpendicular, turn the camera by their
// root sum square.
double turning_deg_s(transforms::AzEl rate) {
  return transforms::rad_to_deg(std::hypot(rate.azimuth_rad, rate.elevation_rad));
}

transforms::RigidTransform pose_in_camera(const PoseMessage& pose) {
  const Eigen::Vector3d p_C(pose.position_m[0], pose.position_m[1], pose.position_m[2]);
  if (!pose.orientation_wxyz) return {Eigen::Matrix3d::Identity(), p_C};
  const auto& q = *pose.orientation_wxyz;
  return transforms::RigidTransform::from_quaternion(Eigen::Quaterniond(q[0], q[1], q[2], q[3]), p_C);
}

}  // namespace

transforms::TrackErrorModel default_track_errors() {
  transforms::TrackErrorModel m;
  m.max_acceleration_rad_s2 = transforms::deg_to_rad(90.0);
  m.pose_lateral_sigma_rad = 30e-6;
  m.pose_depth_sigma_fraction = 0.001;
  return m;
}

std::optional<std::string> LivePathConfig::validate() const {
  if (auto e = check_range("live.max_angular_acceleration_deg_s2",
                           transforms::rad_to_deg(errors.max_acceleration_rad_s2), 0, 100'000))
    return e;
  if (auto e = check_range("camera.lateral_sigma_urad", errors.pose_lateral_sigma_rad * 1e6, 0, 100'000))
    return e;
  if (auto e = check_range("camera.depth_sigma_percent", errors.pose_depth_sigma_fraction * 100.0, 0, 100))
    return e;
  if (auto e = check_ms("live.max_extrapolation_ms", limits.max_extrapolation, 0, 1000)) return e;
  if (auto e = check_ms("live.max_gap_ms", limits.max_gap, 1, 60'000)) return e;
  if (auto e = check_ms("live.max_time_uncertainty_ms", max_time_uncertainty, 0, 1000)) return e;
  if (auto e = check_ms("live.max_wait_ms", max_wait, 0, 1000)) return e;
  if (auto e = check_range("live.max_time_error_deg", max_time_error_deg, 0, 90)) return e;
  if (history_capacity < 16 || history_capacity > (std::size_t{1} << 22))
    return "live.history_samples: expected 16..4194304, got " + std::to_string(history_capacity);
  for (int i = 0; i < 3; ++i) {
    const std::string key = "camera.lever_arm_m[" + std::to_string(i) + "]";
    if (auto e = check_range(key, T_E_C.translation_m()(i), -10, 10)) return e;
  }
  return std::nullopt;
}

std::shared_ptr<const LiveStation> make_live_station(std::string id, const calib::Solution& solution) {
  static_assert(transforms::kStationParams == calib::kTiltParams && calib::kX == 0 && calib::kHeading == 3 &&
                    calib::kTiltX == 4 && calib::kTiltY == 5 && calib::kElevationIndex == 6,
                "a station parameter's index is the same in the solver and in the chain's Jacobian");
  auto live = std::make_shared<LiveStation>();
  live->id = std::move(id);
  live->station = solution.station;
  live->covariance = solution.station_covariance();
  return live;
}

LivePath::LivePath(const LivePathConfig& config)
    : config_(config),
      history_(config.history_capacity),
      uncertainty_(config.history_capacity),
      errors_(config.errors) {
  chain_.T_E_C = config_.T_E_C;
  set_calibration(nullptr);
}

void LivePath::on_sample(const transforms::TimedAngles& sample) {
  if (history_.push(sample)) {
    uncertainty_.push(sample.time, next_uncertainty_);
    ++counters_.samples;
  } else {
    ++counters_.samples_out_of_order;
  }
}

void LivePath::set_time_uncertainty(std::optional<std::chrono::nanoseconds> uncertainty) {
  next_uncertainty_ = uncertainty.value_or(std::chrono::nanoseconds{0});
}

void LivePath::set_encoder_quantum(double quantum_rad) {
  errors_.quantum_rad = quantum_rad;
}

void LivePath::time_scale_changed() {
  history_.clear();
  uncertainty_.clear();
  ++counters_.time_scale_changes;
}

void LivePath::set_calibration(std::shared_ptr<const LiveStation> calibration) {
  calibration_ = std::move(calibration);
  station_covariance_ = calibration_ ? calibration_->covariance : StationCovariance::Zero();
  // Uncalibrated tracks are given in R: the identity station.
  chain_.station = calibration_ ? calibration_->station : transforms::StationPose{};
  chain_.refresh();
}

TrackMessage LivePath::convert(const PoseMessage& pose) {
  const transforms::UnixTime t{std::chrono::nanoseconds(pose.t_ns)};
  transforms::HistoryLookup lookup = history_.at(t, config_.limits);
  const transforms::AzEl rate = turning_rate(history_, t, lookup, config_.limits);
  // How far the angles' time may be from t_ns: the samples' own uncertainty, and under "latest"
  // also the distance from t_ns to the newest sample, whose angles are taken whatever t_ns says.
  std::chrono::nanoseconds uncertainty = uncertainty_.at(t);
  std::chrono::nanoseconds misalignment{0};
  if (config_.alignment == TimeAlignment::latest && !history_.empty()) {
    lookup.angles = history_.newest().angles;   // status and age still say how t_ns relates to it
    lookup.span = std::chrono::nanoseconds{0};  // one reading, not two interpolated
    uncertainty = uncertainty_.at(history_.newest().time);
    misalignment = std::chrono::abs(t - history_.newest().time);
  }
  const double time_error_s = std::chrono::duration<double>(uncertainty + misalignment).count();
  const bool time_uncertain = uncertainty > config_.max_time_uncertainty ||
                              turning_deg_s(rate) * time_error_s > config_.max_time_error_deg;
  const transforms::RigidTransform T_G_P = chain_.T_G_P(lookup.angles, pose_in_camera(pose));

  TrackMessage track;
  track.target = pose.target;
  track.source_seq = pose.seq;
  track.t_ns = pose.t_ns;
  const Eigen::Vector3d& p_G = T_G_P.translation_m();
  track.position_m = {p_G.x(), p_G.y(), p_G.z()};
  if (pose.orientation_wxyz) {
    Eigen::Quaterniond q = T_G_P.quaternion();
    if (q.w() < 0) q.coeffs() = -q.coeffs();  // one of the two signs, always the same one
    track.orientation_wxyz = std::array<double, 4>{q.w(), q.x(), q.y(), q.z()};
  }
  track.azimuth_deg = transforms::rad_to_deg(lookup.angles.azimuth_rad);
  track.elevation_deg = transforms::rad_to_deg(lookup.angles.elevation_rad);
  track.encoder_age_ms = std::chrono::duration<double, std::milli>(lookup.age).count();
  if (calibration_) track.calibration = calibration_->id;
  track.status = status_of(lookup.status, calibration_ != nullptr, time_uncertain);
  if (lookup.status != transforms::HistoryStatus::empty) {
    // The clock's uncertainty is a bound: uniform within it, σ = u/√3. Under "latest" the angles are
    // from the wrong instant by `misalignment` exactly, which moves them by rate × misalignment.
    const double u_s = std::chrono::duration<double>(uncertainty).count();
    const double m_s = std::chrono::duration<double>(misalignment).count();
    const auto time_sigma = std::chrono::duration_cast<std::chrono::nanoseconds>(
        std::chrono::duration<double>(std::sqrt(u_s * u_s / 3.0 + m_s * m_s)));
    const Eigen::Vector3d p_C(pose.position_m[0], pose.position_m[1], pose.position_m[2]);
    const Eigen::Matrix3d camera = pose.position_cov_m2 ? transforms::unpack(*pose.position_cov_m2)
                                                        : transforms::pose_covariance(errors_, p_C);
    // Under "latest" the misalignment already is the time since the newest sample: a stale lookup's
    // own motion term would count it twice.
    transforms::HistoryLookup judged = lookup;
    if (config_.alignment == TimeAlignment::latest) judged.age = std::chrono::nanoseconds{0};
    const Eigen::Matrix3d c = transforms::position_covariance(
        transforms::point_jacobians(chain_, lookup.angles, p_C), station_covariance_,
        transforms::angle_covariance(errors_, judged, rate, time_sigma), camera);
    // A POSE far beyond any range (finite, but its square is not) has no covariance a double can
    // hold: the TRACK goes out without one rather than not at all.
    if (c.allFinite()) {
      track.position_cov_m2 = transforms::pack(c);
      // Each diagonal is a sum of squares; max() only keeps rounding from taking it below zero.
      track.position_sigma_m =
          std::array<double, 3>{std::sqrt(std::max(c(0, 0), 0.0)), std::sqrt(std::max(c(1, 1), 0.0)),
                                std::sqrt(std::max(c(2, 2), 0.0))};
    }
  }
  ++counters_.tracks;
  ++counters_.tracks_by_status[static_cast<std::size_t>(track.status)];
  return track;
}

}  // namespace fieldtrack::daemon
