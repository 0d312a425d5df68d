// The TRACK covariance's terms (docs/geometry.md, "Uncertainty of a TRACK").
#include "fieldtrack/transforms/track_covariance.hpp"

#include <algorithm>
#include <cmath>

namespace fieldtrack::transforms {

Eigen::Matrix3d unpack(const PackedCovariance& c) {
  Eigen::Matrix3d m;
  m << c[0], c[1], c[2], c[1], c[3], c[4], c[2], c[4], c[5];
  return m;
}

PackedCovariance pack(const Eigen::Matrix3d& m) {
  // The mean of the two off-diagonal entries, so rounding never makes the packed form asymmetric.
  return {m(0, 0), 0.5 * (m(0, 1) + m(1, 0)), 0.5 * (m(0, 2) + m(2, 0)),
          m(1, 1), 0.5 * (m(1, 2) + m(2, 1)), m(2, 2)};
}

Eigen::Matrix2d angle_covariance(const TrackErrorModel& model, const HistoryLookup& lookup, AzEl rate,
                                 std::chrono::nanoseconds time_sigma) {
  // A stale lookup holds the newest reading: one reading, no interpolation, no bend; the motion since
  // is added below.
  const bool held = lookup.status == HistoryStatus::stale;
  const double span_s = held ? 0.0 : std::chrono::duration<double>(lookup.span).count();
  const double f = lookup.fraction;
  // a·(1 − f) + b·f of two readings with independent errors: variance ((1 − f)² + f²) of one.
  const double independent = span_s > 0.0 ? (1.0 - f) * (1.0 - f) + f * f : 1.0;
  const double noise = model.encoder_sigma_rad * model.encoder_sigma_rad * independent;
  const double count = model.quantum_rad * model.quantum_rad / 12.0;
  // Linear interpolation misses α·|f(1 − f)|·Δt²/2 of a motion of acceleration α: the acceleration the
  // neighbouring samples show, never more than the turntable can do. Taken as uniform within that
  // (variance δ²/3): the samples say how large it is, not which way the next bend goes.
  const double bend = std::abs(f * (1.0 - f)) * span_s * span_s / 2.0;
  const Eigen::Vector2d acceleration(
      std::min(lookup.acceleration.azimuth_rad, model.max_acceleration_rad_s2),
      std::min(lookup.acceleration.elevation_rad, model.max_acceleration_rad_s2));
  const Eigen::Vector2d step(lookup.rate.azimuth_rad * span_s, lookup.rate.elevation_rad * span_s);
  Eigen::Matrix2d c = Eigen::Matrix2d::Zero();
  for (int axis = 0; axis < 2; ++axis) {
    // Two readings less than a count apart mostly round to the same count, and their rounding errors
    // are then one and the same: interpolating does not average them down.
    const bool moved_a_count = span_s > 0.0 && std::abs(step(axis)) >= model.quantum_rad;
    const double curvature = acceleration(axis) * bend;
    c(axis, axis) = noise + count * (moved_a_count ? independent : 1.0) + curvature * curvature / 3.0;
  }
  const Eigen::Vector2d turning(rate.azimuth_rad, rate.elevation_rad);
  const double time_s = std::chrono::duration<double>(time_sigma).count();
  c += turning * turning.transpose() * (time_s * time_s);
  if (held) {
    // Held at the newest sample while the head went on turning for `age`.
    const double age_s = std::chrono::duration<double>(lookup.age).count();
    c += turning * turning.transpose() * (age_s * age_s);
  }
  return c;
}

Eigen::Matrix3d pose_covariance(const TrackErrorModel& model, const Eigen::Vector3d& p_C) {
  const double range = p_C.norm();
  const double lateral = model.pose_lateral_sigma_rad * range;
  const double depth = model.pose_depth_sigma_fraction * range;
  return Eigen::Vector3d(lateral * lateral, lateral * lateral, depth * depth).asDiagonal();
}

Eigen::Matrix3d position_covariance(
    const PointJacobians& j, const Eigen::Matrix<double, kStationParams, kStationParams>& station_covariance,
    const Eigen::Matrix2d& angles, const Eigen::Matrix3d& camera) {
  return j.station * station_covariance * j.station.transpose() + j.encoder * angles * j.encoder.transpose() +
         j.camera * camera * j.camera.transpose();
}

}  // namespace fieldtrack::transforms
