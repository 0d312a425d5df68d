// What every soak program shares: a private temp dir, a simulated 1 kHz streaming turntable on a pty
// in this process, the real fieldtrackd as a child process configured to read it (started, killed
// and restarted as often as a soak needs, always on the same state directory), its control socket,
// the loopback POSE and TRACK sockets, and the /proc readings (RSS, open descriptors) a soak
// compares before and after. The soaks run outside CI (docs/soak.md); this is their fixture.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "fieldtrack/drivers/simulator.hpp"
#include "fieldtrack/launch/daemon_process.hpp"
#include "fieldtrack/launch/loopback_udp.hpp"
#include "fieldtrack/launch/temp_dir.hpp"
#include "fieldtrack/protocol/control_client.hpp"

namespace fieldtrack::soak {

using Json = nlohmann::json;

/// A process's memory and descriptors, from /proc/PID/status and /proc/PID/fd.
struct ProcReading {
  std::size_t rss_kib = 0;
  std::size_t fds = 0;
};

/// \brief Reads \p pid's VmRSS and counts its open descriptors; throws std::runtime_error naming
/// the file when the process is gone.
ProcReading read_proc(pid_t pid);

/// \brief "RSS 5120 KiB, 14 fds".
std::string describe(const ProcReading& reading);

/// \brief fieldtrackd next to this program (build/soak/.. /bin/fieldtrackd).
std::filesystem::path default_daemon_path();

class Rig {
 public:
  /// \brief Makes the temp dir (`<tmp>/<name>-XXXXXX`) and starts the simulator in it.
  Rig(std::filesystem::path daemon_binary, const std::string& name);
  ~Rig();
  Rig(const Rig&) = delete;
  Rig& operator=(const Rig&) = delete;

  /// \brief Writes the config (the defaults below merged with \p patch), starts fieldtrackd, waits
  /// for READY=1 and connects a control client. Throws std::runtime_error with the log's tail.
  void start_daemon(const Json& patch = Json::object());
  /// \brief SIGKILL and reap; the exit status (128 + 9 expected).
  int kill_daemon();
  /// \brief SIGTERM and reap; the exit status (0 expected).
  int stop_daemon();

  drivers::Simulator& simulator() { return *simulator_; }
  launch::DaemonProcess& daemon() { return *daemon_; }
  daemon::control::ControlClient& control() { return *control_; }
  /// \brief `status`'s result; throws std::runtime_error when it fails.
  Json status();

  std::uint16_t pose_port() const { return pose_port_; }
  const launch::LoopbackUdpSocket& tracks() const { return tracks_; }
  const launch::LoopbackUdpSocket& sender() const { return sender_; }
  std::filesystem::path socket_path() const { return dir_.path() / "control.sock"; }
  std::filesystem::path state_dir() const { return dir_.path() / "state"; }
  std::filesystem::path log_file() const { return dir_.path() / "fieldtrackd.log"; }
  /// \brief Leaves the temp dir in place (after a failure, for a look).
  void keep() { dir_.keep(); }
  const std::filesystem::path& path() const { return dir_.path(); }

 private:
  std::filesystem::path binary_;
  launch::TempDir dir_;
  std::unique_ptr<drivers::Simulator> simulator_;
  launch::LoopbackUdpSocket tracks_;
  launch::LoopbackUdpSocket sender_;
  std::unique_ptr<launch::DaemonProcess> daemon_;
  std::unique_ptr<daemon::control::ControlClient> control_;
  std::uint16_t pose_port_ = 0;
};

/// A mark on the runway centerline, in the field frame.
struct Mark {
  const char* id;
  double x, y, z;
};
/// Two marks around the rig's station, about 60 degrees of azimuth apart: enough for a solve.
inline constexpr Mark kMarks[] = {{"P1", 0.0, 250.0, 0.0}, {"P3", 0.0, 410.0, 0.0}};

/// \brief Seconds on the steady clock since \p start.
double seconds_since(std::chrono::steady_clock::time_point start);

}  // namespace fieldtrack::soak
