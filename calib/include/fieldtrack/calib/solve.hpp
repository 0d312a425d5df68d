// The calibration entry point: the station (position, heading, and for the tilt model the leveling
// residuals) from sightings of known control points, with its uncertainty, per-sighting residuals,
// blunders found by data snooping, and warnings about weak geometry.
#pragma once

#include "fieldtrack/calib/problem.hpp"
#include "fieldtrack/calib/result.hpp"

namespace fieldtrack::calib {

/// \brief Solves a calibration problem (docs/geometry.md, "Calibration: what is measured and solved";
/// docs/solve.md, "The global test" and "Choosing the model").
///
/// Exactly two sightings with Model::level: the closed form (Method::closed_form); otherwise least
/// squares seeded by the closed form of the best-conditioned pair, with Baarda data snooping
/// (|w| > 3 flags the worst sighting, which is left out and the fit repeated, one a pass, at most 20 %
/// of the sightings in all, never down to no redundancy, and while at least 2 (tilt: 4) distinct
/// points stay). Then the global test: χ² of the kept residuals against its 95 % quantile. A fit that
/// still fails it is a model misfit (Solution::model_misfit()), the likely cause in its first warning.
/// Model::automatic solves both models and keeps tilt where an F-test says the data support it
/// (Solution::model_choice says why). Each sighting is weighted by its own σ (Sighting::sigma_rad, or
/// the Problem's when 0): covariance (JᵀPJ)⁻¹ with P = diag(1/σᵢ²) at the reported solution;
/// Residual::normalized is max(|azimuth|, |elevation|)/σᵢ (plain, not standardised).
///
/// \return ErrorCode::bad_input for malformed input (the reason starts with the field, e.g.
///         `sightings[3]: unknown point "P9"`); ErrorCode::degenerate when the geometry cannot
///         determine the solution (the reason starts with `calib: `).
Result<Solution> solve(const Problem& problem);

}  // namespace fieldtrack::calib
