// live.max_wait_ms through fieldtrackd: POSEs stamped at the moment they are sent are newer than any
// encoder sample the daemon has; converted at once they are extrapolated, but allowed to wait for
// the next sample (a millisecond away at 1 kHz) they are interpolated, and the wait is counted.
#include "fixture.hpp"

namespace fieldtrack::integration {
namespace {

struct Outcome {
  std::size_t tracks = 0;
  std::size_t ok = 0;
  std::size_t extrapolated = 0;
  std::uint64_t waited = 0;
  std::uint64_t wait_expired = 0;
};

class PoseWaitTest : public FieldtrackdTest {
 protected:
  Outcome measure(double max_wait_ms) {
    start_daemon({{"live", {{"max_wait_ms", max_wait_ms}}}});
    // Calibrated, so that a TRACK's status tells interpolated (`ok`) from extrapolated. The store
    // keeps it for the second run.
    if (control_->result("status")["calibration"].is_null()) calibrate(marks());
    for (int i = 1; i <= 100; ++i) {
      send_pose(static_cast<std::uint64_t>(i), {0, 500, 20}, 0ms);
      std::this_thread::sleep_for(10ms);
    }
    Outcome o;
    for (const auto& t : receiver_->drain()) {
      ++o.tracks;
      const std::string status = t["status"].get<std::string>();
      o.ok += status == "ok";
      o.extrapolated += status == "extrapolated";
    }
    const Json tracks = control_->result("status")["tracks"];
    o.waited = tracks["waited"].get<std::uint64_t>();
    o.wait_expired = tracks["wait_expired"].get<std::uint64_t>();
    std::printf("max_wait_ms %.0f: %zu tracks, %zu ok, %zu extrapolated; %llu waited, %llu waits ran out\n",
                max_wait_ms, o.tracks, o.ok, o.extrapolated, static_cast<unsigned long long>(o.waited),
                static_cast<unsigned long long>(o.wait_expired));
    stop_daemon();
    return o;
  }
};

TEST_F(PoseWaitTest, APoseNewerThanEverySampleWaitsForTheNextAndIsInterpolated) {
  start_simulator(1.0);
  const Outcome at_once = measure(0);
  const Outcome waiting = measure(20);
  ASSERT_EQ(at_once.tracks, 100u);
  ASSERT_EQ(waiting.tracks, 100u);
  EXPECT_EQ(at_once.waited, 0u);
  EXPECT_GE(at_once.extrapolated, 50u) << "a POSE of now is past the newest sample";
  // A sample comes every millisecond; a loaded machine may hold one past the 20 ms wait.
  EXPECT_GE(waiting.waited, 90u);
  EXPECT_GE(waiting.ok, 90u);
  EXPECT_LE(waiting.wait_expired, 10u);
}

}  // namespace
}  // namespace fieldtrack::integration
