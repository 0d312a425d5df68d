// The control socket: the wire protocol as pure functions (ControlProtocol*), and the server over real
// AF_UNIX sockets in a temporary directory with a fake handler (ControlServer*). The server runs on its
// own thread; clients are plain blocking sockets with poll() timeouts, so every wait is bounded.
#include <fcntl.h>
#include <grp.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>
#include <atomic>
#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <future>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "control_server.hpp"
#include "fieldtrack/launch/temp_dir.hpp"
#include "fieldtrack/protocol/control_protocol.hpp"
#include "fieldtrack/protocol/json_fields.hpp"

namespace fieldtrack::daemon {
namespace {

using namespace std::chrono_literals;
using control::ErrorCode;
using Json = nlohmann::json;

// ---------------------------------------------------------------------------------------------
// The protocol, byte for byte

TEST(ControlProtocol, ErrorCodesHaveStableNames) {
  const std::vector<std::string> expected = {"bad_request",     "wrong_state", "too_large",
                                             "unknown_command", "bad_args",    "busy",
                                             "not_permitted",   "internal",    "failed"};
  for (const auto& name : expected) {
    const auto code = control::error_code_from_string(name);
    ASSERT_TRUE(code.has_value()) << name;
    EXPECT_EQ(control::to_string(*code), name);
  }
  EXPECT_EQ(control::to_string(ErrorCode::bad_request), "bad_request");
  EXPECT_EQ(control::to_string(ErrorCode::internal), "internal");
  EXPECT_FALSE(control::error_code_from_string("nope").has_value());
}

TEST(ControlProtocol, DecodesWellFormedRequests) {
  struct Row {
    const char* line;
    Json id;
    const char* cmd;
    Json args;
  };
  const std::vector<Row> rows = {
      {R"({"id": 7, "cmd": "calib.sight", "args": {"point": "P1", "seconds": 10}})", 7, "calib.sight",
       Json{{"point", "P1"}, {"seconds", 10}}},
      {R"({"id": "a-1", "cmd": "status"})", "a-1", "status", Json::object()},
      {R"({"cmd": "status", "args": null})", nullptr, "status", Json::object()},
      {R"({"id": -3, "cmd": "x"})", -3, "x", Json::object()},
  };
  for (const auto& row : rows) {
    const auto decoded = control::decode_request(row.line, 16);
    ASSERT_TRUE(std::holds_alternative<control::Request>(decoded)) << row.line;
    const auto& request = std::get<control::Request>(decoded);
    EXPECT_EQ(request.id, row.id) << row.line;
    EXPECT_EQ(request.cmd, row.cmd) << row.line;
    EXPECT_EQ(request.args, row.args) << row.line;
  }
}

TEST(ControlProtocol, RejectsMalformedEnvelopesNamingTheField) {
  struct Row {
    std::string line;
    Json id;  // echoed when it could be read
    std::string message_contains;
  };
  const std::vector<Row> rows = {
      {"{nope", nullptr, "request: not valid JSON"},
      {"[1, 2]", nullptr, "request: expected an object, got array"},
      {R"({"id": 1})", 1, "request.cmd: missing"},
      {R"({"id": 2, "cmd": 5})", 2, "request.cmd: expected a string, got number"},
      {R"({"id": "x", "cmd": ""})", "x", "request.cmd: expected 1..64 bytes, got 0"},
      {R"({"id": 3, "cmd": "s", "args": [1]})", 3, "request.args: expected an object, got array"},
      {R"({"id": 4, "cmd": "s", "verb": 1})", 4, "request.verb: unknown field"},
      {R"({"id": 1.5, "cmd": "s"})", nullptr, "request.id: expected an integer or a string"},
      {R"({"id": true, "cmd": "s"})", nullptr, "request.id: expected an integer or a string"},
      {R"({"id": ")" + std::string(129, 'i') + R"(", "cmd": "s"})", nullptr, "request.id"},
      {"\"\xff\"", nullptr, "request: not valid JSON"},
  };
  for (const auto& row : rows) {
    const auto decoded = control::decode_request(row.line, 16);
    ASSERT_TRUE(std::holds_alternative<control::RequestError>(decoded)) << row.line;
    const auto& error = std::get<control::RequestError>(decoded);
    EXPECT_EQ(error.code, ErrorCode::bad_request) << row.line;
    EXPECT_EQ(error.id, row.id) << row.line;
    EXPECT_NE(error.message.find(row.message_contains), std::string::npos)
        << row.line << " -> " << error.message;
  }
}

std::string nested_request(int depth) {  // total JSON depth, the envelope being level 1
  std::string args;
  for (int i = 2; i < depth; ++i) args += "[";
  for (int i = 2; i < depth; ++i) args += "]";
  return R"({"id": 1, "cmd": "echo", "args": {"a": )" + (args.empty() ? std::string("0") : args) + "}}";
}

TEST(ControlProtocol, NestingBoundIsExact) {
  EXPECT_TRUE(std::holds_alternative<control::Request>(control::decode_request(nested_request(16), 16)));
  const auto deep = control::decode_request(nested_request(17), 16);
  ASSERT_TRUE(std::holds_alternative<control::RequestError>(deep));
  EXPECT_EQ(std::get<control::RequestError>(deep).message, "request: nested deeper than 16 levels");
}

TEST(ControlProtocol, EncodesRepliesAsSingleLines) {
  EXPECT_EQ(control::encode_result(7, Json{{"a", 1}}), "{\"id\":7,\"ok\":true,\"result\":{\"a\":1}}\n");
  EXPECT_EQ(control::encode_error("x", ErrorCode::wrong_state, "no session\nstart one"),
            "{\"error\":{\"code\":\"wrong_state\",\"message\":\"no session start "
            "one\"},\"id\":\"x\",\"ok\":false}\n");
  // What a request carried into a message (an unknown command's name, a key, the parser's "last
  // read") reaches the CLI's terminal: no control character, C0, DEL or C1, gets there raw.
  EXPECT_EQ(
      control::encode_error(1, ErrorCode::unknown_command, "unknown command \"a\x1b[2Jb\x7f\xc2\x9b\tc\"\r"),
      "{\"error\":{\"code\":\"unknown_command\",\"message\":\"unknown command "
      "\\\"a<U+001B>[2Jb<U+007F><U+009B><U+0009>c\\\" \"},\"id\":1,\"ok\":false}\n");
  // Other characters, as UTF-8, are left as they are: a degree sign is not a control.
  EXPECT_EQ(control::encode_error(2, ErrorCode::bad_args, "args.z\xc2\xb0: unknown field"),
            "{\"error\":{\"code\":\"bad_args\",\"message\":\"args.z\xc2\xb0: unknown field\"},\"id\":2,"
            "\"ok\":false}\n");
  // Envelope members cannot be overridden by a handler's fields.
  EXPECT_EQ(control::encode_progress(3, Json{{"id", 9}, {"event", "x"}, {"ok", true}, {"left_s", 2.5}}),
            "{\"event\":\"progress\",\"id\":3,\"left_s\":2.5}\n");
  // A handler's invalid UTF-8 is replaced, not thrown on.
  const std::string line = control::encode_result(nullptr, Json{{"s", std::string("a\xff")}});
  EXPECT_EQ(line, "{\"id\":null,\"ok\":true,\"result\":{\"s\":\"a\xEF\xBF\xBD\"}}\n");
}

TEST(ControlProtocol, FramerSplitsJoinsAndBoundsLines) {
  control::LineFramer framer(8);
  const auto feed = [&](std::string_view bytes) {
    framer.feed(std::span<const char>(bytes.data(), bytes.size()));
  };
  feed("ab");
  EXPECT_FALSE(framer.next_line().has_value());
  feed("c\r\n12345678\n\nxy");
  EXPECT_EQ(framer.next_line(), "abc");
  EXPECT_EQ(framer.next_line(), "12345678");  // exactly the limit
  EXPECT_EQ(framer.next_line(), "");
  EXPECT_FALSE(framer.next_line().has_value());
  feed("z\n");
  EXPECT_EQ(framer.next_line(), "xyz");
  EXPECT_FALSE(framer.overflowed());

  feed("123456789\nok\n");  // one over: the framing is lost for good
  EXPECT_FALSE(framer.next_line().has_value());
  EXPECT_TRUE(framer.overflowed());
  EXPECT_FALSE(framer.next_line().has_value());

  control::LineFramer endless(8);  // detected without waiting for a newline that may never come
  endless.feed(std::span<const char>("0123456789", 10));
  EXPECT_FALSE(endless.next_line().has_value());
  EXPECT_TRUE(endless.overflowed());
}

TEST(ControlProtocol, PeerAllowlistRule) {
  const uid_t own = 500;
  const std::vector<uid_t> uids = {1001};
  const std::vector<gid_t> gids = {200};
  struct Row {
    const char* what;
    control::PeerCredentials peer;
    bool allowed;
  };
  const std::vector<Row> rows = {
      {"root", {1, 0, 0, {}, false}, true},
      {"the daemon's own uid", {1, 500, 500, {}, false}, true},
      {"listed uid", {1, 1001, 1001, {}, false}, true},
      {"listed effective gid", {1, 1002, 200, {}, false}, true},
      {"listed supplementary group", {1, 1003, 1003, {27, 200}, true}, true},
      {"nothing listed", {1, 1004, 1004, {27, 100}, true}, false},
      {"gid equal to a listed uid", {1, 1005, 1001, {}, false}, false},
  };
  for (const auto& row : rows)
    EXPECT_EQ(control::peer_allowed(row.peer, own, uids, gids), row.allowed) << row.what;
  EXPECT_FALSE(control::peer_allowed({1, 1001, 1001, {}, false}, own, {}, {}));
}

TEST(ControlProtocol, ConfigValidationNamesTheKey) {
  EXPECT_FALSE(ControlConfig{}.validate().has_value());
  struct Row {
    void (*mutate)(ControlConfig&);
    const char* message;
  };
  const std::vector<Row> rows = {
      {[](ControlConfig& c) { c.max_clients = 0; }, "control.max_clients: expected 1..256, got 0"},
      {[](ControlConfig& c) { c.max_depth = 65; }, "control.max_depth: expected 2..64, got 65"},
      {[](ControlConfig& c) { c.max_request_bytes = 10; },
       "control.max_request_bytes: expected 256..16777216, got 10"},
      {[](ControlConfig& c) { c.max_in_flight = 0; }, "control.max_in_flight: expected 1..256, got 0"},
      {[](ControlConfig& c) { c.idle_timeout = std::chrono::seconds(-1); },
       "control.idle_timeout_s: expected 0..86400, got -1"},
      {[](ControlConfig& c) { c.socket_path = "run/x.sock"; },
       "control.socket_path: expected an absolute file path of at most 107 bytes, got \"run/x.sock\""},
      {[](ControlConfig& c) {
         c.allowed_gids = {10, static_cast<gid_t>(-1)};
       },
       "control.allowed_gids[1]: expected a gid, got 4294967295"},
  };
  for (const auto& row : rows) {
    ControlConfig config;
    row.mutate(config);
    EXPECT_EQ(config.validate().value_or("(valid)"), row.message);
  }
}

TEST(ControlProtocol, ReplyAnswersInternalWhenDroppedAndIgnoresLateCalls) {
  struct Capture final : ReplySink {
    std::vector<std::string> lines;
    std::vector<std::optional<ErrorCode>> finals;
    bool gone = false;
    void send_progress(const Json&, std::string line) override { lines.push_back(std::move(line)); }
    void send_final(const Json&, std::string line, std::optional<ErrorCode> error) override {
      lines.push_back(std::move(line));
      finals.push_back(error);
    }
    bool peer_gone() const override { return gone; }
  };
  auto sink = std::make_shared<Capture>();
  int abandoned = 0;
  {
    ControlReply reply(5, sink, {}, [&] { ++abandoned; });
    reply.progress(Json{{"n", 1}});
    EXPECT_FALSE(reply.done());
  }
  ASSERT_EQ(sink->lines.size(), 2u);
  EXPECT_EQ(sink->lines[1],
            control::encode_error(5, ErrorCode::internal, "the command ended without an answer"));
  EXPECT_EQ(abandoned, 1);
  {
    ControlReply reply(6, sink, {});
    EXPECT_TRUE(reply.finish(Json{{"x", 1}}));
    EXPECT_FALSE(reply.fail(ErrorCode::busy, "late"));
    EXPECT_FALSE(reply.finish());
    reply.progress(Json{{"late", true}});
  }
  ASSERT_EQ(sink->lines.size(), 3u);
  EXPECT_EQ(sink->lines[2], control::encode_result(6, Json{{"x", 1}}));
  {
    ControlReply orphan(7, std::weak_ptr<ReplySink>{}, {});  // the connection is long gone
    EXPECT_TRUE(orphan.peer_gone());
    EXPECT_TRUE(orphan.finish());
  }
  EXPECT_EQ(sink->lines.size(), 3u);
}

// ---------------------------------------------------------------------------------------------
// Test client: a blocking AF_UNIX socket, every wait bounded by poll().

class Client {
 public:
  explicit Client(const std::string& path) {
    fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    std::memcpy(address.sun_path, path.data(), path.size());
    connected_ =
        fd_ >= 0 && ::connect(fd_, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) == 0;
  }
  ~Client() { close(); }
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  bool connected() const { return connected_; }
  void close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  void shutdown_send() { ::shutdown(fd_, SHUT_WR); }

