// Option parsing shared by the daemon verbs: `--name VALUE`, `--name=VALUE`, flags, `--` and
// positional arguments, with errors that name the verb and the option.
#pragma once

#include <initializer_list>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "commands.hpp"

namespace fieldtrack::cli {

struct OptionSpec {
  std::string_view name;  ///< with its dashes: "--socket"
  bool takes_value = false;
};

struct ParsedOptions {
  std::map<std::string, std::string, std::less<>> values;  ///< flags map to ""
  std::vector<std::string> positionals;

  bool has(std::string_view name) const { return values.find(name) != values.end(); }
  std::optional<std::string> get(std::string_view name) const;
};

/// \brief Parses \p args against \p specs (`--help`/`-h` is always known). On failure returns
/// nullopt after setting \p error to e.g. `calib sight: --seconds needs a value (see --help)`.
std::optional<ParsedOptions> parse_options(std::string_view verb, const Args& args,
                                           std::initializer_list<OptionSpec> specs, std::string& error);

/// \brief A positive, finite number of seconds, or nullopt after setting \p error.
std::optional<double> parse_seconds(std::string_view verb, const std::string& text, std::string& error);

}  // namespace fieldtrack::cli
