// The live chain's Jacobians against central differences of FieldChain::T_G_P itself, at stations
// with and without tilt, a lever arm and points off the optical axis; and two values by hand.
#include <gtest/gtest.h>

#include "fieldtrack/transforms/angles.hpp"
#include "fieldtrack/transforms/chain_jacobian.hpp"
#include "finite_difference.hpp"

namespace fieldtrack::transforms {
namespace {

using Vector7 = Eigen::Matrix<double, 7, 1>;

StationPose station_from(const Vector7& x) {
  StationPose s;
  s.position_m = x.head<3>();
  s.heading_rad = x(3);
  s.tilt_x_rad = x(4);
  s.tilt_y_rad = x(5);
  s.elevation_index_rad = x(6);
  return s;
}

Eigen::Vector3d point(const StationPose& station, const RigidTransform& T_E_C, AzEl encoder,
                      const Eigen::Vector3d& p_C) {
  FieldChain chain;
  chain.station = station;
  chain.T_E_C = T_E_C;
  chain.refresh();
  return chain.T_G_P(encoder, {Eigen::Matrix3d::Identity(), p_C}).translation_m();
}

struct Case {
  const char* name;
  Vector7 station;  // x, y, z, heading, tilt_x, tilt_y, index (radians)
  AzEl encoder;
  Eigen::Vector3d p_C;
  Eigen::Vector3d lever_arm_m;
};

TEST(PointJacobians, MatchCentralDifferences) {
  const double d = deg_to_rad(1.0);
  const Case cases[] = {
      {"level, on the axis",
       (Vector7() << -60, 450, 4.5, 0.3, 0, 0, 0).finished(),
       {0.2, 0.05},
       {0, 0, 1200},
       {0, 0, 0}},
      {"tilted with an index error",
       (Vector7() << 80, 900, 3, -2.0, 0.05 * d, -0.03 * d, 0.02 * d).finished(),
       {-1.1, 0.3},
       {14, -9, 800},
       {0, 0, 0}},
      {"large tilt, looking up, lever arm",
       (Vector7() << 5, -7, 2, 1.0, 3 * d, -4 * d, 1 * d).finished(),
       {2.9, 1.2},
       {-3, 2, 50},
       {0.12, -0.05, 0.3}},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const RigidTransform T_E_C{default_T_E_C().rotation(), c.lever_arm_m};
    FieldChain chain;
    chain.station = station_from(c.station);
    chain.T_E_C = T_E_C;
    chain.refresh();
    const PointJacobians j = point_jacobians(chain, c.encoder, c.p_C);

    const Eigen::MatrixXd station_numeric = test::numeric_jacobian(
        [&](const Vector7& x) { return Eigen::VectorXd(point(station_from(x), T_E_C, c.encoder, c.p_C)); },
        c.station, 1e-7);
    const Eigen::MatrixXd encoder_numeric = test::numeric_jacobian(
        [&](const Eigen::Vector2d& a) {
          return Eigen::VectorXd(point(station_from(c.station), T_E_C, {a(0), a(1)}, c.p_C));
        },
        Eigen::Vector2d(c.encoder.azimuth_rad, c.encoder.elevation_rad), 1e-7);
    const Eigen::MatrixXd camera_numeric = test::numeric_jacobian(
        [&](const Eigen::Vector3d& p) {
          return Eigen::VectorXd(point(station_from(c.station), T_E_C, c.encoder, p));
        },
        c.p_C, 1e-4);

    // Metres per radian at ranges up to 1.2 km: central differences of 1e-7 rad are good to ~1e-5.
    EXPECT_LT((j.station - station_numeric).cwiseAbs().maxCoeff(), 2e-5) << j.station << "\n"
                                                                         << station_numeric;
    EXPECT_LT((j.encoder - encoder_numeric).cwiseAbs().maxCoeff(), 2e-5) << j.encoder << "\n"
                                                                         << encoder_numeric;
    EXPECT_LT((j.camera - camera_numeric).cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST(PointJacobians, ByHandAtZeroAngles) {
  // Station at the origin, heading 0, looking along +Y at a point 100 m ahead: a heading or azimuth
  // turn of 1 rad moves it by 100 m toward -X (counter-clockwise seen from above), an elevation turn
  // by 100 m up, and an index error the other way.
  FieldChain chain;
  chain.refresh();
  const PointJacobians j = point_jacobians(chain, {0, 0}, {0, 0, 100});
  EXPECT_LT((j.station.col(3) - Eigen::Vector3d(-100, 0, 0)).norm(), 1e-12);
  EXPECT_LT((j.encoder.col(0) - Eigen::Vector3d(-100, 0, 0)).norm(), 1e-12);
  EXPECT_LT((j.encoder.col(1) - Eigen::Vector3d(0, 0, 100)).norm(), 1e-12);
  EXPECT_LT((j.station.col(6) - Eigen::Vector3d(0, 0, -100)).norm(), 1e-12);
  // Tilt about X (rolls +Y up) raises the point; tilt about Y does not move a point on the Y axis.
  EXPECT_LT((j.station.col(4) - Eigen::Vector3d(0, 0, 100)).norm(), 1e-12);
  EXPECT_LT(j.station.col(5).norm(), 1e-12);
  // Optical axis z_C along +Y: a metre of depth is a metre along +Y.
  EXPECT_LT((j.camera.col(2) - Eigen::Vector3d(0, 1, 0)).norm(), 1e-15);
}

}  // namespace
}  // namespace fieldtrack::transforms