  bool send(std::string_view bytes) {
    while (!bytes.empty()) {
      pollfd p{fd_, POLLOUT, 0};
      if (::poll(&p, 1, 5000) <= 0) return false;
      const ssize_t n = ::send(fd_, bytes.data(), bytes.size(), MSG_NOSIGNAL);
      if (n <= 0) return false;
      bytes.remove_prefix(static_cast<std::size_t>(n));
    }
    return true;
  }
  bool send_line(std::string_view line) { return send(std::string(line) + "\n"); }

  /// The next line, or nullopt on timeout or end of stream (then eof() says which).
  std::optional<std::string> line(std::chrono::milliseconds timeout = 5s) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      if (const auto newline = buffer_.find('\n'); newline != std::string::npos) {
        std::string out = buffer_.substr(0, newline);
        buffer_.erase(0, newline + 1);
        return out;
      }
      if (eof_) return std::nullopt;
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) return std::nullopt;
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) continue;
      char chunk[65536];
      const ssize_t n = ::recv(fd_, chunk, sizeof(chunk), 0);
      if (n <= 0) {
        eof_ = true;  // end of stream or ECONNRESET (the server closed with our bytes unread)
        continue;
      }
      buffer_.append(chunk, static_cast<std::size_t>(n));
    }
  }

  Json reply(std::chrono::milliseconds timeout = 5s) {
    const auto text = line(timeout);
    if (!text) {
      ADD_FAILURE() << (eof_ ? "connection closed" : "timed out") << " waiting for a reply";
      return Json();
    }
    return Json::parse(*text, nullptr, /*allow_exceptions=*/false);
  }

  /// True if the server closes the connection within the timeout (lines still arriving are discarded).
  bool closed_by_server(std::chrono::milliseconds timeout = 5s) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (!eof_ && std::chrono::steady_clock::now() < deadline) {
      buffer_.clear();
      line(
          std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()));
    }
    return eof_;
  }

 private:
  int fd_ = -1;
  bool connected_ = false;
  bool eof_ = false;
  std::string buffer_;
};

