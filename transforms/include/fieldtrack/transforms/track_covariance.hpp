// The covariance of a TRACK's field-frame position, to first order (docs/geometry.md, "Uncertainty of
// a TRACK"): Σ_G = J_s Σ_s J_sᵀ + J_a Σ_a J_aᵀ + R_G_C Σ_C R_G_Cᵀ, from the calibration's covariance
// (s), the encoder angles at the exposure time (a: reading noise, the count, the interpolation, the
// time alignment) and the vision system's point (C). All inputs are independent of each other.
#pragma once

#include <Eigen/Core>
#include <array>
#include <chrono>

#include "fieldtrack/transforms/chain_jacobian.hpp"
#include "fieldtrack/transforms/encoder_history.hpp"

namespace fieldtrack::transforms {

/// What is known of the errors that are not in the calibration (config keys in docs/config.md).
struct TrackErrorModel {
  /// 1σ of one encoder reading's noise, both axes (device.encoder_sigma_arcsec).
  double encoder_sigma_rad = 0.0;
  /// The encoder's count (its resolution); rounding to it is uniform, q²/12. Zero: not known.
  double quantum_rad = 0.0;
  /// The largest angular acceleration the turntable performs: bounds the acceleration the samples
  /// show, behind the error of interpolating linearly between two of them
  /// (live.max_angular_acceleration_deg_s2).
  double max_acceleration_rad_s2 = 0.0;
  /// The vision system's 1σ when a POSE brings no covariance: across the optical axis as an angle
  /// (x_C, y_C) and along it as a fraction of the range (z_C) (camera.lateral_sigma_urad,
  /// camera.depth_sigma_percent).
  double pose_lateral_sigma_rad = 0.0;
  double pose_depth_sigma_fraction = 0.0;
};

/// Upper triangle of a symmetric 3×3 in the wire's order: xx, xy, xz, yy, yz, zz.
using PackedCovariance = std::array<double, 6>;

/// \brief The 3×3 of a packed covariance, and back.
Eigen::Matrix3d unpack(const PackedCovariance& packed);
PackedCovariance pack(const Eigen::Matrix3d& covariance);

/// \brief The covariance of the encoder angles a lookup returned (azimuth, elevation; rad²): the
/// readings' noise through the interpolation weights, the count, the bend the linear interpolation
/// misses (at the acceleration the neighbouring samples show, capped by the model's), and, with the turntable
/// turning at \p rate (rad/s, taken over more than two samples so reading noise does not pass for motion), \p
/// time_sigma of the exposure time's mapping and the motion since the newest sample when the lookup held it
/// (stale).
Eigen::Matrix2d angle_covariance(const TrackErrorModel& model, const HistoryLookup& lookup, AzEl rate,
                                 std::chrono::nanoseconds time_sigma);

/// \brief The default covariance of a camera-frame point (no covariance in the POSE).
Eigen::Matrix3d pose_covariance(const TrackErrorModel& model, const Eigen::Vector3d& p_C);

/// \brief Σ_G of the point: \p station_covariance in the order of kStationParams (zero rows and
/// columns for parameters not solved), \p angles from angle_covariance, \p camera the point's Σ_C.
Eigen::Matrix3d position_covariance(
    const PointJacobians& jacobians,
    const Eigen::Matrix<double, kStationParams, kStationParams>& station_covariance,
    const Eigen::Matrix2d& angles, const Eigen::Matrix3d& camera);

}  // namespace fieldtrack::transforms
