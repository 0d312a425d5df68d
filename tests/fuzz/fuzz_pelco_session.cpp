// The Pelco-D session fed raw device bytes (session_harness.hpp). Beyond what holds for every
// session: everything it sends is a well-formed Pelco-D frame to the configured address, a position
// query while nothing else was asked of it, and no more than one query goes unanswered at a time,
// so the timeouts never outnumber the queries; every sample's angles are ones the head can report.
#include "pelco_d.hpp"
#include "session_harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fieldtrack::drivers;
  DriverConfig config;
  config.protocol = Protocol::kPelcoD;
  config.serial.baud = 9600;
  fieldtrack::fuzz::SessionHarness harness(config);
  harness.run({data, size},
              [](const DriverConfig& c, SessionHost& host) { return make_pelco_session(c, host); });
  const auto& host = harness.host();

  for (const auto& bytes : host.sent) {
    FUZZ_CHECK(bytes.size() == pelco::kFrameSize);
    pelco::Parser parser;
    parser.push(bytes);
    const auto frame = parser.next();
    FUZZ_CHECK(frame.has_value());
    FUZZ_CHECK(frame->address == config.pelco.address && frame->cmd1 == 0);
    FUZZ_CHECK(frame->cmd2 == pelco::kQueryPan || frame->cmd2 == pelco::kQueryTilt);
  }
  FUZZ_CHECK(host.counters_.timeouts <= host.sent.size());
  for (const RawSample& s : host.samples) {
    FUZZ_CHECK(s.elevation_deg >= -config.pelco.max_down_deg && s.elevation_deg <= 90.0);
    FUZZ_CHECK(s.azimuth_deg > -360.0 && s.azimuth_deg < 720.0);
    FUZZ_CHECK(!s.device_time && !s.sequence);  // Pelco-D heads keep no time and count nothing
  }
  FUZZ_CHECK(!harness.session().clock_status(harness.now()).has_value());
  return 0;
}
