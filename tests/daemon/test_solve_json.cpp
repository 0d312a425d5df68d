// The JSON form of interfaces.md §1: units on the wire, defaults, field paths in errors, and the
// solution's field names.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "fieldtrack/geodesy/field_frame.hpp"
#include "fieldtrack/protocol/problem_json.hpp"
#include "fieldtrack/protocol/solve_json.hpp"
#include "fieldtrack/transforms/angles.hpp"

namespace fieldtrack::daemon {
namespace {

using transforms::kPi;

TEST(ParseProblem, ConvertsDegreesAndAppliesDefaults) {
  const auto problem = parse_problem(R"({
    "control_points": [{"id": "A", "x": 1.5, "y": 260, "z": -0.25}, {"id": "B", "x": 0, "y": 350, "z": 0}],
    "sightings": [{"point": "B", "azimuth_deg": -90.0, "elevation_deg": 45.0}]})");
  ASSERT_TRUE(problem) << problem.error().reason;
  const auto& p = problem.value();
  ASSERT_EQ(p.control_points.size(), 2u);
  EXPECT_EQ(p.control_points[0].id, "A");
  EXPECT_DOUBLE_EQ(p.control_points[0].position_m.x(), 1.5);
  EXPECT_DOUBLE_EQ(p.control_points[0].position_m.z(), -0.25);
  ASSERT_EQ(p.sightings.size(), 1u);
  EXPECT_EQ(p.sightings[0].point_id, "B");
  EXPECT_DOUBLE_EQ(p.sightings[0].encoder.azimuth_rad, -kPi / 2);
  EXPECT_DOUBLE_EQ(p.sightings[0].encoder.elevation_rad, kPi / 4);
  EXPECT_NEAR(p.sigma_rad, 20.0 / 3600.0 * kPi / 180.0, 1e-18);  // default 20 arcsec
  EXPECT_EQ(p.model, calib::Model::level);
}

TEST(ParseProblem, ReadsSigmaAndModel) {
  const auto problem =
      parse_problem(R"({"control_points": [], "sightings": [], "sigma_arcsec": 3.6, "model": "tilt"})");
  ASSERT_TRUE(problem) << problem.error().reason;
  EXPECT_NEAR(problem.value().sigma_rad, 1e-3 * kPi / 180.0, 1e-18);
  EXPECT_EQ(problem.value().model, calib::Model::tilt);
}

TEST(ParseProblem, ReadsEachSightingsSigmaAndWritesItBack) {
  const auto problem = parse_problem(R"({"control_points": [], "sigma_arcsec": 10, "sightings": [
      {"point": "A", "azimuth_deg": 1, "elevation_deg": -2, "sigma_arcsec": 18.3},
      {"point": "B", "azimuth_deg": 3, "elevation_deg": -1}]})");
  ASSERT_TRUE(problem) << problem.error().reason;
  const calib::Problem& p = problem.value();
  EXPECT_NEAR(p.sightings[0].sigma_rad, 18.3 / 3600.0 * kPi / 180.0, 1e-18);
  EXPECT_EQ(p.sightings[1].sigma_rad, 0.0);  // the problem's 10″
  const nlohmann::ordered_json back = problem_json(p);
  EXPECT_NEAR(back["sightings"][0]["sigma_arcsec"].get<double>(), 18.3, 1e-12);
  EXPECT_FALSE(back["sightings"][1].contains("sigma_arcsec"));
  EXPECT_NEAR(back["sigma_arcsec"].get<double>(), 10.0, 1e-12);
}

struct ErrorCase {
  const char* input;
  const char* reason;
};

