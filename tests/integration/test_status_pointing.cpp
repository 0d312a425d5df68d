// `status` says where the turntable points (docs/protocol.md §9.1 device.angles_deg): the newest
// sample's azimuth and elevation in degrees with docs/geometry.md's signs, after the config's
// per-axis sign and zero offset, so that a crew setting those (docs/operator.md §5) reads them.
#include <cmath>

#include "fixture.hpp"

namespace fieldtrack::integration {
namespace {

using transforms::rad_to_deg;

constexpr double kNoiseArcsec = 1.0;           // per reading
constexpr double kToleranceDeg = 10.0 / 3600;  // 10σ of one reading

// Degrees wrapped into (-180, 180], as the daemon reports them.
double wrapped_deg(double deg) {
  return rad_to_deg(transforms::wrap_pi(transforms::deg_to_rad(deg)));
}

bool near(const Json& angles, double azimuth_deg, double elevation_deg) {
  return angles.is_object() && std::abs(angles["azimuth"].get<double>() - azimuth_deg) < kToleranceDeg &&
         std::abs(angles["elevation"].get<double>() - elevation_deg) < kToleranceDeg;
}

TEST_F(FieldtrackdTest, StatusShowsTheAnglesOfTheNewestSampleAsTheSimulatorIsAimed) {
  start_simulator(kNoiseArcsec);
  start_daemon();
  for (const auto& mark : marks()) {
    sim_->point_at(mark.position_G);
    // The truth, computed from the station pose, not by the daemon.
    const transforms::AzEl truth = transforms::observe(true_station(), mark.position_G);
    const double azimuth = rad_to_deg(truth.azimuth_rad);
    const double elevation = rad_to_deg(truth.elevation_rad);
    EXPECT_TRUE(status_becomes([&](const Json& s) {
      return near(s["device"]["angles_deg"], azimuth, elevation);
    })) << mark.id
        << ": expected az " << azimuth << " el " << elevation << ", status "
        << control_->result("status")["device"].dump();
  }
  stop_daemon();
}

// A head that counts pan clockwise from its own zero: with azimuth sign -1 and zero offset 10°,
// the readout is -(reading - 10°), and the elevation offset shifts the elevation.
TEST_F(FieldtrackdTest, StatusAnglesFollowTheConfiguredSignAndZeroOffset) {
  start_simulator(kNoiseArcsec);
  start_daemon({{"device",
                 {{"azimuth", {{"sign", -1}, {"zero_offset_deg", 10.0}}},
                  {"elevation", {{"sign", 1}, {"zero_offset_deg", 0.5}}}}}});
  const Mark mark = marks()[1];  // a copy: marks() returns a new vector
  sim_->point_at(mark.position_G);
  const transforms::AzEl reading = transforms::observe(true_station(), mark.position_G);
  const double azimuth = wrapped_deg(-(rad_to_deg(reading.azimuth_rad) - 10.0));
  const double elevation = rad_to_deg(reading.elevation_rad) - 0.5;
  EXPECT_TRUE(status_becomes([&](const Json& s) {
    return near(s["device"]["angles_deg"], azimuth, elevation);
  })) << "expected az "
      << azimuth << " el " << elevation << ", status " << control_->result("status")["device"].dump();
  stop_daemon();
}

}  // namespace
}  // namespace fieldtrack::integration
