// The drift check of the guided calibration session (`calib check POINT`): a sight of a surveyed
// point compared with what the live calibration predicts for it. The residual's σ combines the
// averaged sighting with the calibration's own covariance propagated through the observation
// Jacobian, so "within 3σ" means the same for a fresh and for an old calibration.
#pragma once

#include <Eigen/Core>
#include <string>

#include "fieldtrack/calib/problem.hpp"
#include "fieldtrack/session/session_types.hpp"
#include "fieldtrack/transforms/result.hpp"

namespace fieldtrack::daemon::detail {

/// \brief What a check sights: the point's surveyed position and the model the live calibration
/// was solved with (told by its covariance's size).
struct DriftTarget {
  calib::Model model = calib::Model::level;
  Eigen::Vector3d point_m = Eigen::Vector3d::Zero();
};

/// \brief The target of a check of \p point (one of live.control_points) against \p live, or why
/// no check can be made: a covariance that is not a finite 4x4 or 7x7 matrix, a sigma that is not
/// finite and positive, a point straight above or below the station. Reasons start with "check: ".
fieldtrack::Result<DriftTarget, std::string> drift_target(const calib::ControlPoint& point,
                                                          const LiveCalibration& live);

/// \brief Observed \p averaged minus the prediction of \p live for \p target, with its σ per axis:
/// \p sighting_sigma_rad (calib::SightingSigma::of_average of the readings averaged) combined with
/// the calibration's own.
CheckResult drift_residual(const LiveCalibration& live, const DriftTarget& target,
                           const AveragedAngles& averaged, double sighting_sigma_rad);

}  // namespace fieldtrack::daemon::detail
