// Bad bytes and vanishing devices: injected corruption, garbage and split frames must be counted
// exactly and never delivered; 200 unplug/replug cycles must leave no descriptor behind and
// samples must resume within a second each time.
#include <dirent.h>
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include <ostream>

#include "rig.hpp"

namespace fieldtrack::drivers::test {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

int open_fd_count() {
  int n = 0;
  DIR* d = ::opendir("/proc/self/fd");
  if (d == nullptr) return -1;
  while (const dirent* e = ::readdir(d)) {
    if (e->d_name[0] != '.') ++n;
  }
  ::closedir(d);
  return n - 1;  // the directory stream itself
}

struct FaultCase {
  Protocol protocol;
  std::uint32_t baud;
  std::uint64_t frames;  // faulty-phase frames to send
};
void PrintTo(const FaultCase& c, std::ostream* os) {
  *os << to_string(c.protocol) << " at " << c.baud;
}

class Corruption : public ::testing::TestWithParam<FaultCase> {};

TEST_P(Corruption, CountersMatchInjectionsAndNoBadSampleIsDelivered) {
  const FaultCase c = GetParam();
  SimulatorConfig sc;
  sc.protocol = c.protocol;
  sc.baud = c.baud;
  sc.initial = {-40.0 * kDeg, 8.0 * kDeg};
  sc.azimuth = {-1, 12.0};
  sc.seed = 99;
  Simulator sim(sc);
  DriverRig rig(config_for(sim, c.protocol, c.baud));
  ASSERT_TRUE(rig.wait_samples(20, 3s));
  const Counters before = rig.status().counters;
  const SimulatorStats sim_before = sim.stats();
  EXPECT_EQ(before.checksum_errors + before.framing_errors, 0u);

  sim.set_fault_rates({0.01, 0.01, 0.01});
  ASSERT_TRUE(DriverRig::wait_until(
      [&] { return sim.stats().frames_sent - sim_before.frames_sent >= c.frames; }, 20s));
  sim.set_fault_rates({});
  // Let every byte already written reach the driver: wait until one more clean sample arrives
  // after the counters stop moving.
  std::this_thread::sleep_for(150ms);
  const std::size_t n_now = rig.sample_count();
  ASSERT_TRUE(rig.wait_samples(n_now + 2, 2s));
  const Counters after = rig.status().counters;
  const SimulatorStats sim_after = sim.stats();

  const std::uint64_t corrupted = sim_after.corrupted_frames - sim_before.corrupted_frames;
  const std::uint64_t garbage = sim_after.garbage_bytes - sim_before.garbage_bytes;
  const std::uint64_t split = sim_after.split_frames - sim_before.split_frames;
  ASSERT_GT(corrupted, 3u);
  ASSERT_GT(garbage, 10u);
  ASSERT_GT(split, 3u);
  const std::uint64_t checksum = after.checksum_errors - before.checksum_errors;
  const std::uint64_t framing = after.framing_errors - before.framing_errors;
  const std::uint64_t skipped = after.bytes_skipped - before.bytes_skipped;
  switch (c.protocol) {
    case Protocol::kPelcoD:
      EXPECT_EQ(checksum, corrupted);
      EXPECT_EQ(framing, 0u);
      EXPECT_EQ(skipped, garbage + 7 * corrupted);
      EXPECT_EQ(after.timeouts - before.timeouts, 0u);  // a corrupted reply is asked again at once
      break;
    case Protocol::kFlirPtu:  // no checksum: a garbled number is a framing error
      EXPECT_EQ(checksum, 0u);
      EXPECT_EQ(framing, corrupted);
      EXPECT_EQ(skipped, garbage);
      EXPECT_EQ(after.timeouts - before.timeouts, 0u);
      break;
    case Protocol::kStream:
      EXPECT_EQ(checksum, corrupted);
      EXPECT_EQ(framing, 0u);
      EXPECT_EQ(skipped, garbage + 29 * corrupted);
      EXPECT_EQ(after.frames_lost - before.frames_lost, corrupted);
      break;
  }

  // Not one corrupted sample: at rest every delivered sample lies within noise of the truth.
  const auto samples = rig.samples();
  std::set<std::uint32_t> sequences;
  for (const Sample& s : samples) {
    const auto truth = sim.true_angles(s.host_time);
    ASSERT_LT(std::abs(az_error_arcsec(s.angles.azimuth_rad, truth.azimuth_rad)), 150.0);
    ASSERT_LT(std::abs(el_error_arcsec(s.angles.elevation_rad, truth.elevation_rad)), 150.0);
    if (s.sequence) {
      EXPECT_TRUE(sequences.insert(*s.sequence).second) << "sequence delivered twice";
      const auto latched = sim.latch_time(*s.sequence);
      ASSERT_TRUE(latched.has_value());
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Drivers, Corruption,
                         ::testing::Values(FaultCase{Protocol::kPelcoD, 115200, 1500},
                                           FaultCase{Protocol::kFlirPtu, 115200, 1500},
                                           FaultCase{Protocol::kStream, 921600, 3000}),
                         [](const auto& param_info) {
                           std::string n(to_string(param_info.param.protocol));
                           std::erase(n, '-');
                           return n;
                         });

struct PlugCase {
  Protocol protocol;
  std::uint32_t baud;
  int cycles;
};
void PrintTo(const PlugCase& c, std::ostream* os) {
  *os << to_string(c.protocol) << ", " << c.cycles << " cycles";
}

class Unplug : public ::testing::TestWithParam<PlugCase> {};

TEST_P(Unplug, ReplugCyclesResumeWithoutLeaks) {
  const PlugCase c = GetParam();
  SimulatorConfig sc;
  sc.protocol = c.protocol;
  sc.baud = c.baud;
  Simulator sim(sc);
  DriverRig rig(config_for(sim, c.protocol, c.baud));
  ASSERT_TRUE(rig.wait_samples(5, 3s));
  const int fds_before = open_fd_count();
  std::chrono::nanoseconds worst{0};
  for (int i = 0; i < c.cycles; ++i) {
    sim.unplug();
    ASSERT_TRUE(DriverRig::wait_until([&] { return !rig.status().connected; }, 1s)) << "cycle " << i;
    sim.replug();
    const std::size_t n = rig.sample_count();
    const auto replugged = std::chrono::steady_clock::now();
    ASSERT_TRUE(rig.wait_samples(n + 1, 1s)) << "no samples within 1 s of replug " << i;
    worst = std::max<std::chrono::nanoseconds>(worst, std::chrono::steady_clock::now() - replugged);
  }
  const Status st = rig.status();
  EXPECT_TRUE(st.connected);
  EXPECT_EQ(st.counters.reconnects, static_cast<std::uint64_t>(c.cycles));
  EXPECT_EQ(st.last_error, "") << "the link is back: the reason it went down is history (and in the log)";
  EXPECT_EQ(open_fd_count(), fds_before);
  EXPECT_LT(worst, 1s);
  const auto states = rig.states();
  EXPECT_EQ(std::count(states.begin(), states.end(), LinkState::kDisconnected), c.cycles);
}

INSTANTIATE_TEST_SUITE_P(Drivers, Unplug,
                         ::testing::Values(PlugCase{Protocol::kStream, 921600, 200},
                                           PlugCase{Protocol::kPelcoD, 115200, 10},
                                           PlugCase{Protocol::kFlirPtu, 115200, 10}),
                         [](const auto& param_info) {
                           std::string n(to_string(param_info.param.protocol));
                           std::erase(n, '-');
                           return n;
                         });

// Nothing listens while unplugged: the driver retries on its backoff, counts failed opens, keeps
// its state "disconnected" and delivers nothing.
TEST(DriversUnplug, StaysDisconnectedAndRetriesWhileGone) {
  SimulatorConfig sc;
  Simulator sim(sc);
  DriverRig rig(config_for(sim, Protocol::kStream, 921600));
  ASSERT_TRUE(rig.wait_samples(5, 3s));
  sim.unplug();
  ASSERT_TRUE(DriverRig::wait_until([&] { return !rig.status().connected; }, 1s));
  std::this_thread::sleep_for(20ms);
  const std::size_t n = rig.sample_count();
  std::this_thread::sleep_for(1050ms);  // the rate is measured over the last second
  const Status st = rig.status();
  EXPECT_EQ(rig.sample_count(), n);
  EXPECT_EQ(st.state, LinkState::kDisconnected);
  EXPECT_GE(st.counters.open_failures, 40u);  // 2, 4, 8, 16, 20, 20 ... ms over a second
  // The link is gone from the file system while unplugged; libserial alone would call that "Bad
  // file descriptor".
  EXPECT_EQ(st.last_error, "open " + sim.path() + ": No such file or directory");
  EXPECT_DOUBLE_EQ(st.sample_rate_hz, 0.0);
  sim.replug();
  EXPECT_TRUE(rig.wait_samples(n + 1, 1s));
  EXPECT_EQ(rig.status().last_error, "");
}

}  // namespace
}  // namespace fieldtrack::drivers::test
