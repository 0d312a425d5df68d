// `fieldtrack status [--json] [--follow [--seconds N]]`: the daemon's state at a glance
// (docs/protocol.md §9.1). --follow asks again every second until SIGINT/SIGTERM/SIGHUP or
// --seconds: on a terminal the summary is redrawn in place, otherwise one plain line a second is appended
// (where the turntable points, the link, the clock), so that a crew setting axis signs and zero
// offsets (docs/operator.md §5) has a readout. Signals are blocked except while waiting in ppoll.
#include <poll.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <ctime>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "commands.hpp"
#include "human_output.hpp"
#include "stop_signals.hpp"
#include "verb_support.hpp"
#include "watch_view.hpp"

namespace fieldtrack::cli {

namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

constexpr auto kFollowInterval = 1s;
// Following, a daemon that does not answer within this long ends the verb (signals wait meanwhile).
constexpr auto kFollowReplyTimeout = 5s;

struct Options {
  bool json = false;
  bool follow = false;
  std::optional<double> seconds;
  std::string socket;
};

// Now as `2026-12-24T20:30:01.123Z`, the time stamp of a plain --follow line.
std::string utc_now_ms() {
  const auto now = std::chrono::system_clock::now();
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count();
  const std::time_t seconds = static_cast<std::time_t>(ms / 1000);
  std::tm utc{};
  ::gmtime_r(&seconds, &utc);
  return fmt::format("{:04}-{:02}-{:02}T{:02}:{:02}:{:02}.{:03}Z", utc.tm_year + 1900, utc.tm_mon + 1,
                     utc.tm_mday, utc.tm_hour, utc.tm_min, utc.tm_sec, ms % 1000);
}

// The summary redrawn over the one drawn before, each line cut to the terminal's width.
class InPlace {
 public:
  std::string frame(const std::string& text) {
    winsize size{};
    std::size_t columns = 80;
    if (::ioctl(STDOUT_FILENO, TIOCGWINSZ, &size) == 0 && size.ws_col > 1) columns = size.ws_col;
    std::string out;
    if (lines_drawn_ > 0) out += "\x1b[" + std::to_string(lines_drawn_) + "F";  // to the first line drawn
    std::istringstream lines(text);
    lines_drawn_ = 0;
    for (std::string line; std::getline(lines, line); ++lines_drawn_)
      out += "\x1b[2K" + fit_to_width(line, columns - 1) + "\n";
    return out + "\x1b[J";  // lines that went away
  }

 private:
  std::size_t lines_drawn_ = 0;
};

// Waits until \p until or a stop signal, whichever comes first.
void wait_until(Clock::time_point until, const StopSignals& signals) {
  while (StopSignals::received() == 0) {
    const auto now = Clock::now();
    if (now >= until) return;
    const auto left = std::chrono::duration_cast<std::chrono::nanoseconds>(until - now).count();
    const timespec timeout{static_cast<std::time_t>(left / 1'000'000'000),
                           static_cast<long>(left % 1'000'000'000)};
    ::ppoll(nullptr, 0, &timeout, signals.wait_mask());
  }
}

int follow(const Options& o) {
  const StopSignals signals;
  ControlClient client(socket_path(o.socket), kFollowReplyTimeout);
  const bool terminal = !o.json && is_capable_terminal(STDOUT_FILENO);
  InPlace screen;
  const auto start = Clock::now();
  const auto stop_at =
      o.seconds
          ? start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(*o.seconds))
          : Clock::time_point::max();
  for (auto next = start; StopSignals::received() == 0 && Clock::now() < stop_at;) {
    const auto reply = client.call("status");
    if (!reply.ok) return fail_reply(reply);
    if (o.json) {
      std::cout << reply.result.dump(-1, ' ', false, Json::error_handler_t::replace) << '\n';
    } else if (terminal) {
      std::cout << screen.frame(format_status(reply.result));
    } else {
      std::cout << utc_now_ms() << "  " << format_status_line(reply.result) << '\n';
    }
    std::cout.flush();
    // A reader that went away (`| head`) ends the follow as Ctrl-C would.
    if (!std::cout) return errno == EPIPE ? kExitOk : fail(kExitFailure, "cannot write standard output");
    next += kFollowInterval;
    wait_until(std::min(next, stop_at), signals);
  }
  return kExitOk;
}

}  // namespace

void add_status(program_options::CommandLine& line, VerbRunners& runners) {
  namespace po = program_options;
  CLI::App& verb = line.add_verb(
      line.app(), "status", "the running daemon: where the turntable points, device, calibration, rates",
      "Shows the running fieldtrackd: where the turntable points (azimuth and elevation in degrees,\n"
      "docs/geometry.md signs, from the newest encoder sample), the turntable device (state, sample\n"
      "rate and age, error counters, clock tracking), the live calibration, the calibration session,\n"
      "POSE and TRACK rates and drops, subscribers, and the control socket's counters.\n"
      "\n"
      "With --follow it asks again every second until Ctrl-C, SIGTERM, a hangup or --seconds: on a\n"
      "terminal the summary is redrawn in place; otherwise one line a second is appended (UTC time, the\n"
      "angles, the link, sample rate and age, the clock's uncertainty and drift). With --json too,\n"
      "one status object a line.",
      "exit status: 0 ok (or stopped), 1 no daemon or refused, 2 usage");
  auto o = std::make_shared<Options>();
  verb.add_flag("--json", o->json, "print the daemon's status object as JSON (docs/protocol.md §9.1)");
  CLI::Option* follow_flag = verb.add_flag("--follow", o->follow, "ask again every second until stopped");
  verb.add_option("--seconds", o->seconds, "with --follow: stop after N seconds")
      ->type_name("N")
      ->check(po::number_in(0.001, 1e7))
      ->needs(follow_flag);
  add_socket_option(verb, o->socket);
  runners[&verb] = [o] {
    return guarded([&] {
      if (o->follow) return follow(*o);
      ControlClient client(socket_path(o->socket));
      const auto reply = client.call("status");
      if (!reply.ok) return fail_reply(reply);
      if (o->json) return print_json(reply.result);
      std::cout << format_status(reply.result);
      return kExitOk;
    });
  };
}

}  // namespace fieldtrack::cli
