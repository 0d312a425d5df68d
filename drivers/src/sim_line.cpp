// Paced writes to the pty master (see sim_line.hpp).
#include "sim_line.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>

namespace fieldtrack::drivers::sim {

void LineOutput::clear() {
  writes_.clear();
  partial_.clear();
  hold_until_ = {};
  burst_ = backlog_ = false;
}

std::optional<SteadyTime> LineOutput::next_due() const {
  if (writes_.empty()) return std::nullopt;
  return std::max(writes_.front().due, hold_until_);
}

void LineOutput::flush(int fd, SteadyTime now, SimulatorStats& stats) {
  backlog_ = false;
  if (now < hold_until_) return;
  std::stable_sort(writes_.begin(), writes_.end(),
                   [](const Write& a, const Write& b) { return a.due < b.due; });
  for (;;) {
    bool fresh = false;
    if (partial_.empty()) {
      if (writes_.empty() || writes_.front().due > now) {
        burst_ = false;  // the backlog is out: back to a line that drops what a full pty refuses
        return;
      }
      partial_ = std::move(writes_.front().bytes);
      writes_.pop_front();
      fresh = true;
    }
    const ssize_t n = ::write(fd, partial_.data(), partial_.size());
    if (n < 0 && burst_ && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      backlog_ = true;
      return;
    }
    if (n < 0) {
      if (fresh || (errno != EAGAIN && errno != EWOULDBLOCK)) {
        partial_.clear();
        ++stats.dropped_frames;
      }
      while (!writes_.empty() && writes_.front().due <= now) {
        writes_.pop_front();
        ++stats.dropped_frames;
      }
      return;
    }
    partial_.erase(partial_.begin(), partial_.begin() + n);
  }
}

}  // namespace fieldtrack::drivers::sim
