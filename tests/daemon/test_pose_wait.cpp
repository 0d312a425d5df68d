// live.max_wait_ms: a POSE newer than the newest sample waits for the sample after it, at most
// max_wait, and POSEs leave in the order they came; everything that waits is counted.
#include <gtest/gtest.h>

#include "pose_wait.hpp"

namespace fieldtrack::daemon {
namespace {

using namespace std::chrono_literals;
using Clock = PoseWait::Clock;

constexpr std::int64_t kT0 = 1'765'620'000'000'000'000;

transforms::UnixTime at_ms(std::int64_t ms) {
  return transforms::UnixTime(std::chrono::nanoseconds(kT0 + ms * 1'000'000));
}

PoseMessage pose_at_ms(std::uint64_t seq, std::int64_t ms) {
  PoseMessage p;
  p.target = "A1";
  p.seq = seq;
  p.t_ns = kT0 + ms * 1'000'000;
  return p;
}

std::vector<std::uint64_t> seqs(const std::vector<PoseMessage>& poses) {
  std::vector<std::uint64_t> out;
  for (const auto& p : poses) out.push_back(p.seq);
  return out;
}

TEST(PoseWait, ZeroNeverWaits) {
  PoseWait wait(0ms);
  const Clock::time_point now{};
  EXPECT_EQ(seqs(wait.arrive(pose_at_ms(1, 50), at_ms(10), now)), std::vector<std::uint64_t>{1});
  EXPECT_EQ(wait.waiting(), 0u);
  EXPECT_EQ(wait.counters().waited, 0u);
}

TEST(PoseWait, APoseNewerThanTheNewestSampleWaitsForTheNext) {
  PoseWait wait(20ms);
  const Clock::time_point now{};
  // Older than the newest sample: interpolated at once.
  EXPECT_EQ(seqs(wait.arrive(pose_at_ms(1, 5), at_ms(10), now)), std::vector<std::uint64_t>{1});
  // Newer: waits, and so does the one behind it, although its own sample is there.
  EXPECT_TRUE(wait.arrive(pose_at_ms(2, 12), at_ms(10), now).empty());
  EXPECT_TRUE(wait.arrive(pose_at_ms(3, 9), at_ms(10), now + 1ms).empty());
  EXPECT_EQ(wait.next_deadline(), now + 20ms);
  EXPECT_TRUE(wait.sample(at_ms(11)).empty());  // not yet past 12 ms
  EXPECT_EQ(seqs(wait.sample(at_ms(13))), (std::vector<std::uint64_t>{2, 3}));
  EXPECT_EQ(wait.waiting(), 0u);
  EXPECT_EQ(wait.counters().waited, 2u);
  EXPECT_EQ(wait.counters().expired, 0u);
}

TEST(PoseWait, AWaitRunsOutAtMaxWait) {
  PoseWait wait(20ms);
  const Clock::time_point now{};
  EXPECT_TRUE(wait.arrive(pose_at_ms(1, 30), at_ms(10), now).empty());
  EXPECT_TRUE(wait.arrive(pose_at_ms(2, 31), std::nullopt, now + 5ms).empty());
  EXPECT_TRUE(wait.expire(now + 19ms).empty());
  EXPECT_EQ(seqs(wait.expire(now + 20ms)), std::vector<std::uint64_t>{1});
  EXPECT_EQ(wait.next_deadline(), now + 25ms);
  EXPECT_EQ(seqs(wait.expire(now + 30ms)), std::vector<std::uint64_t>{2});
  EXPECT_FALSE(wait.next_deadline());
  EXPECT_EQ(wait.counters().waited, 2u);
  EXPECT_EQ(wait.counters().expired, 2u);
}

TEST(PoseWait, TheQueueIsBounded) {
  PoseWait wait(1s);
  const Clock::time_point now{};
  for (std::uint64_t i = 0; i < PoseWait::kMaxWaiting; ++i)
    EXPECT_TRUE(wait.arrive(pose_at_ms(i, 100), at_ms(10), now).empty());
  EXPECT_EQ(seqs(wait.arrive(pose_at_ms(9999, 100), at_ms(10), now)), std::vector<std::uint64_t>{0});
  EXPECT_EQ(wait.waiting(), PoseWait::kMaxWaiting);
  EXPECT_EQ(wait.counters().expired, 1u);
}

}  // namespace
}  // namespace fieldtrack::daemon
