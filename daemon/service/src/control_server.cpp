// The control socket server (see control_server.hpp and docs/protocol.md). One acceptor; one
// ControlConnection per admitted client, owned by the server and kept alive by its own pending
// operations. A connection reads into a LineFramer, decodes each line and calls the handler; replies
// come back through ReplySink into a per-connection output queue written with gathered async writes.
// Every limit is enforced here, so a handler never sees an oversized, too deep or malformed request.
#include "control_server.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <boost/asio/steady_timer.hpp>
#include <boost/asio/write.hpp>
#include <cerrno>
#include <cstring>
#include <deque>
#include <stdexcept>
#include <system_error>

#include "fieldtrack/drivers/errno_text.hpp"
#include "fieldtrack/protocol/json_fields.hpp"

namespace fieldtrack::daemon {

using Json = nlohmann::json;
using control::ErrorCode;
using Socket = boost::asio::local::stream_protocol::socket;

namespace {

constexpr std::size_t kReadChunk = std::size_t{16} * 1024;
constexpr std::size_t kMaxGather = 64;  // queued lines handed to one write
constexpr mode_t kDirectoryMode = 0750;
constexpr mode_t kSocketMode = 0660;
using drivers::errno_text;

void set_cloexec(int fd) {
  const int flags = ::fcntl(fd, F_GETFD);
  if (flags >= 0) ::fcntl(fd, F_SETFD, flags | FD_CLOEXEC);
}

// The runtime directory is created (not its parents): normally systemd's RuntimeDirectory= made it.
void prepare_directory(const std::string& socket_path) {
  const std::string directory = socket_path.substr(0, socket_path.rfind('/'));
  if (directory.empty()) return;  // a socket in "/" itself
  if (::mkdir(directory.c_str(), kDirectoryMode) == 0) {
    ::chmod(directory.c_str(), kDirectoryMode);  // exactly 0750, whatever the umask
    return;
  }
  const int error = errno;
  struct stat info {};
  if (error == EEXIST && ::stat(directory.c_str(), &info) == 0 && S_ISDIR(info.st_mode)) return;
  throw std::runtime_error(
      "control.socket_path: cannot create directory " + directory + ": " +
      (error == EEXIST ? std::string("exists and is not a directory") : errno_text(error)));
}

// A socket file nobody listens on is left over from a daemon that died; one with a listener is a
// daemon that is running, and is never taken over. Anything else at the path is not ours to delete.
void clear_stale_socket(const std::string& path) {
  struct stat info {};
  if (::lstat(path.c_str(), &info) != 0) {
    if (errno == ENOENT) return;
    throw std::runtime_error("control.socket_path: cannot stat " + path + ": " + errno_text(errno));
  }
  if (!S_ISSOCK(info.st_mode)) {
    throw std::runtime_error("control.socket_path: " + path + " exists and is not a socket");
  }
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd < 0) throw std::runtime_error("control.socket_path: socket(): " + errno_text(errno));
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  std::memcpy(address.sun_path, path.data(), path.size());
  const int result = ::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof(address));
  const int error = errno;
  ::close(fd);
  if (result == 0 || error == EAGAIN || error == EINPROGRESS) {
    throw std::runtime_error("control.socket_path: " + path +
                             ": another fieldtrackd is listening on it (stop it first)");
  }
  if (error != ECONNREFUSED) {
    throw std::runtime_error("control.socket_path: cannot probe " + path + ": " + errno_text(error));
  }
  if (::unlink(path.c_str()) != 0 && errno != ENOENT) {
    throw std::runtime_error("control.socket_path: cannot remove stale " + path + ": " + errno_text(errno));
  }
}

