// One encoder sample as it leaves a driver: docs/geometry.md angles (radians, azimuth CCW from above,
// elevation up), the host time at which the device latched it, and the device's own time stamp and
// sequence number where the protocol carries them.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>

#include "fieldtrack/transforms/turntable.hpp"
#include "fieldtrack/transforms/unix_time.hpp"

namespace fieldtrack::drivers {

/// Samples are stamped in UNIX time. Drivers stamp with the steady clock and convert through a
/// fixed offset taken at construction, so a wall-clock step never reorders samples (docs/drivers.md,
/// "Time stamps").
using transforms::UnixTime;

struct Sample {
  transforms::AzEl angles;  // after the per-axis sign and zero offset
  /// Best estimate of when the device latched the encoders: receive time minus transmission time
  /// minus fixed latency; for the streaming protocol, the device clock mapped onto the host clock.
  UnixTime host_time;
  /// When the last byte of the frame was read, converted the same way (diagnostics).
  UnixTime receive_time;
  std::optional<std::chrono::microseconds> device_time;  // streaming protocol only
  std::optional<std::uint32_t> sequence;                 // streaming protocol only
  std::uint16_t status_bits = 0;  // streaming protocol only (docs/streaming-protocol.md)
  /// How far host_time may be off the true latch time (docs/drivers.md, "Time stamps"): the
  /// device-clock mapping's uncertainty (streaming protocol), half the bracket of the query and
  /// reply it came from (polled protocols); nullopt when the driver cannot say.
  std::optional<std::chrono::nanoseconds> time_uncertainty;

  std::int64_t t_ns() const { return host_time.time_since_epoch().count(); }
};

}  // namespace fieldtrack::drivers
