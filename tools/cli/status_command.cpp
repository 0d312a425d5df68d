// `fieldtrack status [--json]`: the daemon's state at a glance (docs/protocol.md §9.1).
#include <iostream>

#include "commands.hpp"
#include "human_output.hpp"
#include "options.hpp"
#include "verb_support.hpp"

namespace fieldtrack::cli {

namespace {

constexpr std::string_view kHelp =
    "usage: fieldtrack status [--json] [--socket PATH]\n"
    "\n"
    "Shows the running fieldtrackd: the turntable device (state, sample rate and age, error\n"
    "counters), the live calibration, the calibration session, POSE and TRACK rates and drops,\n"
    "subscribers, and the control socket's counters.\n"
    "\n"
    "  --json          print the daemon's status object as JSON (docs/protocol.md §9.1)\n"
    "  --socket PATH   the daemon's control socket (default $FIELDTRACK_SOCKET, else\n"
    "                  /run/fieldtrack/control.sock)\n"
    "\n"
    "exit status: 0 ok, 1 no daemon or refused, 2 usage\n";

}  // namespace

int run_status(const Args& args) {
  std::string error;
  const auto options = parse_options("status", args, {{"--json"}, {"--socket", true}}, error);
  if (!options) return fail(kExitBadInput, error);
  if (options->has("--help")) {
    std::cout << kHelp;
    return kExitOk;
  }
  if (!options->positionals.empty()) {
    return fail(kExitBadInput,
                "status: unexpected argument \"" + options->positionals[0] + "\" (see --help)");
  }
  return guarded([&] {
    ControlClient client(resolve_socket_path(options->get("--socket")));
    const auto reply = client.call("status");
    if (!reply.ok) return fail_reply(reply);
    if (options->has("--json")) return print_json(reply.result);
    std::cout << format_status(reply.result);
    return kExitOk;
  });
}

}  // namespace fieldtrack::cli