std::string error_code(const Json& reply) {
  return reply.contains("error") ? reply["error"].value("code", "") : "";
}
std::string error_message(const Json& reply) {
  return reply.contains("error") ? reply["error"].value("message", "") : "";
}

template <typename Predicate>
bool eventually(Predicate predicate, std::chrono::milliseconds timeout = 5s) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (predicate()) return true;
    std::this_thread::sleep_for(5ms);
  }
  return predicate();
}

// ---------------------------------------------------------------------------------------------
// Server fixture with a fake handler

class ControlServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    config_.socket_path = (directory_.path() / "run" / "control.sock").string();  // run/ does not exist yet
    install_commands();
  }

  void TearDown() override { stop(); }

  void start() {
    server_ = std::make_unique<ControlServer>(io_, config_, commands_);
    thread_ = std::thread([this] { io_.run(); });
  }

  /// Runs \p f on the server's thread and returns its value (counters are only read there).
  template <typename F>
  auto on_io(F f) {
    std::packaged_task<decltype(f())()> task(std::move(f));
    auto result = task.get_future();
    boost::asio::post(io_, [&task] { task(); });
    if (result.wait_for(5s) != std::future_status::ready) {
      ADD_FAILURE() << "the io_context did not run the task";
      std::abort();  // the task refers to this frame
    }
    return result.get();
  }

  void stop() {
    if (!thread_.joinable()) return;
    on_io([this] {
      server_->close();
      return 0;
    });
    work_.reset();
    io_.stop();
    thread_.join();
  }

  ControlCounters counters() {
    return on_io([this] { return server_->counters(); });
  }

  // echo: args back. slow: progress `steps` times every `interval_ms`, then the result; stops when the
  // peer is gone. drop: keeps nothing. hold: keeps the reply. bad_args / throw: the handler throws.
  void install_commands() {
    commands_.add("echo", [](const Json& args, std::shared_ptr<ControlReply> reply) { reply->finish(args); });
    commands_.add("slow", [this](const Json& args, std::shared_ptr<ControlReply> reply) {
      const int steps = args.value("steps", 3);
      const auto interval = std::chrono::milliseconds(args.value("interval_ms", 30));
      auto timer = std::make_shared<boost::asio::steady_timer>(io_);
      tick(timer, std::move(reply), 1, steps, interval);
    });
    commands_.add("drop", [](const Json&, std::shared_ptr<ControlReply>) {});
    commands_.add("hold",
                  [this](const Json&, std::shared_ptr<ControlReply> reply) { held_.push_back(reply); });
    commands_.add("bad_args", [](const Json& args, std::shared_ptr<ControlReply> reply) {
      const auto point = json::expect_string(json::require(args, "args", "point"), "args.point");
      reply->finish(Json{{"point", point}});
    });
    commands_.add("throw",
                  [](const Json&, std::shared_ptr<ControlReply>) { throw std::runtime_error("boom"); });
    commands_.add("peer", [](const Json&, std::shared_ptr<ControlReply> reply) {
      const auto& peer = reply->peer();
      reply->finish(
          Json{{"pid", peer.pid}, {"uid", peer.uid}, {"gid", peer.gid}, {"groups_known", peer.groups_known}});
    });
    commands_.add("big", [](const Json& args, std::shared_ptr<ControlReply> reply) {
      reply->finish(Json{{"data", std::string(args.value("bytes", std::size_t{100000}), 'x')}});
    });
  }

  void tick(std::shared_ptr<boost::asio::steady_timer> timer, std::shared_ptr<ControlReply> reply, int step,
            int steps, std::chrono::milliseconds interval) {
    timer->expires_after(interval);
    timer->async_wait([this, timer, reply, step, steps, interval](const boost::system::error_code& ec) {
      if (ec) return;
      if (reply->peer_gone()) {
        ++gone_seen_;
        return;  // cancelled: the reply is dropped unanswered, which must be harmless
      }
      if (step > steps) {
        reply->finish(Json{{"steps", steps}});
        return;
      }
      reply->progress(Json{{"step", step}});
      tick(timer, reply, step + 1, steps, interval);
    });
  }

  boost::asio::io_context io_;
  boost::asio::executor_work_guard<boost::asio::io_context::executor_type> work_{io_.get_executor()};
  ControlCommandTable commands_;
  std::vector<std::shared_ptr<ControlReply>> held_;  // io thread only
  std::atomic<int> gone_seen_{0};
  launch::TempDir directory_{"fieldtrack-control"};
  ControlConfig config_;
  std::unique_ptr<ControlServer> server_;
  std::thread thread_;
};

