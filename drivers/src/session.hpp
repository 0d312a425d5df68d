// What a protocol session (the protocol's conversation: handshake, polling, commands) needs from
// the driver core, and what the core asks of a session. Sessions are I/O-free: they get bytes with
// their receive time and hand back bytes to send and raw samples; the core owns the transport,
// timers, counters and the boundary conversion into docs/geometry.md angles.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "fieldtrack/drivers/driver.hpp"
#include "fieldtrack/drivers/host_clock.hpp"
#include "parse_stats.hpp"

namespace fieldtrack::drivers {

/// \brief A sample in the device's own degrees, before sign and zero offset.
struct RawSample {
  double azimuth_deg = 0.0;
  double elevation_deg = 0.0;
  SteadyTime latched;   // best estimate of when the device latched it
  SteadyTime received;  // when its last byte arrived
  std::optional<std::chrono::microseconds> device_time;
  std::optional<std::uint32_t> sequence;
  std::uint16_t status_bits = 0;
  std::optional<std::chrono::nanoseconds> time_uncertainty;  // how far latched may be off
};

class SessionHost {
 public:
  virtual ~SessionHost() = default;
  virtual void send(std::span<const std::uint8_t> bytes) = 0;
  virtual void deliver(const RawSample& sample) = 0;
  virtual Counters& counters() = 0;
  virtual void device_message(const std::string& text) = 0;  // error replies, limit messages (logged)
};

/// \brief Where the last byte of a frame ended up in time: a read of a chunk completes at \p rx
/// after the chunk's last byte; a byte \p bytes_after earlier arrived that many characters before.
struct LineTiming {
  std::chrono::nanoseconds character_time{0};
  std::chrono::nanoseconds fixed_latency{0};

  SteadyTime last_byte(SteadyTime rx, std::uint64_t bytes_after) const {
    return rx - character_time * static_cast<std::int64_t>(bytes_after);
  }
  /// \brief Latch time of a frame of \p length bytes whose last byte arrived at \p end.
  SteadyTime latched(SteadyTime end, std::size_t length) const {
    return end - character_time * static_cast<std::int64_t>(length) - fixed_latency;
  }
};

class Session {
 public:
  virtual ~Session() = default;
  /// \brief The line is open: reset parsers, start the handshake.
  virtual void on_open(SteadyTime now) = 0;
  /// \brief \p bytes were read; the read completed at \p rx.
  virtual void on_bytes(std::span<const std::uint8_t> bytes, SteadyTime rx) = 0;
  /// \brief The deadline returned by deadline() has passed.
  virtual void on_timer(SteadyTime now) = 0;
  virtual std::optional<SteadyTime> deadline() const = 0;
  virtual CommandResult move_to(double azimuth_deg, double elevation_deg) = 0;
  virtual CommandResult stop() = 0;
  virtual Capabilities capabilities() const = 0;
  /// \brief Parser counters (frames, checksum and framing errors, skipped bytes) since construction.
  virtual ParseStats parse_stats() const = 0;
  /// \brief The device clock's tracking at \p now, for devices that stamp their samples; the
  /// realtime-step members are the driver's to fill.
  virtual std::optional<ClockStatus> clock_status(SteadyTime /*now*/) const { return std::nullopt; }
};

std::unique_ptr<Session> make_pelco_session(const DriverConfig& config, SessionHost& host);
std::unique_ptr<Session> make_flir_session(const DriverConfig& config, SessionHost& host);
std::unique_ptr<Session> make_stream_session(const DriverConfig& config, SessionHost& host);

}  // namespace fieldtrack::drivers
