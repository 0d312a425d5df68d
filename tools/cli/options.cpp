// Command-line options of the daemon verbs (see options.hpp).
#include "options.hpp"

#include <cmath>
#include <cstdlib>

namespace fieldtrack::cli {

std::optional<std::string> ParsedOptions::get(std::string_view name) const {
  const auto it = values.find(name);
  if (it == values.end()) return std::nullopt;
  return it->second;
}

namespace {

// "<verb>: <before><name><after>".
std::string option_error(std::string_view verb, const std::string& name, std::string_view before,
                         std::string_view after) {
  std::string error(verb);
  error.append(": ").append(before).append(name).append(after);
  return error;
}

}  // namespace

std::optional<ParsedOptions> parse_options(std::string_view verb, const Args& args,
                                           std::initializer_list<OptionSpec> specs, std::string& error) {
  ParsedOptions parsed;
  bool only_positionals = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    if (only_positionals || arg.size() < 2 || arg[0] != '-') {
      parsed.positionals.push_back(arg);
      continue;
    }
    if (arg == "--") {
      only_positionals = true;
      continue;
    }
    if (arg == "--help" || arg == "-h") {
      parsed.values["--help"] = "";
      continue;
    }
    const auto equals = arg.find('=');
    const std::string name = arg.substr(0, equals);
    const OptionSpec* spec = nullptr;
    for (const auto& candidate : specs) {
      if (candidate.name == name) spec = &candidate;
    }
    if (spec == nullptr) {
      error = option_error(verb, name, "unknown option ", " (see --help)");
      return std::nullopt;
    }
    if (!spec->takes_value) {
      if (equals != std::string::npos) {
        error = option_error(verb, name, "", " takes no value");
        return std::nullopt;
      }
      parsed.values[name] = "";
      continue;
    }
    if (equals != std::string::npos) {
      parsed.values[name] = arg.substr(equals + 1);
    } else if (i + 1 < args.size()) {
      parsed.values[name] = args[++i];
    } else {
      error = option_error(verb, name, "", " needs a value (see --help)");
      return std::nullopt;
    }
  }
  return parsed;
}

std::optional<double> parse_seconds(std::string_view verb, const std::string& text, std::string& error) {
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(value) || value <= 0.0) {
    error = std::string(verb) + ": --seconds: expected a positive number of seconds, got \"" + text + "\"";
    return std::nullopt;
  }
  return value;
}

}  // namespace fieldtrack::cli