TEST_F(ControlServerTest, CreatesDirectoryAndSocketWithTheirModes) {
  start();
  struct stat info {};
  ASSERT_EQ(::stat(config_.socket_path.c_str(), &info), 0);
  EXPECT_TRUE(S_ISSOCK(info.st_mode));
  EXPECT_EQ(info.st_mode & 07777, 0660u);
  ASSERT_EQ(::stat((directory_.path() / "run").c_str(), &info), 0);
  EXPECT_EQ(info.st_mode & 07777, 0750u);
}

TEST_F(ControlServerTest, EchoesIdsOfEitherType) {
  start();
  Client client(config_.socket_path);
  ASSERT_TRUE(client.connected());
  client.send_line(R"({"id": 41, "cmd": "echo", "args": {"point": "P1"}})");
  EXPECT_EQ(client.reply(), (Json{{"id", 41}, {"ok", true}, {"result", {{"point", "P1"}}}}));
  client.send(R"({"id": "q", "cmd": "echo"})"
              "\r\n\n");  // CRLF and a blank line are fine
  EXPECT_EQ(client.reply(), (Json{{"id", "q"}, {"ok", true}, {"result", Json::object()}}));
  client.send_line(R"({"cmd": "echo"})");
  EXPECT_EQ(client.reply(), (Json{{"id", nullptr}, {"ok", true}, {"result", Json::object()}}));
  const auto seen = counters();
  EXPECT_EQ(seen.requests, 3u);
  EXPECT_EQ(seen.connections_accepted, 1u);
  EXPECT_EQ(seen.clients, 1u);
  EXPECT_EQ(seen.to_json()["requests"], 3);
}

