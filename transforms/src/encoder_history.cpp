// Interpolation of turntable angles in a time-stamped ring of encoder samples.
#include "fieldtrack/transforms/encoder_history.hpp"

#include <algorithm>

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

}  // namespace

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
  return between(before, after, t, status, age);
}

}  // namespace fieldtrack::transforms
