// fieldtrack-soak-malformed: N malformed control requests over the real fieldtrackd's control
// socket, from a seeded generator of every kind docs/protocol.md §4 refuses: bytes that are not
// JSON, cut-off requests, non-objects, invalid UTF-8, nesting too deep, ids, cmds and args of the
// wrong type, unknown members and commands, arguments that do not fit, commands in the wrong state,
// lines over the size limit, and one to three bytes of a request replaced; besides, every 100
// requests two clients that close at once (half a line; a request whose reply has nowhere to go),
// and every 1000 a crowd of 20 clients at once, more than max_clients leaves room for. Every one
// must get exactly one final reply with ok false, a known code (the one expected, where the kind fixes it), a
// one-line message naming the problem and its id echoed when it had a readable one; the daemon's error
// counters must add up to what was seen, it must still answer status and turn a POSE into a TRACK,
// and hold no more descriptors than after the warm-up (RSS is reported beside them). Exit status 0
// when all holds, 1 when not.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string_view>

#include <fmt/format.h>

#include "fieldtrack/drivers/host_clock.hpp"
#include "program_options.hpp"
#include "rig.hpp"

namespace {

namespace po = fieldtrack::program_options;
using namespace std::chrono_literals;
using fieldtrack::soak::Json;
using Clock = std::chrono::steady_clock;

struct Options {
  int count = 10000;
  std::string daemon = fieldtrack::soak::default_daemon_path().string();
  std::uint64_t seed = 1;
};

// One malformed request: the line, the code it must get ("" when any error code will do), and the
// id the reply must carry (null when the line has no readable id).
struct Request {
  std::string kind;
  std::string line;
  std::string code;
  Json id;
};

class Generator {
 public:
  explicit Generator(std::uint64_t seed) : random_(seed) {}

  Request next(std::int64_t id) {
    switch (pick(15)) {
      case 0:
        return garbage();
      case 1:
        return cut_off(id);
      case 2:
        return not_an_object();
      case 3:
        return bad_utf8(id);
      case 4:
        return too_deep(id);
      case 5:
        return bad_id();
      case 6:
        return bad_cmd(id);
      case 7:
        return bad_args_type(id);
      case 8:
        return unknown_member(id);
      case 9:
        return unknown_command(id);
      case 10:
        return unfitting_args(id);
      case 11:
        return wrong_state(id);
      case 12:
        return pick(20) == 0 ? too_large(id) : mutated(id);
      default:
        return mutated(id);
    }
  }

 private:
  int pick(int n) { return std::uniform_int_distribution<int>(0, n - 1)(random_); }
  std::string text(std::size_t length, char low, char high) {
    std::string s;
    for (std::size_t i = 0; i < length; ++i) s += static_cast<char>(low + pick(high - low + 1));
    return s;
  }
  static std::string envelope(std::int64_t id, const std::string& cmd, const std::string& args) {
    return R"({"id":)" + std::to_string(id) + R"(,"cmd":")" + cmd + R"(","args":)" + args + "}";
  }