TEST_F(ControlServerTest, PipelinedRequestsAreAnsweredInOrder) {
  start();
  Client client(config_.socket_path);
  std::string batch;
  for (int i = 0; i < 50; ++i)
    batch += Json{{"id", i}, {"cmd", "echo"}, {"args", {{"n", i * i}}}}.dump() + "\n";
  ASSERT_TRUE(client.send(batch));
  for (int i = 0; i < 50; ++i) {
    const Json reply = client.reply();
    EXPECT_EQ(reply["id"], i);
    EXPECT_EQ(reply["result"]["n"], i * i);
  }
  EXPECT_EQ(counters().requests, 50u);
}

TEST_F(ControlServerTest, AsyncCommandsDoNotBlockOtherRequestsOrClients) {
  start();
  Client a(config_.socket_path), b(config_.socket_path), c(config_.socket_path);
  a.send(R"({"id": 1, "cmd": "slow", "args": {"steps": 3, "interval_ms": 40}})"
         "\n"
         R"({"id": 2, "cmd": "echo", "args": {"who": "a"}})"
         "\n");
  b.send_line(R"({"id": 1, "cmd": "slow", "args": {"steps": 2, "interval_ms": 30}})");
  c.send_line(R"({"id": 9, "cmd": "echo", "args": {"who": "c"}})");
  // The quick answers come first, on both connections, while the slow ones run.
  EXPECT_EQ(c.reply(), (Json{{"id", 9}, {"ok", true}, {"result", {{"who", "c"}}}}));
  EXPECT_EQ(a.reply(), (Json{{"id", 2}, {"ok", true}, {"result", {{"who", "a"}}}}));
  for (int step = 1; step <= 3; ++step) {
    EXPECT_EQ(a.reply(), (Json{{"id", 1}, {"event", "progress"}, {"step", step}}));
  }
  EXPECT_EQ(a.reply(), (Json{{"id", 1}, {"ok", true}, {"result", {{"steps", 3}}}}));
  EXPECT_EQ(b.reply()["step"], 1);
  EXPECT_EQ(b.reply()["step"], 2);
  EXPECT_EQ(b.reply(), (Json{{"id", 1}, {"ok", true}, {"result", {{"steps", 2}}}}));
  const auto seen = counters();
  EXPECT_EQ(seen.requests, 4u);
  EXPECT_EQ(seen.clients, 3u);
}

TEST_F(ControlServerTest, OversizeLineIsAnsweredTooLargeAndClosed) {
  config_.max_request_bytes = 256;
  start();
  Client client(config_.socket_path);
  client.send(R"({"id": 1, "cmd": "echo", "args": {"pad": ")" + std::string(300, 'p') + "\"}}\n");
  const Json reply = client.reply();
  EXPECT_EQ(reply["id"], nullptr);
  EXPECT_EQ(error_code(reply), "too_large");
  EXPECT_NE(error_message(reply).find("256"), std::string::npos);
  EXPECT_TRUE(client.closed_by_server());

  Client endless(config_.socket_path);  // no newline ever: still bounded
  endless.send(std::string(4096, '['));
  EXPECT_EQ(error_code(endless.reply()), "too_large");
  EXPECT_TRUE(endless.closed_by_server());
  EXPECT_EQ(counters().errors_of(ErrorCode::too_large), 2u);
  EXPECT_EQ(counters().requests, 0u);
}

