// spdlog setup, the escaping of every message, and the warning throttle (see logging.hpp).
#include "logging.hpp"

#include <spdlog/pattern_formatter.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/sinks/systemd_sink.h>
#include <spdlog/spdlog.h>

#include <cstdlib>

namespace fieldtrack::daemon {

namespace {

// The length of the well-formed UTF-8 sequence of a printable character at the front of \p text
// (RFC 3629: no overlong forms, no surrogates, nothing above U+10FFFF; C1 controls U+0080..U+009F
// are not printable), or 0 when the front byte is to be escaped.
std::size_t printable_length(std::string_view text) {
  const auto byte = [&](std::size_t i) { return static_cast<unsigned char>(text[i]); };
  const unsigned char b0 = byte(0);
  if (b0 < 0x80) return b0 >= 0x20 && b0 != 0x7f && b0 != '\\' ? 1 : 0;
  std::size_t n = 0;
  unsigned char low = 0x80, high = 0xbf;  // the range of the second byte
  if (b0 >= 0xc2 && b0 <= 0xdf) {
    n = 2;
    if (b0 == 0xc2) low = 0xa0;  // U+0080..U+009F are the C1 controls
  } else if (b0 >= 0xe0 && b0 <= 0xef) {
    n = 3;
    if (b0 == 0xe0) low = 0xa0;   // overlong below U+0800
    if (b0 == 0xed) high = 0x9f;  // U+D800..U+DFFF are surrogates
  } else if (b0 >= 0xf0 && b0 <= 0xf4) {
    n = 4;
    if (b0 == 0xf0) low = 0x90;   // overlong below U+10000
    if (b0 == 0xf4) high = 0x8f;  // above U+10FFFF
  } else {
    return 0;
  }
  if (text.size() < n || byte(1) < low || byte(1) > high) return 0;
  for (std::size_t i = 2; i < n; ++i) {
    if (byte(i) < 0x80 || byte(i) > 0xbf) return 0;
  }
  return n;
}

bool needs_escape(std::string_view text) {
  for (std::size_t i = 0; i < text.size();) {
    const std::size_t n = printable_length(text.substr(i));
    if (n == 0) return true;
    i += n;
  }
  return false;
}

// Wraps spdlog's pattern formatter: the message it formats is the escaped one. Messages that need
// no escape (nearly all) are passed through without a copy.
class EscapingFormatter final : public spdlog::formatter {
 public:
  EscapingFormatter(std::string pattern, std::string eol)
      : pattern_(std::move(pattern)),
        eol_(std::move(eol)),
        inner_(pattern_, spdlog::pattern_time_type::local, eol_) {}

  void format(const spdlog::details::log_msg& msg, spdlog::memory_buf_t& dest) override {
    const std::string_view payload(msg.payload.data(), msg.payload.size());
    if (!needs_escape(payload)) return inner_.format(msg, dest);
    const std::string escaped = escape_log_text(payload);
    spdlog::details::log_msg copy = msg;
    copy.payload = escaped;
    inner_.format(copy, dest);
    // The console sink colours the level by the range the pattern formatter marks on its message.
    msg.color_range_start = copy.color_range_start;
    msg.color_range_end = copy.color_range_end;
  }

  std::unique_ptr<spdlog::formatter> clone() const override {
    return std::make_unique<EscapingFormatter>(pattern_, eol_);
  }

 private:
  std::string pattern_;
  std::string eol_;
  spdlog::pattern_formatter inner_;
};

bool journal_wanted(LogTarget target) {
  if (target == LogTarget::journal) return true;
  if (target == LogTarget::console) return false;
  const char* stream = std::getenv("JOURNAL_STREAM");
  return stream != nullptr && *stream != '\0';
}

}  // namespace

std::string escape_log_text(std::string_view text) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size();) {
    if (const std::size_t n = printable_length(text.substr(i)); n > 0) {
      out.append(text.substr(i, n));
      i += n;
      continue;
    }
    const auto b = static_cast<unsigned char>(text[i++]);
    out += "\\x";
    out += kHex[b >> 4];
    out += kHex[b & 0xf];
  }
  return out;
}

std::unique_ptr<spdlog::formatter> make_log_formatter(const std::string& pattern, const std::string& eol) {
  return std::make_unique<EscapingFormatter>(pattern, eol);
}

bool set_log_level(std::string_view level) {
  const auto parsed = spdlog::level::from_str(std::string(level));
  if (parsed == spdlog::level::off && level != "off") return false;
  spdlog::set_level(parsed);
  return true;
}

void setup_logging(const LogConfig& config) {
  std::shared_ptr<spdlog::logger> logger;
  if (journal_wanted(config.target)) {
    // The journal stamps time, unit and pid itself; the message is enough. The sink formats (its
    // default sends the raw message) so that the journal gets the escaped one, without a line end.
    logger = std::make_shared<spdlog::logger>(
        "fieldtrackd", std::make_shared<spdlog::sinks::systemd_sink_mt>("", /*enable_formatting=*/true));
    logger->set_formatter(make_log_formatter("%v", ""));
  } else {
    logger = std::make_shared<spdlog::logger>("fieldtrackd",
                                              std::make_shared<spdlog::sinks::stderr_color_sink_mt>());
    logger->set_formatter(make_log_formatter("%Y-%m-%dT%H:%M:%S.%e %^%-5l%$ %v"));
  }
  spdlog::set_default_logger(logger);
  set_log_level(config.level);
  spdlog::flush_on(spdlog::level::info);
}

bool LogThrottle::allow(std::string_view key, Clock::time_point now, std::uint64_t& suppressed) {
  auto it = entries_.find(key);
  if (it == entries_.end()) it = entries_.emplace(std::string(key), Entry{}).first;
  Entry& e = it->second;
  if (e.logged && now - e.last < period_) {
    ++e.held;
    ++suppressed_total_;
    return false;
  }
  suppressed = e.held;
  e.held = 0;
  e.last = now;
  e.logged = true;
  return true;
}

}  // namespace fieldtrack::daemon