control::PeerCredentials read_peer_credentials(int fd) {
  ucred credentials{};
  socklen_t length = sizeof(credentials);
  if (::getsockopt(fd, SOL_SOCKET, SO_PEERCRED, &credentials, &length) != 0 ||
      length != sizeof(credentials)) {
    throw std::system_error(errno, std::generic_category(), "SO_PEERCRED");
  }
  control::PeerCredentials peer;
  peer.pid = credentials.pid;
  peer.uid = credentials.uid;
  peer.gid = credentials.gid;
#ifdef SO_PEERGROUPS
  // The groups the peer process had at connect() (Linux 4.13+), not the group database's idea of its
  // user: no NSS lookup on the io_context thread, and a process that dropped groups is not trusted.
  std::vector<gid_t> groups(16);
  for (int attempt = 0; attempt < 3; ++attempt) {
    socklen_t bytes = static_cast<socklen_t>(groups.size() * sizeof(gid_t));
    if (::getsockopt(fd, SOL_SOCKET, SO_PEERGROUPS, groups.data(), &bytes) == 0) {
      groups.resize(bytes / sizeof(gid_t));
      peer.groups = std::move(groups);
      peer.groups_known = true;
      break;
    }
    if (errno != ERANGE) break;
    groups.resize(bytes / sizeof(gid_t) + 1);
  }
#endif
  return peer;
}

// One line to a connection that is about to be closed without being admitted. The socket is fresh,
// so its send buffer is empty and a short line fits without blocking.
void refuse(Socket& socket, const std::string& line) {
  boost::system::error_code ignored;
  socket.non_blocking(true, ignored);
  socket.write_some(boost::asio::buffer(line), ignored);
  socket.shutdown(Socket::shutdown_both, ignored);
  socket.close(ignored);
}

}  // namespace

Json ControlCounters::to_json() const {
  Json by_code = Json::object();
  for (std::size_t i = 0; i < control::kErrorCodeCount; ++i) {
    by_code[std::string(control::to_string(static_cast<ErrorCode>(i)))] = errors[i];
  }
  return Json{{"clients", clients},
              {"connections_accepted", connections_accepted},
              {"connections_refused", connections_refused},
              {"connections_busy", connections_busy},
              {"requests", requests},
              {"errors", by_code},
              {"dropped_slow", dropped_slow},
              {"closed_idle", closed_idle},
              {"abandoned_replies", abandoned_replies},
              {"handler_exceptions", handler_exceptions}};
}

// ---------------------------------------------------------------------------------------------
// ControlReply

ControlReply::ControlReply(Json id, std::weak_ptr<ReplySink> sink, control::PeerCredentials peer,
                           std::function<void()> on_abandoned)
    : id_(std::move(id)),
      sink_(std::move(sink)),
      peer_(std::move(peer)),
      on_abandoned_(std::move(on_abandoned)) {}

ControlReply::~ControlReply() {
  if (done_) return;
  try {
    if (on_abandoned_) on_abandoned_();
    fail(ErrorCode::internal, "the command ended without an answer");
  } catch (...) {  // a destructor has nowhere to report to; the client then sees the connection close
  }
}

void ControlReply::progress(const Json& fields) {
  if (done_) return;
  const auto sink = sink_.lock();
  if (!sink || sink->peer_gone()) return;
  sink->send_progress(id_, control::encode_progress(id_, fields));
}

bool ControlReply::finish(const Json& result) {
  if (done_) return false;
  done_ = true;
  if (const auto sink = sink_.lock())
    sink->send_final(id_, control::encode_result(id_, result), std::nullopt);
  return true;
}

bool ControlReply::fail(ErrorCode code, std::string_view message) {
  if (done_) return false;
  done_ = true;
  if (const auto sink = sink_.lock()) sink->send_final(id_, control::encode_error(id_, code, message), code);
  return true;
}

bool ControlReply::peer_gone() const {
  const auto sink = sink_.lock();
  return !sink || sink->peer_gone();
}

// ---------------------------------------------------------------------------------------------
// ControlCommandTable

void ControlCommandTable::add(std::string cmd, Command command) {
  commands_[std::move(cmd)] = std::move(command);
}

void ControlCommandTable::handle(const std::string& cmd, const Json& args,
                                 std::shared_ptr<ControlReply> reply) {
  const auto it = commands_.find(cmd);
  if (it != commands_.end()) {
    it->second(args, std::move(reply));
    return;
  }
  std::string known;
  for (const auto& [name, unused] : commands_) known += (known.empty() ? "" : ", ") + name;
  reply->fail(ErrorCode::unknown_command, "unknown command \"" + cmd + "\" (known: " + known + ")");
}

// ---------------------------------------------------------------------------------------------
// ControlConnection

