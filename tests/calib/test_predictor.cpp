// The predictor against a covariance built independently from finite differences of
// transforms::observe, its refusals, the requirement flags, and the next-sighting ranking.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <algorithm>
#include <numeric>

#include "fieldtrack/calib/predictor.hpp"
#include "fieldtrack/transforms/angles.hpp"
#include "finite_difference.hpp"
#include "synthetic.hpp"

namespace fieldtrack::calib {
namespace {

constexpr double kSigmaRad = 20.0 * transforms::kRadPerArcsec;

// σ²·(JᵀJ)⁻¹ with J from central differences of transforms::observe over the state.
Eigen::MatrixXd numeric_covariance(const transforms::StationPose& station, Model model,
                                   const std::vector<PlannedPoint>& plan) {
  const int n = parameter_count(model);
  const StateVector x = to_state(station, model);
  Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(n, n);
  for (const PlannedPoint& p : plan) {
    const transforms::AzEl at = transforms::observe(station, p.position_m);
    const auto angles = [&](const StateVector& state) {
      const transforms::AzEl a = transforms::observe(to_station(state), p.position_m);
      return Eigen::Vector2d(transforms::wrap_pi(a.azimuth_rad - at.azimuth_rad),
                             a.elevation_rad - at.elevation_rad);
    };
    const Eigen::MatrixXd J = fieldtrack::test::numeric_jacobian(angles, x, 1e-6);
    normal += p.sightings * J.transpose() * J;
  }
  return kSigmaRad * kSigmaRad * normal.inverse();
}

double relative_distance(const transforms::StationPose& station, const Eigen::MatrixXd& covariance,
                         const std::vector<PlannedPoint>& plan) {
  double out = 0.0;
  for (const PlannedPoint& p : plan) {
    const Eigen::Vector2d v = (p.position_m - station.position_m).head<2>();
    const Eigen::Vector2d g = -v / v.norm();
    out = std::max(out, std::sqrt(g.dot(covariance.topLeftCorner<2, 2>() * g)) / v.norm());
  }
  return out;
}

std::vector<PlannedPoint> runway_plan(std::initializer_list<int> counts) {
  const auto points = synthetic::centerline_points({-50, -30, -10, 10, 30, 50});
  std::vector<PlannedPoint> plan;
  auto count = counts.begin();
  for (const auto& p : points) plan.push_back({p, count == counts.end() ? 0 : *count++});
  return plan;
}

TEST(Predictor, MatchesANumericCovarianceForBothModels) {
  transforms::StationPose tilted = synthetic::level_station({5.0, -10.0, 4.5}, 30.0);
  tilted.tilt_x_rad = 0.001;
  std::vector<PlannedPoint> around;
  for (int k = 0; k < 7; ++k) {
    const double a = 2.0 * transforms::kPi * k / 7.0;
    around.push_back(
        {{5.0 + 60.0 * std::cos(a), -10.0 + (40.0 + 5.0 * k) * std::sin(a), 0.3 * k}, 1 + k % 2});
  }
  const struct {
    const char* name;
    transforms::StationPose station;
    Model model;
    std::vector<PlannedPoint> plan;
  } cases[] = {
      {"runway, six points, P2 twice", synthetic::runway_station(), Model::level,
       runway_plan({1, 2, 1, 1, 1, 1})},
      {"runway, three points, three unsighted", synthetic::runway_station(), Model::level,
       runway_plan({1, 0, 1, 0, 1})},
      {"tilt, seven points around", tilted, Model::tilt, around},
  };
  for (const auto& c : cases) {
    const Result<Prediction> r = predict(c.station, c.model, c.plan, kSigmaRad);
    ASSERT_TRUE(r.ok()) << c.name << ": " << r.error().reason;
    const Eigen::MatrixXd expected = numeric_covariance(c.station, c.model, c.plan);
    const Prediction& p = r.value();
    const double got[kTiltParams] = {p.sigma.x_m,
                                     p.sigma.y_m,
                                     p.sigma.z_m,
                                     p.sigma.heading_rad,
                                     p.sigma.tilt_x_rad,
                                     p.sigma.tilt_y_rad,
                                     p.sigma.elevation_index_rad};
    for (int k = 0; k < parameter_count(c.model); ++k) {
      EXPECT_NEAR(got[k] / std::sqrt(expected(k, k)), 1.0, 1e-5) << c.name << ": parameter " << k;
    }
    EXPECT_NEAR(p.heading_sigma_rad, p.sigma.heading_rad, 0.0);
    EXPECT_NEAR(p.relative_distance_sigma / relative_distance(c.station, expected, c.plan), 1.0, 1e-5)
        << c.name;
  }
}

TEST(Predictor, RequirementFlags) {
  const Prediction six =
      predict(synthetic::runway_station(), Model::level, runway_plan({1, 1, 1, 1, 1, 1}), kSigmaRad).value();
  EXPECT_TRUE(six.meets_requirement());
  // Two close points 10 m either side of the station's foot: heading 1σ far above 0.1°.
  const Prediction two =
      predict(synthetic::runway_station(), Model::level, runway_plan({0, 0, 1, 1}), kSigmaRad).value();
  EXPECT_GT(two.heading_sigma_rad, kHeadingRequirementRad);
  EXPECT_FALSE(two.meets_heading);
  EXPECT_FALSE(two.meets_requirement());
  EXPECT_GE(two.worst_distance_point, 0);
}

TEST(Predictor, RefusesWhatThePlanCannotDetermine) {
  const Result<Prediction> one =
      predict(synthetic::runway_station(), Model::level, runway_plan({3}), kSigmaRad);
  ASSERT_FALSE(one.ok());
  EXPECT_EQ(one.error().code, ErrorCode::degenerate);
  EXPECT_NE(one.error().reason.find("calib: geometry cannot determine "), std::string::npos)
      << one.error().reason;
  const Result<Prediction> none =
      predict(synthetic::runway_station(), Model::level, runway_plan({}), kSigmaRad);
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.error().code, ErrorCode::degenerate);
  const Result<Prediction> bad_sigma =
      predict(synthetic::runway_station(), Model::level, runway_plan({1, 1}), 0.0);
  ASSERT_FALSE(bad_sigma.ok());
  EXPECT_EQ(bad_sigma.error().code, ErrorCode::bad_input);
  std::vector<PlannedPoint> negative = runway_plan({1, 1});
  negative[1].sightings = -1;
  EXPECT_EQ(predict(synthetic::runway_station(), Model::level, negative, kSigmaRad).error().code,
            ErrorCode::bad_input);
}

TEST(Predictor, RanksTheNextSightingByTheScoreItWouldGive) {
  const transforms::StationPose station = synthetic::runway_station();
  for (const std::vector<PlannedPoint>& plan :
       {runway_plan({0, 0, 1}), runway_plan({0, 0, 1, 1}), runway_plan({1, 0, 0, 0, 0, 1})}) {
    const std::vector<NextSighting> ranked = rank_next_sighting(station, Model::level, plan, kSigmaRad);
    ASSERT_EQ(ranked.size(), plan.size());
    // The same score computed independently for every candidate.
    std::vector<double> expected(plan.size(), std::numeric_limits<double>::infinity());
    int sighted = 0;
    for (const PlannedPoint& p : plan) sighted += p.sightings > 0 ? 1 : 0;
    for (size_t k = 0; k < plan.size(); ++k) {
      std::vector<PlannedPoint> with = plan;
      ++with[k].sightings;
      if (sighted == 1 && plan[k].sightings > 0) continue;  // still one point: undetermined
      const Eigen::MatrixXd c = numeric_covariance(station, Model::level, with);
      expected[k] = std::max(std::sqrt(c(kHeading, kHeading)) / kHeadingRequirementRad,
                             relative_distance(station, c, plan) / kRelativeDistanceRequirement);
    }
    for (size_t r = 0; r < ranked.size(); ++r) {
      const size_t k = static_cast<size_t>(ranked[r].point);
      if (std::isinf(expected[k])) {
        EXPECT_FALSE(ranked[r].determined) << "candidate " << k;
        continue;
      }
      EXPECT_TRUE(ranked[r].determined) << "candidate " << k;
      EXPECT_NEAR(ranked[r].score / expected[k], 1.0, 1e-5) << "candidate " << k;
      if (r > 0) {
        EXPECT_LE(ranked[r - 1].score, ranked[r].score);
      }
    }
  }
  // From the middle pair alone the best next mark is a far one (wide azimuth spread), not a repeat.
  const std::vector<NextSighting> ranked =
      rank_next_sighting(station, Model::level, runway_plan({0, 0, 1, 1}), kSigmaRad);
  EXPECT_TRUE(ranked.front().point == 0 || ranked.front().point == 5) << ranked.front().point;
}

}  // namespace
}  // namespace fieldtrack::calib
