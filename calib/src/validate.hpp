// Input checks of a calibration problem and the data-level degenerate cases, and the problem as the
// solver uses it: each sighting with its point's position, and the distinct sighted points.
#pragma once

#include <vector>

#include "fieldtrack/calib/closed_form.hpp"
#include "fieldtrack/calib/problem.hpp"
#include "fieldtrack/calib/result.hpp"

namespace fieldtrack::calib::detail {

/// A control point that has at least one sighting, with its per-point mean encoder angles.
struct SightedPoint {
  int control_index = 0;
  int sighting_count = 0;
  transforms::AzEl mean;  ///< circular mean of the azimuths, mean of the elevations
};

struct PreparedProblem {
  std::vector<PointSighting> sightings;  ///< input order, azimuths wrapped into (-pi, pi]
  std::vector<int> point_of_sighting;    ///< index into points
  std::vector<SightedPoint> points;
};

/// \brief Checks \p problem and prepares it for the solver.
/// \return ErrorCode::bad_input for malformed input (naming the field), ErrorCode::degenerate for
///         fewer than 2 (tilt: 4) distinct sighted points, sighted points within 1 mm of each other,
///         every line of sight within 3σ of horizontal, or the only two sighted points at the same
///         height seen in the same direction (with more points that is a blunder for data snooping).
Result<PreparedProblem> prepare(const Problem& problem);

inline constexpr double kCoincidentPointsM = 1e-3;

}  // namespace fieldtrack::calib::detail
