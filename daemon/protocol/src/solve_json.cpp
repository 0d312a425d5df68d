// interfaces.md §1 in JSON: reading a calibration problem, writing its solution. Angles are degrees
// and arc-seconds on the wire and radians inside (docs/geometry.md, "Angles").
#include "fieldtrack/protocol/solve_json.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>

#include "fieldtrack/geodesy/field_frame.hpp"
#include "fieldtrack/protocol/json_fields.hpp"
#include "fieldtrack/protocol/problem_json.hpp"
#include "fieldtrack/transforms/angles.hpp"

namespace fieldtrack::daemon {

using json::Json;
using transforms::arcsec_to_rad;
using transforms::deg_to_rad;
using transforms::rad_to_arcsec;
using transforms::rad_to_deg;

namespace {

// A WGS-84 position from `lat_deg`, `lon_deg`, `h_m` (ellipsoidal height) members of \p value.
geodesy::Geodetic read_geodetic(const Json& value, const std::string& path) {
  geodesy::Geodetic p;
  p.latitude_deg = json::expect_number(json::require(value, path, "lat_deg"), json::join(path, "lat_deg"));
  p.longitude_deg = json::expect_number(json::require(value, path, "lon_deg"), json::join(path, "lon_deg"));
  p.height_m = json::expect_number(json::require(value, path, "h_m"), json::join(path, "h_m"));
  if (std::abs(p.latitude_deg) > 90.0) {
    throw json::FieldError(json::join(path, "lat_deg") + ": expected -90..90, got " +
                           value["lat_deg"].dump());
  }
  if (std::abs(p.longitude_deg) > 180.0) {
    throw json::FieldError(json::join(path, "lon_deg") + ": expected -180..180, got " +
                           value["lon_deg"].dump());
  }
  return p;
}

geodesy::Geodetic read_geodetic_object(const Json& value, const std::string& path) {
  json::expect_object(value, path);
  json::reject_unknown(value, path, {"lat_deg", "lon_deg", "h_m"});
  return read_geodetic(value, path);
}

// The optional `field_frame` of a problem or points file: two runway thresholds (the reference
// first), or an origin and the centerline's true bearing (docs/geometry.md, "The geodetic field
// frame").
std::optional<geodesy::FieldFrame> read_field_frame(const Json& doc) {
  const Json* frame = json::optional(doc, "field_frame");
  if (frame == nullptr) return std::nullopt;
  json::expect_object(*frame, "field_frame");
  json::reject_unknown(*frame, "field_frame", {"thresholds", "origin", "true_bearing_deg"});
  const Json* thresholds = json::optional(*frame, "thresholds");
  try {
    if (thresholds != nullptr) {
      if (json::optional(*frame, "origin") != nullptr ||
          json::optional(*frame, "true_bearing_deg") != nullptr) {
        throw json::FieldError(
            "field_frame: give either thresholds or origin and true_bearing_deg, not both");
      }
      json::expect_array(*thresholds, "field_frame.thresholds");
      if (thresholds->size() != 2) {
        throw json::FieldError("field_frame.thresholds: expected 2 thresholds (the origin first), got " +
                               std::to_string(thresholds->size()));
      }
      return geodesy::FieldFrame::from_thresholds(
          read_geodetic_object((*thresholds)[0], "field_frame.thresholds[0]"),
          read_geodetic_object((*thresholds)[1], "field_frame.thresholds[1]"));
    }
    const auto origin =
        read_geodetic_object(json::require(*frame, "field_frame", "origin"), "field_frame.origin");
    const double bearing_deg = json::expect_number(json::require(*frame, "field_frame", "true_bearing_deg"),
                                                   "field_frame.true_bearing_deg");
    return geodesy::FieldFrame::from_bearing(origin, bearing_deg);
  } catch (const std::invalid_argument& e) {
    throw json::FieldError(std::string("field_frame: ") + e.what());
  }
}

}  // namespace

calib::ControlPoint read_control_point(const Json& value, const std::string& path,
                                       const geodesy::FieldFrame* frame) {
  json::expect_object(value, path);
  json::reject_unknown(value, path, {"id", "x", "y", "z", "lat_deg", "lon_deg", "h_m"});
  calib::ControlPoint point;
  point.id = json::expect_string(json::require(value, path, "id"), json::join(path, "id"));
  if (point.id.empty()) throw json::FieldError(json::join(path, "id") + ": must not be empty");
  const auto has = [&](std::string_view key) { return json::optional(value, key) != nullptr; };
  if (has("lat_deg") || has("lon_deg") || has("h_m")) {
    if (has("x") || has("y") || has("z")) {
      throw json::FieldError(path + ": give either x, y, z or lat_deg, lon_deg, h_m, not both");
    }
    if (frame == nullptr) {
      throw json::FieldError(path + ": lat_deg, lon_deg, h_m need a \"field_frame\" to convert them");
    }
    point.position_m = frame->to_field(read_geodetic(value, path));
    return point;
  }
  point.position_m = {json::expect_number(json::require(value, path, "x"), json::join(path, "x")),
                      json::expect_number(json::require(value, path, "y"), json::join(path, "y")),
                      json::expect_number(json::require(value, path, "z"), json::join(path, "z"))};
  return point;
}

std::vector<calib::ControlPoint> read_control_points(const Json& value, const std::string& path,
                                                     const geodesy::FieldFrame* frame) {
  json::expect_array(value, path);
  std::vector<calib::ControlPoint> points;
  points.reserve(value.size());
  for (std::size_t i = 0; i < value.size(); ++i)
    points.push_back(read_control_point(value[i], json::index(path, i), frame));
  return points;
}

calib::Sighting read_sighting(const Json& value, const std::string& path) {
  json::expect_object(value, path);
  json::reject_unknown(value, path, {"point", "azimuth_deg", "elevation_deg", "sigma_arcsec"});
  calib::Sighting sighting;
  sighting.point_id = json::expect_string(json::require(value, path, "point"), json::join(path, "point"));
  sighting.encoder.azimuth_rad = deg_to_rad(
      json::expect_number(json::require(value, path, "azimuth_deg"), json::join(path, "azimuth_deg")));
  sighting.encoder.elevation_rad = deg_to_rad(
      json::expect_number(json::require(value, path, "elevation_deg"), json::join(path, "elevation_deg")));
  if (const Json* sigma = json::optional(value, "sigma_arcsec")) {
    const std::string at = json::join(path, "sigma_arcsec");
    const double sigma_arcsec = json::expect_number(*sigma, at);
    if (!(sigma_arcsec > 0.0))
      throw json::FieldError(at + ": expected a positive number, got " + sigma->dump());
    sighting.sigma_rad = arcsec_to_rad(sigma_arcsec);
  }
  return sighting;
}

namespace {

calib::Model read_model(const Json& value) {
  const std::string name = json::expect_string(value, "model");
  if (name == "level") return calib::Model::level;
  if (name == "tilt") return calib::Model::tilt;
  if (name == "auto") return calib::Model::automatic;
  throw json::FieldError("model: expected \"level\", \"tilt\" or \"auto\", got \"" + name + "\"");
}

calib::Error bad_input(const json::FieldError& e) {
  return {calib::ErrorCode::bad_input, e.what()};
}

}  // namespace

calib::Result<calib::Problem> parse_problem(std::string_view json_text) {
  try {
    const Json doc = json::parse(json_text, "problem");
    json::expect_object(doc, "problem");
    json::reject_unknown(doc, "", {"control_points", "sightings", "sigma_arcsec", "model", "field_frame"});
    calib::Problem problem;
    const auto frame = read_field_frame(doc);
    problem.control_points = read_control_points(json::require(doc, "", "control_points"), "control_points",
                                                 frame ? &*frame : nullptr);
    const Json& sightings = json::expect_array(json::require(doc, "", "sightings"), "sightings");
    problem.sightings.reserve(sightings.size());
    for (std::size_t i = 0; i < sightings.size(); ++i) {
      problem.sightings.push_back(read_sighting(sightings[i], json::index("sightings", i)));
    }
    if (const Json* sigma = json::optional(doc, "sigma_arcsec")) {
      const double sigma_arcsec = json::expect_number(*sigma, "sigma_arcsec");
      if (sigma_arcsec <= 0.0) {
        throw json::FieldError("sigma_arcsec: expected a positive number, got " + sigma->dump());
      }
      problem.sigma_rad = arcsec_to_rad(sigma_arcsec);
    }
    if (const Json* model = json::optional(doc, "model")) problem.model = read_model(*model);
    return problem;
  } catch (const json::FieldError& e) {
    return bad_input(e);
  }
}

calib::Result<std::vector<calib::ControlPoint>> parse_control_points(std::string_view json_text) {
  try {
    const Json doc = json::parse(json_text, "control points");
    if (doc.is_object()) {
      const auto frame = read_field_frame(doc);
      return read_control_points(json::require(doc, "", "control_points"), "control_points",
                                 frame ? &*frame : nullptr);
    }
    return read_control_points(doc, "control_points");
  } catch (const json::FieldError& e) {
    return bad_input(e);
  }
}

std::string solution_to_json(const calib::Solution& solution, int indent) {
  return solution_json(solution).dump(indent);
}

nlohmann::ordered_json problem_json(const calib::Problem& problem) {
  nlohmann::ordered_json out;
  auto points = nlohmann::ordered_json::array();
  for (const auto& p : problem.control_points) {
    points.push_back(
        {{"id", p.id}, {"x", p.position_m.x()}, {"y", p.position_m.y()}, {"z", p.position_m.z()}});
  }
  out["control_points"] = std::move(points);
  auto sightings = nlohmann::ordered_json::array();
  for (const auto& s : problem.sightings) {
    sightings.push_back({{"point", s.point_id},
                         {"azimuth_deg", rad_to_deg(s.encoder.azimuth_rad)},
                         {"elevation_deg", rad_to_deg(s.encoder.elevation_rad)}});
    if (s.sigma_rad > 0.0) sightings.back()["sigma_arcsec"] = rad_to_arcsec(s.sigma_rad);
  }
  out["sightings"] = std::move(sightings);
  out["sigma_arcsec"] = rad_to_arcsec(problem.sigma_rad);
  out["model"] = problem.model == calib::Model::tilt        ? "tilt"
                 : problem.model == calib::Model::automatic ? "auto"
                                                            : "level";
  return out;
}

nlohmann::ordered_json solution_json(const calib::Solution& solution) {
  const auto& station = solution.station;
  const bool tilt = solution.model == calib::Model::tilt;
  nlohmann::ordered_json out;  // field order as in interfaces.md
  out["station"] = {
      {"x", station.position_m.x()}, {"y", station.position_m.y()}, {"z", station.position_m.z()}};
  out["heading_deg"] = rad_to_deg(station.heading_rad);
  if (tilt) {
    out["tilt_x_deg"] = rad_to_deg(station.tilt_x_rad);
    out["tilt_y_deg"] = rad_to_deg(station.tilt_y_rad);
    out["elevation_index_deg"] = rad_to_deg(station.elevation_index_rad);
  }
  const auto& s = solution.sigma;
  out["sigma"] = {{"x", s.x_m}, {"y", s.y_m}, {"z", s.z_m}, {"heading_deg", rad_to_deg(s.heading_rad)}};
  if (tilt) {
    out["sigma"]["tilt_x_deg"] = rad_to_deg(s.tilt_x_rad);
    out["sigma"]["tilt_y_deg"] = rad_to_deg(s.tilt_y_rad);
    out["sigma"]["elevation_index_deg"] = rad_to_deg(s.elevation_index_rad);
  }
  out["model"] = tilt ? "tilt" : "level";
  out["method"] = solution.method == calib::Method::closed_form ? "closed_form" : "least_squares";
  if (solution.model_requested == calib::Model::automatic) out["model_choice"] = solution.model_choice;
  out["status"] = solution.model_misfit() ? "model_misfit" : "ok";
  out["rms_arcsec"] = rad_to_arcsec(solution.rms_rad);
  const calib::GlobalTest& test = solution.global_test;
  out["sigma_arcsec"] = rad_to_arcsec(solution.sigma_rad);
  out["global_test"] = !test.tested() ? "none" : test.passed() ? "pass" : "fail";
  out["variance_factor"] = test.variance_factor;
  out["chi2"] = test.chi2;
  out["chi2_limit"] = test.critical;
  out["redundancy"] = test.redundancy;
  auto residuals = nlohmann::ordered_json::array();
  for (const auto& r : solution.residuals) {
    residuals.push_back(nlohmann::ordered_json{{"point", r.point_id},
                                               {"azimuth_arcsec", rad_to_arcsec(r.azimuth_rad)},
                                               {"elevation_arcsec", rad_to_arcsec(r.elevation_rad)},
                                               {"sigma_arcsec", rad_to_arcsec(r.sigma_rad)},
                                               {"normalized", r.normalized},
                                               {"outlier", r.outlier}});
  }
  out["residuals"] = std::move(residuals);
  out["warnings"] = solution.warnings;
  return out;
}

}  // namespace fieldtrack::daemon