namespace detail {

class ControlConnection final : public ReplySink, public std::enable_shared_from_this<ControlConnection> {
 public:
  ControlConnection(ControlServer& server, Socket socket, control::PeerCredentials peer)
      : server_(&server),
        config_(server.config_),
        counters_(server.counters_),
        socket_(std::move(socket)),
        idle_timer_(socket_.get_executor()),
        framer_(config_.max_request_bytes),
        peer_(std::move(peer)) {}

  void start() {
    last_activity_ = std::chrono::steady_clock::now();
    arm_idle_timer(last_activity_);
    read_more();
  }

  /// \brief The server is going away: no more handler calls, no more sends.
  void detach() { server_ = nullptr; }

  void close() {
    if (gone_) return;
    const auto self = shared_from_this();  // forget() may drop the server's reference
    gone_ = true;
    idle_timer_.cancel();
    boost::system::error_code ignored;
    socket_.shutdown(Socket::shutdown_both, ignored);
    socket_.close(ignored);
    out_.clear();
    out_bytes_ = 0;
    in_flight_.clear();
    if (server_ != nullptr) server_->forget(this);
  }

  void send_progress(const Json& /*id*/, std::string line) override {
    if (peer_gone()) return;
    enqueue(std::move(line));
  }

  void send_final(const Json& id, std::string line, std::optional<ErrorCode> error) override {
    if (peer_gone()) return;
    in_flight_.erase(id.dump());
    last_activity_ = std::chrono::steady_clock::now();
    if (error) ++counters_->errors[static_cast<std::size_t>(*error)];
    enqueue(std::move(line));
    if (!gone_ && read_closed_ && in_flight_.empty()) close_after_flush();
  }

  bool peer_gone() const override { return gone_ || closing_; }

 private:
  void read_more() {
    socket_.async_read_some(boost::asio::buffer(read_buffer_),
                            [self = shared_from_this()](const boost::system::error_code& ec, std::size_t n) {
                              self->on_read(ec, n);
                            });
  }

  void on_read(const boost::system::error_code& ec, std::size_t n) {
    if (gone_ || closing_) return;
    if (ec == boost::asio::error::eof) return on_end_of_requests();
    if (ec) return close();
    framer_.feed(std::span<const char>(read_buffer_.data(), n));
    while (auto line = framer_.next_line()) {
      on_line(*line);
      if (peer_gone()) return;
    }
    if (framer_.overflowed()) {
      send_error(nullptr, ErrorCode::too_large,
                 "request: longer than control.max_request_bytes = " +
                     std::to_string(config_.max_request_bytes) + " bytes; closing the connection");
      return close_after_flush();
    }
    read_more();
  }

  // The client shut down its sending side: answer what is in flight, then close. A client that closed
  // completely (POLLHUP) is gone now, so its long commands can stop.
  void on_end_of_requests() {
    pollfd probe{socket_.native_handle(), POLLOUT, 0};
    if (::poll(&probe, 1, 0) > 0 && (probe.revents & (POLLHUP | POLLERR)) != 0) return close();
    read_closed_ = true;
    if (in_flight_.empty()) close_after_flush();
  }

  void on_line(const std::string& line) {
    last_activity_ = std::chrono::steady_clock::now();
    if (line.empty()) return;  // blank lines are keep-alives for people typing at socat
    auto decoded = control::decode_request(line, config_.max_depth);
    if (auto* error = std::get_if<control::RequestError>(&decoded)) {
      return send_error(error->id, error->code, error->message);
    }
    dispatch(std::get<control::Request>(std::move(decoded)));
  }

  void dispatch(const control::Request& request) {
    std::string key = request.id.dump();
    if (in_flight_.count(key) != 0) {
      return send_error(request.id, ErrorCode::bad_request,
                        "request.id: " + key + " is already in flight on this connection");
    }
    if (in_flight_.size() >= static_cast<std::size_t>(config_.max_in_flight)) {
      return send_error(request.id, ErrorCode::busy,
                        "request: " + std::to_string(config_.max_in_flight) +
                            " requests already in flight on this connection (control.max_in_flight)");
    }
    if (server_ == nullptr) return;
    in_flight_.insert(std::move(key));
    ++counters_->requests;
    auto reply = std::make_shared<ControlReply>(request.id, weak_from_this(), peer_,
                                                [counters = counters_] { ++counters->abandoned_replies; });
    try {
      server_->handler_.handle(request.cmd, request.args, reply);
    } catch (const json::FieldError& e) {
      ++counters_->handler_exceptions;
      reply->fail(ErrorCode::bad_args, e.what());
    } catch (const std::exception& e) {
      ++counters_->handler_exceptions;
      reply->fail(ErrorCode::internal, request.cmd + ": " + e.what());
    } catch (...) {
      ++counters_->handler_exceptions;
      reply->fail(ErrorCode::internal, request.cmd + ": unknown exception");
    }
  }

