// Streaming-protocol ("FTS1") frame search over arbitrary bytes. Invariants: every frame found is
// the bytes it came from (encode of the decoded message gives them back, CRC included); frames never
// overlap; every byte pushed is accounted for once the parser is reset (skipped, or part of a
// frame); each rejected candidate dropped at least its first byte; and where the reads split the
// stream changes nothing.
#include <algorithm>
#include <vector>

#include "fuzz_check.hpp"
#include "stream_protocol.hpp"

namespace {

using namespace fieldtrack::drivers;

struct Run {
  std::vector<std::vector<std::uint8_t>> encoded;  // each frame's message, encoded again
  std::vector<std::uint64_t> ends;
  ParseStats stats;
};

template <class Feed>
Run parse(Feed&& feed) {
  stream::Parser parser;
  Run run;
  feed([&](std::span<const std::uint8_t> chunk) {
    parser.push(chunk);
    while (auto frame = parser.next()) {
      run.encoded.push_back(stream::encode(frame->message));
      FUZZ_CHECK(run.encoded.back().size() == frame->length);
      run.ends.push_back(frame->end_offset);
    }
  });
  parser.reset();
  run.stats = parser.stats();
  return run;
}

bool same_run(const Run& a, const Run& b) {
  return a.encoded == b.encoded && a.ends == b.ends && a.stats.frames_ok == b.stats.frames_ok &&
         a.stats.checksum_errors == b.stats.checksum_errors &&
         a.stats.framing_errors == b.stats.framing_errors && a.stats.bytes_skipped == b.stats.bytes_skipped;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> bytes(data, size);
  const Run whole = parse([&](auto push) { push(bytes); });

  FUZZ_CHECK(whole.stats.frames_ok == whole.encoded.size());
  std::uint64_t framed = 0;
  std::uint64_t previous_end = 0;
  for (std::size_t i = 0; i < whole.encoded.size(); ++i) {
    const auto& wire = whole.encoded[i];
    FUZZ_CHECK(wire.size() >= stream::kHeaderSize + stream::kCrcSize);
    FUZZ_CHECK(whole.ends[i] >= previous_end + wire.size() && whole.ends[i] <= size);
    previous_end = whole.ends[i];
    FUZZ_CHECK(std::equal(wire.begin(), wire.end(), data + whole.ends[i] - wire.size()));
    framed += wire.size();
  }
  FUZZ_CHECK(whole.stats.bytes_skipped + framed == size);
  FUZZ_CHECK(whole.stats.checksum_errors + whole.stats.framing_errors <= whole.stats.bytes_skipped);

  FUZZ_CHECK(same_run(whole, parse([&](auto push) { fieldtrack::fuzz::push_in_chunks(bytes, 1, push); })));
  FUZZ_CHECK(same_run(whole, parse([&](auto push) { fieldtrack::fuzz::push_in_chunks(bytes, 31, push); })));
  return 0;
}
