// A virtual turntable on the master side of a pty: it speaks Pelco-D, FLIR PTU or the streaming
// protocol, so a driver under test goes through the real serial path. It owns one thread, paces
// itself to its configured baud (a pty has none), moves with slew-rate and acceleration limits,
// reports quantised, noisy encoder angles, and can be unplugged, replugged and told to inject
// garbage, split frames and corrupted frames. true_angles() gives the ground truth to test against.
//
// The stable path (a symlink in a directory the simulator owns, named like a /dev/serial/by-id
// entry) is what a driver should be configured with: unplug() closes the pty master and removes
// the link; replug() opens a fresh pty and points the link at its slave.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "fieldtrack/drivers/config.hpp"
#include "fieldtrack/drivers/sample.hpp"
#include "fieldtrack/transforms/station.hpp"
#include "fieldtrack/transforms/turntable.hpp"

namespace fieldtrack::drivers {

struct SimulatorConfig {
  Protocol protocol = Protocol::kStream;
  std::uint32_t baud = 921600;  // virtual line speed: replies and frames are paced to it
  double stream_rate_hz = 1000.0;
  transforms::StationPose station;  // the true pose of the turntable in G
  transforms::AzEl initial;         // docs/geometry.md angles at start
  double slew_rate_deg_s = 60.0;
  double acceleration_deg_s2 = 180.0;
  double noise_arcsec = 20.0;               // 1 sigma, per axis, per reading
  double quantum_arcsec = 0.0;              // encoder step before the protocol's own; 0 = none
  double flir_resolution_arcsec = 46.2857;  // FLIR PTU arc-seconds per position (PR / TR)
  /// How the device's raw angles relate to docs/geometry.md (same meaning as in DriverConfig): raw =
  /// zero_offset + sign * geometry. A driver configured with the same values reproduces the truth.
  AxisConfig azimuth;
  AxisConfig elevation;
  PelcoConfig pelco;
  std::chrono::microseconds latency{200};             // encoder latch to first bit on the wire
  double clock_drift_ppm = 40.0;                      // device clock rate error (streaming protocol)
  std::chrono::microseconds clock_offset{123456789};  // device clock reading at simulator start
  bool flir_echo = true;                              // a PTU powers up echoing; the driver sends ED
  std::string link_dir;   // where the by-id-style symlink goes; "" = a new temp dir
  std::string link_name;  // "" = usb-fieldtrack_sim_<protocol>-if00-port0
  std::uint64_t seed = 1;
};

/// \brief Fault-injection and traffic counters; a test compares them with the driver's Counters.
struct SimulatorStats {
  std::uint64_t frames_sent = 0;       // frames and replies written (corrupted ones included)
  std::uint64_t corrupted_frames = 0;  // frames sent with one covered byte altered
  std::uint64_t garbage_bytes = 0;     // bytes written that are no part of any frame
  std::uint64_t split_frames = 0;      // frames written in two parts with a pause between
  std::uint64_t dropped_frames = 0;    // not written because the pty was full (nobody reading)
  std::uint64_t commands = 0;          // well-formed commands received from the host
  std::uint64_t moves = 0;             // absolute moves among them
  std::uint64_t plug_cycles = 0;       // replugs
};

/// \brief Probabilities per outgoing frame, drawn from the simulator's seeded generator.
struct FaultRates {
  double corrupt = 0.0;
  double garbage = 0.0;  // a burst of 1..16 bytes before the frame
  double split = 0.0;
};

class Simulator {
 public:
  /// \brief Opens the first pty and the link; throws std::runtime_error if it cannot.
  explicit Simulator(SimulatorConfig config);
  ~Simulator();  // stops the thread, closes the pty, removes the link (and its temp dir)
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  /// \brief The stable by-id-style path to give the driver.
  std::string path() const;
  /// \brief The current pty slave (/dev/pts/N), empty while unplugged.
  std::string pty_path() const;

  /// \brief Slews to docs/geometry.md angles within the rate and acceleration limits.
  void slew_to(transforms::AzEl target);
  /// \brief Slews until the line of sight falls on \p point_G (field frame), using the station pose.
  void point_at(const Eigen::Vector3d& point_G);
  /// \brief Follows a scripted trajectory (docs/geometry.md angles against host time), within the limits.
  void follow(std::function<transforms::AzEl(UnixTime)> trajectory);
  /// \brief Stops where it is.
  void hold();

  void unplug();
  void replug();
  bool plugged() const;

  void inject_garbage(std::size_t bytes);
  void inject_split_frames(int count);
  void inject_corrupted_frames(int count);
  void set_fault_rates(FaultRates rates);
  /// \brief Holds every byte the device sends for \p duration from now, as a loaded kernel holds
  /// tty bytes from their reader, then releases them in one burst. The device meanwhile latches,
  /// answers and streams on its own clock, so the held frames carry the times they were made.
  void stall(std::chrono::nanoseconds duration);
  /// \brief Pelco-D: \p count times, right after one of the head's replies, a second controller on
  /// the same bus asks the head for its pan and gets an answer (both on the line, well-formed).
  /// The answer reads 40 degrees off the truth, so that a test can tell it from the head's own.
  void inject_second_controller(int count);

  /// \brief True docs/geometry.md angles at host time \p t, interpolated from the motion history (the
  /// last 60 s; outside it, the nearest end).
  transforms::AzEl true_angles(UnixTime t) const;
  /// \brief The host time at which the frame with this sequence number latched (streaming), if kept.
  std::optional<UnixTime> latch_time(std::uint32_t sequence) const;
  SimulatorStats stats() const;
  const SimulatorConfig& config() const;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fieldtrack::drivers
