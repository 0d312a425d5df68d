// Device clock tracking: tracked sample times must be closer to the truth than raw receive times,
// both on synthetic data with known drift and jitter, and end to end through the pty.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "clock_tracker.hpp"
#include "rig.hpp"

namespace fieldtrack::drivers::test {
namespace {

using std::chrono::nanoseconds;

struct Rms {
  double sum = 0;
  int n = 0;
  void add(nanoseconds e) {
    const double us = static_cast<double>(e.count()) / 1e3;
    sum += us * us;
    ++n;
  }
  double us() const { return std::sqrt(sum / n); }
};

// 1000 samples/s for 20 s; the device clock runs 50 ppm fast from an arbitrary origin; reads are
// late by an exponential delay of mean 400 us with occasional 5 ms scheduling stalls.
TEST(DriversClockTracker, RemovesReadJitterAndLearnsDrift) {
  ClockTracker tracker(std::chrono::milliseconds(250), 40);
  std::mt19937_64 rng(3);
  std::exponential_distribution<double> delay(1.0 / 400e3);
  std::uniform_real_distribution<double> u(0, 1);
  const nanoseconds host0 = std::chrono::hours(1000);
  Rms raw, tracked;
  for (int i = 0; i < 20000; ++i) {
    const nanoseconds truth = host0 + std::chrono::milliseconds(i);
    const nanoseconds device = std::chrono::seconds(77) + nanoseconds(std::llround(i * 1e6 * (1 + 50e-6)));
    const nanoseconds device_us = std::chrono::duration_cast<std::chrono::microseconds>(device);
    nanoseconds observed = truth + nanoseconds(std::llround(delay(rng)));
    if (u(rng) < 0.002) observed += std::chrono::milliseconds(5);
    const nanoseconds mapped = tracker.update(device_us, observed);
    if (i >= 2000) {  // after two seconds of learning
      raw.add(observed - truth);
      tracked.add(mapped - truth);
    }
  }
  std::printf("synthetic: tracked %.1f us RMS, raw %.1f us RMS, drift %.2f ppm\n", tracked.us(), raw.us(),
              tracker.drift() * 1e6);
  EXPECT_LT(tracked.us(), 0.1 * raw.us()) << "tracked " << tracked.us() << " us, raw " << raw.us() << " us";
  EXPECT_LT(tracked.us(), 40.0);
  EXPECT_NEAR(tracker.drift(), -50e-6, 5e-6);  // host runs slower than the device clock
  EXPECT_EQ(tracker.resets(), 0u);
}

TEST(DriversClockTracker, RestartsWhenTheDeviceClockJumps) {
  ClockTracker tracker(std::chrono::milliseconds(100), 10);
  const nanoseconds host0 = std::chrono::hours(5);
  for (int i = 0; i < 500; ++i)
    tracker.update(std::chrono::milliseconds(i), host0 + std::chrono::milliseconds(i));
  // Device reset: its clock starts again from zero.
  const nanoseconds host1 = host0 + std::chrono::milliseconds(500);
  const nanoseconds mapped = tracker.update(nanoseconds(0), host1);
  EXPECT_EQ(tracker.resets(), 1u);
  EXPECT_EQ(mapped, host1);
}

TEST(DriversClockTracker, TrackedTimesBeatRawReceiveTimesThroughThePty) {
  SimulatorConfig sc;
  sc.clock_drift_ppm = 80.0;
  Simulator sim(sc);
  DriverConfig dc = config_for(sim, Protocol::kStream, 921600);
  DriverRig rig(dc);
  ASSERT_TRUE(rig.wait_samples(10, 3s));
  std::this_thread::sleep_for(1s);
  rig.clear_samples();
  ASSERT_TRUE(rig.wait_samples(1500, 5s));
  const auto frame_time = dc.serial.character_time() * 29 + dc.fixed_latency;
  Rms raw, tracked;
  for (const Sample& s : rig.samples()) {
    ASSERT_TRUE(s.sequence.has_value());
    const auto truth = sim.latch_time(*s.sequence);
    ASSERT_TRUE(truth.has_value());
    raw.add(s.receive_time - frame_time - *truth);
    tracked.add(s.host_time - *truth);
  }
  std::printf("pty: tracked %.1f us RMS, raw %.1f us RMS\n", tracked.us(), raw.us());
  // What remains tracked is the smallest delay of the two threads' wake-ups, which on a loaded
  // machine is itself load-dependent; so the bound is relative.
  EXPECT_LT(tracked.us(), 0.5 * raw.us()) << "tracked " << tracked.us() << " us, raw " << raw.us() << " us";
}

}  // namespace
}  // namespace fieldtrack::drivers::test
