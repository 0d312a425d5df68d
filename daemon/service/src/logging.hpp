// fieldtrackd's logging: spdlog to the console (stderr) or, when systemd runs the daemon, to the
// journal with priorities; and a throttle so that a warning that repeats (a flood of bad datagrams,
// a device that keeps failing to open) is logged at most once per period, with a count of what it
// held back.
//
// Messages carry text from outside: a POSE's class, a device's error reply, a point id sent over the
// control socket, a file name or a value in the config file. Every message is escaped on its way to
// the sink (escape_log_text), whoever logged it, so no sender can start a line of its own (a forged
// time stamp and level) or put bytes that are not UTF-8 into the journal.
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <string_view>

#include <spdlog/fwd.h>

#include "config.hpp"

namespace fieldtrack::daemon {

/// \brief Installs the default spdlog logger per \p config (target auto: the journal when
/// JOURNAL_STREAM is set, i.e. stderr is connected to the journal). Safe to call again (SIGHUP).
void setup_logging(const LogConfig& config);

/// \brief Applies a new level; returns false for an unknown level name.
bool set_log_level(std::string_view level);

/// \brief \p text as printable UTF-8 on one line: each byte of a control character (line breaks
/// included, C1 controls too), each byte that is not part of well-formed UTF-8, and each backslash
/// becomes `\xNN`, so that an escape found in a log line was a byte, never typed text; everything
/// else is kept.
std::string escape_log_text(std::string_view text);

/// \brief An spdlog formatter of \p pattern (spdlog's pattern flags) whose message is escaped with
/// escape_log_text; each line ends with \p eol.
std::unique_ptr<spdlog::formatter> make_log_formatter(const std::string& pattern,
                                                      const std::string& eol = "\n");

class LogThrottle {
 public:
  using Clock = std::chrono::steady_clock;
  explicit LogThrottle(std::chrono::milliseconds period) : period_(period) {}

  /// \brief Whether a warning of kind \p key may be logged now. When it may, \p suppressed is how
  /// many of this kind were held back since the last one logged.
  bool allow(std::string_view key, Clock::time_point now, std::uint64_t& suppressed);
  void set_period(std::chrono::milliseconds period) { period_ = period; }

  /// Warnings held back since start, all kinds.
  std::uint64_t suppressed_total() const { return suppressed_total_; }

 private:
  struct Entry {
    Clock::time_point last{};
    std::uint64_t held = 0;
    bool logged = false;
  };
  std::chrono::milliseconds period_;
  std::map<std::string, Entry, std::less<>> entries_;
  std::uint64_t suppressed_total_ = 0;
};

}  // namespace fieldtrack::daemon
