// The streaming session fed raw device bytes (session_harness.hpp). Beyond what holds for every
// session, its counters must add up against a bare parser run over the same bytes: every CRC-valid
// sample frame is either delivered (frames_ok) or, when its device time is beyond what 64-bit
// nanoseconds hold, counted in bad_device_times; a command frame from the device is a framing
// error; gaps in the sequence are frames_lost. Each sample carries its frame's device time and
// sequence, and the device clock's uncertainty is never negative.
#include <chrono>
#include <cmath>
#include <variant>
#include <vector>

#include "session_harness.hpp"
#include "stream_protocol.hpp"

namespace {

using namespace fieldtrack::drivers;

// What the session must report, counted from the frames alone.
struct Expected {
  std::uint64_t samples = 0;
  std::uint64_t bad_times = 0;
  std::uint64_t commands = 0;
  std::uint64_t lost = 0;
  std::vector<stream::SampleMsg> delivered;
  ParseStats parser;
};

Expected expected_from(const std::vector<std::uint8_t>& bytes) {
  constexpr std::uint64_t kMaxDeviceUs = static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::nanoseconds::max()).count());
  Expected e;
  stream::Parser parser;
  parser.push(bytes);
  bool have_sequence = false;
  std::uint32_t last = 0;
  while (auto frame = parser.next()) {
    const auto* m = std::get_if<stream::SampleMsg>(&frame->message);
    if (m == nullptr) {
      ++e.commands;
      continue;
    }
    if (have_sequence && m->sequence != last + 1) {
      const std::uint32_t gap = m->sequence - last - 1;
      if (gap < 1000000u) e.lost += gap;
    }
    have_sequence = true;
    last = m->sequence;
    if (m->device_time_us > kMaxDeviceUs) {
      ++e.bad_times;
    } else {
      ++e.samples;
      e.delivered.push_back(*m);
    }
  }
  e.parser = parser.stats();
  return e;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> input(data, size);
  DriverConfig config;
  config.protocol = Protocol::kStream;
  config.serial.baud = 921600;
  fieldtrack::fuzz::SessionHarness harness(config);
  harness.run(input, [&](const DriverConfig& c, SessionHost& host) { return make_stream_session(c, host); });
  const auto& host = harness.host();
  const Expected e = expected_from(fieldtrack::fuzz::device_bytes(input));
  const ParseStats stats = harness.session().parse_stats();

  FUZZ_CHECK(host.samples.size() == e.samples);
  FUZZ_CHECK(stats.frames_ok == e.samples);
  FUZZ_CHECK(host.counters_.bad_device_times == e.bad_times);
  FUZZ_CHECK(stats.framing_errors == e.parser.framing_errors + e.commands);
  FUZZ_CHECK(stats.checksum_errors == e.parser.checksum_errors);
  FUZZ_CHECK(host.counters_.frames_lost == e.lost);
  FUZZ_CHECK(host.sent.empty());  // the session only ever speaks when told to move or stop
  for (std::size_t i = 0; i < host.samples.size(); ++i) {
    const RawSample& s = host.samples[i];
    FUZZ_CHECK(s.sequence == e.delivered[i].sequence);
    FUZZ_CHECK(s.device_time.has_value() &&
               static_cast<std::uint64_t>(s.device_time->count()) == e.delivered[i].device_time_us);
    FUZZ_CHECK(s.status_bits == e.delivered[i].status);
    FUZZ_CHECK(s.azimuth_deg >= 0.0 && s.azimuth_deg < 360.0);
    FUZZ_CHECK(s.elevation_deg >= -180.0 && s.elevation_deg <= 180.0);
  }
  const auto clock = harness.session().clock_status(harness.now());
  FUZZ_CHECK(clock.has_value());
  FUZZ_CHECK(!clock->uncertainty || clock->uncertainty->count() >= 0);
  FUZZ_CHECK(std::abs(clock->drift_ppm) <= 200.0 + 1e-9);  // the drift bound, in ppm
  return 0;
}
