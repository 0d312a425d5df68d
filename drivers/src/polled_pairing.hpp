// Polled heads answer pan and tilt in separate replies, tens of milliseconds apart at low baud, so
// a sample needs the other axis at the same instant. Queries alternate (P T P T ...); when a reading
// arrives, the previous reading of the other axis lies between the last two readings of this axis,
// and this axis is interpolated to that instant. Each reply thus yields one sample, one reply late,
// with no extrapolation. Pan interpolates on the circle (period 360 deg). A sample's time may be
// off by as much as the worst of the three readings it comes from.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "session.hpp"

namespace fieldtrack::drivers {

class PolledPairing {
 public:
  enum class Axis { kPan, kTilt };

  explicit PolledPairing(std::chrono::nanoseconds max_gap) : max_gap_(max_gap) {}

  /// \brief Adds one reading latched at \p t, give or take \p uncertainty; returns a sample if one
  /// is now bracketed.
  std::optional<RawSample> push(Axis axis, SteadyTime t, SteadyTime received, double deg,
                                std::chrono::nanoseconds uncertainty = std::chrono::nanoseconds{0}) {
    Reading& mine = axis == Axis::kPan ? pan_ : tilt_;
    const Reading& other = axis == Axis::kPan ? tilt_ : pan_;
    const Reading previous = mine;
    mine = {t, received, deg, uncertainty, true};
    if (!previous.valid || !other.valid) return std::nullopt;
    if (!(previous.t < other.t && other.t <= t) || t - previous.t > max_gap_) return std::nullopt;
    const double f = std::chrono::duration<double>(other.t - previous.t).count() /
                     std::chrono::duration<double>(t - previous.t).count();
    double delta = deg - previous.deg;
    if (axis == Axis::kPan) delta = std::remainder(delta, 360.0);
    const double interpolated = previous.deg + f * delta;
    RawSample s;
    s.azimuth_deg = axis == Axis::kPan ? interpolated : other.deg;
    s.elevation_deg = axis == Axis::kPan ? other.deg : interpolated;
    s.latched = other.t;
    s.received = other.received;
    s.time_uncertainty = std::max({previous.uncertainty, other.uncertainty, uncertainty});
    return s;
  }
  void reset() { pan_ = tilt_ = {}; }

 private:
  struct Reading {
    SteadyTime t{};
    SteadyTime received{};
    double deg = 0.0;
    std::chrono::nanoseconds uncertainty{0};
    bool valid = false;
  };
  std::chrono::nanoseconds max_gap_;
  Reading pan_;
  Reading tilt_;
};

}  // namespace fieldtrack::drivers
