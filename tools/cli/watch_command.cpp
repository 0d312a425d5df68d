// `fieldtrack watch`: a WATCH subscriber of interfaces.md §2. It sends WATCH, answers the daemon's
// CHALLENGE with the cookie, then shows the VERSION and every TRACK until SIGINT/SIGTERM/SIGHUP or
// --seconds, renewing the lease (a third of it, at most every 10 s) and cancelling it with
// `enable: false` on the way out. The UDP socket is connected to the daemon's address, so the
// kernel drops datagrams from anyone else and reports an unreachable port. With --socket it first
// asks the daemon's status for the publish address and port. One poll loop: signals
// are blocked except inside ppoll, so a stop request is never missed between checks.
#include <netdb.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "commands.hpp"
#include "fieldtrack/protocol/messages.hpp"
#include "stop_signals.hpp"
#include "verb_support.hpp"
#include "watch_view.hpp"

namespace fieldtrack::cli {

namespace {

using Clock = WatchClock;
using namespace std::chrono_literals;

constexpr auto kRetryInterval = 1s;      // WATCH again while no answer came
constexpr auto kMaxRenewInterval = 10s;  // renew at least this often, whatever the lease
constexpr auto kSilence = 2s;            // no datagram this long: renew every kRetryInterval
constexpr auto kTerminalRefresh = 200ms;
constexpr auto kPlainRefresh = 1s;
constexpr std::size_t kReceiveBytes = 65536;

struct WatchOptions {
  bool json = false;
  std::string address = "127.0.0.1";
  std::string port = "47801";
  std::optional<double> seconds;
  double timeout_s = 5.0;
  std::string socket;                           // given: the address and port come from the daemon's status
  const CLI::Option* address_option = nullptr;  // given on the command line: wins over the daemon's
  const CLI::Option* port_option = nullptr;
};

// A UDP socket connected to the daemon's track port.
class UdpLink {
 public:
  UdpLink() = default;
  ~UdpLink() {
    if (fd_ >= 0) ::close(fd_);
  }
  UdpLink(const UdpLink&) = delete;
  UdpLink& operator=(const UdpLink&) = delete;

  /// The reason it failed, empty on success.
  std::string open(const std::string& address, const std::string& port) {
    addrinfo hints{};
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_DGRAM;
    hints.ai_flags = AI_NUMERICSERV;
    addrinfo* found = nullptr;
    if (const int rc = ::getaddrinfo(address.c_str(), port.c_str(), &hints, &found); rc != 0)
      return "cannot resolve \"" + printable(address) + "\": " + ::gai_strerror(rc);
    std::string error = "no address for \"" + printable(address) + "\"";
    for (const addrinfo* ai = found; ai != nullptr; ai = ai->ai_next) {
      fd_ = ::socket(ai->ai_family, ai->ai_socktype | SOCK_CLOEXEC, ai->ai_protocol);
      if (fd_ >= 0 && ::connect(fd_, ai->ai_addr, ai->ai_addrlen) == 0) break;
      error = std::string("cannot open a UDP socket to it: ") + std::strerror(errno);
      if (fd_ >= 0) ::close(fd_);
      fd_ = -1;
    }
    ::freeaddrinfo(found);
    return fd_ >= 0 ? std::string() : error;
  }

  /// 0, or the errno of a failed send (ECONNREFUSED: nothing listens there).
  int send(const std::string& datagram) const {
    return ::send(fd_, datagram.data(), datagram.size(), MSG_DONTWAIT) < 0 ? errno : 0;
  }

  /// One waiting datagram into \p out: its true length, -1 when none waits, or -errno.
  long receive(std::string& out) {
    out.resize(kReceiveBytes);
    const ssize_t n = ::recv(fd_, out.data(), out.size(), MSG_DONTWAIT | MSG_TRUNC);
    if (n < 0) return errno == EAGAIN || errno == EWOULDBLOCK ? -1 : -errno;
    out.resize(std::min(static_cast<std::size_t>(n), out.size()));
    return static_cast<long>(n);
  }

  int fd() const { return fd_; }

