// The demo's runway, station, marks and targets (see the header). The station is where the seed's
// real trial stood: about 66 m left of the centerline, 4.5 m above it, near the touchdown zone;
// the four marks are painted on the centerline, up to 100 m apart, seen 37° to either side.
#include "scenario.hpp"

#include <cmath>

#include "fieldtrack/transforms/angles.hpp"
#include "fieldtrack/transforms/chain.hpp"

namespace fieldtrack::demo {

namespace {

constexpr double kGlideSlopeDeg = 3.0;
constexpr double kAimPointY = 300.0;  // the glide path meets the runway here, 300 m past the threshold
constexpr double kApproachSpeed = 70.0;
constexpr double kTaxiwayX = 120.0;
constexpr double kTaxiSpeed = 8.0;

}  // namespace

Scenario make_scenario(double flight_s) {
  Scenario s;
  s.flight_s = flight_s;
  s.station.position_m = {-66.0, 450.0, 4.5};
  s.station.heading_rad = transforms::deg_to_rad(-72.4);  // the vehicle parked at an angle to the runway
  s.control_points = {{"P1", {0.0, 400.0, 0.0}},
                      {"P2", {0.0, 430.0, 0.0}},
                      {"P3", {0.0, 470.0, 0.0}},
                      {"P4", {0.0, 500.0, 0.0}}};
  const double slope = std::tan(transforms::deg_to_rad(kGlideSlopeDeg));
  Target aircraft;
  aircraft.id = "A1";
  aircraft.description = "aircraft, 3° approach";
  aircraft.pose_rate_hz = 100.0;
  // Over the threshold (y = 0) at the end of the flight, 15.7 m up: the glide path's crossing height.
  aircraft.velocity_m_s = {0.0, kApproachSpeed, -kApproachSpeed * slope};
  aircraft.start_m = {0.0, -kApproachSpeed * flight_s, (kAimPointY + kApproachSpeed * flight_s) * slope};
  Target vehicle;
  vehicle.id = "V1";
  vehicle.description = "vehicle on the taxiway";
  vehicle.pose_rate_hz = 50.0;
  vehicle.start_m = {kTaxiwayX, -150.0, 2.0};
  vehicle.velocity_m_s = {0.0, kTaxiSpeed, 0.0};
  s.targets = {aircraft, vehicle};
  return s;
}

Eigen::Vector3d camera_position(const transforms::StationPose& station, const Eigen::Vector3d& target_G,
                                transforms::AzEl encoder) {
  transforms::FieldChain chain;
  chain.station = station;
  chain.refresh();
  return chain.T_G_P(encoder, transforms::RigidTransform{}).inverse().apply(target_G);
}

Eigen::Vector3d with_vision_noise(const Eigen::Vector3d& p_C, const VisionModel& model,
                                  std::mt19937_64& rng) {
  std::normal_distribution<double> unit(0.0, 1.0);
  const double range = p_C.norm();
  const double lateral = model.lateral_sigma_rad * range;
  Eigen::Vector3d noisy = p_C;
  noisy.x() += lateral * unit(rng);
  noisy.y() += lateral * unit(rng);
  noisy.z() += model.depth_sigma_fraction * range * unit(rng);
  return noisy;
}

}  // namespace fieldtrack::demo