TEST(ParseProblem, ErrorsNameTheField) {
  const ErrorCase cases[] = {
      {"", "problem: not valid JSON"},
      {"{\"control_points\": [], \"sightings\": [] } trailing", "problem: not valid JSON"},
      {"7", "problem: expected an object, got number"},
      {R"({"sightings": []})", "control_points: missing"},
      {R"({"control_points": {}, "sightings": []})", "control_points: expected an array, got object"},
      {R"({"control_points": [{"id": "A", "x": 0, "y": 0}], "sightings": []})",
       "control_points[0].z: missing"},
      {R"({"control_points": [{"id": 5, "x": 0, "y": 0, "z": 0}], "sightings": []})",
       "control_points[0].id: expected a string, got number"},
      {R"({"control_points": [{"id": "", "x": 0, "y": 0, "z": 0}], "sightings": []})",
       "control_points[0].id: must not be empty"},
      {R"({"control_points": [{"id": "A", "x": 0, "y": 0, "z": 0, "w": 1}], "sightings": []})",
       "control_points[0].w: unknown field"},
      {R"({"control_points": [], "sightings": [{"point": "A", "azimuth_deg": null, "elevation_deg": 0}]})",
       "sightings[0].azimuth_deg: expected a number, got null"},
      {R"({"control_points": [], "sightings": [], "sigma_arcsec": -2})",
       "sigma_arcsec: expected a positive number"},
      {R"({"control_points": [], "sightings": [{"point": "A", "azimuth_deg": 0, "elevation_deg": 0, "sigma_arcsec": 0}]})",
       "sightings[0].sigma_arcsec: expected a positive number, got 0"},
      {R"({"control_points": [], "sightings": [{"point": "A", "azimuth_deg": 0, "elevation_deg": 0, "sigma_arcsec": "5"}]})",
       "sightings[0].sigma_arcsec: expected a number, got string"},
      {R"({"control_points": [], "sightings": [], "model": "Level"})",
       "model: expected \"level\", \"tilt\" or \"auto\""},
      {R"({"control_points": [], "sightings": [[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]})",
       "problem: nested deeper than 64 levels"},
  };
  for (const auto& c : cases) {
    const auto problem = parse_problem(c.input);
    ASSERT_FALSE(problem) << c.input;
    EXPECT_EQ(problem.error().code, calib::ErrorCode::bad_input);
    EXPECT_EQ(problem.error().reason.rfind(c.reason, 0), 0u) << "got: " << problem.error().reason;
  }
}

TEST(ParseControlPoints, AcceptsBareArrayOrObject) {
  const auto bare = parse_control_points(R"([{"id": "A", "x": 1, "y": 2, "z": 3}])");
  ASSERT_TRUE(bare) << bare.error().reason;
  ASSERT_EQ(bare.value().size(), 1u);
  EXPECT_DOUBLE_EQ(bare.value()[0].position_m.y(), 2.0);
  const auto wrapped = parse_control_points(R"({"control_points": [{"id": "A", "x": 1, "y": 2, "z": 3}]})");
  ASSERT_TRUE(wrapped);
  EXPECT_EQ(wrapped.value()[0].id, "A");
  const auto bad = parse_control_points(R"({"points": []})");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().reason, "control_points: missing");
}

// Control points in WGS-84 go through the problem's field frame (docs/geometry.md, "The geodetic
// field frame"); the expected field coordinates come from the same frame built directly.
TEST(ParseProblem, ConvertsWgs84ControlPointsThroughTheFieldFrame) {
  const geodesy::Geodetic reference{51.4775, -0.48499, 75.2};
  const auto direct = geodesy::FieldFrame::from_bearing(reference, 89.67);
  const geodesy::Geodetic far = direct.to_geodetic({0.0, 3592.0, -1.0});
  const geodesy::Geodetic mark = direct.to_geodetic({-66.0, 300.0, 0.4});
  nlohmann::json doc = {
      {"field_frame",
       {{"thresholds",
         {{{"lat_deg", reference.latitude_deg},
           {"lon_deg", reference.longitude_deg},
           {"h_m", reference.height_m}},
          {{"lat_deg", far.latitude_deg}, {"lon_deg", far.longitude_deg}, {"h_m", far.height_m}}}}}},
      {"control_points",
       {{{"id", "THR"},
         {"lat_deg", reference.latitude_deg},
         {"lon_deg", reference.longitude_deg},
         {"h_m", reference.height_m}},
        {{"id", "M"},
         {"lat_deg", mark.latitude_deg},
         {"lon_deg", mark.longitude_deg},
         {"h_m", mark.height_m}},
        {{"id", "F"}, {"x", 1.0}, {"y", 2.0}, {"z", 3.0}}}},
      {"sightings", nlohmann::json::array()}};
  auto problem = parse_problem(doc.dump());
  ASSERT_TRUE(problem) << problem.error().reason;
  const auto& points = problem.value().control_points;
  ASSERT_EQ(points.size(), 3u);
  EXPECT_LT(points[0].position_m.norm(), 1e-9);
  EXPECT_LT((points[1].position_m - Eigen::Vector3d(-66.0, 300.0, 0.4)).norm(), 1e-6);
  EXPECT_EQ(points[2].position_m, Eigen::Vector3d(1.0, 2.0, 3.0));  // field points stay as given

  // The same frame by origin and true bearing.
  doc["field_frame"] = {{"origin",
                         {{"lat_deg", reference.latitude_deg},
                          {"lon_deg", reference.longitude_deg},
                          {"h_m", reference.height_m}}},
                        {"true_bearing_deg", 89.67}};
  problem = parse_problem(doc.dump());
  ASSERT_TRUE(problem) << problem.error().reason;
  EXPECT_LT((problem.value().control_points[1].position_m - Eigen::Vector3d(-66.0, 300.0, 0.4)).norm(), 1e-6);

  // A points file (calib start --points) may carry the frame too.
  doc.erase("sightings");
  const auto points_file = parse_control_points(doc.dump());
  ASSERT_TRUE(points_file) << points_file.error().reason;
  EXPECT_LT((points_file.value()[1].position_m - Eigen::Vector3d(-66.0, 300.0, 0.4)).norm(), 1e-6);
}

