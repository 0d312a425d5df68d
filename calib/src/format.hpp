// printf-style formatting into a std::string for the library's error and warning texts (no I/O).
#pragma once

#include <string>

namespace fieldtrack::calib::detail {

std::string format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));

}  // namespace fieldtrack::calib::detail