  Request garbage() {
    // '#' opens no JSON value; no '\n' inside, so it is one line.
    return {"not JSON", "#" + text(1 + static_cast<std::size_t>(pick(200)), ' ', '~'), "bad_request",
            nullptr};
  }
  Request cut_off(std::int64_t id) {
    const std::string full = envelope(id, "status", R"({"x":[1,2,{"y":"z"}]})");
    const auto length = 1 + static_cast<std::size_t>(pick(static_cast<int>(full.size()) - 1));
    return {"cut off", full.substr(0, length), "bad_request", nullptr};
  }
  Request not_an_object() {
    const std::vector<std::string> values = {"[1,2,3]", R"("status")", "42", "null",
                                             "true",    "-0.5e3",      "[]", R"([{"id":1,"cmd":"status"}])"};
    return {"not an object", values[static_cast<std::size_t>(pick(static_cast<int>(values.size())))],
            "bad_request", nullptr};
  }
  Request bad_utf8(std::int64_t id) {
    std::string bytes;
    for (int i = 0, n = 1 + pick(4); i < n; ++i) bytes += static_cast<char>(0x80 + pick(0x80));
    // A lone continuation byte or a lead byte not followed by its continuation bytes.
    if ((static_cast<unsigned char>(bytes[0]) & 0xC0) == 0xC0 && bytes.size() > 1) bytes[1] = 'A';
    if (static_cast<unsigned char>(bytes[0]) >= 0xC0 && bytes.size() == 1) bytes += 'A';
    return {"invalid UTF-8", envelope(id, "status", R"({"note":")" + bytes + R"("})"), "bad_request",
            nullptr};
  }
  Request too_deep(std::int64_t id) {
    const int depth = 16 + pick(200);
    return {"nested too deep",
            envelope(id, "status",
                     R"({"a":)" + std::string(static_cast<std::size_t>(depth), '[') +
                         std::string(static_cast<std::size_t>(depth), ']') + "}"),
            "bad_request", nullptr};
  }
  Request bad_id() {
    const std::vector<std::string> ids = {"1.5",  "true", "{}", "[1]", "\"" + std::string(129, 'i') + "\"",
                                          "1e400"};
    return {"bad id",
            R"({"id":)" + ids[static_cast<std::size_t>(pick(static_cast<int>(ids.size())))] +
                R"(,"cmd":"status"})",
            "bad_request", nullptr};
  }
  Request bad_cmd(std::int64_t id) {
    const std::vector<std::string> cmds = {R"(,"args":{})",  R"(,"cmd":7)",
                                           R"(,"cmd":null)", R"(,"cmd":["status"])",
                                           R"(,"cmd":"")",   R"(,"cmd":")" + std::string(65, 'c') + "\""};
    return {"bad cmd",
            R"({"id":)" + std::to_string(id) +
                cmds[static_cast<std::size_t>(pick(static_cast<int>(cmds.size())))] + "}",
            "bad_request", id};
  }
  Request bad_args_type(std::int64_t id) {
    const std::vector<std::string> args = {"[]", "7", R"("x")", "true", "[{}]"};
    return {"args not an object",
            envelope(id, "status", args[static_cast<std::size_t>(pick(static_cast<int>(args.size())))]),
            "bad_request", id};
  }
  Request unknown_member(std::int64_t id) {
    // Not a second "id", "cmd" or "args": a repeated member is read as its last value (nlohmann).
    std::string name = text(1 + static_cast<std::size_t>(pick(12)), 'a', 'z');
    if (name == "id" || name == "cmd" || name == "args") name += "_x";
    return {"unknown member", R"({"id":)" + std::to_string(id) + R"(,"cmd":"status",")" + name + R"(":1})",
            "bad_request", id};
  }
  Request unknown_command(std::int64_t id) {
    std::string name = text(1 + static_cast<std::size_t>(pick(20)), 'a', 'z');
    if (pick(2) == 0) name = "calib." + name;
    if (kKnown.contains(name)) name += ".x";
    return {"unknown command", envelope(id, name, "{}"), "unknown_command", id};
  }
  Request unfitting_args(std::int64_t id) {
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"calib.start", "{}"},
        {"calib.start", R"({"points":7})"},
        {"calib.start", R"({"points":[]})"},
        {"calib.start", R"({"points":[{"id":"P1","x":0,"y":1,"z":0}]})"},
        {"calib.start", R"({"points":[{"id":"P1","x":0,"y":1}, {"id":"P2","x":0,"y":2,"z":0}]})"},
        {"calib.start", R"({"points":[{"id":"P1","x":"0","y":1,"z":0}, {"id":"P2","x":0,"y":2,"z":0}]})"},
        {"calib.start", R"({"points":[{"id":"P1","x":0,"y":1,"z":0}, {"id":"P1","x":0,"y":2,"z":0}]})"},
        {"calib.start", R"({"points":[{"id":7,"x":0,"y":1,"z":0}, {"id":"P2","x":0,"y":2,"z":0}]})"},
        {"calib.sight", "{}"},
        {"calib.sight", R"({"point":7})"},
        {"calib.sight", R"({"point":"P1","seconds":0})"},
        {"calib.sight", R"({"point":"P1","seconds":-1})"},
        {"calib.sight", R"({"point":"P1","seconds":1e9})"},
        {"calib.sight", R"({"point":"P1","seconds":"ten"})"},
        {"calib.check", "{}"},
        {"calib.check", R"({"point":[]})"},
        {"calib.rollback", R"({"id":7})"},
        {"calib.rollback", R"({"id":"../../etc/passwd"})"},
        {"calib.rollback", R"({"id":"cal-nonexistent"})"},
        {"calib.commit", R"({"note":7})"},
        {"status", R"({"verbose":true})"},
    };
    const auto& [cmd, args] = cases[static_cast<std::size_t>(pick(static_cast<int>(cases.size())))];
    return {"unfitting args " + cmd, envelope(id, cmd, args), "bad_args", id};
  }
  Request wrong_state(std::int64_t id) {
    const std::vector<std::pair<std::string, std::string>> cases = {{"calib.solve", "{}"},
                                                                    {"calib.commit", "{}"},
                                                                    {"calib.sight", R"({"point":"P1"})"},
                                                                    {"calib.rollback", "{}"},
                                                                    {"calib.check", R"({"point":"P1"})"}};
    const auto& [cmd, args] = cases[static_cast<std::size_t>(pick(static_cast<int>(cases.size())))];
    return {"wrong state " + cmd, envelope(id, cmd, args), "wrong_state", id};
  }
  Request too_large(std::int64_t id) {
    return {"too large",
            envelope(id, "status",
                     R"({"pad":")" + std::string(65536 + static_cast<std::size_t>(pick(10000)), 'p') + "\"}"),
            "too_large", nullptr};
  }
  Request mutated(std::int64_t id) {
    std::string line = envelope(id, "calib.solve", R"({"x":[1,"y"]})");
    for (int i = 0, n = 1 + pick(3); i < n; ++i) {
      char c = static_cast<char>(pick(256));
      if (c == '\n') c = '\t';
      line[static_cast<std::size_t>(pick(static_cast<int>(line.size())))] = c;
    }
    return {"mutated", line, "", Json()};  // any error code; the id may be what was mutated
  }

  const std::set<std::string> kKnown = {"status",      "calib.start",  "calib.sight",
                                        "calib.solve", "calib.commit", "calib.abort",
                                        "calib.show",  "calib.check",  "calib.rollback"};
  std::mt19937_64 random_;
};