TEST(ParseProblem, Wgs84ErrorsNameTheField) {
  const std::string thr = R"({"lat_deg": 45, "lon_deg": 7, "h_m": 300})";
  const std::string far = R"({"lat_deg": 45.03, "lon_deg": 7.02, "h_m": 301})";
  const std::string frame = R"("field_frame": {"thresholds": [)" + thr + "," + far + "]}";
  const std::string geo_point = R"({"id": "A", "lat_deg": 45.01, "lon_deg": 7.0, "h_m": 300})";
  const std::pair<std::string, std::string> cases[] = {
      {R"({"control_points": [)" + geo_point + R"(], "sightings": []})",
       "control_points[0]: lat_deg, lon_deg, h_m need a \"field_frame\""},
      {"{" + frame +
           R"(, "control_points": [{"id": "A", "lat_deg": 45, "lon_deg": 7, "h_m": 1, "z": 0}], "sightings": []})",
       "control_points[0]: give either x, y, z or lat_deg, lon_deg, h_m, not both"},
      {"{" + frame + R"(, "control_points": [{"id": "A", "lat_deg": 45, "lon_deg": 7}], "sightings": []})",
       "control_points[0].h_m: missing"},
      {"{" + frame +
           R"(, "control_points": [{"id": "A", "lat_deg": 95, "lon_deg": 7, "h_m": 0}], "sightings": []})",
       "control_points[0].lat_deg: expected -90..90, got 95"},
      {R"({"field_frame": {"thresholds": [)" + thr + R"(]}, "control_points": [], "sightings": []})",
       "field_frame.thresholds: expected 2 thresholds (the origin first), got 1"},
      {R"({"field_frame": {"thresholds": [)" + thr + "," + thr +
           R"(]}, "control_points": [], "sightings": []})",
       "field_frame: thresholds are 0.000 m apart horizontally"},
      {R"({"field_frame": {"thresholds": [)" + thr +
           R"(, {"lat_deg": 45, "lon_deg": 7, "height_m": 0}]}, "control_points": [], "sightings": []})",
       "field_frame.thresholds[1].height_m: unknown field"},
      {R"({"field_frame": {"origin": )" + thr + R"(}, "control_points": [], "sightings": []})",
       "field_frame.true_bearing_deg: missing"},
      {R"({"field_frame": {"origin": )" + thr +
           R"(, "true_bearing_deg": 30, "thresholds": []}, "control_points": [], "sightings": []})",
       "field_frame: give either thresholds or origin and true_bearing_deg, not both"},
      {R"({"field_frame": {"origin": {"lat_deg": 90, "lon_deg": 0, "h_m": 0}, "true_bearing_deg": 0}, "control_points": [], "sightings": []})",
       "field_frame: field frame origin: a field frame cannot have its origin at a pole"},
      {R"({"field_frame": [], "control_points": [], "sightings": []})",
       "field_frame: expected an object, got array"},
  };
  for (const auto& [input, reason] : cases) {
    const auto problem = parse_problem(input);
    ASSERT_FALSE(problem) << input;
    EXPECT_EQ(problem.error().code, calib::ErrorCode::bad_input);
    EXPECT_EQ(problem.error().reason.rfind(reason, 0), 0u) << "got: " << problem.error().reason;
  }
}