 private:
  int fd_ = -1;
};

// Standard output through write(2), so a reader that went away is noticed, not fatal.
class Output {
 public:
  void write(std::string_view text) {
    while (!text.empty() && !closed_) {
      const ssize_t n = ::write(STDOUT_FILENO, text.data(), text.size());
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        closed_ = true;
        error_ = errno == EPIPE ? 0 : errno;
        return;
      }
      text.remove_prefix(static_cast<std::size_t>(n));
    }
  }
  bool closed() const { return closed_; }
  int error() const { return error_; }  // 0 when the reader simply went away

 private:
  bool closed_ = false;
  int error_ = 0;
};

Clock::duration seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

std::string counted(std::uint64_t n, const std::string& noun) {
  return std::to_string(n) + " " + noun + (n == 1 ? "" : "s");
}

std::string seconds_text(double s) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f s", s);
  return text;
}

class Watcher {
 public:
  Watcher(const WatchOptions& options, UdpLink& link, const StopSignals& signals)
      : options_(options),
        link_(link),
        signals_(signals),
        peer_(options.address.find(':') != std::string::npos ? "[" + options.address + "]:" + options.port
                                                             : options.address + ":" + options.port),
        terminal_(!options.json && ::isatty(STDOUT_FILENO) == 1) {}

  int run();

 private:
  enum class Phase { challenge, version, streaming };

  void send_watch(bool enable, Clock::time_point now);
  void schedule_watch(Clock::time_point now);
  std::optional<int> drain(Clock::time_point now);
  std::optional<int> on_datagram(const std::string& datagram, Clock::time_point now);
  void on_version(const daemon::VersionMessage& version, Clock::time_point now);
  void on_track(const daemon::TrackMessage& track, std::string datagram, Clock::time_point now);
  std::optional<int> check_answer_deadline(Clock::time_point now) const;
  void show(Clock::time_point now);
  void redraw(Clock::time_point now);
  std::string header(Clock::time_point now) const;
  int finish(Clock::time_point now);

  const WatchOptions& options_;
  UdpLink& link_;
  const StopSignals& signals_;
  const std::string peer_;
  const bool terminal_;
  Output out_;
  TrackTable table_;
  Phase phase_ = Phase::challenge;
  std::optional<std::string> cookie_;
  std::string release_;
  double lease_s_ = 30.0;
  bool refused_ = false;  // the last send found no socket at the port
  Clock::time_point start_;
  Clock::time_point next_send_;
  Clock::time_point last_send_;
  Clock::time_point last_datagram_;
  Clock::time_point next_show_;
  std::size_t lines_drawn_ = 0;
  bool plain_header_done_ = false;
};

void Watcher::send_watch(bool enable, Clock::time_point now) {
  const int error = link_.send(daemon::encode_watch({enable, cookie_}));
  refused_ = error == ECONNREFUSED;
  last_send_ = now;
  schedule_watch(now);
}

// The next WATCH: a retry while unanswered, else the lease renewal.
void Watcher::schedule_watch(Clock::time_point now) {
  Clock::duration wait = kRetryInterval;
  if (phase_ == Phase::streaming && !refused_) {
    const auto third =
        std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(lease_s_ / 3.0));
    wait = std::clamp<Clock::duration>(third, 100ms, kMaxRenewInterval);
  }
  next_send_ = now + wait;
}

void Watcher::on_version(const daemon::VersionMessage& version, Clock::time_point now) {
  const bool first = table_.counters().subscriptions == 0;
  phase_ = Phase::streaming;
  release_ = printable(version.release);
  lease_s_ = version.lease_s > 0.0 && std::isfinite(version.lease_s) ? version.lease_s : 30.0;
  table_.on_version();
  schedule_watch(now);
  if (!options_.json && !terminal_) {
    out_.write(std::string(first ? "subscribed to" : "subscribed again to") + " fieldtrackd " + release_ +
               " at " + peer_ + " (lease " + seconds_text(lease_s_) + ")\n");
  }
}

void Watcher::on_track(const daemon::TrackMessage& track, std::string datagram, Clock::time_point now) {
  if (phase_ != Phase::streaming) {  // the VERSION went missing; the TRACKs say we are subscribed
    phase_ = Phase::streaming;
    schedule_watch(now);
  }
  table_.on_track(track, now);
  if (!options_.json) return;
  // A raw line break is JSON whitespace (strings cannot hold one), so this keeps one object a line.
  std::replace_if(
      datagram.begin(), datagram.end(), [](char c) { return c == '\n' || c == '\r'; }, ' ');
  datagram.push_back('\n');
  out_.write(datagram);
}

