// solve(): the interfaces.md example, hand-worked stations, exact synthetic data recovered to 1e-9 by
// both methods and both models, residuals and the warnings a person reads.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "fieldtrack/calib/closed_form.hpp"
#include "fieldtrack/calib/solve.hpp"
#include "fieldtrack/transforms/angles.hpp"
#include "finite_difference.hpp"
#include "synthetic.hpp"

namespace fieldtrack::calib {
namespace {

using transforms::deg_to_rad;
using transforms::rad_to_deg;

bool has_warning(const Solution& s, const std::string& part) {
  return std::any_of(s.warnings.begin(), s.warnings.end(),
                     [&](const std::string& w) { return w.find(part) != std::string::npos; });
}

Problem interfaces_example() {
  Problem p;
  p.control_points = {{"P1", {0, 260, 0}}, {"P2", {0, 350, 0}}};
  p.sightings = {{"P1", {deg_to_rad(-98.03353543), deg_to_rad(-3.38473654)}},
                 {"P2", {deg_to_rad(-11.96646457), deg_to_rad(-3.38473654)}}};
  return p;
}

TEST(Solve, InterfacesExample) {
  const Result<Solution> r = solve(interfaces_example());
  ASSERT_TRUE(r.ok()) << r.error().reason;
  const Solution& s = r.value();
  EXPECT_EQ(s.method, Method::closed_form);
  EXPECT_NEAR(s.station.position_m.x(), -48.2, 5e-6);
  EXPECT_NEAR(s.station.position_m.y(), 305.0, 5e-6);
  EXPECT_NEAR(s.station.position_m.z(), 3.9, 5e-6);
  EXPECT_NEAR(rad_to_deg(s.station.heading_rad), -35.0, 1e-7);
  // interfaces.md's rounded figures
  EXPECT_NEAR(s.sigma.x_m, 0.0066, 0.00005);
  EXPECT_NEAR(s.sigma.y_m, 0.1124, 0.00005);
  EXPECT_NEAR(s.sigma.z_m, 0.0045, 0.00005);
  EXPECT_NEAR(rad_to_deg(s.sigma.heading_rad), 0.0715, 0.00005);
  ASSERT_EQ(s.residuals.size(), 2u);
  for (const Residual& res : s.residuals) {
    EXPECT_NEAR(res.azimuth_rad, 0.0, 1e-14);
    EXPECT_NEAR(res.elevation_rad, 0.0, 1e-14);
    EXPECT_FALSE(res.outlier);
  }
  EXPECT_EQ(s.residuals[0].point_id, "P1");
  EXPECT_NEAR(s.rms_rad, 0.0, 1e-14);
  const std::vector<std::string> expected_warnings = {
      "azimuth spread 86.1° is outside the recommended 40°–80°",
      "no redundancy: a wrong sighting cannot be detected"};
  EXPECT_EQ(s.warnings, expected_warnings);
}

// The two-sighting covariance checked independently: the closed form maps the four angles onto the four
// parameters, so its covariance is σ²·J_cf·J_cfᵀ with J_cf the closed form's sensitivity by finite
// differences; this must equal σ²·(JᵀJ)⁻¹ of the observation model.
TEST(Solve, TwoSightingCovarianceIsTheClosedFormsSensitivity) {
  const Problem p = interfaces_example();
  const Eigen::Vector3d b = p.control_points[0].position_m, c = p.control_points[1].position_m;
  const auto station_of_angles = [&](const Eigen::Vector4d& angles) {
    const Result<transforms::StationPose> s =
        closed_form({b, {angles(0), angles(1)}}, {c, {angles(2), angles(3)}});
    const transforms::StationPose& st = s.value();
    return Eigen::Vector4d(st.position_m.x(), st.position_m.y(), st.position_m.z(), st.heading_rad);
  };
  const Eigen::Vector4d angles(p.sightings[0].encoder.azimuth_rad, p.sightings[0].encoder.elevation_rad,
                               p.sightings[1].encoder.azimuth_rad, p.sightings[1].encoder.elevation_rad);
  const Eigen::MatrixXd J_station_angles =
      fieldtrack::test::numeric_jacobian(station_of_angles, angles, 1e-7);
  const Eigen::MatrixXd expected =
      p.sigma_rad * p.sigma_rad * J_station_angles * J_station_angles.transpose();
  const Solution s = solve(p).value();
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      EXPECT_NEAR(s.covariance(i, j), expected(i, j), 1e-6 * std::sqrt(expected(i, i) * expected(j, j)))
          << i << "," << j;
    }
  }
}