TEST_F(ControlServerTest, InvalidJsonIsRejectedAndTheConnectionStaysUsable) {
  start();
  Client client(config_.socket_path);
  client.send("{nope\n");
  Json reply = client.reply();
  EXPECT_EQ(reply["id"], nullptr);
  EXPECT_EQ(reply["ok"], false);
  EXPECT_EQ(error_code(reply), "bad_request");
  EXPECT_EQ(error_message(reply).rfind("request: not valid JSON", 0), 0u);
  client.send_line(R"({"id": 5, "args": {}})");
  reply = client.reply();
  EXPECT_EQ(reply["id"], 5);
  EXPECT_EQ(error_message(reply), "request.cmd: missing");
  client.send_line(R"({"id": 6, "cmd": "echo", "args": {"still": "here"}})");
  EXPECT_EQ(client.reply()["result"]["still"], "here");
  const auto seen = counters();
  EXPECT_EQ(seen.errors_of(ErrorCode::bad_request), 2u);
  EXPECT_EQ(seen.requests, 1u);
}

TEST_F(ControlServerTest, NestingBeyondMaxDepthIsBadRequest) {
  config_.max_depth = 8;
  start();
  Client client(config_.socket_path);
  client.send(nested_request(9) + "\n" + nested_request(8) + "\n");
  const Json deep = client.reply();
  EXPECT_EQ(error_code(deep), "bad_request");
  EXPECT_EQ(error_message(deep), "request: nested deeper than 8 levels");
  EXPECT_EQ(client.reply()["ok"], true);
}

TEST_F(ControlServerTest, UnknownCommandIsAnsweredByTheCommandTable) {
  start();
  Client client(config_.socket_path);
  client.send_line(R"({"id": 1, "cmd": "calib.fly"})");
  const Json reply = client.reply();
  EXPECT_EQ(error_code(reply), "unknown_command");
  EXPECT_EQ(error_message(reply).rfind("unknown command \"calib.fly\" (known: bad_args, big, drop, echo", 0),
            0u);
  EXPECT_EQ(counters().errors_of(ErrorCode::unknown_command), 1u);
}

TEST_F(ControlServerTest, HandlerExceptionsBecomeBadArgsOrInternal) {
  start();
  Client client(config_.socket_path);
  client.send(R"({"id": 1, "cmd": "bad_args", "args": {}})"
              "\n"
              R"({"id": 2, "cmd": "throw"})"
              "\n");
  Json reply = client.reply();
  EXPECT_EQ(reply["id"], 1);
  EXPECT_EQ(error_code(reply), "bad_args");
  EXPECT_EQ(error_message(reply), "args.point: missing");
  reply = client.reply();
  EXPECT_EQ(reply["id"], 2);
  EXPECT_EQ(error_code(reply), "internal");
  EXPECT_EQ(error_message(reply), "throw: boom");
  EXPECT_EQ(counters().handler_exceptions, 2u);
}

TEST_F(ControlServerTest, ReplyDroppedUnfinishedAnswersInternal) {
  start();
  Client client(config_.socket_path);
  client.send_line(R"({"id": "d", "cmd": "drop"})");
  EXPECT_EQ(client.reply(),
            (Json{{"id", "d"},
                  {"ok", false},
                  {"error", {{"code", "internal"}, {"message", "the command ended without an answer"}}}}));
  const auto seen = counters();
  EXPECT_EQ(seen.abandoned_replies, 1u);
  EXPECT_EQ(seen.errors_of(ErrorCode::internal), 1u);
}

TEST_F(ControlServerTest, DisconnectDuringAsyncCommandIsSeenByTheHandler) {
  start();
  {
    Client client(config_.socket_path);
    client.send(R"({"id": 1, "cmd": "slow", "args": {"steps": 100, "interval_ms": 10}})"
                "\n"
                R"({"id": 2, "cmd": "hold"})"
                "\n");
    EXPECT_EQ(client.reply()["event"], "progress");
  }  // closed mid-command
  EXPECT_TRUE(eventually([&] { return gone_seen_.load() == 1; }));
  EXPECT_TRUE(on_io([this] { return held_.size() == 1 && held_[0]->peer_gone(); }));
  EXPECT_TRUE(on_io([this] { return held_[0]->finish(); }));  // sending into the void is harmless
  EXPECT_TRUE(eventually([&] { return counters().clients == 0; }));
  Client next(config_.socket_path);
  next.send_line(R"({"id": 3, "cmd": "echo"})");
  EXPECT_EQ(next.reply()["ok"], true);
}

TEST_F(ControlServerTest, HalfClosedClientStillGetsItsAnswers) {
  start();
  Client client(config_.socket_path);
  client.send_line(R"({"id": 1, "cmd": "slow", "args": {"steps": 2, "interval_ms": 20}})");
  client.shutdown_send();  // like `printf ... | socat - UNIX-CONNECT:...`
  EXPECT_EQ(client.reply()["step"], 1);
  EXPECT_EQ(client.reply()["step"], 2);
  EXPECT_EQ(client.reply()["result"]["steps"], 2);
  EXPECT_TRUE(client.closed_by_server());
}

