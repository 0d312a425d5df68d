// First-order sensitivity of a field-frame point to everything the live chain is built from
// (docs/geometry.md, "The live chain" and "Uncertainty of a TRACK"): the station, the encoder angles
// and the point in the camera frame. The TRACK covariance is these Jacobians applied to the
// covariances of their inputs; tests check them against central differences.
#pragma once

#include <Eigen/Core>

#include "fieldtrack/transforms/chain.hpp"

namespace fieldtrack::transforms {

/// Number of station parameters, in the order of StationPose's members: x, y, z, heading,
/// tilt_x, tilt_y, elevation_index (the order of calib::Param).
inline constexpr int kStationParams = 7;

/// ∂p_G/∂(inputs) for p_G = T_G_R(station) · T_R_E(true angles) · T_E_C · p_C.
struct PointJacobians {
  Eigen::Matrix<double, 3, kStationParams> station;  ///< per station parameter (m/m, m/rad)
  Eigen::Matrix<double, 3, 2> encoder;               ///< per encoder azimuth, elevation (m/rad)
  Eigen::Matrix3d camera;                            ///< per p_C: the rotation R_G_C
};

/// \brief The Jacobians of the chain's point at encoder reading \p encoder (index offset included, as
/// FieldChain::T_G_P takes it) and camera-frame point \p p_C.
PointJacobians point_jacobians(const FieldChain& chain, AzEl encoder, const Eigen::Vector3d& p_C);

}  // namespace fieldtrack::transforms
