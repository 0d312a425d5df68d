// Validation of the driver config: the first problem found, named by its field path. The only place
// the driver's ranges are stated; the daemon's config reader checks JSON types only.
#include "fieldtrack/drivers/config.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

namespace fieldtrack::drivers {
namespace {

constexpr std::array<std::uint32_t, 10> kBauds{2400,  4800,   9600,   19200,  38400,
                                               57600, 115200, 230400, 460800, 921600};

template <class T>
std::string got(std::string_view field, std::string_view expected, const T& value) {
  std::ostringstream s;
  s << field << ": expected " << expected << ", got " << value;
  return s.str();
}

}  // namespace

std::chrono::nanoseconds SerialConfig::character_time() const {
  const int bits = 1 + 8 + (parity == Parity::kNone ? 0 : 1) + stop_bits;
  return std::chrono::nanoseconds(static_cast<std::int64_t>(std::llround(bits * 1e9 / baud)));
}

std::optional<std::string> SerialConfig::validate() const {
  if (device_path.empty())
    return "serial.device_path: expected a path (e.g. /dev/serial/by-id/...), got \"\"";
  if (std::find(kBauds.begin(), kBauds.end(), baud) == kBauds.end())
    return got("serial.baud",
               "one of 2400..921600 (2400, 4800, 9600, 19200, 38400, 57600, 115200, 230400, "
               "460800, 921600)",
               baud);
  if (stop_bits != 1 && stop_bits != 2) return got("serial.stop_bits", "1 or 2", stop_bits);
  return std::nullopt;
}

std::optional<std::string> AxisConfig::validate(std::string_view name) const {
  const std::string field(name);
  if (sign != 1 && sign != -1) return got(field + ".sign", "+1 or -1", sign);
  if (!std::isfinite(zero_offset_deg) || std::abs(zero_offset_deg) > 360.0)
    return got(field + ".zero_offset_deg", "-360..360", zero_offset_deg);
  return std::nullopt;
}

std::optional<std::string> ReconnectConfig::validate() const {
  if (initial_delay.count() < 1 || initial_delay.count() > 60000)
    return got("reconnect.initial_delay_ms", "1..60000", initial_delay.count());
  if (max_delay.count() < 1 || max_delay.count() > 60000)
    return got("reconnect.max_delay_ms", "1..60000", max_delay.count());
  if (max_delay < initial_delay)
    return got("reconnect.max_delay_ms",
               "at least initial_delay_ms (" + std::to_string(initial_delay.count()) + ")",
               max_delay.count());
  return std::nullopt;
}

std::optional<std::string> PelcoConfig::validate() const {
  if (address == 0) return got("pelco.address", "1..255", 0);
  if (!(max_down_deg >= 0.0 && max_down_deg <= 180.0))
    return got("pelco.max_down_deg", "0..180", max_down_deg);
  return std::nullopt;
}

std::optional<std::string> StreamConfig::validate() const {
  if (window.count() < 10 || window.count() > 10000)
    return got("stream.window_ms", "10..10000", window.count());
  if (windows < 2 || windows > 1000) return got("stream.windows", "2..1000", windows);
  return std::nullopt;
}

std::chrono::nanoseconds DriverConfig::round_trip() const {
  // Pelco-D: 7 + 7 bytes; FLIR PTU: "PP " (3) and "* -1234567\r\n" (12) at the longest.
  const std::int64_t characters = protocol == Protocol::kFlirPtu ? 15 : 14;
  return characters * serial.character_time() + fixed_latency;
}

std::chrono::nanoseconds DriverConfig::poll_cycle() const {
  return std::max<std::chrono::nanoseconds>(round_trip(), poll_period);
}

std::chrono::nanoseconds DriverConfig::gap_after_lost_reply() const {
  return std::max<std::chrono::nanoseconds>(reply_timeout, poll_period) + 2 * poll_cycle();
}

std::optional<std::string> DriverConfig::validate() const {
  if (auto e = serial.validate()) return e;
  if (auto e = azimuth.validate("azimuth")) return e;
  if (auto e = elevation.validate("elevation")) return e;
  if (poll_period.count() < 0 || poll_period > std::chrono::seconds(10))
    return got("poll_period_us", "0..10000000", poll_period.count());
  if (reply_timeout.count() < 1 || reply_timeout.count() > 10000)
    return got("reply_timeout_ms", "1..10000", reply_timeout.count());
  if (fixed_latency.count() < 0 || fixed_latency > std::chrono::seconds(1))
    return got("fixed_latency_us", "0..1000000", fixed_latency.count());
  if (protocol != Protocol::kStream && reply_timeout <= round_trip()) {
    std::ostringstream s;
    s << "more than a query's round trip (" << std::chrono::duration<double, std::milli>(round_trip()).count()
      << " ms at " << serial.baud << " baud with fixed_latency_us)";
    return got("reply_timeout_ms", s.str(), reply_timeout.count());
  }
  if (auto e = reconnect.validate()) return e;
  if (!(encoder_sigma_arcsec >= 0.0 && encoder_sigma_arcsec <= 3600.0))
    return got("encoder_sigma_arcsec", "0..3600", encoder_sigma_arcsec);
  // Every section, whichever protocol is chosen: a bad value waiting in an unused section would
  // surface only the day someone switches protocol.
  if (auto e = pelco.validate()) return e;
  return stream.validate();
}

}  // namespace fieldtrack::drivers
