// `fieldtrack`: the operator's command line. Dispatches a verb to its handler.
#include <cstdio>
#include <iostream>
#include <string_view>

#include "commands.hpp"

namespace fieldtrack::cli {

int fail(int status, std::string_view reason) {
  std::string line(reason);
  for (char& c : line) {
    if (c == '\n' || c == '\r') c = ' ';  // the error is one line, always
  }
  std::cerr << "fieldtrack: error: " << line << '\n';
  return status;
}

namespace {

constexpr std::string_view kUsage =
    "usage: fieldtrack <verb> [options]\n"
    "\n"
    "verbs:\n"
    "  status [--json] the running daemon: device, calibration, session, rates, drops\n"
    "  calibrate --points FILE\n"
    "                  guided calibration at a terminal: prompts, progress, result, confirm\n"
    "  calib CMD       one calibration step: start, sight, solve, commit, abort, show,\n"
    "                  check, rollback ('fieldtrack calib --help')\n"
    "  solve FILE|-    solve a calibration problem offline (JSON in, JSON out)\n"
    "  watch [--json]  subscribe to the daemon's tracks and show them live\n"
    "\n"
    "Run 'fieldtrack <verb> --help' for the options of a verb.\n";

struct Verb {
  std::string_view name;
  int (*run)(const Args&);
};

constexpr Verb kVerbs[] = {
    {"solve", run_solve},         {"status", run_status}, {"calib", run_calib},
    {"calibrate", run_calibrate}, {"watch", run_watch},
};

}  // namespace
}  // namespace fieldtrack::cli

int main(int argc, char** argv) {
  using namespace fieldtrack::cli;
  if (argc < 2) {
    std::cerr << kUsage;
    return kExitBadInput;
  }
  const std::string_view verb = argv[1];
  if (verb == "--help" || verb == "-h" || verb == "help") {
    std::cout << kUsage;
    return kExitOk;
  }
  for (const auto& v : kVerbs) {
    if (v.name == verb) return v.run(Args(argv + 2, argv + argc));
  }
  return fail(kExitBadInput, "unknown verb \"" + std::string(verb) + "\" (try 'fieldtrack --help')");
}
