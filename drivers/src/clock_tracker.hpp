// Tracks a device clock against the host clock (offset and drift) from frames that carry a device
// time stamp, so sample times do not inherit the host's read jitter.
//
// Each frame gives x = host_receive - device_time, where host_receive is already corrected for
// transmission time and fixed latency. Read delays only ever add to x, so the truth lies along the
// lower envelope: per window of device time keep the minimum of x, and fit a line (offset + drift *
// device time) through the last N minima by least squares. Until two windows exist, the running
// minimum is used. A jump of more than a second (device reset) restarts the tracker.
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>

namespace fieldtrack::drivers {

class ClockTracker {
 public:
  ClockTracker(std::chrono::nanoseconds window, int windows) : window_(window), max_windows_(windows) {}

  /// \brief Feeds one observation; returns the host time (same clock as \p host_observed) mapped
  /// from \p device_time.
  std::chrono::nanoseconds update(std::chrono::nanoseconds device_time,
                                  std::chrono::nanoseconds host_observed);
  /// \brief Host time for a device time under the current fit (no update).
  std::chrono::nanoseconds map(std::chrono::nanoseconds device_time) const;
  void reset();
  std::uint64_t resets() const { return resets_; }
  /// \brief Current drift estimate, host seconds per device second minus one.
  double drift() const { return drift_; }

 private:
  struct Point {
    double device_s;  // relative to base_device_
    double x_ns;      // host - device, relative to base
  };
  void refit();

  std::chrono::nanoseconds window_;
  int max_windows_;
  bool started_ = false;
  std::chrono::nanoseconds base_device_{0};
  std::chrono::nanoseconds base_host_{0};
  std::int64_t window_index_ = 0;
  Point window_min_{0, 0};
  bool window_has_min_ = false;
  std::deque<Point> minima_;
  double offset_ns_ = 0.0;  // x at device_s = 0
  double drift_ = 0.0;      // ns of x per s of device time, /1e9
  std::chrono::nanoseconds last_device_{0};
  std::uint64_t resets_ = 0;
};

}  // namespace fieldtrack::drivers
