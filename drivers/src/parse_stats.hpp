// Counters every byte-stream parser keeps: what decoded, what was rejected and why, and how many
// bytes were thrown away while looking for the next frame. The driver adds them into its Counters.
#pragma once

#include <cstdint>

namespace fieldtrack::drivers {

struct ParseStats {
  std::uint64_t frames_ok = 0;
  std::uint64_t checksum_errors = 0;
  std::uint64_t framing_errors = 0;
  std::uint64_t bytes_skipped = 0;
};

}  // namespace fieldtrack::drivers
