// Elementary rotations and angle wrapping, checked against hand-worked values.
#include <gtest/gtest.h>

#include "fieldtrack/transforms/angles.hpp"
#include "fieldtrack/transforms/rigid_transform.hpp"

namespace fieldtrack::transforms {
namespace {

struct WrapCase {
  double in_rad, expected_rad;
};

TEST(WrapPi, MapsIntoHalfOpenInterval) {
  const WrapCase cases[] = {
      {0.0, 0.0},
      {kPi, kPi},
      {-kPi, kPi},
      {3 * kPi, kPi},
      {-1.5 * kPi, 0.5 * kPi},
      {2 * kPi + 0.25, 0.25},
      {-0.25, -0.25},
      {7.5 * kPi, -0.5 * kPi},
  };
  for (const auto& c : cases) {
    EXPECT_NEAR(wrap_pi(c.in_rad), c.expected_rad, 1e-12) << "in " << c.in_rad;
  }
}

TEST(Units, DegreesAndArcseconds) {
  EXPECT_DOUBLE_EQ(deg_to_rad(180.0), kPi);
  EXPECT_DOUBLE_EQ(rad_to_deg(kPi / 2), 90.0);
  EXPECT_DOUBLE_EQ(rad_to_arcsec(deg_to_rad(1.0)), 3600.0);
  EXPECT_NEAR(arcsec_to_rad(20.0), 9.69627362e-5, 1e-13);
}

// Each row: rotation, input vector, expected output, read as "R maps in to out".
struct RotationCase {
  const char* name;
  Eigen::Matrix3d rotation;
  Eigen::Vector3d in, out;
};

TEST(Rotations, ActiveRightHanded) {
  const double q = kPi / 2;
  const RotationCase cases[] = {
      {"Rz(90) x -> y", Rz(q), {1, 0, 0}, {0, 1, 0}},
      {"Rz(90) y -> -x", Rz(q), {0, 1, 0}, {-1, 0, 0}},
      {"Rx(90) y -> z", Rx(q), {0, 1, 0}, {0, 0, 1}},
      {"Rx(90) z -> -y", Rx(q), {0, 0, 1}, {0, -1, 0}},
      {"Ry(90) z -> x", Ry(q), {0, 0, 1}, {1, 0, 0}},
      {"Ry(90) x -> -z", Ry(q), {1, 0, 0}, {0, 0, -1}},
      {"Rz(-30) keeps z", Rz(-kPi / 6), {0, 0, 2}, {0, 0, 2}},
  };
  for (const auto& c : cases) {
    EXPECT_LT((c.rotation * c.in - c.out).norm(), 1e-12)
        << c.name << ": got " << (c.rotation * c.in).transpose();
  }
}

TEST(RigidTransform, ComposeAndInvert) {
  const RigidTransform T_A_B(Rz(0.3) * Rx(-0.2), Eigen::Vector3d(1, -2, 3));
  const RigidTransform T_B_C(Ry(1.1), Eigen::Vector3d(-4, 0.5, 2));
  const Eigen::Vector3d p_C(0.7, -0.1, 5.0);

  // Composition maps like applying the factors right to left.
  EXPECT_LT(((T_A_B * T_B_C).apply(p_C) - T_A_B.apply(T_B_C.apply(p_C))).norm(), 1e-12);
  // The inverse undoes the transform.
  EXPECT_LT((T_A_B.inverse().apply(T_A_B.apply(p_C)) - p_C).norm(), 1e-12);
  const RigidTransform I = T_A_B * T_A_B.inverse();
  EXPECT_LT((I.rotation() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_LT(I.translation_m().norm(), 1e-12);
  // A worked case: 90 deg about z then shift.
  const RigidTransform T(Rz(kPi / 2), Eigen::Vector3d(10, 0, 0));
  EXPECT_LT((T.apply({1, 0, 0}) - Eigen::Vector3d(10, 1, 0)).norm(), 1e-12);
  EXPECT_LT((T.inverse().apply({10, 1, 0}) - Eigen::Vector3d(1, 0, 0)).norm(), 1e-12);
}

TEST(RigidTransform, FromQuaternionNormalises) {
  // (w, x, y, z) = (1, 0, 0, 1) scaled: 90 deg about z once normalised.
  const auto T = RigidTransform::from_quaternion(Eigen::Quaterniond(2, 0, 0, 2), Eigen::Vector3d::Zero());
  EXPECT_LT((T.rotate({1, 0, 0}) - Eigen::Vector3d(0, 1, 0)).norm(), 1e-12);
}

}  // namespace
}  // namespace fieldtrack::transforms
