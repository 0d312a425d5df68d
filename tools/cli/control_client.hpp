// A blocking client of fieldtrackd's control socket (docs/protocol.md): one AF_UNIX stream
// connection speaking JSON lines, one request at a time. call() sends a request with a fresh id,
// hands each progress event to a callback and returns the final reply. Everything that keeps the
// daemon from answering (no socket, no permission, the daemon closing the connection or sending
// something that is not a reply) throws ClientError with the exit status and a one-line reason;
// an answer that is an error (`"ok": false`) is returned, not thrown.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

namespace fieldtrack::cli {

/// The socket when --socket is not given and FIELDTRACK_SOCKET is not set.
inline constexpr std::string_view kDefaultSocketPath = "/run/fieldtrack/control.sock";

/// \brief The socket to use: \p flag (from --socket) if given, else $FIELDTRACK_SOCKET if set and
/// non-empty, else kDefaultSocketPath.
std::string resolve_socket_path(const std::optional<std::string>& flag);

/// The daemon could not be asked or did not answer; status is the process exit status to use.
class ClientError : public std::runtime_error {
 public:
  ClientError(int status, const std::string& reason) : std::runtime_error(reason), status_(status) {}
  int status() const { return status_; }

 private:
  int status_;
};

/// The final reply to one request. (The NOLINT: nlohmann's destructor may allocate while it
/// flattens nested values, which clang-tidy sees escaping the implicit noexcept members.)
struct DaemonReply {  // NOLINT(bugprone-exception-escape)
  bool ok = false;
  nlohmann::json result;      ///< the result object when ok
  std::string error_code;     ///< protocol.md §4 code when !ok
  std::string error_message;  ///< one line for a person when !ok
};

class ControlClient {
 public:
  using ProgressHandler = std::function<void(const nlohmann::json& event)>;

  /// \brief Connects to \p socket_path. Throws ClientError: status 2 for a path that cannot be a
  /// socket address, 1 when nothing listens there or permission is denied.
  /// \param reply_timeout longest silence (no progress, no reply) tolerated while waiting.
  explicit ControlClient(std::string socket_path,
                         std::chrono::milliseconds reply_timeout = std::chrono::seconds(60));
  ~ControlClient();
  ControlClient(const ControlClient&) = delete;
  ControlClient& operator=(const ControlClient&) = delete;

  /// \brief Sends `{"id":N,"cmd":cmd,"args":args}` and waits for its final reply, calling
  /// \p on_progress for each progress event on the way. Throws ClientError (status 1) when the
  /// connection fails or the daemon's lines are not replies.
  DaemonReply call(std::string_view cmd, const nlohmann::json& args = nlohmann::json::object(),
                   const ProgressHandler& on_progress = {});

  const std::string& socket_path() const { return path_; }

 private:
  void open_socket();
  void reconnect_if_closed();
  void send_line(const std::string& line);
  std::optional<std::string> read_line();  ///< nullopt at end of stream
  [[noreturn]] void closed_by_daemon() const;

  std::string path_;
  std::chrono::milliseconds reply_timeout_;
  int fd_ = -1;
  std::string buffer_;
  std::int64_t next_id_ = 1;
};

}  // namespace fieldtrack::cli