  void send_error(const Json& id, ErrorCode code, const std::string& message) {
    ++counters_->errors[static_cast<std::size_t>(code)];
    enqueue(control::encode_error(id, code, message));
  }

  // A single reply larger than the limit is still sent; the limit is on what a client leaves unread.
  void enqueue(std::string line) {
    if (gone_) return;
    if (!out_.empty() && out_bytes_ + line.size() > config_.max_output_bytes) {
      ++counters_->dropped_slow;
      return close();
    }
    out_bytes_ += line.size();
    out_.push_back(std::move(line));
    if (writing_ == 0) write_next();
  }

  void write_next() {
    std::vector<boost::asio::const_buffer> buffers;
    for (std::size_t i = 0; i < out_.size() && i < kMaxGather; ++i)
      buffers.push_back(boost::asio::buffer(out_[i]));
    writing_ = buffers.size();
    boost::asio::async_write(socket_, buffers,
                             [self = shared_from_this()](const boost::system::error_code& ec, std::size_t) {
                               self->on_written(ec);
                             });
  }

  void on_written(const boost::system::error_code& ec) {
    if (gone_) return;
    if (ec) return close();
    for (; writing_ > 0; --writing_) {
      out_bytes_ -= out_.front().size();
      out_.pop_front();
    }
    if (!out_.empty()) return write_next();
    if (closing_) close();
  }

  void close_after_flush() {
    closing_ = true;
    if (writing_ == 0 && out_.empty()) close();
  }

  // Idle means nothing in flight and no request or answer for idle_timeout: a long calib.sight keeps
  // its client.
  void arm_idle_timer(std::chrono::steady_clock::time_point from) {
    if (config_.idle_timeout.count() == 0) return;
    idle_timer_.expires_at(from + config_.idle_timeout);
    idle_timer_.async_wait([self = shared_from_this()](const boost::system::error_code& ec) {
      if (ec || self->gone_) return;
      const auto now = std::chrono::steady_clock::now();
      if (!self->in_flight_.empty() || self->writing_ > 0) return self->arm_idle_timer(now);
      if (now - self->last_activity_ < self->config_.idle_timeout)
        return self->arm_idle_timer(self->last_activity_);
      ++self->counters_->closed_idle;
      self->close();
    });
  }

  ControlServer* server_;
  const ControlConfig config_;  // a copy: pending handlers may outlive the server
  std::shared_ptr<ControlCounters> counters_;
  Socket socket_;
  boost::asio::steady_timer idle_timer_;
  std::array<char, kReadChunk> read_buffer_{};
  control::LineFramer framer_;
  control::PeerCredentials peer_;
  std::deque<std::string> out_;
  std::size_t out_bytes_ = 0;
  std::size_t writing_ = 0;          // lines of out_ in the current write
  std::set<std::string> in_flight_;  // dumped ids
  std::chrono::steady_clock::time_point last_activity_;
  bool read_closed_ = false;  // the client half-closed
  bool closing_ = false;      // flushing, then closing; nothing more is sent
  bool gone_ = false;
};

}  // namespace detail

// ---------------------------------------------------------------------------------------------
// ControlServer

