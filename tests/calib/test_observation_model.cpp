#include <gtest/gtest.h>
#include <cstdio>
#include "fieldtrack/calib/solve.hpp"
using namespace fieldtrack;
TEST(Smoke, Example) {
  calib::Problem p;
  p.control_points = {{"P1", {0, 260, 0}}, {"P2", {0, 350, 0}}};
  p.sightings = {{"P1", {transforms::deg_to_rad(-98.03353543), transforms::deg_to_rad(-3.38473654)}},
                 {"P2", {transforms::deg_to_rad(-11.96646457), transforms::deg_to_rad(-3.38473654)}}};
  auto r = calib::solve(p);
  ASSERT_TRUE(r.ok()) << r.error().reason;
  auto& s = r.value();
  std::printf("%.6f %.6f %.6f hdg %.6f\n", s.station.position_m.x(), s.station.position_m.y(), s.station.position_m.z(), transforms::rad_to_deg(s.station.heading_rad));
  std::printf("sig %.5f %.5f %.5f %.5f\n", s.sigma.x_m, s.sigma.y_m, s.sigma.z_m, transforms::rad_to_deg(s.sigma.heading_rad));
  for (auto& w : s.warnings) std::printf("W: %s\n", w.c_str());
  p.sightings.push_back(p.sightings[0]);
  auto r2 = calib::solve(p);
  ASSERT_TRUE(r2.ok()) << r2.error().reason;
  auto& s2 = r2.value();
  std::printf("%.9f %.9f %.9f hdg %.9f it %d\n", s2.station.position_m.x(), s2.station.position_m.y(), s2.station.position_m.z(), transforms::rad_to_deg(s2.station.heading_rad), s2.iterations);
}
