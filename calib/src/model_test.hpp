// The global model test of a least-squares fit, and the words for a fit that fails it: the first
// question an adjustment asks of its result, before any single sighting is called a blunder.
#pragma once

#include <span>
#include <string>

#include "fieldtrack/calib/problem.hpp"
#include "validate.hpp"

namespace fieldtrack::calib::detail {

/// The share of the sightings data snooping may flag in all (never down to no redundancy either).
inline constexpr double kMaxFlaggedShare = 0.2;
inline constexpr double kTestLevel = 0.95;

/// \brief How many of \p sightings sightings data snooping may flag: 20 %, rounded down.
int max_flagged(int sightings);

/// \brief χ² = Σ (r/σ)² with each residual's own a-priori σ (Residual::sigma_rad), σ̂₀² and the 95 %
/// test over the residuals not flagged as outliers.
GlobalTest global_test(std::span<const Residual> residuals, int parameters);

/// \brief The warning that opens a misfit solution: what failed, and the likely cause. Elevation
/// residuals that follow the sighting azimuth like a sine (plus a constant) are what a turntable that
/// is not level, or has an elevation index error, leaves in a level fit; then the answer is the tilt
/// model, which needs 4 distinct points.
std::string misfit_warning(Model model, const PreparedProblem& prepared, std::span<const Residual> residuals,
                           const GlobalTest& test, double sigma_rad);

}  // namespace fieldtrack::calib::detail