// Whatever the datagram is: a message of §2 handled, or a malformed one counted.
std::optional<int> Watcher::on_datagram(const std::string& datagram, Clock::time_point now) {
  using daemon::DropReason;
  auto track = daemon::decode_track(datagram);
  if (track) {
    on_track(track.value(), datagram, now);
    return std::nullopt;
  }
  std::string reason = track.error().detail;
  if (track.error().reason == DropReason::wrong_class) {
    if (auto challenge = daemon::decode_challenge(datagram)) {
      const bool renewing = phase_ == Phase::streaming;
      cookie_ = challenge.value().cookie;
      if (!renewing) phase_ = Phase::version;
      send_watch(true, now);
      return std::nullopt;
    } else if (challenge.error().reason != DropReason::wrong_class) {
      reason = challenge.error().detail;
    } else if (auto version = daemon::decode_version(datagram)) {
      on_version(version.value(), now);
      return std::nullopt;
    } else if (version.error().reason != DropReason::wrong_class) {
      reason = version.error().detail;
    } else if (auto error = daemon::decode_error(datagram)) {
      return fail(kExitFailure, "watch: fieldtrackd at " + peer_ +
                                    " refused the subscription: " + printable(error.value().message));
    } else if (error.error().reason != DropReason::wrong_class) {
      reason = error.error().detail;
    } else {
      reason = "not a TRACK, CHALLENGE, VERSION or ERROR: " + reason;
    }
  }
  table_.on_malformed(std::string(daemon::drop_reason_name(track.error().reason)) + ": " + reason);
  return std::nullopt;
}

std::optional<int> Watcher::drain(Clock::time_point now) {
  std::string datagram;
  for (int budget = 0; budget < 10000; ++budget) {  // let the loop breathe under a flood
    const long n = link_.receive(datagram);
    if (n == -1) return std::nullopt;
    if (n < 0) {
      refused_ = -n == ECONNREFUSED;  // an ICMP answer to an earlier WATCH
      continue;
    }
    refused_ = false;
    last_datagram_ = now;
    if (static_cast<std::size_t>(n) > datagram.size()) {
      table_.on_malformed("oversize: " + std::to_string(n) + " bytes");
      continue;
    }
    if (auto status = on_datagram(datagram, now)) return status;
  }
  return std::nullopt;
}

std::optional<int> Watcher::check_answer_deadline(Clock::time_point now) const {
  if (phase_ == Phase::streaming) return std::nullopt;
  const double limit_s =
      options_.seconds ? std::min(options_.timeout_s, *options_.seconds) : options_.timeout_s;
  if (std::chrono::duration<double>(now - start_).count() < limit_s) return std::nullopt;
  const std::string waited = seconds_text(limit_s);
  if (phase_ == Phase::version)
    return fail(kExitFailure, "watch: " + peer_ + " sent a CHALLENGE but no VERSION within " + waited +
                                  " (a firewall, or a daemon that refuses this client?)");
  return fail(kExitFailure, "watch: no answer from " + peer_ + " within " + waited +
                                (refused_ ? " (connection refused: nothing listens on that port)" : "") +
                                "; is fieldtrackd running, and publish.address/port set to that?");
}

std::string Watcher::header(Clock::time_point now) const {
  const auto& c = table_.counters();
  const double silent_s = std::chrono::duration<double>(now - last_datagram_).count();
  std::string line = "fieldtrackd " + (release_.empty() ? std::string("?") : release_) + " at " + peer_ +
                     "  " + std::to_string(c.tracks) + " tracks  " + std::to_string(c.lost) + " lost  " +
                     std::to_string(c.malformed) + " malformed";
  if (!table_.calibration().empty()) line += "  calibration " + table_.calibration();
  if (refused_) {
    line += "  (not answering: connection refused)";
  } else if (phase_ == Phase::streaming && silent_s > std::chrono::duration<double>(kSilence).count()) {
    line += "  (nothing for " + seconds_text(silent_s) + ")";
  }
  return line;
}

