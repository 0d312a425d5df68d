// The turntable driver the daemon talks to: one serial device, one protocol, running on the
// daemon's io_context. Samples arrive through a callback on that io_context's thread; status() and
// capabilities() are plain structs. A device that goes away is a state ("disconnected"), never an
// exit: the driver reopens the configured path on a backoff timer.
//
// Error policy: the constructor throws std::invalid_argument for an invalid config; nothing on the
// running path throws. Bad bytes are counted and never delivered.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "fieldtrack/drivers/config.hpp"
#include "fieldtrack/drivers/sample.hpp"
#include "fieldtrack/transforms/turntable.hpp"

namespace boost::asio {
class io_context;
}

namespace fieldtrack::drivers {

struct Capabilities {
  double azimuth_resolution_rad = 0.0;  // one count of the device; 0 while unknown (FLIR before PR)
  double elevation_resolution_rad = 0.0;
  double nominal_rate_hz = 0.0;  // expected sample rate at the configured baud
};

struct Counters {
  std::uint64_t frames_ok = 0;         // frames that decoded and passed every check
  std::uint64_t checksum_errors = 0;   // well-framed candidates whose checksum failed
  std::uint64_t framing_errors = 0;    // bad length/type/command, unparseable lines
  std::uint64_t bytes_skipped = 0;     // bytes discarded while resynchronising
  std::uint64_t reconnects = 0;        // successful opens after the first
  std::uint64_t samples = 0;           // samples delivered to the callback
  std::uint64_t frames_lost = 0;       // streaming protocol: gaps in the sequence counter
  std::uint64_t timeouts = 0;          // polled protocols: queries without a reply
  std::uint64_t device_errors = 0;     // error replies and limit messages from the device
  std::uint64_t open_failures = 0;     // failed attempts to open the configured path
  std::uint64_t writes_dropped = 0;    // commands not sent: the line was closed or its queue full
  std::uint64_t bad_device_times = 0;  // streaming protocol: frames whose device time no clock can have
  std::uint64_t unsolicited = 0;       // polled protocols: well-formed frames that answer no query in flight
};

/// How far the samples' host times can be trusted (docs/drivers.md, "Time stamps").
struct ClockStatus {
  /// Streaming protocol: how far the device-clock mapping may be off now. nullopt when the device
  /// has no clock (polled protocols) or before its first sample.
  std::optional<std::chrono::nanoseconds> uncertainty;
  double drift_ppm = 0.0;                      // host rate against the device clock's, minus one, in ppm
  std::uint64_t delayed_samples = 0;           // samples that arrived over 1 ms later than the envelope
  std::uint64_t tracker_resets = 0;            // the device clock restarted (went back or leapt ahead)
  std::uint64_t realtime_steps = 0;            // wall-clock steps this process has followed
  std::optional<UnixTime> last_realtime_step;  // when the last one was followed (new time scale)
};

enum class LinkState { kStopped, kConnecting, kConnected, kDisconnected };

struct Status {
  LinkState state = LinkState::kStopped;
  bool connected = false;
  double sample_rate_hz = 0.0;  // measured over the last second or so
  std::optional<std::chrono::nanoseconds> last_sample_age;
  Counters counters;
  ClockStatus clock;
  /// Why the link last went down or an open failed; empty if never, and cleared when the link
  /// opens again (the log keeps the history).
  std::string last_error;
};

enum class CommandResult { kAccepted, kNotConnected, kOutOfRange };

using SampleCallback = std::function<void(const Sample&)>;
/// \brief Called on every change of LinkState with the reason (e.g. "read: Input/output error").
using StateCallback = std::function<void(LinkState, const std::string& reason)>;

class Driver {
 public:
  /// \brief Throws std::invalid_argument with config.validate()'s message if the config is invalid.
  Driver(boost::asio::io_context& io, DriverConfig config, SampleCallback on_sample,
         StateCallback on_state = {});
  ~Driver();
  Driver(const Driver&) = delete;
  Driver& operator=(const Driver&) = delete;

  /// \brief Opens the device (asynchronously; failures retry on the backoff timer). Idempotent.
  void start();
  /// \brief Closes the device and cancels every timer; no callback runs afterwards. Idempotent.
  /// Call on the io_context thread (or with the io_context stopped).
  void shutdown();

  /// \brief Absolute move to docs/geometry.md angles; the driver applies sign and zero offset.
  CommandResult move_to(transforms::AzEl target);
  /// \brief Stops any motion.
  CommandResult stop();

  Status status() const;
  Capabilities capabilities() const;
  const DriverConfig& config() const;

 private:
  class Impl;
  std::shared_ptr<Impl> impl_;
};

}  // namespace fieldtrack::drivers
