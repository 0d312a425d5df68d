// The two-point closed form of docs/geometry.md, generalised to control points at different heights: the
// station that sees two known points under the measured encoder angles, without iteration. It answers
// the two-sighting problem exactly and seeds the least-squares solver.
#pragma once

#include <Eigen/Core>

#include "fieldtrack/calib/result.hpp"
#include "fieldtrack/transforms/station.hpp"
#include "fieldtrack/transforms/turntable.hpp"

namespace fieldtrack::calib {

/// \brief A control point's field position (G, metres) and the encoder reading on it (radians).
struct PointSighting {
  Eigen::Vector3d point_m = Eigen::Vector3d::Zero();
  transforms::AzEl encoder;
  /// The sighting's σ over the problem's: the solver weights its residuals by 1/sigma_scale². The
  /// closed form, exact for two sightings, ignores it.
  double sigma_scale = 1.0;
};

/// \brief The level station (position and heading; tilts and index zero) that sees \p first and
/// \p second under their encoder angles. No heap allocation unless it fails.
/// \return ErrorCode::degenerate when the points coincide horizontally, a line of sight is
///         horizontal, both are seen in the same direction, no station fits the angles, or two
///         station heights fit them equally (possible only for points at different heights).
Result<transforms::StationPose> closed_form(const PointSighting& first, const PointSighting& second);

}  // namespace fieldtrack::calib
