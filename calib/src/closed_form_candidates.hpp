// The closed form's candidate stations and failure kinds without any text, so the solver can try
// pairs cheaply and word its own reasons with point ids.
#pragma once

#include <array>
#include <string>
#include <string_view>

#include "fieldtrack/calib/closed_form.hpp"

namespace fieldtrack::calib::detail {

enum class ClosedFormFailure {
  none,
  coincident,        ///< the points are less than 1 mm apart horizontally
  horizontal_sight,  ///< a line of sight is horizontal: its range is unobservable
  same_direction,    ///< both points seen in the same direction at the same elevation
  no_station,        ///< no station with positive ranges fits the angles
};

struct ClosedFormCandidates {
  std::array<transforms::StationPose, 2> station;
  int count = 0;  ///< 0 (see failure), 1, or 2 when two station heights fit (points at different heights)
  ClosedFormFailure failure = ClosedFormFailure::none;
};

ClosedFormCandidates closed_form_candidates(const PointSighting& first, const PointSighting& second);

/// \brief The reason for a failed or ambiguous closed form, naming the points.
std::string describe_closed_form_failure(const ClosedFormCandidates& candidates, const PointSighting& first,
                                         const PointSighting& second, std::string_view first_name,
                                         std::string_view second_name);

}  // namespace fieldtrack::calib::detail
