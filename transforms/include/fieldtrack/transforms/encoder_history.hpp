// A time-stamped history of encoder samples, and the angles at any instant inside it
// (docs/geometry.md, "The live chain": angles are interpolated at each frame's exposure time, never
// taken as the latest sample). A fixed-capacity ring: no allocation after construction, so it can
// sit on the real-time path.
#pragma once

#include <chrono>
#include <cstddef>
#include <vector>

#include "fieldtrack/transforms/turntable.hpp"
#include "fieldtrack/transforms/unix_time.hpp"

namespace fieldtrack::transforms {

struct TimedAngles {
  UnixTime time;
  AzEl angles;
};

/// How an interpolated answer came about; anything but `interpolated` deserves a flag downstream.
enum class HistoryStatus {
  interpolated,  ///< between two samples no further apart than max_gap
  extrapolated,  ///< past the newest sample by at most max_extrapolation
  stale,         ///< past the newest sample by more than max_extrapolation: angles are the newest sample's
  gap,           ///< between two samples further apart than max_gap (the device was away)
  too_old,       ///< before the oldest sample kept: angles are the oldest sample's
  empty,         ///< no sample yet
};

struct HistoryLookup {
  AzEl angles;
  HistoryStatus status = HistoryStatus::empty;
  /// Time from the newest sample at or before the instant to the instant (>= 0; zero when empty
  /// or too old).
  std::chrono::nanoseconds age{0};
  /// The two samples the answer was drawn from, for its error (the TRACK covariance): the time
  /// between them (zero when one sample gave the answer), where the instant lies between them
  /// (0 at the earlier, 1 at the later, above 1 when extrapolated), and the angular rate between
  /// them in rad/s (azimuth the shorter way round; zero with one sample).
  std::chrono::nanoseconds span{0};
  double fraction = 0.0;
  AzEl rate;
  /// The largest angular acceleration (rad/s², magnitude per axis) that the samples next to the
  /// two show: from the three that end with them and the three that start with them, where those
  /// exist. Zero when there are no three samples within max_gap of each other.
  AzEl acceleration;
};

struct HistoryLimits {
  std::chrono::nanoseconds max_extrapolation{std::chrono::milliseconds(20)};
  std::chrono::nanoseconds max_gap{std::chrono::milliseconds(250)};
};

class EncoderHistory {
 public:
  /// \param capacity samples kept (the oldest are overwritten); at least 2.
  explicit EncoderHistory(std::size_t capacity = 4096);

  /// \brief Appends a sample. Samples must come in increasing time order: one not newer than the
  /// newest is refused (returns false) and leaves the history as it was.
  bool push(const TimedAngles& sample);

  /// \brief The angles at \p t: linear between the bracketing samples (azimuth along the shorter
  /// way round, result wrapped into (-pi, pi]), linear extrapolation from the last two samples up
  /// to limits.max_extrapolation past the newest.
  HistoryLookup at(UnixTime t, const HistoryLimits& limits) const;

  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  const TimedAngles& newest() const { return sample(size_ - 1); }
  const TimedAngles& oldest() const { return sample(0); }
  void clear() { size_ = 0; }

 private:
  /// i-th sample in time order, 0 = oldest.
  const TimedAngles& sample(std::size_t i) const { return ring_[(head_ + i) % ring_.size()]; }
  AzEl acceleration_around(std::size_t i, const HistoryLimits& limits) const;

  std::vector<TimedAngles> ring_;
  std::size_t head_ = 0;  // index of the oldest sample
  std::size_t size_ = 0;
};

}  // namespace fieldtrack::transforms
