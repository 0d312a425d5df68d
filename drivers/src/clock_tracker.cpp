// The lower-envelope clock tracker: window minima, their lower convex hull, and the supporting line
// under it (see clock_tracker.hpp for the method and its guarantees).
#include "clock_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace fieldtrack::drivers {
namespace {

// Beyond the drift bound, how far earlier than its arrival a sample may map before its clock is
// taken for a new one: a forward leap of the device clock smaller than this goes unnoticed, and
// the hull absorbs it within its span.
constexpr double kLeapFloorNs = 10e6;

}  // namespace

ClockTracker::ClockTracker(std::chrono::nanoseconds window, int windows, Limits limits)
    : window_(window), max_windows_(static_cast<std::size_t>(std::max(windows, 2))), limits_(limits) {}

void ClockTracker::reset() {
  if (started_) ++resets_;
  started_ = false;
  minima_.clear();
  slope_ = 0.0;
  intercept_ns_ = 0.0;
}

void ClockTracker::start(std::chrono::nanoseconds device_time, std::chrono::nanoseconds host_observed) {
  started_ = true;
  base_device_ = device_time;
  base_host_ = host_observed;
  last_device_ = device_time;
  window_index_ = 0;
  window_min_ = {0.0, 0.0};
  minima_.clear();
  slope_ = 0.0;
  intercept_ns_ = 0.0;
  last_close_ = {0.0, 0.0};
  gap_ns_ = 0.0;
  gap_host_ = host_observed;
}

// x = host - device, exact in integers. Both differences fit 64 bits, but a device clock that leaps
// to the end of its range (d near 2^63 ns) seen by a read that returned late (host before its
// base) would overflow them combined; such a point is a new clock, whose x only needs its sign and
// size, so it is taken in double.
ClockTracker::Point ClockTracker::to_point(std::chrono::nanoseconds device_time,
                                           std::chrono::nanoseconds host_observed) const {
  const auto d = device_time - base_device_;
  const auto since_base = (host_observed - base_host_).count();
  const double d_ns = static_cast<double>(d.count());
  std::int64_t x_ns = 0;
  if (__builtin_sub_overflow(since_base, d.count(), &x_ns))
    return {d_ns, static_cast<double>(since_base) - d_ns};
  return {d_ns, static_cast<double>(x_ns)};
}

std::chrono::nanoseconds ClockTracker::map(std::chrono::nanoseconds device_time) const {
  const auto d = device_time - base_device_;
  return base_host_ + d + std::chrono::nanoseconds(std::llround(line_at(static_cast<double>(d.count()))));
}

std::optional<std::chrono::nanoseconds> ClockTracker::uncertainty(std::chrono::nanoseconds host_now) const {
  if (!started_) return std::nullopt;
  const double silent_ns =
      static_cast<double>(std::max(host_now - gap_host_, std::chrono::nanoseconds(0)).count());
  return std::chrono::nanoseconds(std::llround(gap_ns_ + limits_.max_drift * silent_ns));
}

bool ClockTracker::is_new_clock(std::chrono::nanoseconds device_time,
                                std::chrono::nanoseconds host_observed) const {
  if (device_time < last_device_) return true;
  const Point p = to_point(device_time, host_observed);
  const double since_last_ns = static_cast<double>((device_time - last_device_).count());
  const double allowed_ns = std::max(kLeapFloorNs, 2.0 * limits_.max_drift * since_last_ns);
  return p.x_ns - line_at(p.d_ns) < -allowed_ns;
}

// The slope of the lower hull's edge over the minima's mean device time: the line below every
// point with the least total distance to them (the minimum-delay estimate). Points are taken
// relative to the oldest so the cross products stay well inside double precision.
double ClockTracker::hull_slope() const {
  const Point o = minima_.front();
  std::vector<Point> hull;
  double mean_d = 0.0;
  for (const Point& m : minima_) {
    const Point p{m.d_ns - o.d_ns, m.x_ns - o.x_ns};
    mean_d += p.d_ns;
    while (hull.size() >= 2) {
      const Point& a = hull[hull.size() - 2];
      const Point& b = hull.back();
      if ((b.d_ns - a.d_ns) * (p.x_ns - a.x_ns) - (b.x_ns - a.x_ns) * (p.d_ns - a.d_ns) > 0) break;
      hull.pop_back();
    }
    hull.push_back(p);
  }
  mean_d /= static_cast<double>(minima_.size());
  std::size_t i = 0;
  while (i + 2 < hull.size() && hull[i + 1].d_ns < mean_d) ++i;
  const double slope = (hull[i + 1].x_ns - hull[i].x_ns) / (hull[i + 1].d_ns - hull[i].d_ns);
  return std::clamp(slope, -limits_.max_drift, limits_.max_drift);
}

void ClockTracker::close_window(double d_now_ns) {
  minima_.push_back(window_min_);
  while (minima_.size() > max_windows_) minima_.pop_front();
  const double slope = minima_.size() >= 2 ? hull_slope() : slope_;
  double intercept = std::numeric_limits<double>::infinity();
  for (const Point& m : minima_) intercept = std::min(intercept, m.x_ns - slope * m.d_ns);
  // However the hull moved (old windows leaving it, a new slope), the line rises no faster than
  // the drift bound allows.
  const double cap = last_close_.x_ns + limits_.max_drift * (d_now_ns - last_close_.d_ns);
  if (slope * d_now_ns + intercept > cap) intercept = cap - slope * d_now_ns;
  slope_ = slope;
  intercept_ns_ = intercept;
  last_close_ = {d_now_ns, line_at(d_now_ns)};
}

std::chrono::nanoseconds ClockTracker::update(std::chrono::nanoseconds device_time,
                                              std::chrono::nanoseconds host_observed) {
  if (started_ && is_new_clock(device_time, host_observed)) reset();
  if (!started_) {
    start(device_time, host_observed);
    return host_observed;
  }
  last_device_ = device_time;
  const Point p = to_point(device_time, host_observed);
  const std::int64_t index = (device_time - base_device_) / window_;
  if (index != window_index_) {
    close_window(p.d_ns);
    window_index_ = index;
    window_min_ = p;
  } else if (p.x_ns < window_min_.x_ns) {
    window_min_ = p;
  }
  const double gap_ns = p.x_ns - line_at(p.d_ns);
  if (gap_ns > static_cast<double>(limits_.delayed_threshold.count())) ++delayed_;
  intercept_ns_ = std::min(intercept_ns_, p.x_ns - slope_ * p.d_ns);
  const double silent_ns =
      static_cast<double>(std::max(host_observed - gap_host_, std::chrono::nanoseconds(0)).count());
  gap_ns_ = std::min(gap_ns_ + limits_.max_drift * silent_ns, std::max(gap_ns, 0.0));
  gap_host_ = host_observed;
  return map(device_time);
}

}  // namespace fieldtrack::drivers
