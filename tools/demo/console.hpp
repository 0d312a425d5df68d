// Where the demo writes for a person: standard output, or standard error when --json takes
// standard output. On a terminal, progress is redrawn in place on one line; elsewhere (a log, a
// pipe, ctest) only the lines that stay are written.
#pragma once

#include <cstdarg>
#include <cstdio>
#include <string>

namespace fieldtrack::demo {

std::string format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));

class Console {
 public:
  Console(std::FILE* out, bool live) : out_(out), live_(live) {}

  bool live() const { return live_; }
  /// \brief A line that stays (clears a progress line first).
  void line(const char* fmt, ...) __attribute__((format(printf, 2, 3)));
  /// \brief A progress line, redrawn in place on a terminal; nothing elsewhere.
  void progress(const std::string& text);

 private:
  std::FILE* out_;
  bool live_;
  bool progress_shown_ = false;
};

}  // namespace fieldtrack::demo