// A client that connects, writes \p bytes and closes at once, reading nothing: the daemon must free
// its end whether the bytes were half a line or a whole request whose reply then has nowhere to go.
void rude_client(const std::string& socket_path, std::string_view bytes) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw std::runtime_error("socket: " + std::string(std::strerror(errno)));
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  socket_path.copy(address.sun_path, sizeof(address.sun_path) - 1);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) == 0) {
    (void)::send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL);
  }
  ::close(fd);
}

bool one_clear_line(const std::string& message) {
  if (message.empty() || message.size() > 1024) return false;
  return std::none_of(message.begin(), message.end(),
                      [](char c) { return static_cast<unsigned char>(c) < 0x20 || c == 0x7f; });
}

int run(const Options& o) {
  const auto started = Clock::now();
  fieldtrack::soak::Rig rig(o.daemon, "fieldtrack-soak-malformed");
  rig.start_daemon();
  const pid_t pid = rig.daemon().pid();
  const std::set<std::string> codes = {"bad_request",   "too_large",   "unknown_command",
                                       "bad_args",      "wrong_state", "busy",
                                       "not_permitted", "internal",    "failed"};
  std::vector<std::string> failures;
  std::map<std::string, std::uint64_t> seen;  // replies by code
  std::map<std::string, std::uint64_t> kinds;
  const auto fail = [&failures](std::string what) {
    std::printf("FAIL %s\n", what.c_str());
    std::fflush(stdout);
    failures.push_back(std::move(what));
  };

  Generator generator(o.seed);
  auto client = std::make_unique<fieldtrack::daemon::control::ControlClient>(rig.socket_path().string(), 10s);
  std::optional<fieldtrack::soak::ProcReading> before;
  std::uint64_t connections = 1, status_checks = 0;
  const int warm_up = std::min(200, o.count);
  for (int i = 1; i <= o.count && failures.size() < 20; ++i) {
    const Request request = generator.next(1000000 + i);
    ++kinds[request.kind];
    client->send_line(request.line);
    std::optional<std::string> reply_line;
    try {
      reply_line = client->read_line(10s);
    } catch (const std::exception& e) {
      fail("request " + std::to_string(i) + " (" + request.kind + "): no reply: " + e.what());
      break;
    }
    if (!reply_line) {
      fail("request " + std::to_string(i) + " (" + request.kind + "): the daemon closed without a reply");
      client = std::make_unique<fieldtrack::daemon::control::ControlClient>(rig.socket_path().string(), 10s);
      ++connections;
      continue;
    }
    const Json reply = Json::parse(*reply_line, nullptr, false);
    const std::string where =
        "request " + std::to_string(i) + " (" + request.kind + ") " +
        Json(request.line.substr(0, 120)).dump(-1, ' ', false, Json::error_handler_t::replace);
    if (reply.is_discarded() || !reply.is_object() || !reply.contains("ok")) {
      fail(fmt::format("{}: the reply is not a final reply: {}", where, reply_line->substr(0, 200)));
      continue;
    }
    if (reply["ok"] != false) {
      fail(fmt::format("{}: accepted: {}", where, reply_line->substr(0, 200)));
      continue;
    }
    const std::string code = reply["error"].value("code", "");
    const std::string message = reply["error"].value("message", "");
    ++seen[code];
    if (!codes.contains(code)) fail(fmt::format("{}: unknown code {}", where, code));
    if (!request.code.empty() && code != request.code)
      fail(fmt::format("{}: code {}, expected {} ({})", where, code, request.code, message));
    if (!one_clear_line(message)) fail(fmt::format("{}: unclear message {}", where, Json(message).dump()));
    if (!request.id.is_null() && reply["id"] != request.id)
      fail(fmt::format("{}: id {}", where, reply["id"].dump()));
    if (code == "too_large") {
      // The framing is lost, so the daemon closes the connection: nothing more may come on it.
      if (client->read_line(10s).has_value()) fail(fmt::format("{}: a line after too_large", where));
      client = std::make_unique<fieldtrack::daemon::control::ControlClient>(rig.socket_path().string(), 10s);
      ++connections;
    } else if (i % 250 == 0) {
      client = std::make_unique<fieldtrack::daemon::control::ControlClient>(rig.socket_path().string(), 10s);
      ++connections;
    }
    // Read before this round's extra clients, whose ends may still be open on the daemon's side.
    if (i == warm_up) before = fieldtrack::soak::read_proc(pid);
    if (i % 1000 == 0) {
      // More clients than control.max_clients (16): those over the limit get one busy line and
      // are closed, the others their status.
      std::vector<std::unique_ptr<fieldtrack::daemon::control::ControlClient>> crowd;
      int answered = 0, refused = 0;
      for (int c = 0; c < 20; ++c) {
        crowd.push_back(
            std::make_unique<fieldtrack::daemon::control::ControlClient>(rig.socket_path().string(), 10s));
        crowd.back()->send_line(R"({"id":1,"cmd":"status"})");
      }
      for (auto& member : crowd) {
        const Json line = Json::parse(member->read_line(10s).value_or("{}"), nullptr, false);
        if (line.is_object() && line.value("ok", false)) {
          ++answered;
        } else if (line.is_object() && line.contains("error") && line["error"].value("code", "") == "busy") {
          ++refused;
          ++seen["busy"];
        } else {
          fail(fmt::format("request {}: a crowd member got {}", i, line.dump()));
        }
      }
      if (refused < 20 - 14 || answered < 1)
        fail(
            fmt::format("request {}: of 20 more clients {} answered, {} refused busy", i, answered, refused));
      connections += crowd.size();
      crowd.clear();
      // Until the daemon has seen the crowd leave, a new client would be refused busy unseen.
      const auto give_up = Clock::now() + 10s;
      while (rig.status()["control"]["clients"].get<int>() > 2 && Clock::now() < give_up)
        std::this_thread::sleep_for(1ms);
    }
    if (i % 100 == 0) {
      rude_client(rig.socket_path().string(), R"({"id":1,"cmd":"sta)");
      rude_client(rig.socket_path().string(), "{\"id\":1,\"cmd\":\"status\"}\n");
      connections += 2;
    }
    if (i % 1000 == 0) {
      rig.status();
      ++status_checks;
      std::printf("request %d: %s\n", i,
                  fieldtrack::soak::describe(fieldtrack::soak::read_proc(pid)).c_str());
      std::fflush(stdout);
    }
  }
  client.reset();
  // The last clients' ends close as the daemon reads their EOF: give it a moment, not a verdict.
  auto after = fieldtrack::soak::read_proc(pid);
  for (const auto give_up = Clock::now() + 5s; before && after.fds > before->fds && Clock::now() < give_up;) {
    std::this_thread::sleep_for(10ms);
    after = fieldtrack::soak::read_proc(pid);
  }
  // Descriptors are counted, not sampled: more at the end than after the warm-up is a leak. (Fewer
  // is fine: a connection just closed may still be open on the daemon's side at the first reading.)
  if (before && after.fds > before->fds)
    fail(fmt::format("fieldtrackd holds {} descriptors at the end, {} after the warm-up", after.fds,
                     before->fds));

  // The daemon's own count of every error line, by code, against what came back (status's own
  // request is not an error; our connections are all closed but the rig's).
  const Json status = rig.status();
  for (const auto& code : codes) {
    const auto counted = status["control"]["errors"].value(code, std::uint64_t{0});
    if (counted != seen[code]) {
      fail("control.errors." + code + " " + std::to_string(counted) + ", replies seen " +
           std::to_string(seen[code]));
    }
  }
  // Still serving the stream: a POSE gives a TRACK.
  rig.sender().send_to(rig.pose_port(),
                       Json{{"class", "POSE"},
                            {"target", "A1"},
                            {"seq", 1},
                            {"t_ns", fieldtrack::drivers::host_now().time_since_epoch().count()},
                            {"position_m", {0.0, 0.0, 100.0}}}
                           .dump());
  if (!rig.tracks().receive(5s)) fail("no TRACK for a POSE after the soak");
  const int exit_status = rig.stop_daemon();
  if (exit_status != 0)
    fail("fieldtrackd ended with " + fieldtrack::launch::DaemonProcess::describe_exit(exit_status));

  std::printf("malformed soak: %d requests, %zu failures, %.0f s, %llu connections, %llu status checks\n",
              o.count, failures.size(), fieldtrack::soak::seconds_since(started),
              static_cast<unsigned long long>(connections), static_cast<unsigned long long>(status_checks));
  std::printf("replies by code:");
  for (const auto& [code, n] : seen)
    std::printf(" %s %llu", code.c_str(), static_cast<unsigned long long>(n));
  std::printf("\nrequests by kind:");
  for (const auto& [kind, n] : kinds)
    std::printf(" [%s] %llu", kind.c_str(), static_cast<unsigned long long>(n));
  std::printf("\nfieldtrackd after %d requests: %s; at the end: %s\n", warm_up,
              before ? fieldtrack::soak::describe(*before).c_str() : "-",
              fieldtrack::soak::describe(after).c_str());
  if (!failures.empty()) {
    rig.keep();
    std::printf("kept %s\n", rig.path().c_str());
  }
  return failures.empty() ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  po::CommandLine line("fieldtrack-soak-malformed",
                       "Sends COUNT malformed requests to the real fieldtrackd's control socket and\n"
                       "checks that each gets a clear error and that the daemon goes on (docs/soak.md).",
                       "exit status: 0 all held, 1 something failed (printed), 2 usage");
  CLI::App& app = line.app();
  app.add_option("count", o.count, "requests (default 10000)")->check(po::number_in(1, 1e8, true));
  app.add_option("--daemon", o.daemon, "the fieldtrackd binary (default: build/bin/fieldtrackd)")
      ->type_name("PATH");
  app.add_option("--seed", o.seed, "seed of the generator (default 1)")
      ->type_name("N")
      ->check(po::non_negative_integer());
  if (auto status = line.parse(argc, argv)) return *status;
  try {
    return run(o);
  } catch (const std::exception& e) {
    return po::report_error("fieldtrack-soak-malformed", 1, e.what());
  }
}
