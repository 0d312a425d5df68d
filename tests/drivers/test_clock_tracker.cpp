// Device clock tracking: tracked sample times must be closer to the truth than raw receive times,
// both on synthetic data with known drift and jitter, and end to end through the pty; and a
// delivery stall released in a burst (drivers/src/clock_replay.hpp) must never move the mapping
// by more than the drift bound allows.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "clock_replay.hpp"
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

double to_ms(nanoseconds t) {
  return static_cast<double>(t.count()) / 1e6;
}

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

replay::StallReplay four_stalls() {
  replay::StallReplay r;
  r.stalls = {{std::chrono::seconds(12), std::chrono::milliseconds(50)},
              {std::chrono::seconds(27), std::chrono::milliseconds(300)},
              {std::chrono::seconds(42), std::chrono::seconds(1)},
              {std::chrono::seconds(57), std::chrono::seconds(2)}};
  r.duration = std::chrono::seconds(70);
  return r;
}

// The kernel held the bytes for 50 ms, 300 ms, 1 s and 2 s and then released them at once: every
// sample, held or not, must still map to within 0.5 ms of the instant the device latched it.
TEST(DriversClockTracker, StalledDeliveryReleasedInABurstKeepsEverySampleWithinHalfAMillisecond) {
  ClockTracker tracker(std::chrono::milliseconds(250), 40);
  const auto stream = replay::make_stall_replay(four_stalls());
  double latest_ms = 0, earliest_ms = 0;
  std::size_t outside = 0, held = 0;
  for (const auto& s : stream) {
    const double error_ms = to_ms(tracker.update(s.device, s.observed) - s.truth);
    latest_ms = std::fmax(latest_ms, error_ms);
    earliest_ms = std::fmin(earliest_ms, error_ms);
    if (std::fabs(error_ms) > 0.5) ++outside;
    if (s.held) ++held;
  }
  std::printf("stall replay: error %+.3f .. %+.3f ms, %zu of %zu samples outside 0.5 ms\n", earliest_ms,
              latest_ms, outside, stream.size());
  EXPECT_EQ(held, 3350u);  // the replay really holds what it says
  EXPECT_EQ(outside, 0u);
  EXPECT_LT(latest_ms, 0.5);
  EXPECT_GT(earliest_ms, -0.5);
  EXPECT_EQ(tracker.resets(), 0u) << "a late sample is no device reset";
}

// What the tracker says about itself around a stall: samples later than the envelope by more than
// the threshold are counted as delayed, the uncertainty grows while nothing arrives (by the drift
// bound per second of silence) and falls back once low-delay samples come again, and the burst
// leaves the line where the drift allows.
TEST(DriversClockTracker, CountsTheBurstAsDelayedAndReportsItsUncertainty) {
  const ClockTracker::Limits limits;
  ClockTracker tracker(std::chrono::milliseconds(250), 40, limits);
  const auto replay = four_stalls();
  const auto stream = replay::make_stall_replay(replay);
  const nanoseconds host0 = stream.front().truth;
  // Samples whose true delay is clearly over (resp. under) the threshold: the tracker's envelope is
  // a few microseconds off the truth, so samples within 20 us of the threshold may go either way.
  std::size_t clearly_delayed = 0, maybe_delayed = 0;
  for (const auto& s : stream) {
    const nanoseconds delay = s.observed - s.truth;
    if (delay > limits.delayed_threshold + std::chrono::microseconds(20)) ++clearly_delayed;
    if (delay > limits.delayed_threshold - std::chrono::microseconds(20)) ++maybe_delayed;
  }
  ASSERT_GT(clearly_delayed, 3000u);

  std::size_t next = 0;
  const auto feed_until = [&](nanoseconds host) {
    while (next < stream.size() && stream[next].observed < host) {
      tracker.update(stream[next].device, stream[next].observed);
      ++next;
    }
  };
  for (const replay::Stall& stall : replay.stalls) {
    const nanoseconds start = host0 + stall.start;
    const nanoseconds release = start + stall.length;
    feed_until(start);
    const double before_ms = to_ms(*tracker.uncertainty(start));
    // The mapping of the device time at the stall's end, before and after the held samples.
    const nanoseconds probe_device = stream[next + static_cast<std::size_t>(to_ms(stall.length))].device;
    const nanoseconds probe_before = tracker.map(probe_device);
    const double silent_ms = to_ms(*tracker.uncertainty(start + stall.length / 2));
    feed_until(release + std::chrono::milliseconds(5));
    const nanoseconds probe_after = tracker.map(probe_device);
    feed_until(release + std::chrono::seconds(1));
    const double after_ms = to_ms(*tracker.uncertainty(release + std::chrono::seconds(1)));
    std::printf(
        "stall %.2f s: uncertainty %.4f ms before, %.4f ms halfway, %.4f ms 1 s after; burst moved the "
        "line %+.4f ms\n",
        to_ms(stall.length) / 1e3, before_ms, silent_ms, after_ms, to_ms(probe_after - probe_before));
    EXPECT_LT(before_ms, 0.05);
    EXPECT_GT(silent_ms, 0.9 * limits.max_drift * to_ms(stall.length / 2));
    EXPECT_GT(silent_ms, before_ms);
    EXPECT_LT(after_ms, 0.05);
    EXPECT_LE(std::abs(to_ms(probe_after - probe_before)), limits.max_drift * to_ms(stall.length) + 0.005);
  }
  feed_until(stream.back().observed + std::chrono::seconds(1));
  std::printf("delayed: %llu (true delay over the threshold: %zu..%zu)\n",
              static_cast<unsigned long long>(tracker.delayed()), clearly_delayed, maybe_delayed);
  EXPECT_GE(tracker.delayed(), clearly_delayed);
  EXPECT_LE(tracker.delayed(), maybe_delayed);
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
  EXPECT_EQ(tracker.delayed(), 0u);
}