struct HandCase {
  const char* name;
  std::vector<Eigen::Vector3d> points;
  std::vector<std::pair<double, double>> az_el_deg;
  Eigen::Vector3d station;
  double heading_deg;
};

TEST(Solve, HandWorkedStations) {
  const double el = -rad_to_deg(std::atan(0.5));  // 5 m down over 10 m
  const double el_diag = -rad_to_deg(std::atan(5.0 / std::sqrt(200.0)));
  const HandCase cases[] = {
      {"two points, station (10,0,5), heading 0",
       {{10, 10, 0}, {0, 0, 0}},
       {{0, el}, {90, el}},
       {10, 0, 5},
       0},
      {"three points, station (10,0,5), heading 90: ahead is G's -X",
       {{10, 10, 0}, {0, 0, 0}, {0, 10, 0}},
       {{-90, el}, {0, el}, {-45, el_diag}},
       {10, 0, 5},
       90},
      {"four points around a station at the origin 5 m up, heading 180",
       {{0, 10, 0}, {10, 0, 0}, {0, -10, 0}, {-10, 0, 0}},
       {{180, el}, {90, el}, {0, el}, {-90, el}},
       {0, 0, 5},
       180},
  };
  for (const HandCase& h : cases) {
    Problem p;
    for (size_t i = 0; i < h.points.size(); ++i) {
      p.control_points.push_back({synthetic::point_name(i), h.points[i]});
      p.sightings.push_back(
          {synthetic::point_name(i), {deg_to_rad(h.az_el_deg[i].first), deg_to_rad(h.az_el_deg[i].second)}});
    }
    const Result<Solution> r = solve(p);
    ASSERT_TRUE(r.ok()) << h.name << ": " << r.error().reason;
    EXPECT_NEAR((r.value().station.position_m - h.station).norm(), 0.0, 1e-9) << h.name;
    EXPECT_NEAR(rad_to_deg(transforms::wrap_pi(r.value().station.heading_rad - deg_to_rad(h.heading_deg))),
                0.0, 1e-9)
        << h.name;
    EXPECT_EQ(r.value().method, h.points.size() == 2 ? Method::closed_form : Method::least_squares) << h.name;
  }
}

struct RandomGeometry {
  transforms::StationPose station;
  std::vector<Eigen::Vector3d> points;
};

// A station on either side of the axis with any heading, and n off-axis points at different heights
// spread along it.
RandomGeometry random_geometry(std::mt19937_64& rng, int n) {
  std::uniform_real_distribution<double> side(30.0, 100.0), along(-150.0, 150.0), height(3.0, 10.0),
      heading(-180.0, 180.0), off_axis(-5.0, 5.0), z(-1.0, 1.0), sign(-1.0, 1.0);
  RandomGeometry g;
  g.station = synthetic::level_station({std::copysign(side(rng), sign(rng)), along(rng) / 3.0, height(rng)},
                                       heading(rng));
  while (static_cast<int>(g.points.size()) < n) {
    const Eigen::Vector3d p(off_axis(rng), along(rng), z(rng));
    const bool apart = std::all_of(g.points.begin(), g.points.end(),
                                   [&](const Eigen::Vector3d& q) { return (q - p).norm() > 10.0; });
    if (apart) g.points.push_back(p);
  }
  return g;
}

