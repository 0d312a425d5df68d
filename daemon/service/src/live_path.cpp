// POSE -> TRACK: T_G_P = T_G_R * T_R_E(angles at t_ns) * T_E_C * T_C_P.
#include "live_path.hpp"

#include <cmath>
#include <sstream>

#include "fieldtrack/transforms/angles.hpp"

namespace fieldtrack::daemon {

namespace {

// A duration the config gives in (possibly fractional) milliseconds.
std::optional<std::string> check_ms(const char* key, std::chrono::nanoseconds value, double lo_ms,
                                    double hi_ms) {
  const double ms = static_cast<double>(value.count()) / 1e6;
  if (ms >= lo_ms && ms <= hi_ms) return std::nullopt;
  std::ostringstream s;
  s << key << ": expected " << lo_ms << ".." << hi_ms << ", got " << ms;
  return s.str();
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

// The turntable's angular rate at t in deg/s, from the angles at t and 50 ms before (long enough
// that encoder noise does not pass for motion). Both axes together: small turns of the azimuth
// and elevation axes, which are perpendicular, turn the camera by their root sum square. Zero when
// the history cannot say (then only the plain time bound judges).
double angular_rate_deg_s(const transforms::EncoderHistory& history, transforms::UnixTime t,
                          const transforms::HistoryLimits& limits) {
  constexpr auto kSpan = std::chrono::milliseconds(50);
  const auto usable = [](const transforms::HistoryLookup& l) {
    return l.status == transforms::HistoryStatus::interpolated ||
           l.status == transforms::HistoryStatus::extrapolated;
  };
  const transforms::HistoryLookup before = history.at(t - kSpan, limits);
  const transforms::HistoryLookup now = history.at(t, limits);
  if (!usable(before) || !usable(now)) return 0.0;
  const double d_az = transforms::wrap_pi(now.angles.azimuth_rad - before.angles.azimuth_rad);
  const double d_el = now.angles.elevation_rad - before.angles.elevation_rad;
  return transforms::rad_to_deg(std::hypot(d_az, d_el)) / std::chrono::duration<double>(kSpan).count();
}

transforms::RigidTransform pose_in_camera(const PoseMessage& pose) {
  const Eigen::Vector3d p_C(pose.position_m[0], pose.position_m[1], pose.position_m[2]);
  if (!pose.orientation_wxyz) return {Eigen::Matrix3d::Identity(), p_C};
  const auto& q = *pose.orientation_wxyz;
  return transforms::RigidTransform::from_quaternion(Eigen::Quaterniond(q[0], q[1], q[2], q[3]), p_C);
}

}  // namespace

std::optional<std::string> LivePathConfig::validate() const {
  if (auto e = check_ms("live.max_extrapolation_ms", limits.max_extrapolation, 0, 1000)) return e;
  if (auto e = check_ms("live.max_gap_ms", limits.max_gap, 1, 60'000)) return e;
  if (auto e = check_ms("live.max_time_uncertainty_ms", max_time_uncertainty, 0, 1000)) return e;
  if (auto e = check_ms("live.max_wait_ms", max_wait, 0, 1000)) return e;
  if (!(max_time_error_deg >= 0.0 && max_time_error_deg <= 90.0)) {
    std::ostringstream s;
    s << "live.max_time_error_deg: expected 0..90, got " << max_time_error_deg;
    return s.str();
  }
  if (history_capacity < 16 || history_capacity > (std::size_t{1} << 22))
    return "live.history_samples: expected 16..4194304, got " + std::to_string(history_capacity);
  for (int i = 0; i < 3; ++i) {
    const double x = T_E_C.translation_m()(i);
    if (!(x >= -10.0 && x <= 10.0)) {
      std::ostringstream s;
      s << "camera.lever_arm_m[" << i << "]: expected -10..10, got " << x;
      return s.str();
    }
  }
  return std::nullopt;
}

LivePath::LivePath(const LivePathConfig& config)
    : config_(config), history_(config.history_capacity), uncertainty_(config.history_capacity) {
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

void LivePath::time_scale_changed() {
  history_.clear();
  uncertainty_.clear();
  ++counters_.time_scale_changes;
}

void LivePath::set_calibration(std::shared_ptr<const LiveStation> calibration) {
  calibration_ = std::move(calibration);
  // Uncalibrated tracks are given in R: the identity station.
  chain_.station = calibration_ ? calibration_->station : transforms::StationPose{};
  chain_.refresh();
}

TrackMessage LivePath::convert(const PoseMessage& pose) {
  const transforms::UnixTime t{std::chrono::nanoseconds(pose.t_ns)};
  transforms::HistoryLookup lookup = history_.at(t, config_.limits);
  // How far the angles' time may be from t_ns: the samples' own uncertainty, and under "latest"
  // also the distance from t_ns to the newest sample, whose angles are taken whatever t_ns says.
  std::chrono::nanoseconds uncertainty = uncertainty_.at(t);
  std::chrono::nanoseconds misalignment{0};
  if (config_.alignment == TimeAlignment::latest && !history_.empty()) {
    lookup.angles = history_.newest().angles;  // status and age still say how t_ns relates to it
    uncertainty = uncertainty_.at(history_.newest().time);
    misalignment = std::chrono::abs(t - history_.newest().time);
  }
  const double time_error_s = std::chrono::duration<double>(uncertainty + misalignment).count();
  const bool time_uncertain =
      uncertainty > config_.max_time_uncertainty ||
      angular_rate_deg_s(history_, t, config_.limits) * time_error_s > config_.max_time_error_deg;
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
  ++counters_.tracks;
  ++counters_.tracks_by_status[static_cast<std::size_t>(track.status)];
  return track;
}

}  // namespace fieldtrack::daemon