TEST(SolutionToJson, FieldsAndUnits) {
  calib::Solution s;
  s.model = calib::Model::tilt;
  s.station.position_m = {-48.0, 305.0, 3.9};
  s.station.heading_rad = -kPi / 4;
  s.station.tilt_x_rad = kPi / 1800;       // 0.1 deg
  s.sigma.heading_rad = kPi / 180 / 3600;  // 1 arcsec
  s.sigma.elevation_index_rad = kPi / 180;
  s.method = calib::Method::least_squares;
  s.rms_rad = 2 * kPi / 180 / 3600;
  s.residuals.push_back({"P1", kPi / 180 / 3600, -kPi / 180 / 3600, 0.05, false, 18.3 * kPi / 180 / 3600});
  s.warnings.push_back("example warning");
  const auto out = nlohmann::json::parse(solution_to_json(s));
  EXPECT_DOUBLE_EQ(out["station"]["x"].get<double>(), -48.0);
  EXPECT_DOUBLE_EQ(out["heading_deg"].get<double>(), -45.0);
  EXPECT_DOUBLE_EQ(out["tilt_x_deg"].get<double>(), 0.1);
  EXPECT_NEAR(out["sigma"]["heading_deg"].get<double>(), 1.0 / 3600, 1e-15);
  EXPECT_DOUBLE_EQ(out["sigma"]["elevation_index_deg"].get<double>(), 1.0);
  EXPECT_EQ(out["method"], "least_squares");
  EXPECT_EQ(out["model"], "tilt");
  EXPECT_NEAR(out["rms_arcsec"].get<double>(), 2.0, 1e-12);
  EXPECT_NEAR(out["residuals"][0]["azimuth_arcsec"].get<double>(), 1.0, 1e-12);
  EXPECT_NEAR(out["residuals"][0]["elevation_arcsec"].get<double>(), -1.0, 1e-12);
  EXPECT_EQ(out["residuals"][0]["outlier"], false);
  EXPECT_NEAR(out["residuals"][0]["sigma_arcsec"].get<double>(), 18.3, 1e-12);  // the a-priori σ it had
  EXPECT_EQ(out["warnings"][0], "example warning");
  // The level model carries no tilt fields.
  s.model = calib::Model::level;
  const auto level = nlohmann::json::parse(solution_to_json(s));
  EXPECT_FALSE(level.contains("tilt_x_deg"));
  EXPECT_FALSE(level["sigma"].contains("tilt_x_deg"));
}

TEST(SolutionToJson, TheGlobalTestAndTheModelChoiceAreReported) {
  calib::Solution s;
  s.sigma_rad = 20 * kPi / 180 / 3600;
  s.global_test = {8, 107.4, 13.425, 15.507};
  const auto misfit = nlohmann::json::parse(solution_to_json(s));
  EXPECT_EQ(misfit["status"], "model_misfit");
  EXPECT_EQ(misfit["global_test"], "fail");
  EXPECT_NEAR(misfit["sigma_arcsec"].get<double>(), 20.0, 1e-12);
  EXPECT_DOUBLE_EQ(misfit["variance_factor"].get<double>(), 13.425);
  EXPECT_DOUBLE_EQ(misfit["chi2"].get<double>(), 107.4);
  EXPECT_DOUBLE_EQ(misfit["chi2_limit"].get<double>(), 15.507);
  EXPECT_EQ(misfit["redundancy"], 8);
  EXPECT_FALSE(misfit.contains("model_choice")) << "only for model auto";

  s.global_test = {8, 6.0, 0.75, 15.507};
  s.model_requested = calib::Model::automatic;
  s.model_choice = "level: tilting the turntable does not explain the sightings better (…)";
  const auto good = nlohmann::json::parse(solution_to_json(s));
  EXPECT_EQ(good["status"], "ok");
  EXPECT_EQ(good["global_test"], "pass");
  EXPECT_EQ(good["model_choice"], s.model_choice);
  s.global_test = {};
  EXPECT_EQ(nlohmann::json::parse(solution_to_json(s))["global_test"], "none") << "no redundancy";
}

}  // namespace
}  // namespace fieldtrack::daemon
