// FLIR PTU reply framing and command words (see flir_ptu.hpp for the protocol).
#include "flir_ptu.hpp"

#include <cctype>
#include <charconv>

namespace fieldtrack::drivers::flir {
namespace {

bool is_blank(std::uint8_t c) {
  return c == ' ' || c == '\r' || c == '\n' || c == '\t';
}
bool is_line_end(std::uint8_t c) {
  return c == '\r' || c == '\n';
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_blank(static_cast<std::uint8_t>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && is_blank(static_cast<std::uint8_t>(s.back()))) s.remove_suffix(1);
  return s;
}

}  // namespace

std::optional<double> parse_number(std::string_view text) {
  text = trim(text);
  if (text.empty()) return std::nullopt;
  double v = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return v;
}

std::optional<long> parse_integer(std::string_view text) {
  text = trim(text);
  if (text.empty()) return std::nullopt;
  long v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return v;
}

std::optional<Reply> ReplyParser::next() {
  while (buffer_.size() > 0) {
    const std::uint8_t c = buffer_[0];
    if (is_blank(c)) {
      buffer_.consume(1);
      continue;
    }
    if (c != '*' && c != '!') {
      buffer_.consume(1);
      ++stats_.bytes_skipped;
      continue;
    }
    if (c == '!') {
      if (buffer_.size() < 2) return std::nullopt;
      const std::uint8_t axis = buffer_[1];
      if (axis == 'P' || axis == 'T') {  // unsolicited limit message, no line end of its own
        Reply r{
            axis == 'P' ? ReplyKind::kPanLimit : ReplyKind::kTiltLimit, {}, buffer_.front_offset() + 2, 2};
        buffer_.consume(2);
        ++stats_.frames_ok;
        return r;
      }
    }
    std::size_t n = 1;
    while (n < buffer_.size() && !is_line_end(buffer_[n]) && n < kMaxLine) ++n;
    if (n == kMaxLine) {  // no line end where one must be: drop the lead byte and resynchronise
      ++stats_.framing_errors;
      buffer_.consume(1);
      ++stats_.bytes_skipped;
      continue;
    }
    if (n == buffer_.size()) return std::nullopt;
    const auto* p = reinterpret_cast<const char*>(buffer_.data());
    Reply r{c == '*' ? ReplyKind::kOk : ReplyKind::kError, std::string(trim({p + 1, n - 1})),
            buffer_.front_offset() + n + 1, n + 1};
    buffer_.consume(n + 1);
    ++stats_.frames_ok;
    return r;
  }
  return std::nullopt;
}

void ReplyParser::reset() {
  stats_.bytes_skipped += buffer_.size();
  buffer_.clear();
}

void CommandParser::push(std::span<const std::uint8_t> bytes) {
  buffer_.append(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  if (buffer_.size() > 4 * kMaxLine) buffer_.erase(0, buffer_.size() - kMaxLine);
}

std::optional<std::string> CommandParser::next() {
  std::size_t start = 0;
  while (start < buffer_.size() && is_blank(static_cast<std::uint8_t>(buffer_[start]))) ++start;
  std::size_t end = start;
  while (end < buffer_.size() && !is_blank(static_cast<std::uint8_t>(buffer_[end]))) ++end;
  if (end == buffer_.size()) {
    buffer_.erase(0, start);
    return std::nullopt;
  }
  std::string word = buffer_.substr(start, end - start);
  buffer_.erase(0, end + 1);
  for (char& ch : word) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  return word;
}

std::string command(std::string_view word) {
  return std::string(word) + ' ';
}
std::string move_pan(long position) {
  return "PP" + std::to_string(position) + ' ';
}
std::string move_tilt(long position) {
  return "TP" + std::to_string(position) + ' ';
}

}  // namespace fieldtrack::drivers::flir
