// Baarda's data snooping (geometry.md, "Least squares"): each residual component standardised by its
// own redundancy, w = r / (σ·sqrt((I − J(JᵀJ)⁻¹Jᵀ)_ii)), so that a blunder stands out even though it
// drags the fit and its neighbours' plain residuals along.
#pragma once

#include <span>

#include "least_squares.hpp"

namespace fieldtrack::calib::detail {

inline constexpr double kSnoopingThreshold = 3.0;
/// Two w-tests whose correlation exceeds this cannot tell their sightings apart.
inline constexpr double kInseparableCorrelation = 0.99;

struct Snoop {
  bool found = false;   ///< false when no component has redundancy
  int kept_index = -1;  ///< position in `kept` of the sighting with the largest |w|
  int component = 0;    ///< 0 azimuth, 1 elevation
  double w = 0.0;       ///< its standardised residual
  int twin = -1;        ///< position in `kept` of a sighting it cannot be told from, or -1
};

/// \brief The largest standardised residual at \p fit over the kept sightings.
Snoop largest_standardised_residual(Model model, std::span<const PointSighting> sightings,
                                    std::span<const int> kept, const Fit& fit, double sigma_rad);

}  // namespace fieldtrack::calib::detail
