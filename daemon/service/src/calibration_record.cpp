// The calibration file codec (see calibration_record.hpp): a record to indented JSON with a CRC-32
// over its canonical payload, and back, refusing anything that is not exactly a version-1 record.
// Field names carry their units (`heading_rad`, `x_m`); the file is for the daemon, and degrees
// would not read back bit for bit.
#include "fieldtrack/service/calibration_record.hpp"

#include <time.h>

#include <algorithm>
#include <array>
#include <boost/crc.hpp>
#include <cmath>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>

#include "fieldtrack/calib/checks.hpp"
#include "fieldtrack/protocol/json_fields.hpp"

namespace fieldtrack::daemon {

namespace {

using json::FieldError;
using json::Json;
using Ordered = nlohmann::ordered_json;  // the file keeps a readable field order

constexpr std::int64_t kMaxInt = std::numeric_limits<std::int64_t>::max();

std::string hex(std::uint32_t value, int digits) {
  std::array<char, 9> text{};
  std::snprintf(text.data(), text.size(), "%0*x", digits, static_cast<unsigned>(value));
  return text.data();
}

std::string model_name(calib::Model model) {
  switch (model) {
    case calib::Model::tilt:
      return "tilt";
    case calib::Model::automatic:
      return "auto";
    case calib::Model::level:
      break;
  }
  return "level";
}

// ---- Encoding ----

Ordered encode_station(const transforms::StationPose& s) {
  return {{"x_m", s.position_m.x()},
          {"y_m", s.position_m.y()},
          {"z_m", s.position_m.z()},
          {"heading_rad", s.heading_rad},
          {"tilt_x_rad", s.tilt_x_rad},
          {"tilt_y_rad", s.tilt_y_rad},
          {"elevation_index_rad", s.elevation_index_rad}};
}

Ordered encode_sigma(const calib::StationSigma& s) {
  return {{"x_m", s.x_m},
          {"y_m", s.y_m},
          {"z_m", s.z_m},
          {"heading_rad", s.heading_rad},
          {"tilt_x_rad", s.tilt_x_rad},
          {"tilt_y_rad", s.tilt_y_rad},
          {"elevation_index_rad", s.elevation_index_rad}};
}

Ordered encode_covariance(const Eigen::MatrixXd& covariance) {
  Ordered rows = Ordered::array();
  for (Eigen::Index r = 0; r < covariance.rows(); ++r) {
    Ordered row = Ordered::array();
    for (Eigen::Index c = 0; c < covariance.cols(); ++c) row.push_back(covariance(r, c));
    rows.push_back(std::move(row));
  }
  return rows;
}

Ordered encode_problem(const calib::Problem& problem) {
  Ordered points = Ordered::array();
  for (const auto& p : problem.control_points) {
    points.push_back(
        {{"id", p.id}, {"x_m", p.position_m.x()}, {"y_m", p.position_m.y()}, {"z_m", p.position_m.z()}});
  }
  Ordered sightings = Ordered::array();
  for (const auto& s : problem.sightings) {
    sightings.push_back({{"point", s.point_id},
                         {"azimuth_rad", s.encoder.azimuth_rad},
                         {"elevation_rad", s.encoder.elevation_rad}});
    if (s.sigma_rad > 0.0) sightings.back()["sigma_rad"] = s.sigma_rad;  // absent: the problem's
  }
  return {{"model", model_name(problem.model)},
          {"sigma_rad", problem.sigma_rad},
          {"control_points", std::move(points)},
          {"sightings", std::move(sightings)}};
}

Ordered encode_solution(const calib::Solution& solution) {
  Ordered residuals = Ordered::array();
  for (const auto& r : solution.residuals) {
    residuals.push_back({{"point", r.point_id},
                         {"azimuth_rad", r.azimuth_rad},
                         {"elevation_rad", r.elevation_rad},
                         {"normalized", r.normalized},
                         {"outlier", r.outlier},
                         {"sigma_rad", r.sigma_rad}});
  }
  return {{"model", model_name(solution.model)},
          {"method", solution.method == calib::Method::closed_form ? "closed_form" : "least_squares"},
          {"station", encode_station(solution.station)},
          {"covariance", encode_covariance(solution.covariance)},
          {"unresolved_tilt_covariance", encode_covariance(solution.unresolved_tilt_covariance)},
          {"sigma", encode_sigma(solution.sigma)},
          {"rms_rad", solution.rms_rad},
          {"residuals", std::move(residuals)},
          {"warnings", solution.warnings},
          {"iterations", solution.iterations}};
}

Ordered encode_record(const CalibrationRecord& record) {
  return {{"id", record.id},
          {"created_ns", static_cast<std::int64_t>(record.created.time_since_epoch().count())},
          {"created_utc", format_utc(record.created)},
          {"note", record.note},
          {"rollback_of", record.rollback_of},
          {"problem", encode_problem(record.problem)},
          {"solution", encode_solution(record.solution)}};
}

// ---- Decoding: every object checked for missing, unknown and wrong-typed fields ----

const Json& object_with(const Json& value, const std::string& path,
                        std::initializer_list<std::string_view> fields) {
  json::expect_object(value, path);
  json::reject_unknown(value, path, fields);
  return value;
}

double number(const Json& object, const std::string& path, std::string_view key) {
  return json::expect_number(json::require(object, path, key), json::join(path, key));
}

std::string text(const Json& object, const std::string& path, std::string_view key) {
  return json::expect_string(json::require(object, path, key), json::join(path, key));
}

// A problem may ask for "auto"; a solution is always the model it solved.
calib::Model decode_model(const Json& object, const std::string& path, bool allow_auto) {
  const std::string name = text(object, path, "model");
  if (name == "level") return calib::Model::level;
  if (name == "tilt") return calib::Model::tilt;
  if (allow_auto && name == "auto") return calib::Model::automatic;
  throw FieldError(json::join(path, "model") +
                   (allow_auto ? ": expected \"level\", \"tilt\" or \"auto\", got \""
                               : ": expected \"level\" or \"tilt\", got \"") +
                   name + "\"");
}

transforms::StationPose decode_station(const Json& value, const std::string& path) {
  object_with(value, path,
              {"x_m", "y_m", "z_m", "heading_rad", "tilt_x_rad", "tilt_y_rad", "elevation_index_rad"});
  transforms::StationPose s;
  s.position_m = {number(value, path, "x_m"), number(value, path, "y_m"), number(value, path, "z_m")};
  s.heading_rad = number(value, path, "heading_rad");
  s.tilt_x_rad = number(value, path, "tilt_x_rad");
  s.tilt_y_rad = number(value, path, "tilt_y_rad");
  s.elevation_index_rad = number(value, path, "elevation_index_rad");
  return s;
}

calib::StationSigma decode_sigma(const Json& value, const std::string& path) {
  object_with(value, path,
              {"x_m", "y_m", "z_m", "heading_rad", "tilt_x_rad", "tilt_y_rad", "elevation_index_rad"});
  calib::StationSigma s;
  s.x_m = number(value, path, "x_m");
  s.y_m = number(value, path, "y_m");
  s.z_m = number(value, path, "z_m");
  s.heading_rad = number(value, path, "heading_rad");
  s.tilt_x_rad = number(value, path, "tilt_x_rad");
  s.tilt_y_rad = number(value, path, "tilt_y_rad");
  s.elevation_index_rad = number(value, path, "elevation_index_rad");
  return s;
}

// An n × n matrix, one array per row.
Eigen::MatrixXd decode_square(const Json& value, const std::string& path, std::size_t n) {
  json::expect_array(value, path);
  if (value.size() != n) {
    throw FieldError(path + ": expected " + std::to_string(n) + " rows, got " + std::to_string(value.size()));
  }
  const auto dim = static_cast<Eigen::Index>(n);
  Eigen::MatrixXd covariance(dim, dim);
  for (std::size_t r = 0; r < n; ++r) {
    const std::string row_path = json::index(path, r);
    const Json& row = json::expect_array(value[r], row_path);
    if (row.size() != n) {
      throw FieldError(row_path + ": expected " + std::to_string(n) + " numbers, got " +
                       std::to_string(row.size()));
    }
    for (std::size_t c = 0; c < n; ++c) {
      covariance(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) =
          json::expect_number(row[c], json::index(row_path, c));
    }
  }
  return covariance;
}

// Square, one row per parameter of the model, in the order of calib::Param.
Eigen::MatrixXd decode_covariance(const Json& value, const std::string& path, calib::Model model) {
  const std::size_t n = model == calib::Model::tilt ? calib::kTiltParams : calib::kLevelParams;
  json::expect_array(value, path);
  if (value.size() != n) {
    throw FieldError(path + ": expected " + std::to_string(n) + " rows for model " + model_name(model) +
                     ", got " + std::to_string(value.size()));
  }
  return decode_square(value, path, n);
}

std::vector<calib::ControlPoint> decode_control_points(const Json& value, const std::string& path) {
  json::expect_array(value, path);
  std::vector<calib::ControlPoint> points;
  for (std::size_t i = 0; i < value.size(); ++i) {
    const std::string p = json::index(path, i);
    object_with(value[i], p, {"id", "x_m", "y_m", "z_m"});
    points.push_back({text(value[i], p, "id"),
                      {number(value[i], p, "x_m"), number(value[i], p, "y_m"), number(value[i], p, "z_m")}});
  }
  return points;
}

std::vector<calib::Sighting> decode_sightings(const Json& value, const std::string& path) {
  json::expect_array(value, path);
  std::vector<calib::Sighting> sightings;
  for (std::size_t i = 0; i < value.size(); ++i) {
    const std::string p = json::index(path, i);
    object_with(value[i], p, {"point", "azimuth_rad", "elevation_rad", "sigma_rad"});
    sightings.push_back({text(value[i], p, "point"),
                         {number(value[i], p, "azimuth_rad"), number(value[i], p, "elevation_rad")},
                         value[i].contains("sigma_rad") ? number(value[i], p, "sigma_rad") : 0.0});
    if (value[i].contains("sigma_rad") &&
        !(sightings.back().sigma_rad > 0.0 && std::isfinite(sightings.back().sigma_rad))) {
      throw FieldError(json::join(p, "sigma_rad") + ": must be finite and > 0 (or absent), got " +
                       Json(sightings.back().sigma_rad).dump());
    }
  }
  return sightings;
}

calib::Problem decode_problem(const Json& value, const std::string& path) {
  object_with(value, path, {"model", "sigma_rad", "control_points", "sightings"});
  calib::Problem problem;
  problem.model = decode_model(value, path, true);
  problem.sigma_rad = number(value, path, "sigma_rad");
  problem.control_points =
      decode_control_points(json::require(value, path, "control_points"), json::join(path, "control_points"));
  problem.sightings =
      decode_sightings(json::require(value, path, "sightings"), json::join(path, "sightings"));
  return problem;
}

std::vector<calib::Residual> decode_residuals(const Json& value, const std::string& path) {
  json::expect_array(value, path);
  std::vector<calib::Residual> residuals;
  for (std::size_t i = 0; i < value.size(); ++i) {
    const std::string p = json::index(path, i);
    object_with(value[i], p, {"point", "azimuth_rad", "elevation_rad", "normalized", "outlier", "sigma_rad"});
    // Records written before per-sighting σ have none: 0 until the problem's σ fills it in.
    residuals.push_back({text(value[i], p, "point"), number(value[i], p, "azimuth_rad"),
                         number(value[i], p, "elevation_rad"), number(value[i], p, "normalized"),
                         json::expect_bool(json::require(value[i], p, "outlier"), json::join(p, "outlier")),
                         value[i].contains("sigma_rad") ? number(value[i], p, "sigma_rad") : 0.0});
  }
  return residuals;
}

std::vector<std::string> decode_strings(const Json& value, const std::string& path) {
  json::expect_array(value, path);
  std::vector<std::string> strings;
  for (std::size_t i = 0; i < value.size(); ++i)
    strings.push_back(json::expect_string(value[i], json::index(path, i)));
  return strings;
}

calib::Method decode_method(const Json& object, const std::string& path) {
  const std::string name = text(object, path, "method");
  if (name == "closed_form") return calib::Method::closed_form;
  if (name == "least_squares") return calib::Method::least_squares;
  throw FieldError(json::join(path, "method") + ": expected \"closed_form\" or \"least_squares\", got \"" +
                   name + "\"");
}

calib::Solution decode_solution(const Json& value, const std::string& path) {
  object_with(value, path,
              {"model", "method", "station", "covariance", "unresolved_tilt_covariance", "sigma", "rms_rad",
               "residuals", "warnings", "iterations"});
  calib::Solution s;
  s.model = decode_model(value, path, false);
  s.method = decode_method(value, path);
  s.station = decode_station(json::require(value, path, "station"), json::join(path, "station"));
  s.covariance =
      decode_covariance(json::require(value, path, "covariance"), json::join(path, "covariance"), s.model);
  // Records written before the auto model's tilt bound have none: zero, as the solver gives for them.
  if (value.contains("unresolved_tilt_covariance")) {
    const std::string tilt_path = json::join(path, "unresolved_tilt_covariance");
    s.unresolved_tilt_covariance = decode_square(value["unresolved_tilt_covariance"], tilt_path, 3);
    if (s.model != calib::Model::level && !s.unresolved_tilt_covariance.isZero(0.0))
      throw FieldError(tilt_path + ": only a level solution has one, this one is " + model_name(s.model));
  }
  s.sigma = decode_sigma(json::require(value, path, "sigma"), json::join(path, "sigma"));
  s.rms_rad = number(value, path, "rms_rad");
  s.residuals = decode_residuals(json::require(value, path, "residuals"), json::join(path, "residuals"));
  s.warnings = decode_strings(json::require(value, path, "warnings"), json::join(path, "warnings"));
  s.iterations = static_cast<int>(json::expect_integer(json::require(value, path, "iterations"),
                                                       json::join(path, "iterations"), 0,
                                                       std::numeric_limits<int>::max()));
  return s;
}

// ---- Consistency: a record must be one that calib::solve could have produced from its problem ----
//
// The checksum proves the bytes are those that were written, not that what was written is whole: a
// record assembled by hand or by a faulty writer can be CRC-valid and still contradict itself. Each
// rule throws naming the record's field and the rule it breaks.

void check_problem(const calib::Problem& problem) {
  if (!(problem.sigma_rad > 0.0)) {
    throw FieldError("record.problem.sigma_rad: must be > 0, got " + Json(problem.sigma_rad).dump());
  }
  if (const auto error = calib::check_control_points(problem.control_points))
    throw FieldError("record.problem." + error->reason);
  for (std::size_t i = 0; i < problem.sightings.size(); ++i) {
    const std::string& id = problem.sightings[i].point_id;
    const bool known = std::any_of(problem.control_points.begin(), problem.control_points.end(),
                                   [&](const calib::ControlPoint& p) { return p.id == id; });
    if (!known) {
      throw FieldError(json::index("record.problem.sightings", i) + ".point: \"" + id +
                       "\" is none of the record's control points");
    }
  }
}

void check_non_negative(double value, const std::string& path) {
  if (!(value >= 0.0)) throw FieldError(path + ": must be >= 0, got " + Json(value).dump());
}

void check_zero_for_level(double value, const std::string& path) {
  if (value != 0.0)
    throw FieldError(path + ": must be 0 for model level (only the tilt model solves it), got " +
                     Json(value).dump());
}

// A covariance every TRACK will carry: non-negative variances, symmetric, and no correlation beyond
// ±1 (|c_ij| <= sqrt(c_ii c_jj)); both up to 1e-9 of sqrt(c_ii c_jj), the rounding of an inverse.
void check_covariance(const Eigen::MatrixXd& c, const std::string& path) {
  const auto at = [&](Eigen::Index i, Eigen::Index j) {
    return json::index(json::index(path, static_cast<std::size_t>(i)), static_cast<std::size_t>(j));
  };
  for (Eigen::Index k = 0; k < c.rows(); ++k) check_non_negative(c(k, k), at(k, k));
  for (Eigen::Index i = 0; i < c.rows(); ++i) {
    for (Eigen::Index j = i + 1; j < c.cols(); ++j) {
      const double scale = std::sqrt(c(i, i) * c(j, j));
      if (std::abs(c(i, j) - c(j, i)) > 1e-9 * scale)
        throw FieldError(at(i, j) + ": not equal to " + at(j, i) + " (not symmetric)");
      if (std::abs(c(i, j)) > scale * (1.0 + 1e-9))
        throw FieldError(at(i, j) + ": a correlation beyond ±1 with its variances, got " +
                         Json(c(i, j)).dump());
    }
  }
}

void check_model_fields(const calib::Solution& s) {
  const calib::StationSigma& sigma = s.sigma;
  for (const auto& [value, name] : {std::pair{sigma.x_m, "x_m"},
                                    {sigma.y_m, "y_m"},
                                    {sigma.z_m, "z_m"},
                                    {sigma.heading_rad, "heading_rad"},
                                    {sigma.tilt_x_rad, "tilt_x_rad"},
                                    {sigma.tilt_y_rad, "tilt_y_rad"},
                                    {sigma.elevation_index_rad, "elevation_index_rad"}}) {
    check_non_negative(value, std::string("record.solution.sigma.") + name);
  }
  check_covariance(s.covariance, "record.solution.covariance");
  check_covariance(s.unresolved_tilt_covariance, "record.solution.unresolved_tilt_covariance");
  if (s.model != calib::Model::level) return;
  check_zero_for_level(s.station.tilt_x_rad, "record.solution.station.tilt_x_rad");
  check_zero_for_level(s.station.tilt_y_rad, "record.solution.station.tilt_y_rad");
  check_zero_for_level(s.station.elevation_index_rad, "record.solution.station.elevation_index_rad");
  check_zero_for_level(sigma.tilt_x_rad, "record.solution.sigma.tilt_x_rad");
  check_zero_for_level(sigma.tilt_y_rad, "record.solution.sigma.tilt_y_rad");
  check_zero_for_level(sigma.elevation_index_rad, "record.solution.sigma.elevation_index_rad");
}

// One residual per sighting, in the sightings' order (calib::Solution::residuals).
void check_residuals(const calib::Problem& problem, const calib::Solution& s) {
  if (s.residuals.size() != problem.sightings.size()) {
    throw FieldError("record.solution.residuals: " + std::to_string(s.residuals.size()) + " residuals for " +
                     std::to_string(problem.sightings.size()) + " sightings (one per sighting)");
  }
  for (std::size_t i = 0; i < s.residuals.size(); ++i) {
    const std::string path = json::index("record.solution.residuals", i);
    if (s.residuals[i].point_id != problem.sightings[i].point_id) {
      throw FieldError(path + ".point: \"" + s.residuals[i].point_id + "\" is not the point of sightings[" +
                       std::to_string(i) + "] (\"" + problem.sightings[i].point_id + "\")");
    }
    check_non_negative(s.residuals[i].normalized, path + ".normalized");
    check_non_negative(s.residuals[i].sigma_rad, path + ".sigma_rad");
  }
}

void check_consistency(const CalibrationRecord& record) {
  check_problem(record.problem);
  const calib::Solution& s = record.solution;
  if (record.problem.model != calib::Model::automatic && s.model != record.problem.model) {
    throw FieldError("record.solution.model: \"" + model_name(s.model) + "\" is not the problem's model (\"" +
                     model_name(record.problem.model) + "\")");
  }
  check_model_fields(s);
  check_non_negative(s.rms_rad, "record.solution.rms_rad");
  check_residuals(record.problem, s);
}

CalibrationRecord decode_record(const Json& value, const std::string& path) {
  object_with(value, path, {"id", "created_ns", "created_utc", "note", "rollback_of", "problem", "solution"});
  CalibrationRecord record;
  record.id = text(value, path, "id");
  if (!is_valid_calibration_id(record.id)) {
    throw FieldError(json::join(path, "id") + ": \"" + record.id + "\" is not a valid calibration id");
  }
  const auto created_ns = json::expect_integer(json::require(value, path, "created_ns"),
                                               json::join(path, "created_ns"), 0, kMaxInt);
  record.created = UnixTime(std::chrono::nanoseconds(created_ns));
  const std::string created_utc = text(value, path, "created_utc");
  if (created_utc != format_utc(record.created)) {
    throw FieldError(json::join(path, "created_utc") + ": \"" + created_utc + "\" is not created_ns (" +
                     format_utc(record.created) + ")");
  }
  record.note = text(value, path, "note");
  record.rollback_of = text(value, path, "rollback_of");
  if (!record.rollback_of.empty() && !is_valid_calibration_id(record.rollback_of)) {
    throw FieldError(json::join(path, "rollback_of") + ": \"" + record.rollback_of +
                     "\" is not a valid calibration id");
  }
  record.problem = decode_problem(json::require(value, path, "problem"), json::join(path, "problem"));
  record.solution = decode_solution(json::require(value, path, "solution"), json::join(path, "solution"));
  for (std::size_t i = 0; i < record.solution.residuals.size() && i < record.problem.sightings.size(); ++i) {
    calib::Residual& r = record.solution.residuals[i];
    if (r.sigma_rad == 0.0) {
      const double own = record.problem.sightings[i].sigma_rad;
      r.sigma_rad = own > 0.0 ? own : record.problem.sigma_rad;
    }
  }
  check_consistency(record);
  return record;
}

// Format and version first, so that a newer file is reported as such and not as a field error.
const Json& checked_payload(const Json& doc) {
  json::expect_object(doc, "file");
  const std::string format = text(doc, "", "format");
  if (format != kCalibrationFormat) {
    throw FieldError("format: expected \"" + std::string(kCalibrationFormat) + "\", got \"" + format + "\"");
  }
  const auto version = json::expect_integer(json::require(doc, "", "version"), "version",
                                            std::numeric_limits<std::int64_t>::min(), kMaxInt);
  if (version != kCalibrationVersion) {
    throw FieldError("version: " + std::to_string(version) + " is not supported (this reader knows version " +
                     std::to_string(kCalibrationVersion) + ")");
  }
  json::reject_unknown(doc, "", {"format", "version", "crc32", "record"});
  const std::string stated = text(doc, "", "crc32");
  const Json& payload = json::expect_object(json::require(doc, "", "record"), "record");
  const std::string actual = hex(crc32(payload.dump()), 8);
  if (stated != actual) {
    throw FieldError("checksum mismatch: crc32 says \"" + stated + "\", the record gives \"" + actual + "\"");
  }
  return payload;
}

}  // namespace

bool is_valid_calibration_id(std::string_view id) {
  if (id.empty() || id.size() > 64 || id.front() == '.' || id.front() == '-') return false;
  for (const char c : id) {
    const bool alnum = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9');
    if (!alnum && c != '.' && c != '_' && c != '-') return false;
  }
  return true;
}

std::string make_calibration_id(UnixTime created, std::uint32_t salt) {
  const std::time_t seconds = std::chrono::floor<std::chrono::seconds>(created.time_since_epoch()).count();
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  std::array<char, 32> stamp{};
  std::strftime(stamp.data(), stamp.size(), "%Y%m%dT%H%M%SZ", &utc);
  return "cal-" + std::string(stamp.data()) + "-" + hex(salt & 0xffffU, 4);
}

std::string format_utc(UnixTime t) {
  const auto since_epoch = t.time_since_epoch();
  const auto seconds = std::chrono::floor<std::chrono::seconds>(since_epoch);
  const std::time_t whole = seconds.count();
  std::tm utc{};
  gmtime_r(&whole, &utc);
  std::array<char, 32> stamp{};
  std::strftime(stamp.data(), stamp.size(), "%Y-%m-%dT%H:%M:%S", &utc);
  std::array<char, 16> fraction{};
  std::snprintf(fraction.data(), fraction.size(), ".%09lldZ",
                static_cast<long long>((since_epoch - seconds).count()));
  return std::string(stamp.data()) + fraction.data();
}

std::uint32_t crc32(std::string_view bytes) {
  boost::crc_32_type crc;
  crc.process_bytes(bytes.data(), bytes.size());
  return crc.checksum();
}

StoreResult<std::string> encode_calibration(const CalibrationRecord& record) {
  try {
    const Ordered payload = encode_record(record);
    const std::string canonical = Json(payload).dump();  // sorted keys: the order the reader sees
    Ordered doc;
    doc["format"] = kCalibrationFormat;
    doc["version"] = kCalibrationVersion;
    doc["crc32"] = hex(crc32(canonical), 8);
    doc["record"] = payload;
    return doc.dump(2) + "\n";
  } catch (const Json::exception& e) {  // only type_error.316, text that is not UTF-8
    return StoreError{std::string("cannot encode calibration \"") + record.id + "\": " + e.what()};
  }
}

StoreResult<CalibrationRecord> decode_calibration(std::string_view file_text) {
  if (file_text.empty()) return StoreError{"empty file"};
  try {
    const Json doc = json::parse(file_text, "file");
    return decode_record(checked_payload(doc), "record");
  } catch (const FieldError& e) {
    return StoreError{e.what()};
  } catch (const Json::exception& e) {
    return StoreError{e.what()};
  }
}

}  // namespace fieldtrack::daemon
