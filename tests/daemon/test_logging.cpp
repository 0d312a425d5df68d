// The daemon's log escaping: what a sender puts in a datagram, a device in its reply or an operator
// in a point id reaches a log line only as printable UTF-8 on that one line, each other byte shown
// as \xNN; and the formatter fieldtrackd installs applies it to every message, whoever logs it.
#include <spdlog/logger.h>
#include <spdlog/sinks/ostream_sink.h>

#include <algorithm>
#include <memory>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "fieldtrack/protocol/messages.hpp"
#include "logging.hpp"

namespace fieldtrack::daemon {
namespace {

TEST(EscapeLogText, KeepsPrintableUtf8AndShowsEveryOtherByteAsAnEscape) {
  struct Case {
    std::string in;
    std::string out;
  };
  const Case cases[] = {
      {"sighting of P1 recorded", "sighting of P1 recorded"},
      {"", ""},
      {"az 12.5° el 3.1″ spread 0.4″", "az 12.5° el 3.1″ spread 0.4″"},  // 2- and 3-byte characters
      {"\xf0\x9f\x9b\xb0 satellite", "\xf0\x9f\x9b\xb0 satellite"},      // 4 bytes, U+1F6F0
      {"X\n2026-12-15T00:00:00.000 info  forged", "X\\x0a2026-12-15T00:00:00.000 info  forged"},
      {"a\r\nb\tc", "a\\x0d\\x0ab\\x09c"},
      {std::string("nul\0here", 8), "nul\\x00here"},
      {"\x1b[31mred", "\\x1b[31mred"},  // a terminal escape
      {"del\x7f", "del\\x7f"},
      {"back\\slash", "back\\x5cslash"},             // so that a typed "\x0a" cannot pass for a newline
      {"typed \\x0a", "typed \\x5cx0a"},             // ... and reads as typed
      {"\xc2\x85next line", "\\xc2\\x85next line"},  // U+0085, a C1 control
      {"\xc2\xa0nbsp", "\xc2\xa0nbsp"},              // U+00A0, the first printable after them
      {"\xff\xfe", "\\xff\\xfe"},                    // never UTF-8
      {"\xc0\xaf", "\\xc0\\xaf"},                    // overlong '/'
      {"\xe0\x80\xaf", "\\xe0\\x80\\xaf"},           // overlong '/' in three bytes
      {"\xed\xa0\x80", "\\xed\\xa0\\x80"},           // a UTF-16 surrogate
      {"\xf4\x90\x80\x80", "\\xf4\\x90\\x80\\x80"},  // above U+10FFFF
      {"cut \xe2\x82", "cut \\xe2\\x82"},            // a sequence cut short at the end
      {"cut \xe2\x82X", "cut \\xe2\\x82X"},          // ... and in the middle
      {"\x80lone", "\\x80lone"},                     // a continuation byte on its own
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.in);
    EXPECT_EQ(escape_log_text(c.in), c.out);
  }
}

// The formatter fieldtrackd installs, on a sink that keeps its lines.
struct CapturedLog {
  CapturedLog() : sink(std::make_shared<spdlog::sinks::ostream_sink_st>(text)), logger("test", sink) {
    logger.set_formatter(make_log_formatter("%l %v"));
  }
  std::ostringstream text;
  std::shared_ptr<spdlog::sinks::ostream_sink_st> sink;
  spdlog::logger logger;
};

TEST(LogFormatter, EveryMessageIsOneEscapedLine) {
  CapturedLog log;
  log.logger.warn("device says {}", "'PP': illegal\r\nwarning  forged");
  log.logger.info("plain {}", "text°");
  EXPECT_EQ(log.text.str(),
            "warning device says 'PP': illegal\\x0d\\x0awarning  forged\n"
            "info plain text°\n");
}

// The reproducer: a POSE whose class holds a line break and a forged time stamp and level. The
// daemon logs the drop with the decoder's detail line.
TEST(LogFormatter, APoseDropDetailCannotStartALineOfItsOwn) {
  const auto pose = decode_pose(
      R"({"class":"X\n2026-12-15T00:00:00.000 info  ","target":"A1","seq":1,"t_ns":1,"position_m":[0,0,0]})");
  ASSERT_FALSE(pose);
  ASSERT_NE(pose.error().detail.find('\n'), std::string::npos) << "the detail quotes the class as sent";
  CapturedLog log;
  log.logger.warn("dropped 1 POSE datagram(s); latest: {}", pose.error().detail);
  const std::string line = log.text.str();
  EXPECT_EQ(std::count(line.begin(), line.end(), '\n'), 1) << line;
  EXPECT_EQ(line,
            "warning dropped 1 POSE datagram(s); latest: class: expected \"POSE\", got "
            "\"X\\x0a2026-12-15T00:00:00.000 info  \"\n");
}

}  // namespace
}  // namespace fieldtrack::daemon