TEST_F(ControlServerTest, DuplicateIdsAndTooManyInFlightAreRefused) {
  config_.max_in_flight = 2;
  start();
  Client client(config_.socket_path);
  client.send(R"({"id": 1, "cmd": "slow", "args": {"steps": 1, "interval_ms": 200}})"
              "\n"
              R"({"id": 1, "cmd": "echo"})"
              "\n"
              R"({"id": 2, "cmd": "slow", "args": {"steps": 1, "interval_ms": 200}})"
              "\n"
              R"({"id": 3, "cmd": "echo"})"
              "\n");
  Json reply = client.reply();
  EXPECT_EQ(reply["id"], 1);
  EXPECT_EQ(error_code(reply), "bad_request");
  EXPECT_EQ(error_message(reply), "request.id: 1 is already in flight on this connection");
  reply = client.reply();
  EXPECT_EQ(reply["id"], 3);
  EXPECT_EQ(error_code(reply), "busy");
  int finals = 0;
  for (int i = 0; i < 4; ++i) finals += client.reply().contains("ok") ? 1 : 0;  // 2 progress + 2 results
  EXPECT_EQ(finals, 2);
  client.send_line(R"({"id": 1, "cmd": "echo"})");  // the id is free again
  EXPECT_EQ(client.reply()["ok"], true);
}

TEST_F(ControlServerTest, PeerCredentialsComeFromTheKernel) {
  start();
  Client client(config_.socket_path);
  client.send_line(R"({"id": 1, "cmd": "peer"})");
  const Json result = client.reply()["result"];
  EXPECT_EQ(result["pid"], ::getpid());
  EXPECT_EQ(result["uid"], ::geteuid());
  EXPECT_EQ(result["gid"], ::getegid());
  EXPECT_EQ(result["groups_known"], true);
}

// Connects as another uid from a forked child (tests run as root) and returns the first line read.
std::string line_seen_as(uid_t uid, gid_t gid, std::vector<gid_t> groups, const std::string& path) {
  int pipe_fds[2];
  groups.push_back(gid);  // before fork(): the child only makes system calls
  if (::pipe(pipe_fds) != 0) return "pipe failed";
  const pid_t child = ::fork();
  if (child == 0) {
    ::close(pipe_fds[0]);
    if (::setgroups(groups.size(), groups.data()) != 0 || ::setgid(gid) != 0 || ::setuid(uid) != 0)
      ::_exit(2);
    const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    std::memcpy(address.sun_path, path.data(), path.size());
    if (::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) != 0) ::_exit(3);
    const char request[] = "{\"id\":1,\"cmd\":\"echo\"}\n";
    // A refused peer may already be closed by now (EPIPE); its one line is still there to read.
    (void)::send(fd, request, sizeof(request) - 1, MSG_NOSIGNAL);
    char buffer[512];
    pollfd p{fd, POLLIN, 0};
    ssize_t n = ::poll(&p, 1, 5000) > 0 ? ::read(fd, buffer, sizeof(buffer)) : -1;
    if (n > 0 && ::write(pipe_fds[1], buffer, static_cast<std::size_t>(n)) < 0) ::_exit(5);
    ::_exit(0);
  }
  ::close(pipe_fds[1]);
  std::string out;
  char buffer[512];
  ssize_t n = 0;
  while ((n = ::read(pipe_fds[0], buffer, sizeof(buffer))) > 0)
    out.append(buffer, static_cast<std::size_t>(n));
  ::close(pipe_fds[0]);
  int status = 0;
  ::waitpid(child, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) return "child failed: " + std::to_string(status);
  return out;
}

TEST_F(ControlServerTest, AllowlistDecidesForOtherUsers) {
  if (::geteuid() != 0) GTEST_SKIP() << "needs root to connect as another uid";
  config_.allowed_uids = {65001};
  config_.allowed_gids = {65100};
  start();
  // Open the file-system gate so that only the credential check decides.
  ASSERT_EQ(::chmod(directory_.path().c_str(), 0755), 0);
  ASSERT_EQ(::chmod((directory_.path() / "run").c_str(), 0755), 0);
  ASSERT_EQ(::chmod(config_.socket_path.c_str(), 0666), 0);
  const Json refused = Json::parse(line_seen_as(65002, 65002, {65003}, config_.socket_path), nullptr, false);
  EXPECT_EQ(error_code(refused), "not_permitted");
  EXPECT_EQ(error_message(refused),
            "uid 65002 gid 65002 is not in control.allowed_uids or control.allowed_gids");
  EXPECT_EQ(Json::parse(line_seen_as(65001, 65001, {}, config_.socket_path), nullptr, false)["ok"], true);
  EXPECT_EQ(Json::parse(line_seen_as(65003, 65100, {}, config_.socket_path), nullptr, false)["ok"], true);
  EXPECT_EQ(Json::parse(line_seen_as(65004, 65004, {65100}, config_.socket_path), nullptr, false)["ok"],
            true);
  const auto seen = counters();
  EXPECT_EQ(seen.connections_refused, 1u);
  EXPECT_EQ(seen.connections_accepted, 3u);
  EXPECT_EQ(seen.errors_of(ErrorCode::not_permitted), 1u);
}

