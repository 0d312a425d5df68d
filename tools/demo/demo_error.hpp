// The one exception of the demo: something it needs did not happen (the daemon did not start,
// a command was refused, a socket failed). main() prints it as one line and exits 1.
#pragma once

#include <stdexcept>
#include <string>

namespace fieldtrack::demo {

class DemoError : public std::runtime_error {
 public:
  explicit DemoError(const std::string& reason) : std::runtime_error(reason) {}
};

}  // namespace fieldtrack::demo