TEST(Solve, LeastSquaresRecoversRandomExactStations) {
  std::mt19937_64 rng(1234);
  for (int trial = 0; trial < 300; ++trial) {
    const RandomGeometry g = random_geometry(rng, 3 + trial % 8);
    const Result<Solution> r = solve(synthetic::make_problem(g.station, g.points));
    ASSERT_TRUE(r.ok()) << "trial " << trial << ": " << r.error().reason;
    const Solution& s = r.value();
    EXPECT_EQ(s.method, Method::least_squares);
    EXPECT_NEAR((s.station.position_m - g.station.position_m).norm(), 0.0, 1e-9) << "trial " << trial;
    EXPECT_NEAR(rad_to_deg(synthetic::heading_error_rad(s.station, g.station)), 0.0, 1e-9)
        << "trial " << trial;
    EXPECT_GT(s.station.heading_rad, -transforms::kPi);
    EXPECT_LE(s.station.heading_rad, transforms::kPi);
    EXPECT_TRUE(
        std::none_of(s.residuals.begin(), s.residuals.end(), [](const Residual& x) { return x.outlier; }))
        << "trial " << trial;
    EXPECT_LT(s.rms_rad, 1e-12);
  }
}

TEST(Solve, TwoSightingsRecoverRandomExactStationsInClosedForm) {
  std::mt19937_64 rng(99);
  int solved = 0;
  for (int trial = 0; trial < 300; ++trial) {
    RandomGeometry g = random_geometry(rng, 2);
    for (auto& p : g.points) p.z() = 0.0;  // equal heights: the closed form's answer is unique
    const Result<Solution> r = solve(synthetic::make_problem(g.station, g.points));
    ASSERT_TRUE(r.ok()) << "trial " << trial << ": " << r.error().reason;
    ++solved;
    EXPECT_EQ(r.value().method, Method::closed_form);
    EXPECT_NEAR((r.value().station.position_m - g.station.position_m).norm(), 0.0, 1e-9) << "trial " << trial;
    EXPECT_NEAR(rad_to_deg(synthetic::heading_error_rad(r.value().station, g.station)), 0.0, 1e-9);
  }
  EXPECT_EQ(solved, 300);
}

TEST(Solve, TiltModelRecoversExactStations) {
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> tilt_deg(-0.5, 0.5), heading(-180.0, 180.0), radius(20.0, 120.0),
      z(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    transforms::StationPose station = synthetic::level_station({5.0, -10.0, 4.5}, heading(rng));
    station.tilt_x_rad = deg_to_rad(tilt_deg(rng));
    station.tilt_y_rad = deg_to_rad(tilt_deg(rng));
    station.elevation_index_rad = deg_to_rad(tilt_deg(rng));
    std::vector<Eigen::Vector3d> points;  // all around the station: tilt shows over a wide azimuth range
    for (int k = 0; k < 8; ++k) {
      const double a = 2.0 * transforms::kPi * k / 8.0, r = radius(rng);
      points.emplace_back(5.0 + r * std::cos(a), -10.0 + r * std::sin(a), z(rng));
    }
    const Result<Solution> r = solve(synthetic::make_problem(station, points, 0.0, nullptr, 1, Model::tilt));
    ASSERT_TRUE(r.ok()) << "trial " << trial << ": " << r.error().reason;
    const Solution& s = r.value();
    EXPECT_EQ(s.model, Model::tilt);
    EXPECT_EQ(s.covariance.rows(), kTiltParams);
    EXPECT_NEAR((s.station.position_m - station.position_m).norm(), 0.0, 1e-9) << "trial " << trial;
    EXPECT_NEAR(rad_to_deg(synthetic::heading_error_rad(s.station, station)), 0.0, 1e-9);
    EXPECT_NEAR(rad_to_deg(s.station.tilt_x_rad - station.tilt_x_rad), 0.0, 1e-9);
    EXPECT_NEAR(rad_to_deg(s.station.tilt_y_rad - station.tilt_y_rad), 0.0, 1e-9);
    EXPECT_NEAR(rad_to_deg(s.station.elevation_index_rad - station.elevation_index_rad), 0.0, 1e-9);
    EXPECT_GT(s.sigma.tilt_x_rad, 0.0);
    EXPECT_GT(s.sigma.elevation_index_rad, 0.0);
  }
}