TEST_F(ControlServerTest, ClientsBeyondMaxClientsGetBusy) {
  config_.max_clients = 2;
  start();
  Client a(config_.socket_path), b(config_.socket_path);
  a.send_line(R"({"id": 1, "cmd": "echo"})");
  b.send_line(R"({"id": 1, "cmd": "echo"})");
  EXPECT_EQ(a.reply()["ok"], true);
  EXPECT_EQ(b.reply()["ok"], true);
  Client c(config_.socket_path);
  const Json reply = c.reply();
  EXPECT_EQ(error_code(reply), "busy");
  EXPECT_EQ(error_message(reply), "2 clients already connected (control.max_clients)");
  EXPECT_TRUE(c.closed_by_server());
  a.close();
  EXPECT_TRUE(eventually([&] { return counters().clients == 1; }));
  Client d(config_.socket_path);
  d.send_line(R"({"id": 1, "cmd": "echo"})");
  EXPECT_EQ(d.reply()["ok"], true);
  EXPECT_EQ(counters().connections_busy, 1u);
}

TEST_F(ControlServerTest, ClientThatDoesNotReadIsDropped) {
  config_.max_output_bytes = 4096;
  start();
  Client client(config_.socket_path);
  std::string batch;
  for (int i = 0; i < 40; ++i)
    batch += Json{{"id", i}, {"cmd", "big"}, {"args", {{"bytes", 100000}}}}.dump() + "\n";
  client.send(batch);  // and never read: 4 MB of replies against a ~200 kB socket buffer
  EXPECT_TRUE(eventually([&] { return counters().dropped_slow == 1; }));
  EXPECT_TRUE(client.closed_by_server());
  EXPECT_EQ(counters().clients, 0u);
  Client other(config_.socket_path);  // the server is unaffected
  other.send_line(R"({"id": 1, "cmd": "echo"})");
  EXPECT_EQ(other.reply()["ok"], true);
}

TEST_F(ControlServerTest, IdleClientIsClosed) {
  config_.idle_timeout = std::chrono::seconds(1);
  start();
  Client idle(config_.socket_path);
  Client busy(config_.socket_path);
  busy.send_line(R"({"id": 1, "cmd": "slow", "args": {"steps": 1, "interval_ms": 1500}})");
  const auto started = std::chrono::steady_clock::now();
  EXPECT_TRUE(idle.closed_by_server(4s));
  EXPECT_GE(std::chrono::steady_clock::now() - started, 900ms);
  EXPECT_EQ(busy.reply()["step"], 1);  // in flight past the timeout: kept
  EXPECT_EQ(busy.reply()["ok"], true);
  EXPECT_EQ(counters().closed_idle, 1u);
}

TEST_F(ControlServerTest, StaleSocketFileIsReplaced) {
  std::filesystem::create_directory(directory_.path() / "run");
  {  // a socket file with nobody listening, as a crashed daemon leaves it
    const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    std::memcpy(address.sun_path, config_.socket_path.data(), config_.socket_path.size());
    ASSERT_EQ(::bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof(address)), 0);
    ::close(fd);
  }
  ASSERT_TRUE(std::filesystem::is_socket(config_.socket_path));
  start();
  Client client(config_.socket_path);
  client.send_line(R"({"id": 1, "cmd": "echo"})");
  EXPECT_EQ(client.reply()["ok"], true);
}

TEST_F(ControlServerTest, LiveSocketRefusesASecondServer) {
  start();
  boost::asio::io_context other_io;
  ControlCommandTable other_commands;
  try {
    ControlServer second(other_io, config_, other_commands);
    ADD_FAILURE() << "a second server started on a live socket";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "control.socket_path: " + config_.socket_path +
                                         ": another fieldtrackd is listening on it (stop it first)");
  }
  Client client(config_.socket_path);  // the first one is untouched
  client.send_line(R"({"id": 1, "cmd": "echo"})");
  EXPECT_EQ(client.reply()["ok"], true);
}

TEST_F(ControlServerTest, SomethingElseAtThePathIsLeftAlone) {
  std::filesystem::create_directory(directory_.path() / "run");
  std::ofstream(config_.socket_path) << "not a socket";
  try {
    ControlServer server(io_, config_, commands_);
    ADD_FAILURE() << "started over a regular file";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()),
              "control.socket_path: " + config_.socket_path + " exists and is not a socket");
  }
  EXPECT_TRUE(std::filesystem::is_regular_file(config_.socket_path));
  config_.max_clients = 0;
  EXPECT_THROW((ControlServer{io_, config_, commands_}), std::invalid_argument);
}

TEST_F(ControlServerTest, CloseRemovesTheSocketAndEndsConnections) {
  start();
  Client client(config_.socket_path);
  client.send_line(R"({"id": 1, "cmd": "hold"})");
  EXPECT_TRUE(eventually([&] { return on_io([this] { return held_.size() == 1; }); }));
  on_io([this] {
    server_->close();
    server_->close();  // idempotent
    return 0;
  });
  EXPECT_FALSE(std::filesystem::exists(config_.socket_path));
  EXPECT_TRUE(client.closed_by_server());
  EXPECT_TRUE(on_io([this] { return held_[0]->peer_gone(); }));
  Client late(config_.socket_path);
  EXPECT_FALSE(late.connected());
}

}  // namespace
}  // namespace fieldtrack::daemon
