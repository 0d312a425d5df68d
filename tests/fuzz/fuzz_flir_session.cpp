// The FLIR PTU session fed raw device bytes (session_harness.hpp). Beyond what holds for every
// session: everything it sends is one printable command word and its delimiter; no more than one
// command goes unanswered at a time, so the timeouts never outnumber the commands; every error
// reply or limit message is counted and passed on as a device message; and every sample's
// elevation lies within a turn of zero, its azimuth within half a turn more (pan interpolates the
// short way round).
#include <algorithm>

#include "flir_ptu.hpp"
#include "session_harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fieldtrack::drivers;
  DriverConfig config;
  config.protocol = Protocol::kFlirPtu;
  config.serial.baud = 9600;
  fieldtrack::fuzz::SessionHarness harness(config);
  harness.run({data, size},
              [](const DriverConfig& c, SessionHost& host) { return make_flir_session(c, host); });
  const auto& host = harness.host();

  for (const auto& bytes : host.sent) {
    FUZZ_CHECK(bytes.size() >= 2 && bytes.back() == ' ');
    FUZZ_CHECK(
        std::all_of(bytes.begin(), bytes.end() - 1, [](std::uint8_t c) { return c > ' ' && c < 0x7f; }));
  }
  FUZZ_CHECK(host.counters_.timeouts <= host.sent.size());
  FUZZ_CHECK(host.counters_.device_errors == host.messages.size());
  for (const RawSample& s : host.samples) {
    // Each reading is within a turn of zero; pan interpolates the short way round between two of
    // them, so a sample's azimuth may lie up to half a turn beyond (the driver wraps it).
    FUZZ_CHECK(std::abs(s.azimuth_deg) <= 540.0);
    FUZZ_CHECK(std::abs(s.elevation_deg) <= 360.0);
    FUZZ_CHECK(!s.device_time && !s.sequence);
  }
  FUZZ_CHECK(!harness.session().clock_status(harness.now()).has_value());
  return 0;
}
