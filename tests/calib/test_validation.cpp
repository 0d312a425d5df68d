// solve()'s refusals: malformed input (bad_input, naming the field) and geometry that cannot determine
// the solution (degenerate, naming the reason), each with a distinctive part of its reason.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

#include "fieldtrack/calib/solve.hpp"
#include "fieldtrack/transforms/angles.hpp"
#include "synthetic.hpp"

namespace fieldtrack::calib {
namespace {

using transforms::deg_to_rad;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

Problem good_problem() {
  return synthetic::make_problem(synthetic::runway_station(),
                                 synthetic::centerline_points({-50, -30, -10, 10, 30, 50}));
}

struct RefusalCase {
  const char* name;
  std::function<void(Problem&)> spoil;
  ErrorCode code;
  const char* reason_part;
};

void expect_refusals(const std::vector<RefusalCase>& cases) {
  for (const RefusalCase& c : cases) {
    Problem p = good_problem();
    c.spoil(p);
    const Result<Solution> r = solve(p);
    ASSERT_FALSE(r.ok()) << c.name;
    EXPECT_EQ(r.error().code, c.code) << c.name << ": " << r.error().reason;
    EXPECT_NE(r.error().reason.find(c.reason_part), std::string::npos) << c.name << ": " << r.error().reason;
  }
}

TEST(Validation, BadInputNamesTheField) {
  expect_refusals({
      {"unknown point", [](Problem& p) { p.sightings[3].point_id = "P9"; }, ErrorCode::bad_input,
       "sightings[3]: unknown point \"P9\""},
      {"duplicate id", [](Problem& p) { p.control_points[2].id = "P1"; }, ErrorCode::bad_input,
       "control_points[2]: duplicate id \"P1\""},
      {"empty id", [](Problem& p) { p.control_points[1].id = ""; }, ErrorCode::bad_input,
       "control_points[1].id"},
      {"NaN coordinate", [](Problem& p) { p.control_points[4].position_m.y() = kNaN; }, ErrorCode::bad_input,
       "control_points[4].y: must be finite"},
      {"infinite coordinate", [](Problem& p) { p.control_points[0].position_m.z() = -kInf; },
       ErrorCode::bad_input, "control_points[0].z: must be finite"},
      {"NaN azimuth", [](Problem& p) { p.sightings[1].encoder.azimuth_rad = kNaN; }, ErrorCode::bad_input,
       "sightings[1].azimuth_deg: must be finite"},
      {"infinite elevation", [](Problem& p) { p.sightings[5].encoder.elevation_rad = kInf; },
       ErrorCode::bad_input, "sightings[5].elevation_deg: must be finite"},
      {"elevation 91.2 deg", [](Problem& p) { p.sightings[0].encoder.elevation_rad = deg_to_rad(91.2); },
       ErrorCode::bad_input, "sightings[0].elevation_deg: |elevation| must be < 90 deg, got 91.2"},
      {"elevation exactly -90 deg",
       [](Problem& p) { p.sightings[2].encoder.elevation_rad = -transforms::kPi / 2; }, ErrorCode::bad_input,
       "sightings[2].elevation_deg: |elevation| must be < 90 deg, got -90"},
      {"sigma zero", [](Problem& p) { p.sigma_rad = 0.0; }, ErrorCode::bad_input,
       "sigma_arcsec: must be finite and > 0, got 0"},
      {"sigma negative", [](Problem& p) { p.sigma_rad = -transforms::arcsec_to_rad(20.0); },
       ErrorCode::bad_input, "sigma_arcsec: must be finite and > 0, got -20"},
      {"sigma NaN", [](Problem& p) { p.sigma_rad = kNaN; }, ErrorCode::bad_input, "sigma_arcsec"},
      {"sigma infinite", [](Problem& p) { p.sigma_rad = kInf; }, ErrorCode::bad_input, "sigma_arcsec"},
  });
}

TEST(Validation, DegenerateGeometryIsRefusedWithItsReason) {
  expect_refusals({
      {"no sightings", [](Problem& p) { p.sightings.clear(); }, ErrorCode::degenerate,
       "at least 2 distinct points, got 0"},
      {"one point sighted three times",
       [](Problem& p) {
         p.sightings = {p.sightings[0], p.sightings[0], p.sightings[0]};
       },
       ErrorCode::degenerate, "at least 2 distinct points, got 1"},
      {"tilt model with three points",
       [](Problem& p) {
         p.model = Model::tilt;
         p.sightings.resize(3);
       },
       ErrorCode::degenerate, "tilt model needs sightings of at least 4 distinct points, got 3"},
      {"coincident marks, both sighted",
       [](Problem& p) {
         p.control_points[3].position_m = p.control_points[1].position_m + Eigen::Vector3d(0, 0.0005, 0);
       },
       ErrorCode::degenerate, "points P2 and P4 are 0.0005 m apart"},
      {"the only two points, at the same height, seen in the same direction",
       [](Problem& p) {
         p.sightings = {p.sightings[1], p.sightings[4]};
         p.sightings[1].encoder = p.sightings[0].encoder;
       },
       ErrorCode::degenerate, "points P2 and P5 are seen in the same direction"},
  });
}

TEST(Validation, CoincidentMarksThatAreNotSightedAreHarmless) {
  Problem p = good_problem();
  p.control_points.push_back({"P1bis", p.control_points[0].position_m});
  EXPECT_TRUE(solve(p).ok());
}

TEST(Validation, AllLinesOfSightHorizontalLeaveTheHeightUnobservable) {
  // The station at the points' height: every elevation is 0 (within 3σ).
  const transforms::StationPose station = synthetic::level_station({-66.0, 0.0, 0.0}, -90.0);
  const Result<Solution> r =
      solve(synthetic::make_problem(station, synthetic::centerline_points({-50, -10, 30, 50})));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::degenerate);
  EXPECT_NE(r.error().reason.find("within 3σ of horizontal"), std::string::npos) << r.error().reason;
  EXPECT_NE(r.error().reason.find("height"), std::string::npos) << r.error().reason;
}

TEST(Validation, IllConditionedGeometryNamesTheParameter) {
  // Tilt model with every point in one narrow azimuth band: a tilt about the line of sight and the
  // elevation index change the elevations alike, so they cannot be told apart.
  transforms::StationPose station = synthetic::level_station({-66.0, 0.0, 4.5}, -90.0);
  const Result<Solution> r =
      solve(synthetic::make_problem(station, {{0, -2, 0}, {0, 2, 0}, {-20, -1, 0}, {-20, 1, 0}, {-40, 0, 0}},
                                    0.0, nullptr, 1, Model::tilt));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::degenerate);
  EXPECT_NE(r.error().reason.find("calib: geometry cannot determine elevation_index (predicted 1σ 2.55°)"),
            std::string::npos)
      << r.error().reason;
}

TEST(Validation, FarAwayPairCannotDetermineThePosition) {
  // Two marks 2 m apart seen from 3 km: the station's position along the line of sight is set by two
  // elevations of 0.1° that differ by 0.4", far below the 20" noise.
  const transforms::StationPose station = synthetic::level_station({-3000.0, 0.0, 5.0}, -90.0);
  const Result<Solution> r = solve(synthetic::make_problem(station, {{0, -1, 0}, {0, 1, 0}}));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::degenerate);
  EXPECT_NE(r.error().reason.find("calib: geometry cannot determine "), std::string::npos)
      << r.error().reason;
  EXPECT_NE(r.error().reason.find(" (predicted 1σ "), std::string::npos) << r.error().reason;
}

}  // namespace
}  // namespace fieldtrack::calib
