// Standardised residuals from the diagonal of the redundancy matrix Q = I − J·(JᵀJ)⁻¹·Jᵀ of the
// whitened Jacobian (each row over its sighting's sigma_scale), one row at a time (J is never formed), and
// the correlation of the largest w-test with every other one, ρ_ij = Q_ij / sqrt(Q_ii·Q_jj), which tells
// whether the geometry can say which sighting is wrong.
#include "snooping.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <limits>

namespace fieldtrack::calib::detail {
namespace {

constexpr double kMinRedundancy = 1e-9;

}  // namespace

Snoop largest_standardised_residual(Model model, std::span<const PointSighting> sightings,
                                    std::span<const int> kept, const Fit& fit, double sigma_rad) {
  Snoop out;
  const int n = parameter_count(model);
  const NormalMatrix normal_inverse = fit.normal.ldlt().solve(NormalMatrix::Identity(n, n));
  const transforms::StationPose station = to_station(fit.state);

  Eigen::Matrix<double, 1, Eigen::Dynamic, Eigen::RowMajor, 1, kTiltParams> worst_row;
  double worst_q = 0.0;
  for (size_t k = 0; k < kept.size(); ++k) {
    const PointSighting& s = sightings[static_cast<size_t>(kept[k])];
    const PredictedAngles predicted = predict_angles(station, model, s.point_m);
    if (!predicted.valid) continue;
    const transforms::AzEl r = angle_residual(s.encoder, predicted.encoder);
    const double residual[2] = {r.azimuth_rad, r.elevation_rad};
    for (int c = 0; c < 2; ++c) {
      const auto row = predicted.J_angles_state.row(c) / s.sigma_scale;  // whitened, as the normal matrix
      const double q = 1.0 - (row * normal_inverse * row.transpose())(0, 0);
      if (!(q > kMinRedundancy)) continue;
      const double w = residual[c] / (s.sigma_scale * sigma_rad * std::sqrt(q));
      if (!out.found || std::abs(w) > std::abs(out.w)) {
        out = {true, static_cast<int>(k), c, w, -1};
        worst_row = row;
        worst_q = q;
      }
    }
  }
  // Separability matters only for a sighting that is going to be flagged.
  if (!out.found || !(std::abs(out.w) > kSnoopingThreshold)) return out;

  for (size_t k = 0; k < kept.size(); ++k) {
    if (static_cast<int>(k) == out.kept_index) continue;
    const PointSighting& s = sightings[static_cast<size_t>(kept[k])];
    const PredictedAngles predicted = predict_angles(station, model, s.point_m);
    if (!predicted.valid) continue;
    for (int c = 0; c < 2; ++c) {
      const auto row = predicted.J_angles_state.row(c) / s.sigma_scale;
      const double q_ii = 1.0 - (row * normal_inverse * row.transpose())(0, 0);
      const double q_ij = -(row * normal_inverse * worst_row.transpose())(0, 0);
      if (q_ii > kMinRedundancy && std::abs(q_ij) > kInseparableCorrelation * std::sqrt(q_ii * worst_q)) {
        out.twin = static_cast<int>(k);
        return out;
      }
    }
  }
  return out;
}

OutsideTest standardised_prediction_error(Model model, const PointSighting& sighting, const Fit& fit,
                                          double sigma_rad) {
  OutsideTest out;
  const PredictedAngles predicted = predict_angles(to_station(fit.state), model, sighting.point_m);
  if (!predicted.valid) {
    out.w = std::numeric_limits<double>::infinity();
    return out;
  }
  const int n = parameter_count(model);
  const NormalMatrix normal_inverse = fit.normal.ldlt().solve(NormalMatrix::Identity(n, n));
  const transforms::AzEl r = angle_residual(sighting.encoder, predicted.encoder);
  const double residual[2] = {r.azimuth_rad, r.elevation_rad};
  for (int c = 0; c < 2; ++c) {
    const auto row = predicted.J_angles_state.row(c) / sighting.sigma_scale;
    const double w = residual[c] / (sighting.sigma_scale * sigma_rad *
                                    std::sqrt(1.0 + (row * normal_inverse * row.transpose())(0, 0)));
    if (c == 0 || std::abs(w) > std::abs(out.w)) out = {w, c};
  }
  return out;
}

}  // namespace fieldtrack::calib::detail
