// FLIR PTU reply framing and the simulator's command tokenizer over arbitrary bytes. Invariants:
// every reply is the bytes it came from ('*' or '!' first, a line end last unless it is a two-byte
// limit message), its text trimmed and on one line; replies never overlap; every byte pushed is a
// reply's, a blank between replies or counted as skipped once the parser is reset; the numbers
// read from a reply are the numbers written in it; command words are non-empty, upper-case and
// without blanks; and where the reads split the stream changes nothing.
#include <cmath>
#include <string>
#include <vector>

#include "flir_ptu.hpp"
#include "fuzz_check.hpp"

namespace {

using namespace fieldtrack::drivers;

bool is_blank(char c) {
  return c == ' ' || c == '\r' || c == '\n' || c == '\t';
}

struct Run {
  std::vector<flir::Reply> replies;
  ParseStats stats;
};

template <class Feed>
Run parse(Feed&& feed) {
  flir::ReplyParser parser;
  Run run;
  feed([&](std::span<const std::uint8_t> chunk) {
    parser.push(chunk);
    while (auto reply = parser.next()) run.replies.push_back(*reply);
  });
  parser.reset();
  run.stats = parser.stats();
  return run;
}

bool same_run(const Run& a, const Run& b) {
  if (a.replies.size() != b.replies.size()) return false;
  for (std::size_t i = 0; i < a.replies.size(); ++i) {
    const auto& x = a.replies[i];
    const auto& y = b.replies[i];
    if (x.kind != y.kind || x.text != y.text || x.end_offset != y.end_offset || x.length != y.length)
      return false;
  }
  return a.stats.frames_ok == b.stats.frames_ok && a.stats.framing_errors == b.stats.framing_errors &&
         a.stats.bytes_skipped == b.stats.bytes_skipped && a.stats.checksum_errors == b.stats.checksum_errors;
}

void check_reply(const flir::Reply& r, std::string_view wire) {
  const bool limit = r.kind == flir::ReplyKind::kPanLimit || r.kind == flir::ReplyKind::kTiltLimit;
  FUZZ_CHECK(wire.front() == (r.kind == flir::ReplyKind::kOk ? '*' : '!'));
  if (limit) {
    FUZZ_CHECK(wire == (r.kind == flir::ReplyKind::kPanLimit ? "!P" : "!T") && r.text.empty());
    return;
  }
  FUZZ_CHECK(r.length <= flir::kMaxLine);
  FUZZ_CHECK(wire.back() == '\r' || wire.back() == '\n');
  FUZZ_CHECK(r.text.find_first_of("\r\n") == std::string::npos);
  FUZZ_CHECK(r.text.empty() || (!is_blank(r.text.front()) && !is_blank(r.text.back())));
  FUZZ_CHECK(wire.find(r.text) != std::string_view::npos);
  // A number read from the text is the one written there: an integer reads the same as a double.
  if (const auto i = flir::parse_integer(r.text)) {
    const auto d = flir::parse_number(r.text);
    FUZZ_CHECK(d.has_value());
    if (std::abs(*i) < (1L << 53)) FUZZ_CHECK(*d == static_cast<double>(*i));
  }
}

void check_commands(std::span<const std::uint8_t> bytes) {
  flir::CommandParser parser;
  fieldtrack::fuzz::push_in_chunks(bytes, 5, [&](std::span<const std::uint8_t> chunk) {
    parser.push(chunk);
    while (auto word = parser.next()) {
      FUZZ_CHECK(!word->empty());
      for (const char c : *word) FUZZ_CHECK(!is_blank(c) && !(c >= 'a' && c <= 'z'));
    }
  });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> bytes(data, size);
  const std::string_view text = fieldtrack::fuzz::as_text(bytes);
  const Run whole = parse([&](auto push) { push(bytes); });

  FUZZ_CHECK(whole.stats.frames_ok == whole.replies.size());
  FUZZ_CHECK(whole.stats.checksum_errors == 0);  // the protocol has no checksum
  std::vector<bool> in_reply(size, false);
  std::uint64_t previous_end = 0;
  for (const auto& r : whole.replies) {
    FUZZ_CHECK(r.length >= 2 && r.end_offset >= previous_end + r.length && r.end_offset <= size);
    previous_end = r.end_offset;
    const std::size_t start = r.end_offset - r.length;
    check_reply(r, text.substr(start, r.length));
    for (std::size_t i = start; i < r.end_offset; ++i) in_reply[i] = true;
  }
  std::uint64_t outside = 0;
  std::uint64_t blanks_outside = 0;
  for (std::size_t i = 0; i < size; ++i) {
    if (in_reply[i]) continue;
    ++outside;
    if (is_blank(text[i])) ++blanks_outside;
  }
  // Outside the replies a byte is skipped, or a blank consumed without a count.
  FUZZ_CHECK(whole.stats.bytes_skipped <= outside && outside - whole.stats.bytes_skipped <= blanks_outside);
  FUZZ_CHECK(whole.stats.framing_errors <= whole.stats.bytes_skipped);

  FUZZ_CHECK(same_run(whole, parse([&](auto push) { fieldtrack::fuzz::push_in_chunks(bytes, 1, push); })));
  FUZZ_CHECK(same_run(whole, parse([&](auto push) { fieldtrack::fuzz::push_in_chunks(bytes, 13, push); })));
  check_commands(bytes);
  return 0;
}
