// The least-squares start: the closed form of pairs of distinct points (per-point mean angles), the best
// by consensus with all sightings, and the gross-error screen that keeps wild sightings (a wrong mark,
// degrees off) from dragging the first fit where no minimum is.
#pragma once

#include <algorithm>
#include <vector>

#include "fieldtrack/calib/observation_model.hpp"
#include "fieldtrack/calib/result.hpp"
#include "fieldtrack/transforms/angles.hpp"
#include "validate.hpp"

namespace fieldtrack::calib::detail {

/// Pairs tried for the seed (best-conditioned first), beyond the first that gives a station.
inline constexpr int kSeedPairs = 8;
/// A sighting farther than this from the seed's prediction is left out of the first fit; it returns if
/// its standardised prediction error at that fit is within the snooping threshold.
inline double gross_gate_rad(double sigma_rad) {
  return std::max(1.0 * transforms::kRadPerDeg, 50.0 * sigma_rad);
}

/// \brief The seed: pairs scored by |sin φ|·min(|β1|, |β2|) (a small floor keeps in-line pairs ranked by
/// elevation); of the first kSeedPairs whose closed form succeeds, the candidate station with the least
/// truncated cost Σ min(r², gate²) over all sightings wins; the search stops at the first candidate
/// that every sighting agrees with (all within the gate).
/// \return ErrorCode::degenerate, with the best pair's closed-form reason, if no pair gives a station.
Result<StateVector> seed_state(const Problem& problem, const PreparedProblem& prepared);

/// \brief Indices of the sightings whose residual at \p state (level model) is within the gross gate.
std::vector<int> within_gross_gate(const PreparedProblem& prepared, const StateVector& state,
                                   double sigma_rad);

}  // namespace fieldtrack::calib::detail