void Watcher::redraw(Clock::time_point now) {
  winsize size{};
  std::size_t columns = 80, rows = 24;
  if (::ioctl(STDOUT_FILENO, TIOCGWINSZ, &size) == 0 && size.ws_col > 0) {
    columns = size.ws_col;
    rows = size.ws_row;
  }
  std::vector<std::string> lines = {header(now), table_.column_header()};
  for (auto& row : table_.rows(now, rows > 4 ? rows - 4 : 1)) lines.push_back(std::move(row));
  std::string frame;
  if (lines_drawn_ > 0) frame += "\x1b[" + std::to_string(lines_drawn_) + "F";  // to the first line drawn
  for (const auto& line : lines) frame += "\x1b[2K" + fit_to_width(line, columns - 1) + "\n";
  frame += "\x1b[J";  // rows that went away
  lines_drawn_ = lines.size();
  out_.write(frame);
}

void Watcher::show(Clock::time_point now) {
  if (options_.json) {
    next_show_ = Clock::time_point::max();  // nothing to refresh: the lines went out as they came
    return;
  }
  if (terminal_) {
    redraw(now);
  } else {
    const auto rows = table_.updated_rows(now);
    std::string text;
    if (!rows.empty() && !plain_header_done_) {
      text = "t s      " + table_.column_header() + "\n";
      plain_header_done_ = true;
    }
    char stamp[32];
    std::snprintf(stamp, sizeof stamp, "%-8.1f ", std::chrono::duration<double>(now - start_).count());
    for (const auto& row : rows) text += stamp + row + "\n";
    out_.write(text);
  }
  next_show_ = now + (terminal_ ? kTerminalRefresh : kPlainRefresh);
}

int Watcher::finish(Clock::time_point now) {
  if (cookie_) send_watch(false, now);  // harmless if the subscription never started
  show(now);
  const auto& c = table_.counters();
  std::string summary =
      "watch: " + counted(c.tracks, "track") + " of " + counted(table_.target_count(), "target") + " from " +
      peer_ + " in " + seconds_text(std::chrono::duration<double>(now - start_).count()) + "; " +
      std::to_string(c.lost) + " lost (seq gaps); " + counted(c.malformed, "malformed datagram");
  if (c.malformed > 0) summary += " (last: " + c.last_malformed + ")";
  if (c.out_of_order > 0) summary += "; " + std::to_string(c.out_of_order) + " out of order";
  if (c.subscriptions > 1) summary += "; subscribed " + std::to_string(c.subscriptions) + " times";
  summary += "\n";
  if (out_.closed() && out_.error() != 0)
    return fail(kExitFailure,
                std::string("watch: cannot write standard output: ") + std::strerror(out_.error()));
  if (options_.json || out_.closed()) {
    std::fputs(summary.c_str(), stderr);
  } else {
    out_.write(summary);
  }
  return kExitOk;
}

int Watcher::run() {
  start_ = Clock::now();
  last_datagram_ = start_;
  next_show_ = start_ + (terminal_ ? kTerminalRefresh : kPlainRefresh);
  send_watch(true, start_);
  const Clock::time_point end =
      options_.seconds ? start_ + seconds(*options_.seconds) : Clock::time_point::max();
  const Clock::time_point answer_deadline = start_ + seconds(options_.timeout_s);
  while (StopSignals::received() == 0 && !out_.closed()) {
    auto now = Clock::now();
    if (auto status = check_answer_deadline(now)) {
      if (cookie_) send_watch(false, now);
      return *status;
    }
    if (now >= end) break;
    // A silent stream may be a daemon that restarted and forgot us: renew early, so it answers
    // the stale cookie with a CHALLENGE and the subscription comes back within seconds.
    if (phase_ == Phase::streaming && now - last_datagram_ > kSilence)
      next_send_ = std::min(next_send_, last_send_ + kRetryInterval);
    if (now >= next_send_) send_watch(true, now);
    if (now >= next_show_) show(now);

    Clock::time_point wake = std::min({next_send_, next_show_, end});
    if (phase_ != Phase::streaming) wake = std::min(wake, answer_deadline);
    const auto wait = std::max<Clock::duration>(wake - now, 0ns);
    const timespec timeout{static_cast<time_t>(wait / 1s), static_cast<long>((wait % 1s) / 1ns)};
    pollfd pfd{link_.fd(), POLLIN, 0};
    const int ready = ::ppoll(&pfd, 1, &timeout, signals_.wait_mask());
    if (ready > 0) {
      if (auto status = drain(Clock::now())) {
        if (cookie_) send_watch(false, Clock::now());
        return *status;
      }
    }
  }
  return finish(Clock::now());
}

