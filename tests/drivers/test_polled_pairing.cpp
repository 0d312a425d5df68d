// Polled heads through the real serial path: only the reply to the query in flight becomes a
// reading. A second controller on the bus never reaches the samples, a corrupted reply is asked
// again at once instead of at the timeout, and a reply held back (a stalled line) is stamped
// within the bracket of its query, its sample saying how far off it may be.
#include <gtest/gtest.h>

#include <cmath>

#include "rig.hpp"

namespace fieldtrack::drivers::test {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

SimulatorConfig pelco_sim(std::uint32_t baud) {
  SimulatorConfig sc;
  sc.protocol = Protocol::kPelcoD;
  sc.baud = baud;
  sc.initial = {-40.0 * kDeg, 8.0 * kDeg};
  sc.noise_arcsec = 1.0;
  sc.seed = 5;
  return sc;
}

TEST(PolledPairing, ASecondControllerOnTheBusNeverReachesTheSamples) {
  Simulator sim(pelco_sim(38400));
  DriverRig rig(config_for(sim, Protocol::kPelcoD, 38400));
  ASSERT_TRUE(rig.wait_samples(20, 3s));
  const Counters before = rig.status().counters;
  sim.inject_second_controller(20);
  // Each exchange is a query and a reply, both well-formed and neither the driver's.
  ASSERT_TRUE(DriverRig::wait_until(
      [&] { return rig.status().counters.unsolicited - before.unsolicited >= 40; }, 10s));
  const std::size_t n = rig.sample_count();
  ASSERT_TRUE(rig.wait_samples(n + 20, 3s));
  const Counters after = rig.status().counters;
  EXPECT_EQ(after.unsolicited - before.unsolicited, 40u);
  EXPECT_EQ(after.checksum_errors + after.framing_errors, 0u);
  // The head stands still: the second controller's answers read 40 deg off, the head's own within
  // its 0.01 deg count.
  for (const Sample& s : rig.samples()) {
    const auto truth = sim.true_angles(s.host_time);
    ASSERT_LT(std::abs(az_error_arcsec(s.angles.azimuth_rad, truth.azimuth_rad)), 60.0);
    ASSERT_LT(std::abs(el_error_arcsec(s.angles.elevation_rad, truth.elevation_rad)), 60.0);
  }
}

TEST(PolledPairing, ACorruptedReplyIsAskedAgainAtOnceNotAtTheTimeout) {
  Simulator sim(pelco_sim(9600));
  DriverConfig config = config_for(sim, Protocol::kPelcoD, 9600);
  config.reply_timeout = 2s;  // a reply waited for would show as a timeout and a 2 s hole
  DriverRig rig(config);
  ASSERT_TRUE(rig.wait_samples(10, 3s));
  const Counters before = rig.status().counters;
  const std::size_t first = rig.sample_count();
  sim.inject_corrupted_frames(5);
  ASSERT_TRUE(DriverRig::wait_until(
      [&] { return rig.status().counters.checksum_errors - before.checksum_errors >= 5; }, 5s));
  const std::size_t n = rig.sample_count();
  ASSERT_TRUE(rig.wait_samples(n + 5, 2s));
  const Counters after = rig.status().counters;
  EXPECT_EQ(after.checksum_errors - before.checksum_errors, 5u);
  EXPECT_EQ(after.timeouts - before.timeouts, 0u);
  // Without a 2 s wait per corrupted reply, the samples since have no hole near that long.
  const auto samples = rig.samples();
  for (std::size_t i = first + 1; i < samples.size(); ++i)
    EXPECT_LT(samples[i].host_time - samples[i - 1].host_time, 500ms) << i;
}

// A stalled line during a slew: replies held back are read after their query's deadline and are
// no readings; every sample delivered lies within its own stated uncertainty of the truth.
TEST(PolledPairing, AStalledLineNeverGivesASampleOffByMoreThanItSays) {
  // About one run in ten, before replies were bracketed from the oldest unanswered query, the burst
  // a stall releases held the late reply to a timed-out query, it arrived after the same axis was
  // asked again, and it passed for that query's answer: 150 ms old with a 0.1 ms bracket.
  SimulatorConfig sc = pelco_sim(115200);
  sc.initial = {0.0, 8.0 * kDeg};
  Simulator sim(sc);
  DriverRig rig(config_for(sim, Protocol::kPelcoD, 115200));
  ASSERT_TRUE(rig.wait_samples(20, 3s));
  const UnixTime t0 = host_now();
  sim.follow([t0](UnixTime t) {
    return transforms::AzEl{20.0 * kDeg * std::chrono::duration<double>(t - t0).count(), 8.0 * kDeg};
  });
  const auto until = [](UnixTime end) {
    return DriverRig::wait_until([end] { return host_now() >= end; }, 5s);
  };
  ASSERT_TRUE(until(t0 + 1s));
  const Counters before = rig.status().counters;
  sim.stall(300ms);
  ASSERT_TRUE(until(t0 + 2500ms));
  const Counters after = rig.status().counters;
  EXPECT_GT(after.timeouts - before.timeouts, 0u);        // the queries in the stall went unanswered
  EXPECT_GT(after.unsolicited - before.unsolicited, 0u);  // and their replies came too late
  int checked = 0;
  for (const Sample& s : rig.samples()) {
    if (s.host_time < t0 + 700ms) continue;  // accelerating to 20 deg/s
    ASSERT_TRUE(s.time_uncertainty.has_value());
    const auto truth = sim.true_angles(s.host_time);
    // 0.01 deg counts (36"), a little noise, and 20 deg/s over the stated uncertainty.
    const double allowed = 40.0 + 20.0 * 3600.0 * std::chrono::duration<double>(*s.time_uncertainty).count();
    EXPECT_LT(std::abs(az_error_arcsec(s.angles.azimuth_rad, truth.azimuth_rad)), allowed)
        << "uncertainty " << s.time_uncertainty->count() << " ns";
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

}  // namespace
}  // namespace fieldtrack::drivers::test
