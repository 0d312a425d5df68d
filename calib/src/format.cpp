// printf-style formatting into a std::string; only ever called to build error and warning texts.
#include "fieldtrack/calib/format.hpp"

#include <cstdarg>
#include <cstdio>

namespace fieldtrack::calib::detail {

std::string format(const char* fmt, ...) {
  char buffer[512];
  va_list args;
  va_start(args, fmt);
  va_list again;  // a second pass for texts longer than the buffer
  va_copy(again, args);
  // va_start above initialises args; clang 14's analyzer does not see it through va_copy.
  const int n =
      std::vsnprintf(buffer, sizeof buffer, fmt, args);  // NOLINT(clang-analyzer-valist.Uninitialized)
  va_end(args);
  std::string out;
  if (n >= 0 && static_cast<size_t>(n) < sizeof buffer) {
    out.assign(buffer, static_cast<size_t>(n));
  } else if (n >= 0) {
    out.resize(static_cast<size_t>(n) + 1);
    std::vsnprintf(out.data(), out.size(), fmt, again);
    out.resize(static_cast<size_t>(n));
  }
  va_end(again);
  return out;
}

}  // namespace fieldtrack::calib::detail
