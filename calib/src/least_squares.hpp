// Levenberg-Marquardt over the observation model with the analytic Jacobian: the fit of a station to a
// chosen subset of the sightings (docs/geometry.md, "Least squares").
#pragma once

#include <span>

#include "fieldtrack/calib/closed_form.hpp"
#include "fieldtrack/calib/observation_model.hpp"

namespace fieldtrack::calib::detail {

/// JᵀPJ, JᵀPr and rᵀPr (rad²) of the kept sightings at one state; J is d(predicted)/d(state) and P
/// weights each sighting by 1/sigma_scale², so rᵀPr/σ² is the χ² of the fit for the problem's σ.
struct Linearization {
  NormalMatrix normal;
  StateVector gradient;
  double cost = 0.0;
  bool valid = false;  ///< false if some point lies straight above or below the station
};

Linearization linearize(Model model, std::span<const PointSighting> sightings, std::span<const int> kept,
                        const StateVector& state);

struct Fit {
  StateVector state;    ///< heading wrapped into (-pi, pi]
  NormalMatrix normal;  ///< JᵀJ at state
  double cost = 0.0;
  int iterations = 0;
  bool converged = false;
};

/// \brief Minimises Σ (wrap(α_i − α̂_i)² + (β_i − β̂_i)²) / sigma_scale_i² over the kept sightings from
/// \p start.
Fit fit_least_squares(Model model, std::span<const PointSighting> sightings, std::span<const int> kept,
                      const StateVector& start);

}  // namespace fieldtrack::calib::detail
