// The drift check's maths: which model the live calibration has, whether the point can be
// predicted at all, and the residual of the averaged sight against the prediction with its σ.
#include "drift_check.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "fieldtrack/calib/observation_model.hpp"
#include "fieldtrack/transforms/angles.hpp"

namespace fieldtrack::daemon::detail {

using transforms::rad_to_arcsec;

fieldtrack::Result<DriftTarget, std::string> drift_target(const calib::ControlPoint& point,
                                                          const LiveCalibration& live) {
  const Eigen::Index n = live.covariance.rows();
  if ((n != calib::kLevelParams && n != calib::kTiltParams) || live.covariance.cols() != n ||
      !live.covariance.allFinite()) {
    return fmt::format("check: live calibration covariance: expected a finite 4x4 or 7x7 matrix, got {}x{}",
                       static_cast<long long>(n), static_cast<long long>(live.covariance.cols()));
  }
  if (!(live.sigma_rad > 0.0) || !std::isfinite(live.sigma_rad)) {
    return fmt::format("check: live calibration sigma: must be finite and > 0, got {:g}",
                       rad_to_arcsec(live.sigma_rad));
  }
  const calib::Model model = n == calib::kTiltParams ? calib::Model::tilt : calib::Model::level;
  if (!calib::predict_angles(live.station, model, point.position_m).valid) {
    return fmt::format("check: point {} is straight above or below the station", point.id.c_str());
  }
  return DriftTarget{model, point.position_m};
}

// Residual against the live calibration; its σ combines the averaged sighting's (the sighting σ
// model: aim, encoder noise over n, the count's rounding, which a still head never averages down) with
// the calibration covariance propagated through the observation Jacobian, J·C·Jᵀ.
CheckResult drift_residual(const LiveCalibration& live, const DriftTarget& target,
                           const AveragedAngles& averaged, double sighting_rad) {
  const calib::PredictedAngles predicted = calib::predict_angles(live.station, target.model, target.point_m);
  const transforms::AzEl residual = calib::angle_residual(averaged.angles, predicted.encoder);
  const Eigen::Matrix2d from_calibration =
      predicted.J_angles_state * live.covariance * predicted.J_angles_state.transpose();

  CheckResult r;
  r.predicted = predicted.encoder;
  r.azimuth_residual_arcsec = rad_to_arcsec(residual.azimuth_rad);
  r.elevation_residual_arcsec = rad_to_arcsec(residual.elevation_rad);
  r.sighting_sigma_arcsec = rad_to_arcsec(sighting_rad);
  r.azimuth_calibration_sigma_arcsec = rad_to_arcsec(std::sqrt(std::max(from_calibration(0, 0), 0.0)));
  r.elevation_calibration_sigma_arcsec = rad_to_arcsec(std::sqrt(std::max(from_calibration(1, 1), 0.0)));
  r.azimuth_sigma_arcsec = std::hypot(r.sighting_sigma_arcsec, r.azimuth_calibration_sigma_arcsec);
  r.elevation_sigma_arcsec = std::hypot(r.sighting_sigma_arcsec, r.elevation_calibration_sigma_arcsec);
  r.normalized = std::max(std::abs(r.azimuth_residual_arcsec) / r.azimuth_sigma_arcsec,
                          std::abs(r.elevation_residual_arcsec) / r.elevation_sigma_arcsec);
  r.within_3_sigma = r.normalized <= 3.0;
  return r;
}

}  // namespace fieldtrack::daemon::detail
