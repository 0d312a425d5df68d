// Validation: every refusal names the field (bad_input) or the geometric reason (degenerate), in the
// order a person would fix them: the numbers first, then the references, then the geometry.
#include "validate.hpp"

#include <fmt/format.h>

#include <cmath>
#include <optional>
#include <string_view>
#include <unordered_map>

#include "fieldtrack/calib/checks.hpp"
#include "fieldtrack/transforms/angles.hpp"

namespace fieldtrack::calib::detail {
namespace {

using transforms::rad_to_deg;

Error bad_input(std::string reason) {
  return {ErrorCode::bad_input, std::move(reason)};
}
Error degenerate(std::string reason) {
  return {ErrorCode::degenerate, std::move(reason)};
}

std::optional<Error> check_control_points(const std::vector<ControlPoint>& points,
                                          std::unordered_map<std::string_view, int>& index_of_id) {
  static constexpr const char* kAxis[3] = {"x", "y", "z"};
  for (size_t i = 0; i < points.size(); ++i) {
    const ControlPoint& point = points[i];
    if (point.id.empty()) return bad_input(fmt::format("control_points[{}].id: must not be empty", i));
    for (int k = 0; k < 3; ++k) {
      if (!std::isfinite(point.position_m(k))) {
        return bad_input(
            fmt::format("control_points[{}].{}: must be finite, got {:g}", i, kAxis[k], point.position_m(k)));
      }
    }
    const auto [it, inserted] = index_of_id.emplace(point.id, static_cast<int>(i));
    if (!inserted) {
      return bad_input(fmt::format("control_points[{}]: duplicate id \"{}\" (first at control_points[{}])", i,
                                   point.id, it->second));
    }
  }
  return std::nullopt;
}

std::optional<Error> check_sighting(const Sighting& sighting, size_t i) {
  const double az = sighting.encoder.azimuth_rad, el = sighting.encoder.elevation_rad;
  if (!std::isfinite(az))
    return bad_input(fmt::format("sightings[{}].azimuth_deg: must be finite, got {:g}", i, az));
  if (!std::isfinite(el)) {
    return bad_input(fmt::format("sightings[{}].elevation_deg: must be finite, got {:g}", i, el));
  }
  if (!(std::abs(el) < transforms::kPi / 2)) {
    return bad_input(fmt::format("sightings[{}].elevation_deg: |elevation| must be < 90 deg, got {:.6g}", i,
                                 rad_to_deg(el)));
  }
  if (!(sighting.sigma_rad >= 0.0) || !std::isfinite(sighting.sigma_rad)) {
    return bad_input(fmt::format("sightings[{}].sigma_arcsec: must be finite and > 0 (or absent), got {:g}",
                                 i, transforms::rad_to_arcsec(sighting.sigma_rad)));
  }
  return std::nullopt;
}

// Circular mean of the azimuths, plain mean of the elevations.
void fill_means(PreparedProblem& prepared) {
  std::vector<Eigen::Vector3d> sums(prepared.points.size(), Eigen::Vector3d::Zero());
  for (size_t i = 0; i < prepared.sightings.size(); ++i) {
    const transforms::AzEl& e = prepared.sightings[i].encoder;
    sums[static_cast<size_t>(prepared.point_of_sighting[i])] +=
        Eigen::Vector3d(std::sin(e.azimuth_rad), std::cos(e.azimuth_rad), e.elevation_rad);
  }
  for (size_t k = 0; k < prepared.points.size(); ++k) {
    SightedPoint& p = prepared.points[k];
    p.mean = {std::atan2(sums[k].x(), sums[k].y()), sums[k].z() / p.sighting_count};
  }
}

std::optional<Error> check_geometry(const Problem& problem, const PreparedProblem& prepared) {
  const auto& points = prepared.points;
  const int distinct = static_cast<int>(points.size());
  if (distinct < 2) {
    return degenerate(fmt::format("calib: need sightings of at least 2 distinct points, got {}", distinct));
  }
  if (problem.model == Model::tilt && distinct < 4) {
    return degenerate(
        fmt::format("calib: the tilt model needs sightings of at least 4 distinct points, got {}", distinct));
  }
  double max_abs_elevation = 0.0;
  for (const PointSighting& s : prepared.sightings) {
    max_abs_elevation = std::max(max_abs_elevation, std::abs(s.encoder.elevation_rad));
  }
  if (max_abs_elevation <= 3.0 * problem.sigma_rad) {
    return degenerate(
        fmt::format("calib: every line of sight is within 3σ of horizontal (largest |elevation| "
                    "{:.4f}°): the station's height above the points, and with it every horizontal "
                    "range, cannot be determined",
                    rad_to_deg(max_abs_elevation)));
  }
  for (size_t i = 0; i < points.size(); ++i) {
    const ControlPoint& a = problem.control_points[static_cast<size_t>(points[i].control_index)];
    for (size_t j = i + 1; j < points.size(); ++j) {
      const ControlPoint& b = problem.control_points[static_cast<size_t>(points[j].control_index)];
      const double distance = (a.position_m - b.position_m).norm();
      if (distance < kCoincidentPointsM) {
        return degenerate(
            fmt::format("calib: points {} and {} are {:.4f} m apart: coincident marks cannot be told "
                        "apart",
                        a.id, b.id, distance));
      }
      const bool same_height = std::abs(a.position_m.z() - b.position_m.z()) < kCoincidentPointsM;
      const bool same_direction =
          std::abs(transforms::wrap_pi(points[i].mean.azimuth_rad - points[j].mean.azimuth_rad)) <
              problem.sigma_rad &&
          std::abs(points[i].mean.elevation_rad - points[j].mean.elevation_rad) < problem.sigma_rad;
      // With a third point the station is fixed without this pair, and one of its sightings is a
      // blunder (typically the other mark sighted) for data snooping to find; with two there is none.
      if (same_height && same_direction && distinct == 2) {
        return degenerate(
            fmt::format("calib: points {} and {} are seen in the same direction (azimuth {:.4f}°, "
                        "elevation {:.4f}°) though they are {:.3f} m apart at the same height: no "
                        "station can see them so",
                        a.id, b.id, rad_to_deg(points[i].mean.azimuth_rad),
                        rad_to_deg(points[i].mean.elevation_rad), distance));
      }
    }
  }
  return std::nullopt;
}

}  // namespace

Result<PreparedProblem> prepare(const Problem& problem) {
  if (!(problem.sigma_rad > 0.0) || !std::isfinite(problem.sigma_rad)) {
    return bad_input(fmt::format("sigma_arcsec: must be finite and > 0, got {:g}",
                                 transforms::rad_to_arcsec(problem.sigma_rad)));
  }
  if (problem.model != Model::level && problem.model != Model::tilt && problem.model != Model::automatic) {
    return bad_input(fmt::format("model: unknown model {}", static_cast<int>(problem.model)));
  }
  std::unordered_map<std::string_view, int> index_of_id;
  if (auto error = check_control_points(problem.control_points, index_of_id)) return *error;

  PreparedProblem prepared;
  prepared.sightings.reserve(problem.sightings.size());
  prepared.point_of_sighting.reserve(problem.sightings.size());
  std::vector<int> distinct_of_control(problem.control_points.size(), -1);
  for (size_t i = 0; i < problem.sightings.size(); ++i) {
    const Sighting& sighting = problem.sightings[i];
    if (auto error = check_sighting(sighting, i)) return *error;
    const auto it = index_of_id.find(sighting.point_id);
    if (it == index_of_id.end()) {
      return bad_input(fmt::format("sightings[{}]: unknown point \"{}\"", i, sighting.point_id));
    }
    int& distinct = distinct_of_control[static_cast<size_t>(it->second)];
    if (distinct < 0) {
      distinct = static_cast<int>(prepared.points.size());
      prepared.points.push_back({it->second, 0, {}});
    }
    ++prepared.points[static_cast<size_t>(distinct)].sighting_count;
    prepared.point_of_sighting.push_back(distinct);
    prepared.sightings.push_back(
        {problem.control_points[static_cast<size_t>(it->second)].position_m,
         {transforms::wrap_pi(sighting.encoder.azimuth_rad), sighting.encoder.elevation_rad},
         sighting.sigma_rad > 0.0 ? sighting.sigma_rad / problem.sigma_rad : 1.0});
  }
  fill_means(prepared);
  if (auto error = check_geometry(problem, prepared)) return *error;
  return prepared;
}

}  // namespace fieldtrack::calib::detail

namespace fieldtrack::calib {

std::optional<Error> check_control_points(const std::vector<ControlPoint>& points) {
  std::unordered_map<std::string_view, int> index_of_id;
  return detail::check_control_points(points, index_of_id);
}

}  // namespace fieldtrack::calib
