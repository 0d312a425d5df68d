// The control socket's input side over arbitrary bytes: the line framer, then the request decoder on
// every line it yields, as the server runs them. The first input byte sets the line limit, the
// second the nesting limit. Invariants: the framer yields exactly the lines a plain split at '\n'
// gives (one trailing '\r' dropped), until the first line over the limit, from where it yields
// nothing and says so, however the bytes were split into reads; a decoded request has a command of
// 1..64 bytes, an object of arguments and an id that is null, an integer or a short string; a
// refusal has a message; and every reply the server would send for it is one line of JSON that
// reads back to the same id, result and message.
#include <string>
#include <variant>
#include <vector>

#include "fieldtrack/protocol/control_protocol.hpp"
#include "fuzz_check.hpp"

namespace {

using namespace fieldtrack::daemon::control;

struct Framed {
  std::vector<std::string> lines;
  bool overflowed = false;
};

// The framer's contract, written plainly.
Framed split(std::string_view text, std::size_t max_line) {
  Framed out;
  std::size_t start = 0;
  for (std::size_t newline = text.find('\n'); newline != std::string_view::npos;
       newline = text.find('\n', start)) {
    std::string_view line = text.substr(start, newline - start);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.size() > max_line) {
      out.overflowed = true;
      return out;
    }
    out.lines.emplace_back(line);
    start = newline + 1;
  }
  out.overflowed = text.size() - start > max_line + 1;  // one byte of grace for a '\r'
  return out;
}

// The framer fed \p bytes in one read (\p period 0) or in reads of 1, 2, ..., period bytes.
Framed frame(std::span<const std::uint8_t> bytes, std::size_t max_line, std::size_t period) {
  LineFramer framer(max_line);
  Framed out;
  const auto read = [&](std::span<const std::uint8_t> chunk) {
    framer.feed({reinterpret_cast<const char*>(chunk.data()), chunk.size()});
    while (auto line = framer.next_line()) out.lines.push_back(std::move(*line));
  };
  if (period == 0) {
    read(bytes);
  } else {
    fieldtrack::fuzz::push_in_chunks(bytes, period, read);
  }
  out.overflowed = framer.overflowed();
  return out;
}

// A reply as the server sends it: one line, which parses, with the id it was given.
Json reply_read_back(const std::string& line, const Json& id) {
  FUZZ_CHECK(!line.empty() && line.back() == '\n' && line.find('\n') == line.size() - 1);
  Json reply = Json::parse(line, nullptr, /*allow_exceptions=*/false);
  FUZZ_CHECK(!reply.is_discarded() && reply.is_object() && reply.contains("id"));
  FUZZ_CHECK(reply.at("id") == id);
  return reply;
}

bool valid_id(const Json& id) {
  return id.is_null() || id.is_number_integer() ||
         (id.is_string() && id.get<std::string>().size() <= kMaxIdBytes);
}

void check_line(const std::string& line, int max_depth) {
  const auto decoded = decode_request(line, max_depth);
  if (const auto* request = std::get_if<Request>(&decoded)) {
    FUZZ_CHECK(!request->cmd.empty() && request->cmd.size() <= kMaxCmdBytes);
    FUZZ_CHECK(request->args.is_object());
    FUZZ_CHECK(valid_id(request->id));
    const Json result = reply_read_back(encode_result(request->id, request->args), request->id);
    FUZZ_CHECK(result.value("ok", false) && result.contains("result") &&
               result.at("result") == request->args);
    reply_read_back(encode_progress(request->id, request->args), request->id);
    return;
  }
  const auto& error = std::get<RequestError>(decoded);
  FUZZ_CHECK(!error.message.empty() && valid_id(error.id));
  const Json reply = reply_read_back(encode_error(error.id, error.code, error.message), error.id);
  FUZZ_CHECK(!reply.value("ok", true) && reply.contains("error"));
  const Json& detail = reply.at("error");
  FUZZ_CHECK(detail.value("code", std::string()) == to_string(error.code));
  FUZZ_CHECK(detail.value("message", std::string("\n")).find_first_of("\r\n") == std::string::npos);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return 0;
  const std::size_t max_line = 1 + data[0] * 4u;  // 1..1021 bytes
  const int max_depth = 1 + data[1] % 64;
  const std::span<const std::uint8_t> bytes(data + 2, size - 2);

  const Framed expected = split(fieldtrack::fuzz::as_text(bytes), max_line);
  for (const std::size_t period : {std::size_t{0}, std::size_t{1}, std::size_t{17}}) {
    const Framed framed = frame(bytes, max_line, period);
    FUZZ_CHECK(framed.lines == expected.lines);
    FUZZ_CHECK(framed.overflowed == expected.overflowed);
  }
  for (const auto& line : expected.lines) check_line(line, max_depth);
  return 0;
}
