// What every daemon verb shares: the control-points file, turning a refused command into the
// verb's exit status and error line, and a guard that turns unexpected exceptions into one.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "commands.hpp"
#include "control_client.hpp"

namespace fieldtrack::cli {

/// \brief The `control_points` array of \p path: a file holding `{"control_points": [...]}` (a
/// whole interfaces.md §1 problem is fine; its other members are ignored) or the bare array.
/// The entries are passed on unchanged; the daemon checks them. On failure returns nullopt after
/// setting \p error to a reason naming the file.
std::optional<nlohmann::json> load_control_points(const std::string& path, std::string& error);

/// \brief Exit status for a refused command: 2 for `bad_args` (the operator's input), else 1.
int exit_status_for(const DaemonReply& reply);

/// \brief Prints the daemon's error message as the one error line; returns exit_status_for().
int fail_reply(const DaemonReply& reply);

/// \brief Runs \p body; ClientError becomes its status and message, any other exception an
/// `unexpected reply` failure (status 1).
int guarded(const std::function<int()>& body);

/// \brief Writes \p result to standard output as indented JSON (the --json form).
int print_json(const nlohmann::json& result);

/// \brief True when \p fd is a terminal that understands cursor control (TERM is not "dumb").
bool is_capable_terminal(int fd);

}  // namespace fieldtrack::cli
