// The analytic Jacobian of (azimuth, elevation) against central differences of the reference
// observation model transforms::observe, for both models, and the predicted angles against observe.
#include <gtest/gtest.h>

#include <random>

#include "fieldtrack/calib/observation_model.hpp"
#include "fieldtrack/transforms/angles.hpp"
#include "finite_difference.hpp"
#include "synthetic.hpp"

namespace fieldtrack::calib {
namespace {

using transforms::deg_to_rad;

// Observed angles as a function of the state, through transforms::observe (not calib's model), each
// relative to the angles at the linearisation point so the azimuth cannot jump by 2 pi.
Eigen::MatrixXd numeric_J_angles_state(const StateVector& x, const Eigen::Vector3d& point) {
  const transforms::AzEl at = transforms::observe(to_station(x), point);
  const auto angles = [&](const StateVector& state) {
    const transforms::AzEl a = transforms::observe(to_station(state), point);
    return Eigen::Vector2d(transforms::wrap_pi(a.azimuth_rad - at.azimuth_rad),
                           a.elevation_rad - at.elevation_rad);
  };
  return test::numeric_jacobian(angles, x, 1e-6);
}

transforms::StationPose random_station(std::mt19937_64& rng, bool tilt) {
  std::uniform_real_distribution<double> pos(-100.0, 100.0), height(-5.0, 20.0), angle(-179.9, 179.9),
      small(-2.0, 2.0);
  transforms::StationPose s = synthetic::level_station({pos(rng), pos(rng), height(rng)}, angle(rng));
  if (tilt) {
    s.tilt_x_rad = deg_to_rad(small(rng));
    s.tilt_y_rad = deg_to_rad(small(rng));
    s.elevation_index_rad = deg_to_rad(small(rng));
  }
  return s;
}

class JacobianTest : public ::testing::TestWithParam<Model> {};

TEST_P(JacobianTest, MatchesFiniteDifferencesOfObserve) {
  const Model model = GetParam();
  std::mt19937_64 rng(20261213);
  std::uniform_real_distribution<double> pos(-300.0, 300.0), height(-3.0, 3.0);
  for (int trial = 0; trial < 200; ++trial) {
    const transforms::StationPose station = random_station(rng, model == Model::tilt);
    const Eigen::Vector3d point(pos(rng), pos(rng), height(rng));
    if ((point - station.position_m).head<2>().norm() < 5.0) continue;
    const StateVector x = to_state(station, model);
    const PredictedAngles predicted = predict_angles(station, model, point);
    ASSERT_TRUE(predicted.valid);
    const Eigen::MatrixXd numeric = numeric_J_angles_state(x, point);
    ASSERT_EQ(predicted.J_angles_state.cols(), parameter_count(model));
    for (int r = 0; r < 2; ++r) {
      for (int c = 0; c < parameter_count(model); ++c) {
        // Positions in metres, derivatives of order 1/range; angles of order 1.
        EXPECT_NEAR(predicted.J_angles_state(r, c), numeric(r, c), 1e-7 * (1.0 + std::abs(numeric(r, c))))
            << "trial " << trial << " row " << r << " col " << c;
      }
    }
  }
}

TEST_P(JacobianTest, AnglesEqualObserve) {
  const Model model = GetParam();
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> pos(-300.0, 300.0);
  for (int trial = 0; trial < 100; ++trial) {
    const transforms::StationPose station = random_station(rng, model == Model::tilt);
    const Eigen::Vector3d point(pos(rng), pos(rng), 0.0);
    const transforms::AzEl expected = transforms::observe(station, point);
    const PredictedAngles predicted = predict_angles(station, model, point);
    ASSERT_TRUE(predicted.valid);
    EXPECT_NEAR(transforms::wrap_pi(predicted.encoder.azimuth_rad - expected.azimuth_rad), 0.0, 1e-13);
    EXPECT_NEAR(predicted.encoder.elevation_rad, expected.elevation_rad, 1e-13);
  }
}

INSTANTIATE_TEST_SUITE_P(BothModels, JacobianTest, ::testing::Values(Model::level, Model::tilt),
                         [](const auto& param_info) {
                           return param_info.param == Model::level ? "level" : "tilt";
                         });

TEST(Jacobian, HandWorkedLevelCase) {
  // Station 10 m up at the origin, heading 0, point 10 m ahead on the ground (d = (0, 10, -10)).
  // Moving the station +X by dx puts the point at azimuth +dx/10 (to the left, counter-clockwise);
  // raising it by dz changes the elevation by -h/(h² + d_z²)·dz = -dz/20; turning it by dψ turns the
  // point's azimuth by -dψ.
  const transforms::StationPose station = synthetic::level_station({0, 0, 10}, 0);
  const PredictedAngles p = predict_angles(station, Model::level, {0, 10, 0});
  ASSERT_TRUE(p.valid);
  EXPECT_NEAR(p.J_angles_state(0, kX), 0.1, 1e-15);
  EXPECT_NEAR(p.J_angles_state(0, kY), 0.0, 1e-15);
  EXPECT_NEAR(p.J_angles_state(0, kHeading), -1.0, 1e-15);
  EXPECT_NEAR(p.J_angles_state(1, kZ), -0.05, 1e-15);
  EXPECT_NEAR(p.J_angles_state(1, kY), -0.05, 1e-15);  // moving closer steepens the depression
  EXPECT_NEAR(p.J_angles_state(1, kHeading), 0.0, 1e-15);
}

TEST(Jacobian, PointStraightBelowIsInvalid) {
  const transforms::StationPose station = synthetic::level_station({1, 2, 10}, 30);
  EXPECT_FALSE(predict_angles(station, Model::level, {1, 2, 0}).valid);
}

TEST(State, RoundTripsBothModels) {
  transforms::StationPose s = synthetic::level_station({1, 2, 3}, 40);
  s.tilt_x_rad = 0.01, s.tilt_y_rad = -0.02, s.elevation_index_rad = 0.003;
  const StateVector level = to_state(s, Model::level);
  ASSERT_EQ(level.size(), kLevelParams);
  EXPECT_EQ(to_station(level).tilt_x_rad, 0.0);
  const transforms::StationPose back = to_station(to_state(s, Model::tilt));
  EXPECT_EQ(back.position_m, s.position_m);
  EXPECT_EQ(back.heading_rad, s.heading_rad);
  EXPECT_EQ(back.tilt_x_rad, s.tilt_x_rad);
  EXPECT_EQ(back.tilt_y_rad, s.tilt_y_rad);
  EXPECT_EQ(back.elevation_index_rad, s.elevation_index_rad);
}

}  // namespace
}  // namespace fieldtrack::calib
