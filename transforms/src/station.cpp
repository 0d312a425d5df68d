// The station pose in G and the observation model d = R_G_R^T (P - t), (a, b) = angles of d.
#include "fieldtrack/transforms/station.hpp"

#include "fieldtrack/transforms/angles.hpp"

namespace fieldtrack::transforms {

Eigen::Matrix3d StationPose::R_G_R() const {
  if (tilt_x_rad == 0.0 && tilt_y_rad == 0.0) return Rz(heading_rad);
  return Rz(heading_rad) * Ry(tilt_y_rad) * Rx(tilt_x_rad);
}

RigidTransform StationPose::T_G_R() const {
  return {R_G_R(), position_m};
}

AzEl observe(const StationPose& station, const Eigen::Vector3d& point_G) {
  const Eigen::Vector3d d_R = station.R_G_R().transpose() * (point_G - station.position_m);
  AzEl angles = direction_angles(d_R);
  angles.elevation_rad += station.elevation_index_rad;
  return angles;
}

AzEl true_angles(const StationPose& station, AzEl encoder) {
  return {encoder.azimuth_rad, encoder.elevation_rad - station.elevation_index_rad};
}

}  // namespace fieldtrack::transforms
