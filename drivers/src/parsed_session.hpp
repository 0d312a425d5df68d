// What every protocol session does with bytes, whatever the protocol: push them through the
// protocol's parser, hand each decoded frame to the session with its receive time, and keep the
// count of frames that decoded but that the session could not use (they are framing errors, not
// frames_ok). A session derives from this and supplies handle().
#pragma once

#include <cstdint>
#include <span>
#include <utility>

#include "session.hpp"

namespace fieldtrack::drivers {

template <class Parser>
class ParsedSession : public Session {
 public:
  using Frame = std::remove_cvref_t<decltype(*std::declval<Parser&>().next())>;

  void on_bytes(std::span<const std::uint8_t> bytes, SteadyTime rx) final {
    std::uint64_t failed = parser_.stats().checksum_errors;
    parser_.push(bytes);
    pushed_ += bytes.size();
    for (;;) {
      auto frame = parser_.next();
      // A candidate that failed its check lay before the frame next() returned, if any.
      if (const std::uint64_t now_failed = parser_.stats().checksum_errors; now_failed != failed) {
        failed = now_failed;
        corrupted(rx);
      }
      if (!frame) break;
      handle(*frame, rx);
    }
  }

  ParseStats parse_stats() const final {
    ParseStats s = parser_.stats();
    s.frames_ok -= rejected_ + discarded_;
    s.framing_errors += rejected_;
    return s;
  }

 protected:
  ParsedSession(const DriverConfig& config, SessionHost& host)
      : config_(config), host_(host), timing_{config.serial.character_time(), config.fixed_latency} {}

  /// \brief One decoded frame; \p rx is when the read that completed it returned.
  virtual void handle(const Frame& frame, SteadyTime rx) = 0;
  /// \brief A frame-shaped run of bytes failed the protocol's check (a corrupted reply, as a rule).
  virtual void corrupted(SteadyTime /*rx*/) {}

  /// \brief When the last byte of the frame ending at stream offset \p end_offset arrived.
  SteadyTime frame_end(SteadyTime rx, std::uint64_t end_offset) const {
    return timing_.last_byte(rx, pushed_ - end_offset);
  }
  /// \brief The last frame decoded but is unusable (a garbled number, a reply to nothing, ...).
  void reject() { ++rejected_; }
  /// \brief The last frame decoded but is dropped for a reason the session counts itself (so it
  /// is neither ok nor a framing error).
  void discard() { ++discarded_; }

  const DriverConfig& config_;
  SessionHost& host_;
  LineTiming timing_;
  Parser parser_;

 private:
  std::uint64_t pushed_ = 0;
  std::uint64_t rejected_ = 0;
  std::uint64_t discarded_ = 0;
};

}  // namespace fieldtrack::drivers
