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

double fraction(UnixTime from, UnixTime to, UnixTime t) {
  return std::chrono::duration<double>(t - from).count() / std::chrono::duration<double>(to - from).count();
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
    if (age > limits.max_extrapolation) return {last.angles, HistoryStatus::stale, age};
    if (size_ < 2 || age.count() == 0) {
      return {last.angles, age.count() == 0 ? HistoryStatus::interpolated : HistoryStatus::extrapolated, age};
    }
    const TimedAngles& prev = sample(size_ - 2);
    if (last.time - prev.time > limits.max_gap) return {last.angles, HistoryStatus::extrapolated, age};
    return {lerp(prev.angles, last.angles, fraction(prev.time, last.time, t)), HistoryStatus::extrapolated,
            age};
  }
  if (t < oldest().time) return {oldest().angles, HistoryStatus::too_old, std::chrono::nanoseconds(0)};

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
  return {lerp(before.angles, after.angles, fraction(before.time, after.time, t)), status, age};
}

}  // namespace fieldtrack::transforms
