// fieldtrackd's core: owns every component on one io_context and wires them together.
//
//   Driver ──samples──► LivePath (encoder history) ◄──POSE── PoseReceiver
//      │                    │ convert()
//      └──samples──► CalibrationService ──install──┘        TrackPublisher ──TRACK──► destinations
//                    (session, store, calib.*)               (WATCH subscribers)
//   ControlServer ──commands──► status, calib.*
//
// Everything runs on the io_context's one thread, so a calibration commit lands between two
// conversions: a TRACK uses the old calibration or the new one, never a mix. Timers: a 100 ms tick
// (session timeouts and progress, rates, throttled warnings), the systemd watchdog, a STATUS= line.
#pragma once

#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <chrono>
#include <deque>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "calibration_service.hpp"
#include "config.hpp"
#include "control_server.hpp"
#include "fieldtrack/drivers/driver.hpp"
#include "live_path.hpp"
#include "logging.hpp"
#include "pose_receiver.hpp"
#include "pose_wait.hpp"
#include "service_notifier.hpp"
#include "track_publisher.hpp"

namespace fieldtrack::daemon {

/// The daemon's release, in VERSION and status.
std::string_view daemon_version();

/// A counter's rate over the last couple of seconds.
class RateMeter {
 public:
  void add(std::chrono::steady_clock::time_point now, std::uint64_t count);
  double per_second() const;

 private:
  std::deque<std::pair<std::chrono::steady_clock::time_point, std::uint64_t>> points_;
};

class Daemon {
 public:
  /// \brief Builds and binds everything: the store is opened and its newest calibration loaded, the
  /// POSE, TRACK and control sockets are bound. Throws std::runtime_error / std::system_error naming
  /// what failed (a port in use, an unusable state directory, another daemon on the socket).
  /// \param config_file re-read on reload(); empty: reload has nothing to read.
  Daemon(boost::asio::io_context& io, DaemonConfig config, std::filesystem::path config_file = {});
  ~Daemon();
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  /// \brief Starts receiving, publishing, serving commands and opening the device; tells systemd
  /// READY=1.
  void start();
  /// \brief Closes every socket and the device and cancels the timers, so that io.run() returns.
  /// Idempotent.
  void stop();
  /// \brief SIGHUP: re-reads the config file, applies what can change while running (log.*,
  /// calibration.* when no session is active) and logs what needs a restart.
  /// \return one line saying what was applied and what was not.
  std::string reload();

  /// \brief The `status` command's result (docs/protocol.md §9.1).
  nlohmann::json status();

  std::uint16_t pose_port() const { return poses_.local_port(); }
  std::uint16_t track_port() const { return tracks_.local_port(); }
  const LivePath& live_path() const { return live_; }

 private:
  void on_sample(const drivers::Sample& sample);
  void on_link_state(drivers::LinkState state, const std::string& reason);
  void on_pose(const PoseMessage& pose);
  void publish(const std::vector<PoseMessage>& poses);
  void arm_wait_timer();
  void arm_tick();
  void tick();
  void arm_watchdog();
  void warn_throttled(std::string_view key, const std::string& message);
  std::string status_line();

  boost::asio::io_context& io_;
  DaemonConfig config_;
  std::filesystem::path config_file_;
  nlohmann::json config_json_;  ///< the file as loaded, to tell which sections a reload changes
  std::chrono::steady_clock::time_point started_;
  ServiceNotifier notifier_;
  LogThrottle throttle_;
  LivePath live_;
  CalibrationService calibration_;
  PoseReceiver poses_;
  TrackPublisher tracks_;
  ControlCommandTable commands_;
  ControlServer control_;
  drivers::Driver driver_;
  boost::asio::steady_timer tick_timer_;
  boost::asio::steady_timer watchdog_timer_;
  PoseWait pose_wait_;                    ///< live.max_wait_ms: POSEs waiting for their sample
  boost::asio::steady_timer wait_timer_;  ///< when the oldest wait runs out
  std::optional<std::chrono::steady_clock::time_point> wait_armed_;
  std::uint64_t realtime_steps_seen_ = 0;          ///< host_clock().steps() as of the last sample
  std::optional<transforms::AzEl> newest_angles_;  ///< the newest sample's, for status
  RateMeter pose_rate_;
  RateMeter track_rate_;
  std::uint64_t drops_seen_ = 0;
  int ticks_ = 0;
  bool running_ = false;
};

}  // namespace fieldtrack::daemon
