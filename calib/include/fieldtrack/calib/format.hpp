// printf-style formatting into a std::string for error and warning texts (no I/O); shared by calib and
// the daemon so every message is built the same way.
#pragma once

#include <string>

namespace fieldtrack::calib::detail {

std::string format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));

}  // namespace fieldtrack::calib::detail
