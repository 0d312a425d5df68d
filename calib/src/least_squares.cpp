// Levenberg-Marquardt with Marquardt's diagonal scaling. Starting from the closed form it is Gauss-Newton
// in all but name (the damping shrinks tenfold on every accepted step), so exact data converge
// quadratically to machine precision; the damping only matters from a poor start.
#include "least_squares.hpp"

#include <Eigen/Cholesky>
#include <cmath>

#include "fieldtrack/transforms/angles.hpp"

namespace fieldtrack::calib::detail {
namespace {

constexpr int kMaxIterations = 100;
constexpr double kStepTolM = 1e-11;
constexpr double kStepTolRad = 1e-13;

bool negligible(const StateVector& step) {
  return step.head<3>().cwiseAbs().maxCoeff() < kStepTolM &&
         step.tail(step.size() - 3).cwiseAbs().maxCoeff() < kStepTolRad;
}

}  // namespace

Linearization linearize(Model model, std::span<const PointSighting> sightings, std::span<const int> kept,
                        const StateVector& state) {
  const int n = parameter_count(model);
  const transforms::StationPose station = to_station(state);
  Linearization out;
  out.normal.setZero(n, n);
  out.gradient.setZero(n);
  for (const int i : kept) {
    const PointSighting& s = sightings[static_cast<size_t>(i)];
    const PredictedAngles predicted = predict_angles(station, model, s.point_m);
    if (!predicted.valid) return out;
    const transforms::AzEl r = angle_residual(s.encoder, predicted.encoder);
    // Whitened by the sighting's own σ relative to the problem's: weight 1/sigma_scale².
    const double weight = 1.0 / (s.sigma_scale * s.sigma_scale);
    const Eigen::Vector2d residual(r.azimuth_rad, r.elevation_rad);
    out.normal.noalias() += weight * (predicted.J_angles_state.transpose() * predicted.J_angles_state);
    out.gradient.noalias() += weight * (predicted.J_angles_state.transpose() * residual);
    out.cost += weight * residual.squaredNorm();
  }
  out.valid = std::isfinite(out.cost);
  return out;
}

Fit fit_least_squares(Model model, std::span<const PointSighting> sightings, std::span<const int> kept,
                      const StateVector& start) {
  Fit fit;
  fit.state = start;
  Linearization current = linearize(model, sightings, kept, fit.state);
  if (!current.valid) return fit;
  double lambda = 1e-6;
  for (fit.iterations = 1; fit.iterations <= kMaxIterations; ++fit.iterations) {
    NormalMatrix damped = current.normal;
    damped.diagonal() *= 1.0 + lambda;
    const StateVector step = damped.ldlt().solve(current.gradient);
    if (!step.allFinite()) break;
    const StateVector candidate = fit.state + step;
    Linearization next = linearize(model, sightings, kept, candidate);
    // Done when the step is below the tolerances, or when the decrease it promises (gᵀδ, the Gauss-Newton
    // model's) is lost in the rounding of the cost: further steps would only wander in that noise.
    const bool done = negligible(step) || step.dot(current.gradient) <= 1e-15 * current.cost + 1e-40;
    if (next.valid && next.cost <= current.cost) {
      fit.state = candidate;
      current = next;
      lambda = std::max(lambda * 0.1, 1e-12);
    } else {
      lambda *= 10.0;
    }
    if (done || lambda > 1e12) {
      fit.converged = done;
      break;
    }
  }
  fit.state(kHeading) = transforms::wrap_pi(fit.state(kHeading));
  fit.normal = current.normal;
  fit.cost = current.cost;
  return fit;
}

}  // namespace fieldtrack::calib::detail
