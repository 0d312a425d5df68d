// The bounded wait of live.max_wait_ms: a POSE newer than the newest encoder sample waits up to
// that long for the sample after it, so that its angles are interpolated, not extrapolated (tf2's
// MessageFilter does the same). POSEs leave in the order they came: one behind a waiting POSE
// waits with it. Pure logic: the daemon feeds it samples and a timer, and converts what leaves.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

#include "fieldtrack/protocol/messages.hpp"
#include "fieldtrack/transforms/unix_time.hpp"

namespace fieldtrack::daemon {

struct PoseWaitCounters {
  std::uint64_t waited = 0;   ///< POSEs that waited for a sample (and then left interpolated or not)
  std::uint64_t expired = 0;  ///< of those, the ones whose wait ran out before the sample came
};

class PoseWait {
 public:
  using Clock = std::chrono::steady_clock;
  /// At most this many POSEs wait at once; one more sends the oldest on without its sample.
  static constexpr std::size_t kMaxWaiting = 4096;

  explicit PoseWait(std::chrono::nanoseconds max_wait) : max_wait_(max_wait) {}

  /// \brief A POSE arrived at \p now while the newest sample is at \p newest (nullopt: none yet).
  /// Returns the POSEs to convert now, in order: \p pose itself unless it has to wait.
  std::vector<PoseMessage> arrive(const PoseMessage& pose, std::optional<transforms::UnixTime> newest,
                                  Clock::time_point now) {
    std::vector<PoseMessage> out;
    const bool newer = !newest || pose.t_ns > newest->time_since_epoch().count();
    if (max_wait_.count() <= 0 || (waiting_.empty() && !newer)) {
      out.push_back(pose);
      return out;
    }
    ++counters_.waited;
    waiting_.push_back({pose, now + max_wait_});
    if (waiting_.size() > kMaxWaiting) {
      out.push_back(waiting_.front().pose);
      waiting_.pop_front();
      ++counters_.expired;
    }
    return out;
  }

  /// \brief A sample at \p newest arrived: the waiting POSEs it has caught up with leave.
  std::vector<PoseMessage> sample(transforms::UnixTime newest) {
    std::vector<PoseMessage> out;
    while (!waiting_.empty() && waiting_.front().pose.t_ns <= newest.time_since_epoch().count()) {
      out.push_back(waiting_.front().pose);
      waiting_.pop_front();
    }
    return out;
  }

  /// \brief The waits that have run out by \p now leave, samples or not.
  std::vector<PoseMessage> expire(Clock::time_point now) {
    std::vector<PoseMessage> out;
    while (!waiting_.empty() && waiting_.front().deadline <= now) {
      out.push_back(waiting_.front().pose);
      waiting_.pop_front();
      ++counters_.expired;
    }
    return out;
  }

  /// \brief When the oldest wait runs out; nullopt when nothing waits.
  std::optional<Clock::time_point> next_deadline() const {
    if (waiting_.empty()) return std::nullopt;
    return waiting_.front().deadline;
  }
  std::size_t waiting() const { return waiting_.size(); }
  const PoseWaitCounters& counters() const { return counters_; }

 private:
  struct Waiting {
    PoseMessage pose;
    Clock::time_point deadline;
  };
  std::chrono::nanoseconds max_wait_;
  std::deque<Waiting> waiting_;
  PoseWaitCounters counters_;
};

}  // namespace fieldtrack::daemon