TEST(Solve, ResidualsAreObservedMinusPredictedAndNormalizedByTheirLargerComponent) {
  // Exact sightings of six points, one reading then nudged by +10" azimuth, -25" elevation: too small to be
  // flagged, so the reported residual of each sighting is against the fit of all six.
  Problem p = synthetic::make_problem(synthetic::runway_station(),
                                      synthetic::centerline_points({-50, -30, -10, 10, 30, 50}));
  p.sightings[2].encoder.azimuth_rad += transforms::arcsec_to_rad(10.0);
  p.sightings[2].encoder.elevation_rad -= transforms::arcsec_to_rad(25.0);
  const Solution s = solve(p).value();
  double sum_squares = 0.0;
  for (size_t i = 0; i < p.sightings.size(); ++i) {
    const transforms::AzEl predicted = transforms::observe(s.station, p.control_points[i].position_m);
    const double az = transforms::wrap_pi(p.sightings[i].encoder.azimuth_rad - predicted.azimuth_rad);
    const double el = p.sightings[i].encoder.elevation_rad - predicted.elevation_rad;
    EXPECT_NEAR(s.residuals[i].azimuth_rad, az, 1e-15);
    EXPECT_NEAR(s.residuals[i].elevation_rad, el, 1e-15);
    EXPECT_NEAR(s.residuals[i].normalized, std::max(std::abs(az), std::abs(el)) / p.sigma_rad, 1e-9);
    EXPECT_FALSE(s.residuals[i].outlier);
    sum_squares += az * az + el * el;
  }
  EXPECT_NEAR(s.rms_rad, std::sqrt(sum_squares / 12.0), 1e-15);
  EXPECT_GT(s.residuals[2].normalized, 0.3);  // the nudge shows, mostly on the nudged sighting
}

TEST(Solve, WarnsAboutLowElevationSpreadAndInLinePoints) {
  // A station 3 m up sees a point 100.7 m away at 1.71° below the horizon, the others above 2°.
  const transforms::StationPose low = synthetic::level_station({-66.0, 0.0, 3.0}, -90.0);
  const Solution s1 = solve(synthetic::make_problem(low, {{0, -76, 0}, {0, -10, 0}, {0, 30, 0}})).value();
  EXPECT_TRUE(has_warning(s1, "point P1: |elevation| 1.71° is below the recommended 2°"));
  EXPECT_FALSE(has_warning(s1, "point P2:"));
  // Three points within 20° of azimuth of each other.
  const Solution s2 =
      solve(synthetic::make_problem(synthetic::runway_station(), synthetic::centerline_points({0, 10, 20})))
          .value();
  EXPECT_TRUE(has_warning(s2, "is outside the recommended 40°–80°"));
  EXPECT_FALSE(has_warning(s2, "no redundancy"));
  // Points on one line through the station, on both sides: solved, with a warning naming the weak parameter.
  const transforms::StationPose station = synthetic::level_station({-66.0, 0.0, 4.5}, -90.0);
  const Result<Solution> r3 =
      solve(synthetic::make_problem(station, {{-20, 0, 0}, {-120, 0, 0}, {10, 0, 0}}));
  ASSERT_TRUE(r3.ok()) << r3.error().reason;
  EXPECT_NEAR((r3.value().station.position_m - station.position_m).norm(), 0.0, 1e-9);
  EXPECT_TRUE(has_warning(r3.value(), "points in line with the station"));
  EXPECT_TRUE(has_warning(r3.value(), "predicted 1σ"));
}

}  // namespace
}  // namespace fieldtrack::calib
