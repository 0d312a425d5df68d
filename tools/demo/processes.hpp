// What the demo runs and talks to besides the simulator: a private temporary directory, the real
// fieldtrackd as a child process (its console log in a file there), and UDP sockets on loopback.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

namespace fieldtrack::demo {

/// A fresh directory under $TMPDIR, removed with everything in it unless keep() was called.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  void keep() { keep_ = true; }
  /// \brief Removes it now; true when it is gone.
  bool remove();

 private:
  std::filesystem::path path_;
  bool keep_ = false;
};

/// fieldtrackd as a child: started with --config, stopped with SIGTERM; killed if still running at
/// destruction (the demo failed half-way).
class DaemonProcess {
 public:
  DaemonProcess(std::filesystem::path binary, std::filesystem::path config, std::filesystem::path log);
  ~DaemonProcess();
  DaemonProcess(const DaemonProcess&) = delete;
  DaemonProcess& operator=(const DaemonProcess&) = delete;

  /// \brief Starts it; throws DemoError if it cannot be started or exits at once.
  void start();
  /// \brief True while the child has not exited (reaps it if it has).
  bool running();
  /// \brief SIGTERM, then waits up to \p grace; returns the exit status, 128 + signal when a
  /// signal ended it (SIGKILL after the grace).
  int terminate(std::chrono::milliseconds grace = std::chrono::seconds(10));
  /// \brief The last \p bytes of its log.
  std::string log_tail(std::size_t bytes = 2000) const;

 private:
  std::optional<int> reap(bool block);

  std::filesystem::path binary_;
  std::filesystem::path config_;
  std::filesystem::path log_;
  pid_t pid_ = -1;
};

/// A UDP socket bound to an ephemeral port of 127.0.0.1.
class UdpSocket {
 public:
  UdpSocket();
  ~UdpSocket();
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;

  int fd() const { return fd_; }
  std::uint16_t port() const { return port_; }
  /// \brief Sends one datagram to 127.0.0.1:\p port; false when the kernel refused it.
  bool send_to(std::uint16_t port, const std::string& datagram) const;
  /// \brief One datagram if one is waiting (never blocks).
  std::optional<std::string> receive_now() const;

 private:
  int fd_ = -1;
  std::uint16_t port_ = 0;
};

}  // namespace fieldtrack::demo
