// Configuration of one turntable driver: plain structs the daemon fills from JSON, each with a
// validate() that names the offending field. Angles in config are degrees (docs/geometry.md); durations
// are std::chrono. Nothing here does I/O.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace fieldtrack::drivers {

enum class Protocol { kPelcoD, kFlirPtu, kStream };
enum class Parity { kNone, kEven, kOdd };
enum class FlowControl { kNone, kHardware, kSoftware };

/// \brief "pelco-d", "flir-ptu", "stream".
std::string_view to_string(Protocol protocol);
/// \brief Inverse of to_string(Protocol); nullopt for an unknown name.
std::optional<Protocol> protocol_from_string(std::string_view name);

/// \brief How the serial line is opened. Prefer a /dev/serial/by-id/... path (docs/drivers.md):
/// it survives re-enumeration when a USB adapter is unplugged and plugged back.
struct SerialConfig {
  std::string device_path;
  std::uint32_t baud = 9600;  // one of 2400, 4800, 9600, 19200, 38400, 57600, 115200, 230400, 460800, 921600
  Parity parity = Parity::kNone;
  int stop_bits = 1;  // 1 or 2
  FlowControl flow_control = FlowControl::kNone;

  /// \brief Seconds on the wire per character (start + 8 data + parity + stop bits).
  std::chrono::nanoseconds character_time() const;
  /// \brief nullopt if valid, else "serial.<field>: expected ..., got ...".
  std::optional<std::string> validate() const;
};

/// \brief Boundary conversion of one axis: angle_geometry = sign * (angle_device - zero_offset).
/// Applied by the driver to every sample and (inverted) to every move; nowhere else.
struct AxisConfig {
  int sign = 1;                  // +1 or -1
  double zero_offset_deg = 0.0;  // device reading at the docs/geometry.md zero

  std::optional<std::string> validate(std::string_view name) const;
};

/// \brief Reconnect policy after the device went away: delay doubles from initial to max.
struct ReconnectConfig {
  std::chrono::milliseconds initial_delay{100};
  std::chrono::milliseconds max_delay{2000};

  std::optional<std::string> validate() const;
};

/// \brief Pelco-D specifics. Vendors differ in pan direction and tilt range.
struct PelcoConfig {
  std::uint8_t address = 1;  // 1..255
  /// Pan counts increase clockwise seen from above (most CCTV heads). The driver then flips the
  /// azimuth sign: geometry azimuth = -azimuth.sign * (pan - azimuth.zero_offset_deg), so the zero
  /// offset stays in the head's own pan reading.
  bool pan_clockwise = true;
  /// Tilt readings above this many degrees below the horizon are taken as "above the horizon"
  /// (36000 - 100*elevation). Heads that tilt 90 deg down and 40 deg up: 90.
  double max_down_deg = 90.0;

  std::optional<std::string> validate() const;
};

/// \brief Clock tracking of the streaming protocol (device clock against host clock).
struct StreamConfig {
  std::chrono::milliseconds window{250};  // one lower-envelope point per window of device time
  int windows = 40;                       // regression over this many windows (10 s at 250 ms)

  std::optional<std::string> validate() const;
};

/// \brief Everything one driver needs.
struct DriverConfig {
  Protocol protocol = Protocol::kStream;
  SerialConfig serial;
  AxisConfig azimuth;
  AxisConfig elevation;
  /// Polled protocols: minimum period between two position queries; zero polls as fast as the
  /// line allows (docs/drivers.md lists the resulting rates per baud).
  std::chrono::microseconds poll_period{0};
  /// A query unanswered for this long is dropped and counted as a timeout. Long enough for the
  /// slowest line's round trip (58 ms at 2400 baud) and short enough that one lost reply opens no
  /// gap under the default live.max_gap_ms of 250 (gap_after_lost_reply()).
  std::chrono::milliseconds reply_timeout{100};
  /// Time from the device latching its encoders to the first bit on the wire.
  std::chrono::microseconds fixed_latency{0};
  ReconnectConfig reconnect;
  PelcoConfig pelco;
  StreamConfig stream;
  /// 1σ of the random noise of one encoder reading, per axis (arcsec). The drivers do not use it: it is
  /// the device's part of the daemon's σ models (calib::SightingSigma, docs/config.md).
  double encoder_sigma_arcsec = 20.0;

  /// \brief Polled protocols: a query and its reply on the line (at most 14 characters at the
  /// configured baud and framing) plus fixed_latency.
  std::chrono::nanoseconds round_trip() const;
  /// \brief Polled protocols: the time from one reading to the next, the round trip or the poll
  /// period if that is longer.
  std::chrono::nanoseconds poll_cycle() const;
  /// \brief Polled protocols: how far apart the two samples around one lost reply may lie,
  /// max(reply_timeout, poll_period) + 1 poll cycle, plus one more cycle as margin for the host's
  /// delays (docs/drivers.md, "Polled protocols"). One lost reply opens no gap in the encoder
  /// history while this is below live.max_gap_ms.
  std::chrono::nanoseconds gap_after_lost_reply() const;

  /// \brief nullopt if valid, else the first error, naming the field ("serial.baud: ...").
  std::optional<std::string> validate() const;
};

}  // namespace fieldtrack::drivers
