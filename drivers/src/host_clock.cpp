// The process-wide steady-to-UNIX offset (see host_clock.hpp).
#include "fieldtrack/drivers/host_clock.hpp"

namespace fieldtrack::drivers {

std::chrono::nanoseconds host_clock_offset() {
  static const std::chrono::nanoseconds offset = [] {
    // Bracket the realtime read between two steady reads and take the midpoint.
    const auto s0 = std::chrono::steady_clock::now();
    const auto r = std::chrono::system_clock::now();
    const auto s1 = std::chrono::steady_clock::now();
    const auto mid = s0 + (s1 - s0) / 2;
    return std::chrono::duration_cast<std::chrono::nanoseconds>(r.time_since_epoch()) -
           std::chrono::duration_cast<std::chrono::nanoseconds>(mid.time_since_epoch());
  }();
  return offset;
}

}  // namespace fieldtrack::drivers
