// One encoder sample as it leaves a driver: geometry.md angles (radians, azimuth CCW from above,
// elevation up), the host time at which the device latched it, and the device's own time stamp and
// sequence number where the protocol carries them.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>

#include "fieldtrack/transforms/turntable.hpp"

namespace fieldtrack::drivers {

/// \brief UNIX time (CLOCK_REALTIME epoch) in nanoseconds, the time base of the vision system's
/// POSE t_ns. Drivers stamp with the steady clock and convert through a fixed offset taken at
/// construction, so a wall-clock step never reorders samples (docs/drivers.md, "Time stamps").
using HostTime = std::chrono::time_point<std::chrono::system_clock, std::chrono::nanoseconds>;

struct Sample {
  transforms::AzEl angles;  // after the per-axis sign and zero offset
  /// Best estimate of when the device latched the encoders: receive time minus transmission time
  /// minus fixed latency; for the streaming protocol, the device clock mapped onto the host clock.
  HostTime host_time;
  /// When the last byte of the frame was read, converted the same way (diagnostics).
  HostTime receive_time;
  std::optional<std::chrono::microseconds> device_time;  // streaming protocol only
  std::optional<std::uint32_t> sequence;                 // streaming protocol only
  std::uint16_t status_bits = 0;  // streaming protocol only (docs/streaming-protocol.md)

  std::int64_t t_ns() const { return host_time.time_since_epoch().count(); }
};

}  // namespace fieldtrack::drivers
