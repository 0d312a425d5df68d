// Lower-envelope regression of host-minus-device time (see clock_tracker.hpp).
#include "clock_tracker.hpp"

#include <cmath>

namespace fieldtrack::drivers {

void ClockTracker::reset() {
  if (started_) ++resets_;
  started_ = false;
  minima_.clear();
  window_has_min_ = false;
  drift_ = 0.0;
  offset_ns_ = 0.0;
}

std::chrono::nanoseconds ClockTracker::map(std::chrono::nanoseconds device_time) const {
  const double d_s = std::chrono::duration<double>(device_time - base_device_).count();
  const double x = offset_ns_ + drift_ * 1e9 * d_s;
  return base_host_ + (device_time - base_device_) + std::chrono::nanoseconds(std::llround(x));
}

void ClockTracker::refit() {
  std::deque<Point> pts = minima_;
  if (window_has_min_) pts.push_back(window_min_);
  if (pts.size() < 3) {
    double lo = pts.front().x_ns;
    for (const Point& p : pts) lo = std::fmin(lo, p.x_ns);
    offset_ns_ = lo;
    drift_ = 0.0;
    return;
  }
  double sd = 0, sx = 0, sdd = 0, sdx = 0;
  for (const Point& p : pts) {
    sd += p.device_s;
    sx += p.x_ns;
    sdd += p.device_s * p.device_s;
    sdx += p.device_s * p.x_ns;
  }
  const double n = static_cast<double>(pts.size());
  const double den = n * sdd - sd * sd;
  const double slope = den > 0 ? (n * sdx - sd * sx) / den : 0.0;  // ns per s
  offset_ns_ = (sx - slope * sd) / n;
  drift_ = slope / 1e9;
}

std::chrono::nanoseconds ClockTracker::update(std::chrono::nanoseconds device_time,
                                              std::chrono::nanoseconds host_observed) {
  if (started_) {
    const auto predicted = map(device_time);
    const auto miss = host_observed - predicted;
    if (device_time < last_device_ || miss > std::chrono::seconds(1) || miss < -std::chrono::seconds(1))
      reset();
  }
  if (!started_) {
    started_ = true;
    base_device_ = device_time;
    base_host_ = host_observed;
    window_index_ = 0;
    window_min_ = {0.0, 0.0};
    window_has_min_ = true;
    offset_ns_ = 0.0;
    drift_ = 0.0;
  }
  last_device_ = device_time;
  const auto d_rel = device_time - base_device_;
  const Point p{std::chrono::duration<double>(d_rel).count(),
                static_cast<double>((host_observed - base_host_ - d_rel).count())};
  const std::int64_t index = d_rel / window_;
  if (index != window_index_) {
    if (window_has_min_) minima_.push_back(window_min_);
    while (static_cast<int>(minima_.size()) > max_windows_) minima_.pop_front();
    window_index_ = index;
    window_has_min_ = false;
  }
  if (!window_has_min_ || p.x_ns < window_min_.x_ns) {
    window_min_ = p;
    window_has_min_ = true;
    refit();
  } else if (minima_.empty()) {
    refit();
  }
  return map(device_time);
}

}  // namespace fieldtrack::drivers