// With --socket: the publish address and port from the daemon's status, where --address and
// --port do not say otherwise. A daemon bound to every address is watched on loopback.
std::optional<int> ask_daemon_for_port(WatchOptions& o) {
  const int status = guarded([&] {
    ControlClient client(socket_path(o.socket));
    const auto reply = client.call("status");
    if (!reply.ok) return fail_reply(reply);
    const nlohmann::json publish = reply.result.value("publish", nlohmann::json());
    if (!publish.is_object() || !publish.value("port", nlohmann::json()).is_number_unsigned() ||
        !publish.value("address", nlohmann::json()).is_string())
      return fail(kExitFailure, "watch: the daemon's status names no publish address and port");
    if (o.address_option->count() == 0) {
      o.address = publish["address"].get<std::string>();
      if (o.address == "0.0.0.0") o.address = "127.0.0.1";
      if (o.address == "::") o.address = "::1";
    }
    if (o.port_option->count() == 0) o.port = std::to_string(publish["port"].get<unsigned>());
    return kExitOk;
  });
  return status == kExitOk ? std::nullopt : std::optional<int>(status);
}

int watch(WatchOptions& o) {
  if (!o.socket.empty()) {
    if (auto status = ask_daemon_for_port(o)) return *status;
  }
  UdpLink link;
  if (const std::string error = link.open(o.address, o.port); !error.empty())
    return fail(kExitFailure, "watch: " + o.address + " port " + o.port + ": " + error);
  const StopSignals signals;
  Watcher watcher(o, link, signals);
  return watcher.run();
}

}  // namespace

void add_watch(program_options::CommandLine& line, VerbRunners& runners) {
  namespace po = program_options;
  CLI::App& verb = line.add_verb(
      line.app(), "watch", "subscribe to the daemon's tracks and show them live",
      "Subscribes to fieldtrackd's TRACK stream (the WATCH handshake) and shows it live until\n"
      "Ctrl-C, SIGTERM, a hangup (its terminal closed) or --seconds; the subscription is cancelled\n"
      "on the way out. Started under nohup, a hangup is ignored.\n"
      "\n"
      "On a terminal, one line per target is refreshed in place: status, position in the field\n"
      "frame (m), the encoder angles used (deg), encoder age (ms), rate over the last second and\n"
      "seconds since its last TRACK; the header counts TRACKs lost (gaps in seq) and malformed\n"
      "datagrams. When standard output is not a terminal, the rows of the targets updated in the\n"
      "last second are appended every second.",
      "exit status: 0 stopped, 1 no answer or refused by the daemon, 2 usage error");
  auto o = std::make_shared<WatchOptions>();
  verb.add_flag("--json", o->json,
                "print every TRACK object as received, one per line (the summary goes to\n"
                "standard error)");
  o->address_option = verb.add_option("--address", o->address,
                                      "the daemon's publish address (default 127.0.0.1, or the daemon's\n"
                                      "publish.address with --socket; a host name works)")
                          ->type_name("A")
                          ->check(po::text_check([](const std::string& text) { return !text.empty(); },
                                                 "an address or host name"));
  o->port_option =
      verb.add_option("--port", o->port,
                      "its track port (default 47801, or the daemon's publish.port with --socket)")
          ->type_name("P")
          ->check(po::number_in(1, 65535, true));
  verb.add_option("--seconds", o->seconds, "stop after N seconds")
      ->type_name("N")
      ->check(po::number_in(0.001, 1e7));
  verb.add_option("--timeout", o->timeout_s,
                  "give up when the daemon has not answered within S seconds (default 5)")
      ->type_name("S")
      ->check(po::number_in(0.01, 3600));
  verb.add_option("--socket", o->socket,
                  "ask the daemon on this control socket for its publish address and port")
      ->type_name("PATH");
  runners[&verb] = [o] { return watch(*o); };
}

}  // namespace fieldtrack::cli
