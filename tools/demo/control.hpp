// The demo talks to fieldtrackd through the CLI's own control client (tools/cli/control_client.hpp),
// exactly as `fieldtrack calib ...` does; a step the daemon refuses ends the demo with its reason.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "control_client.hpp"
#include "demo_error.hpp"

namespace fieldtrack::demo {

using cli::ControlClient;

/// \brief The result of \p cmd; DemoError naming the command and the daemon's reason when refused.
inline nlohmann::json must_succeed(ControlClient& control, std::string_view cmd,
                                   const nlohmann::json& args = nlohmann::json::object(),
                                   const ControlClient::ProgressHandler& on_progress = {}) {
  cli::DaemonReply reply = control.call(cmd, args, on_progress);
  if (!reply.ok)
    throw DemoError(std::string(cmd) + " refused: " + reply.error_code + ": " + reply.error_message);
  return std::move(reply.result);
}

}  // namespace fieldtrack::demo