// A device clock that leaps forward maps its samples earlier than they arrived, which no delay can
// explain: that is a new clock, not a late sample.
TEST(DriversClockTracker, RestartsWhenTheDeviceClockLeapsForward) {
  ClockTracker tracker(std::chrono::milliseconds(100), 10);
  const nanoseconds host0 = std::chrono::hours(5);
  for (int i = 0; i < 500; ++i)
    tracker.update(std::chrono::milliseconds(i), host0 + std::chrono::milliseconds(i));
  const nanoseconds host1 = host0 + std::chrono::milliseconds(500);
  const nanoseconds mapped = tracker.update(std::chrono::seconds(30), host1);
  EXPECT_EQ(tracker.resets(), 1u);
  EXPECT_EQ(mapped, host1);
  // A sample merely late by 3 s is no reset.
  tracker.update(std::chrono::seconds(30) + std::chrono::milliseconds(1), host1 + std::chrono::seconds(3));
  EXPECT_EQ(tracker.resets(), 1u);
  EXPECT_EQ(tracker.delayed(), 1u);
}

// The largest device time a stream frame may carry (2^63 ns, less than a microsecond), reached in one
// leap and seen by a read that returned a microsecond before the first one's time (reads return
// late): host - device no longer fits 64 bits, which was undefined behaviour (UBSan: signed
// overflow in to_point). It is a new clock like any other leap.
TEST(DriversClockTracker, ALeapToTheEndOfTheDeviceClocksRangeIsANewClock) {
  ClockTracker tracker(std::chrono::milliseconds(100), 10);
  const nanoseconds host0 = std::chrono::hours(1);
  tracker.update(nanoseconds(0), host0);
  const nanoseconds last_device = std::chrono::microseconds(9'223'372'036'854'775LL);
  const nanoseconds host1 = host0 - std::chrono::microseconds(1);
  const nanoseconds mapped = tracker.update(last_device, host1);
  EXPECT_EQ(tracker.resets(), 1u);
  EXPECT_EQ(mapped, host1);
  EXPECT_EQ(tracker.map(last_device), host1) << "the new clock starts at that sample";
}

TEST(DriversClockTracker, HasNoUncertaintyBeforeTheFirstSample) {
  ClockTracker tracker(std::chrono::milliseconds(100), 10);
  EXPECT_FALSE(tracker.uncertainty(std::chrono::hours(1)).has_value());
  tracker.update(std::chrono::seconds(1), std::chrono::hours(1));
  ASSERT_TRUE(tracker.uncertainty(std::chrono::hours(1)).has_value());
  EXPECT_EQ(*tracker.uncertainty(std::chrono::hours(1)), nanoseconds(0));
  // One second of silence at the default 200 ppm bound: 0.2 ms.
  EXPECT_EQ(*tracker.uncertainty(std::chrono::hours(1) + std::chrono::seconds(1)),
            std::chrono::microseconds(200));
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
  // What remains tracked is the smallest delay of the two threads' wake-ups, and how much of the raw
  // delay that removes depends on this machine's wake-ups: half on a loaded one, but an idle CI run
  // under ASan read 55 us against 105 us. So through the pty only "better than raw" is asserted; how
  // well the tracker follows the minimum delay is held on the synthetic stream above, where the
  // delays are known.
  EXPECT_LT(tracked.us(), raw.us()) << "tracked " << tracked.us() << " us, raw " << raw.us() << " us";
  const Status status = rig.status();
  ASSERT_TRUE(status.clock.uncertainty.has_value());
  EXPECT_GE(status.clock.uncertainty->count(), 0);
  // How well drift is learned is asserted on the synthetic stream above, where the delays are
  // known. Through a pty the estimate carries the machine's wake-up delays (a loaded CI run read
  // -140 ppm for a true -80), so here only the wiring is checked: status reports the tracker's
  // estimate in ppm, inside the tracker's 200 ppm bound and not the untouched zero.
  EXPECT_NE(status.clock.drift_ppm, 0.0);
  EXPECT_LE(std::abs(status.clock.drift_ppm), 200.0);
}

}  // namespace
}  // namespace fieldtrack::drivers::test
