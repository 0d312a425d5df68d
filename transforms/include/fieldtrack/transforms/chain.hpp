// The live chain of docs/geometry.md: T_G_P = T_G_R * T_R_E(azimuth, elevation) * T_E_C * T_C_P,
// and the camera mount T_E_C with its default (image right = x_E, image down = -z_E, optical axis = y_E).
#pragma once

#include "fieldtrack/transforms/angles.hpp"
#include "fieldtrack/transforms/rigid_transform.hpp"
#include "fieldtrack/transforms/station.hpp"
#include "fieldtrack/transforms/turntable.hpp"

namespace fieldtrack::transforms {

/// \brief The default camera mount: x_C = x_E, y_C = -z_E, z_C = y_E, no lever arm.
RigidTransform default_T_E_C();

/// \brief Everything of the chain that does not change from frame to frame.
struct FieldChain {
  StationPose station;                     // from calibration
  RigidTransform T_G_R = station.T_G_R();  // cached; call refresh() after editing station
  RigidTransform T_E_C = default_T_E_C();  // from config (factory calibration)
  // The first factors of R_G_R = Rz(heading)·Ry(tilt_y)·Rx(tilt_x), cached for the Jacobians.
  Eigen::Matrix3d R_heading = Rz(station.heading_rad);
  Eigen::Matrix3d R_heading_tilt_y = R_heading * Ry(station.tilt_y_rad);

  void refresh() {
    T_G_R = station.T_G_R();
    R_heading = Rz(station.heading_rad);
    R_heading_tilt_y = R_heading * Ry(station.tilt_y_rad);
  }

  /// \brief Pose of target P in G, given the encoder reading at the exposure time and T_C_P.
  RigidTransform T_G_P(AzEl encoder, const RigidTransform& T_C_P) const;
};

}  // namespace fieldtrack::transforms
