// The simulator's side of the wire: bytes queued with the time their last byte would leave a real
// line at the configured baud, written to the pty master when that time comes. A pty has no baud
// and a full one refuses writes; like a UART talking into the void, whole frames are then dropped
// (and counted) while a frame already begun is finished later, so the byte stream stays
// well-formed.
#pragma once

#include <algorithm>
#include <deque>
#include <optional>
#include <vector>

#include "fieldtrack/drivers/host_clock.hpp"
#include "fieldtrack/drivers/simulator.hpp"

namespace fieldtrack::drivers::sim {

struct Write {
  SteadyTime due;
  std::vector<std::uint8_t> bytes;
};

class LineOutput {
 public:
  void queue(Write write) { writes_.push_back(std::move(write)); }
  /// \brief Holds every write until \p until, then releases what is due in one burst, as a
  /// kernel that sat on tty bytes does: the backlog is written as fast as the pty takes it, and
  /// none of it is dropped while the reader catches up.
  void hold_until(SteadyTime until) {
    hold_until_ = std::max(hold_until_, until);
    burst_ = true;
  }
  /// \brief Forgets everything queued or half written (the line was unplugged).
  void clear();
  /// \brief A write is half done: wait for the pty to take more.
  bool mid_write() const { return !partial_.empty() || backlog_; }
  std::optional<SteadyTime> next_due() const;
  /// \brief Writes to \p fd whatever is due by \p now; \p stats counts what had to be dropped.
  void flush(int fd, SteadyTime now, SimulatorStats& stats);

 private:
  std::deque<Write> writes_;
  std::vector<std::uint8_t> partial_;  // the unwritten rest of a write the pty did not take whole
  SteadyTime hold_until_{};            // nothing is written before this
  bool burst_ = false;                 // a hold was asked for and its backlog is not yet written
  bool backlog_ = false;               // a burst found the pty full: wait for it to take more
};

}  // namespace fieldtrack::drivers::sim
