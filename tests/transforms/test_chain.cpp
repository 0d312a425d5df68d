// The live chain T_G_P = T_G_R * T_R_E * T_E_C * T_C_P, one worked example per row.
#include <gtest/gtest.h>

#include "fieldtrack/transforms/angles.hpp"
#include "fieldtrack/transforms/chain.hpp"

namespace fieldtrack::transforms {
namespace {

TEST(CameraMount, DefaultAxes) {
  const RigidTransform T_E_C = default_T_E_C();
  // Optical axis z_C is the line of sight y_E; image down y_C is -z_E; image right x_C is x_E.
  EXPECT_LT((T_E_C.rotate({0, 0, 1}) - Eigen::Vector3d(0, 1, 0)).norm(), 1e-15);
  EXPECT_LT((T_E_C.rotate({0, 1, 0}) - Eigen::Vector3d(0, 0, -1)).norm(), 1e-15);
  EXPECT_LT((T_E_C.rotate({1, 0, 0}) - Eigen::Vector3d(1, 0, 0)).norm(), 1e-15);
  EXPECT_NEAR(T_E_C.rotation().determinant(), 1.0, 1e-15);
}

struct ChainCase {
  const char* name;
  Eigen::Vector3d station_m;
  double heading_deg, azimuth_deg, elevation_deg;
  Eigen::Vector3d target_C;  // position of P in C
  Eigen::Vector3d expected_G;
};

TEST(FieldChain, PositionOfTargetInField) {
  const ChainCase cases[] = {
      {"on the optical axis, all angles zero", {1, 2, 3}, 0, 0, 0, {0, 0, 100}, {1, 102, 3}},
      {"heading 90 turns the view to -X", {1, 2, 3}, 90, 0, 0, {0, 0, 100}, {-99, 2, 3}},
      {"azimuth 90 does the same", {1, 2, 3}, 0, 90, 0, {0, 0, 100}, {-99, 2, 3}},
      {"heading 90 and azimuth -90 cancel", {1, 2, 3}, 90, -90, 0, {0, 0, 100}, {1, 102, 3}},
      {"elevation 90 looks up", {1, 2, 3}, 0, 0, 90, {0, 0, 100}, {1, 2, 103}},
      {"image right is field +X at zero angles", {0, 0, 0}, 0, 0, 0, {5, 0, 100}, {5, 100, 0}},
      {"image down is field -Z at zero angles", {0, 0, 0}, 0, 0, 0, {0, 5, 100}, {0, 100, -5}},
      {"elevation -30 to a point ahead", {0, 0, 50}, 0, 0, -30, {0, 0, 100}, {0, 100 * std::sqrt(0.75), 0}},
  };
  for (const auto& c : cases) {
    FieldChain chain;
    chain.station.position_m = c.station_m;
    chain.station.heading_rad = deg_to_rad(c.heading_deg);
    chain.refresh();
    const RigidTransform T_C_P(Eigen::Matrix3d::Identity(), c.target_C);
    const RigidTransform T_G_P = chain.T_G_P({deg_to_rad(c.azimuth_deg), deg_to_rad(c.elevation_deg)}, T_C_P);
    EXPECT_LT((T_G_P.translation_m() - c.expected_G).norm(), 1e-9)
        << c.name << ": got " << T_G_P.translation_m().transpose();
  }
}

TEST(FieldChain, OrientationComposesAndIndexIsRemoved) {
  FieldChain chain;
  chain.station.heading_rad = deg_to_rad(20);
  chain.station.elevation_index_rad = deg_to_rad(0.25);
  chain.refresh();
  const AzEl encoder{deg_to_rad(10), deg_to_rad(5.25)};  // true elevation 5 deg
  const RigidTransform T_C_P(Rx(0.1), Eigen::Vector3d(0, 0, 10));
  const RigidTransform got = chain.T_G_P(encoder, T_C_P);
  const Eigen::Matrix3d expected =
      Rz(deg_to_rad(20)) * Rz(deg_to_rad(10)) * Rx(deg_to_rad(5)) * default_T_E_C().rotation() * Rx(0.1);
  EXPECT_LT((got.rotation() - expected).norm(), 1e-12);
  // The target sits on the line of sight at 10 m: field azimuth 30 deg, elevation 5 deg.
  const Eigen::Vector3d dir = got.translation_m() / 10.0;
  EXPECT_NEAR(rad_to_deg(std::atan2(-dir.x(), dir.y())), 30.0, 1e-10);
  EXPECT_NEAR(rad_to_deg(std::asin(dir.z())), 5.0, 1e-10);
}

}  // namespace
}  // namespace fieldtrack::transforms
