// A daemon as a child process, started the way systemd starts a Type=notify service: NOTIFY_SOCKET
// names a datagram socket this object binds, and start() returns once the child sent READY=1 there.
// Its standard output and error are appended to a log file. The child gets SIGTERM when the thread that
// started it ends (PR_SET_PDEATHSIG), so a crashed test or tool leaves no daemon behind.
//
// The callers are multi-threaded (simulator, io_context and receiver threads), so between fork()
// and execve() the child only makes async-signal-safe system calls: argv, envp, the signal mask and
// the log file descriptor are all made before fork().
#pragma once

#include <sys/types.h>

#include <chrono>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace fieldtrack::launch {

struct DaemonOptions {
  std::filesystem::path binary;
  std::vector<std::string> arguments;   ///< after argv[0]
  std::filesystem::path log_file;       ///< standard output and error, appended
  std::filesystem::path notify_socket;  ///< where the notify socket is bound (under 108 bytes)
  /// NAME=value settings over the inherited environment. The inherited NOTIFY_SOCKET and WATCHDOG_*
  /// never reach the child: it reports to this object, not to whatever started the caller.
  std::vector<std::string> environment;
  /// Keeps reading the notify socket after READY=1, for notifications() and wait_for_notification().
  /// Off by default: sd_notify blocks on a full socket nobody reads, so the socket is closed once
  /// the child is ready.
  bool keep_notify_socket = false;
};

class DaemonProcess {
 public:
  explicit DaemonProcess(DaemonOptions options);
  /// \brief SIGKILL and reap, if it still runs (the caller failed half-way).
  ~DaemonProcess();
  DaemonProcess(const DaemonProcess&) = delete;
  DaemonProcess& operator=(const DaemonProcess&) = delete;

  /// \brief Starts it and waits up to \p timeout for READY=1.
  /// \throw std::runtime_error naming what failed (not executable, exited with its status, no
  /// READY=1 in time), with the end of its log.
  void start(std::chrono::milliseconds timeout = std::chrono::seconds(20));

  /// \brief True while the child has not exited (reaps it if it has).
  bool running();
  pid_t pid() const { return pid_; }
  void signal(int signal) const;
  /// \brief SIGTERM, then SIGKILL after \p grace; the exit status (128 + signal when one ended it),
  /// also when it had exited before; -1 if it never started.
  int terminate(std::chrono::milliseconds grace = std::chrono::seconds(10));
  /// \brief For a child already told to stop: waits up to \p grace for it to exit, then SIGKILL; the
  /// exit status as terminate(). Sends no second SIGTERM, which could reach a daemon whose handler is
  /// already gone and end it by the signal instead of its own exit.
  int wait_exit(std::chrono::milliseconds grace = std::chrono::seconds(10));
  /// \brief SIGKILL and reap; the exit status as terminate().
  int kill();

  /// \brief The notify messages not returned before (READY=1's among them on the first call), and
  /// those that arrive within \p window. Needs DaemonOptions::keep_notify_socket.
  std::vector<std::string> notifications(std::chrono::milliseconds window);
  /// \brief Reads notify messages, the unreturned ones first, until one holds the line \p line
  /// (e.g. "READY=1", which fieldtrackd sends again when a reload is done); false if none does
  /// within \p timeout. The messages read are consumed. Needs DaemonOptions::keep_notify_socket.
  bool wait_for_notification(std::string_view line, std::chrono::milliseconds timeout);

  std::string log() const;
  /// \brief The last \p bytes of the log, "..." in front when cut.
  std::string log_tail(std::size_t bytes = 2000) const;

  /// \brief "exit N" or "signal N" for an exit status as terminate() returns it.
  static std::string describe_exit(int status);

 private:
  std::optional<int> reap(bool block);
  void bind_notify_socket();
  void close_notify_socket();
  void require_notify_socket(const char* caller) const;
  std::optional<std::string> receive_notification(std::chrono::milliseconds timeout);

  DaemonOptions options_;
  pid_t pid_ = -1;
  std::optional<int> exit_status_;
  int notify_fd_ = -1;
  std::vector<std::string> unread_;
};

}  // namespace fieldtrack::launch
