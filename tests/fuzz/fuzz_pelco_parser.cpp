// Pelco-D frame search over arbitrary bytes. Invariants: every frame found is the 7 bytes it came
// from (encode of the decoded fields gives them back); frames never overlap; every byte pushed is
// accounted for once the parser is reset (skipped, or part of a frame); each rejected candidate
// dropped at least its first byte; and where the reads split the stream changes nothing.
#include <algorithm>
#include <vector>

#include "fuzz_check.hpp"
#include "pelco_d.hpp"

namespace {

using namespace fieldtrack::drivers;

struct Run {
  std::vector<pelco::Frame> frames;
  ParseStats stats;
};

template <class Feed>
Run parse(Feed&& feed) {
  pelco::Parser parser;
  Run run;
  feed([&](std::span<const std::uint8_t> chunk) {
    parser.push(chunk);
    while (auto frame = parser.next()) run.frames.push_back(*frame);
  });
  parser.reset();
  run.stats = parser.stats();
  return run;
}

bool same_frame(const pelco::Frame& a, const pelco::Frame& b) {
  return a.address == b.address && a.cmd1 == b.cmd1 && a.cmd2 == b.cmd2 && a.data1 == b.data1 &&
         a.data2 == b.data2 && a.end_offset == b.end_offset;
}

bool same_run(const Run& a, const Run& b) {
  if (a.frames.size() != b.frames.size()) return false;
  for (std::size_t i = 0; i < a.frames.size(); ++i) {
    if (!same_frame(a.frames[i], b.frames[i])) return false;
  }
  return a.stats.frames_ok == b.stats.frames_ok && a.stats.checksum_errors == b.stats.checksum_errors &&
         a.stats.framing_errors == b.stats.framing_errors && a.stats.bytes_skipped == b.stats.bytes_skipped;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> bytes(data, size);
  const Run whole = parse([&](auto push) { push(bytes); });

  FUZZ_CHECK(whole.stats.frames_ok == whole.frames.size());
  FUZZ_CHECK(whole.stats.bytes_skipped + whole.frames.size() * pelco::kFrameSize == size);
  FUZZ_CHECK(whole.stats.checksum_errors + whole.stats.framing_errors <= whole.stats.bytes_skipped);
  FUZZ_CHECK(whole.stats.framing_errors == 0);  // every Pelco-D header is a valid one
  std::uint64_t previous_end = 0;
  for (const auto& f : whole.frames) {
    FUZZ_CHECK(f.end_offset >= previous_end + pelco::kFrameSize && f.end_offset <= size);
    previous_end = f.end_offset;
    const auto wire = pelco::encode(f.address, f.cmd1, f.cmd2, f.data());
    FUZZ_CHECK(std::equal(wire.begin(), wire.end(), data + f.end_offset - pelco::kFrameSize));
  }

  FUZZ_CHECK(same_run(whole, parse([&](auto push) { fieldtrack::fuzz::push_in_chunks(bytes, 1, push); })));
  FUZZ_CHECK(same_run(whole, parse([&](auto push) { fieldtrack::fuzz::push_in_chunks(bytes, 9, push); })));
  return 0;
}
