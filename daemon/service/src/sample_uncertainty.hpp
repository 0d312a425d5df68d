// How far each encoder sample's time stamp may be off, kept beside the encoder history: the live
// path asks for the uncertainty of the samples a POSE's angles come from (the two around its t_ns),
// not for the newest one's, because a POSE is usually a vision latency older than the newest
// sample. A fixed-capacity ring, like the history, so nothing allocates on the live path.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <vector>

#include "fieldtrack/transforms/unix_time.hpp"

namespace fieldtrack::daemon {

class SampleUncertainty {
 public:
  explicit SampleUncertainty(std::size_t capacity) : ring_(std::max<std::size_t>(capacity, 2)) {}

  /// \brief The sample at \p time (newer than every earlier one) may be off by \p uncertainty.
  void push(transforms::UnixTime time, std::chrono::nanoseconds uncertainty) {
    if (size_ < ring_.size()) {
      ring_[(head_ + size_++) % ring_.size()] = {time, uncertainty};
    } else {
      ring_[head_] = {time, uncertainty};
      head_ = (head_ + 1) % ring_.size();
    }
  }

  /// \brief The larger uncertainty of the newest sample at or before \p t and the one after it
  /// (the pair an interpolation at \p t uses); past the newest, the newest's; zero when empty.
  std::chrono::nanoseconds at(transforms::UnixTime t) const {
    if (size_ == 0) return std::chrono::nanoseconds{0};
    std::size_t lo = 0;  // first index whose time is after t
    std::size_t hi = size_;
    while (lo < hi) {
      const std::size_t mid = (lo + hi) / 2;
      if (entry(mid).time <= t) {
        lo = mid + 1;
      } else {
        hi = mid;
      }
    }
    if (lo == size_) return entry(size_ - 1).uncertainty;
    if (lo == 0) return entry(0).uncertainty;
    return std::max(entry(lo - 1).uncertainty, entry(lo).uncertainty);
  }

  void clear() { size_ = 0; }

 private:
  struct Entry {
    transforms::UnixTime time{};
    std::chrono::nanoseconds uncertainty{0};
  };
  const Entry& entry(std::size_t i) const { return ring_[(head_ + i) % ring_.size()]; }

  std::vector<Entry> ring_;
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

}  // namespace fieldtrack::daemon