ControlServer::ControlServer(boost::asio::io_context& io, const ControlConfig& config,
                             ControlHandler& handler)
    : config_(config),
      handler_(handler),
      acceptor_(io),
      counters_(std::make_shared<ControlCounters>()),
      alive_(std::make_shared<bool>(true)),
      own_uid_(::geteuid()) {
  if (const auto error = config_.validate()) throw std::invalid_argument(*error);
  const std::string& path = config_.socket_path;
  prepare_directory(path);
  clear_stale_socket(path);
  try {
    acceptor_.open();
    set_cloexec(acceptor_.native_handle());
    acceptor_.bind(boost::asio::local::stream_protocol::endpoint(path));
  } catch (const boost::system::system_error& e) {
    throw std::runtime_error("control.socket_path: cannot bind " + path + ": " + e.code().message());
  }
  // Before listen() nobody can connect, so the mode is in place before the first client.
  struct stat info {};
  if (::chmod(path.c_str(), kSocketMode) != 0 || ::stat(path.c_str(), &info) != 0) {
    const int error = errno;
    ::unlink(path.c_str());
    throw std::runtime_error("control.socket_path: cannot chmod " + path + ": " + errno_text(error));
  }
  socket_dev_ = info.st_dev;
  socket_ino_ = info.st_ino;
  boost::system::error_code ec;
  acceptor_.listen(boost::asio::socket_base::max_listen_connections, ec);
  if (ec) {
    ::unlink(path.c_str());
    throw std::runtime_error("control.socket_path: cannot listen on " + path + ": " + ec.message());
  }
  open_ = true;
  accept_next();
}

ControlServer::~ControlServer() {
  try {
    close();
  } catch (...) {  // a destructor must not throw; close() only fails when the process is already dying
  }
}

void ControlServer::close() {
  if (!open_) return;
  open_ = false;
  *alive_ = false;
  boost::system::error_code ignored;
  acceptor_.close(ignored);
  retry_timer_.reset();
  auto connections = std::move(connections_);
  connections_.clear();
  for (auto& [raw, connection] : connections) {
    connection->detach();
    connection->close();
  }
  counters_->clients = 0;
  struct stat info {};
  if (::lstat(config_.socket_path.c_str(), &info) == 0 && info.st_dev == socket_dev_ &&
      info.st_ino == socket_ino_) {
    ::unlink(config_.socket_path.c_str());
  }
}

void ControlServer::accept_next() {
  acceptor_.async_accept([this, alive = alive_](const boost::system::error_code& ec, Socket socket) {
    if (!*alive) return;
    if (!ec) {
      admit(std::move(socket));
      return accept_next();
    }
    if (ec == boost::asio::error::operation_aborted) return;
    // Out of descriptors or similar: try again shortly instead of spinning on the error.
    if (!retry_timer_) retry_timer_ = std::make_unique<boost::asio::steady_timer>(acceptor_.get_executor());
    retry_timer_->expires_after(std::chrono::milliseconds(100));
    retry_timer_->async_wait([this, alive](const boost::system::error_code& wait_ec) {
      if (!wait_ec && *alive) accept_next();
    });
  });
}

void ControlServer::admit(Socket socket) {
  set_cloexec(socket.native_handle());
  control::PeerCredentials peer;
  try {
    peer = read_peer_credentials(socket.native_handle());
  } catch (const std::system_error&) {
    ++counters_->connections_refused;
    ++counters_->errors[static_cast<std::size_t>(ErrorCode::not_permitted)];
    return refuse(socket,
                  control::encode_error(nullptr, ErrorCode::not_permitted, "cannot read peer credentials"));
  }
  if (!control::peer_allowed(peer, own_uid_, config_.allowed_uids, config_.allowed_gids)) {
    ++counters_->connections_refused;
    ++counters_->errors[static_cast<std::size_t>(ErrorCode::not_permitted)];
    return refuse(
        socket, control::encode_error(nullptr, ErrorCode::not_permitted,
                                      "uid " + std::to_string(peer.uid) + " gid " + std::to_string(peer.gid) +
                                          " is not in control.allowed_uids or control.allowed_gids"));
  }
  if (connections_.size() >= static_cast<std::size_t>(config_.max_clients)) {
    ++counters_->connections_busy;
    ++counters_->errors[static_cast<std::size_t>(ErrorCode::busy)];
    return refuse(socket, control::encode_error(nullptr, ErrorCode::busy,
                                                std::to_string(config_.max_clients) +
                                                    " clients already connected (control.max_clients)"));
  }
  auto connection = std::make_shared<detail::ControlConnection>(*this, std::move(socket), std::move(peer));
  connections_.emplace(connection.get(), connection);
  ++counters_->connections_accepted;
  counters_->clients = connections_.size();
  connection->start();
}

void ControlServer::forget(detail::ControlConnection* connection) {
  connections_.erase(connection);
  counters_->clients = connections_.size();
}

}  // namespace fieldtrack::daemon
