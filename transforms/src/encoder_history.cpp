// Interpolation of turntable angles in a time-stamped ring of encoder samples.
#include "fieldtrack/transforms/encoder_history.hpp"

#include <algorithm>
#include <cmath>

#include "fieldtrack/transforms/angles.hpp"

namespace fieldtrack::transforms {

namespace {

// a + f * (b - a), the azimuth along the shorter way round.
AzEl lerp(const AzEl& a, const AzEl& b, double f) {
  return {wrap_pi(a.azimuth_rad + f * wrap_pi(b.azimuth_rad - a.azimuth_rad)),
          a.elevation_rad + f * (b.elevation_rad - a.elevation_rad)};
}

// A lookup answered by one sample's angles.
HistoryLookup one(const AzEl& angles, HistoryStatus status, std::chrono::nanoseconds age) {
  HistoryLookup out;
  out.angles = angles;
  out.status = status;
  out.age = age;
  return out;
}

// The lookup between samples a (earlier) and b at instant t.
HistoryLookup between(const TimedAngles& a, const TimedAngles& b, UnixTime t, HistoryStatus status,
                      std::chrono::nanoseconds age) {
  const double span_s = std::chrono::duration<double>(b.time - a.time).count();
  const double f = std::chrono::duration<double>(t - a.time).count() / span_s;
  HistoryLookup out = one(lerp(a.angles, b.angles, f), status, age);
  out.span = b.time - a.time;
  out.fraction = f;
  out.rate = {wrap_pi(b.angles.azimuth_rad - a.angles.azimuth_rad) / span_s,
              (b.angles.elevation_rad - a.angles.elevation_rad) / span_s};
  return out;
}

// |d rate / dt| per axis over three consecutive samples.
AzEl acceleration_of(const TimedAngles& a, const TimedAngles& b, const TimedAngles& c) {
  const double ab = std::chrono::duration<double>(b.time - a.time).count();
  const double bc = std::chrono::duration<double>(c.time - b.time).count();
  const double mid = (ab + bc) / 2.0;
  return {std::abs(wrap_pi(c.angles.azimuth_rad - b.angles.azimuth_rad) / bc -
                   wrap_pi(b.angles.azimuth_rad - a.angles.azimuth_rad) / ab) /
              mid,
          std::abs((c.angles.elevation_rad - b.angles.elevation_rad) / bc -
                   (b.angles.elevation_rad - a.angles.elevation_rad) / ab) /
              mid};
}

}  // namespace

// The acceleration the neighbours of samples i-1 and i show (HistoryLookup::acceleration).
AzEl EncoderHistory::acceleration_around(std::size_t i, const HistoryLimits& limits) const {
  AzEl out;
  const auto close = [&](std::size_t a, std::size_t b) {
    return sample(b).time - sample(a).time <= limits.max_gap;
  };
  const auto take = [&](std::size_t first) {
    if (!close(first, first + 1) || !close(first + 1, first + 2)) return;
    const AzEl a = acceleration_of(sample(first), sample(first + 1), sample(first + 2));
    out.azimuth_rad = std::max(out.azimuth_rad, a.azimuth_rad);
    out.elevation_rad = std::max(out.elevation_rad, a.elevation_rad);
  };
  if (i >= 2) take(i - 2);
  if (i + 1 < size_) take(i - 1);
  return out;
}

EncoderHistory::EncoderHistory(std::size_t capacity) : ring_(std::max<std::size_t>(capacity, 2)) {}

bool EncoderHistory::push(const TimedAngles& s) {
  if (size_ > 0 && s.time <= newest().time) return false;
  if (size_ < ring_.size()) {
    ring_[(head_ + size_) % ring_.size()] = s;
    ++size_;
  } else {
    ring_[head_] = s;
    head_ = (head_ + 1) % ring_.size();
  }
  return true;
}

HistoryLookup EncoderHistory::at(UnixTime t, const HistoryLimits& limits) const {
  if (size_ == 0) return {};
  const TimedAngles& last = newest();
  if (t >= last.time) {
    const auto age = t - last.time;
    const bool stale = age > limits.max_extrapolation;
    const HistoryStatus held = stale              ? HistoryStatus::stale
                               : age.count() == 0 ? HistoryStatus::interpolated
                                                  : HistoryStatus::extrapolated;
    if (size_ < 2) return one(last.angles, held, age);
    const TimedAngles& prev = sample(size_ - 2);
    if (last.time - prev.time > limits.max_gap) return one(last.angles, held, age);
    // Past the newest sample: extrapolated along the last two. Held at the newest when stale or
    // exactly on it; the span and rate still say how fast the angles were changing.
    HistoryLookup out = between(prev, last, t, HistoryStatus::extrapolated, age);
    out.acceleration = acceleration_around(size_ - 1, limits);
    if (held != HistoryStatus::extrapolated) {
      out.angles = last.angles;
      out.status = held;
    }
    return out;
  }
  if (t < oldest().time) return one(oldest().angles, HistoryStatus::too_old, std::chrono::nanoseconds(0));

  // Binary search for the first sample newer than t; it exists because t < newest.
  std::size_t lo = 0, hi = size_ - 1;
  while (lo < hi) {
    const std::size_t mid = lo + (hi - lo) / 2;
    if (sample(mid).time <= t) {
      lo = mid + 1;
    } else {
      hi = mid;
    }
  }
  const TimedAngles& after = sample(lo);
  const TimedAngles& before = sample(lo - 1);
  const auto age = t - before.time;
  const HistoryStatus status =
      after.time - before.time > limits.max_gap ? HistoryStatus::gap : HistoryStatus::interpolated;
  HistoryLookup out = between(before, after, t, status, age);
  out.acceleration = acceleration_around(lo, limits);
  return out;
}

}  // namespace fieldtrack::transforms
