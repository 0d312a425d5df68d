// The verbs of the `fieldtrack` command line (interfaces.md §3). Each takes the arguments after
// its verb and returns the process exit status; failures print one `fieldtrack: error:` line.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace fieldtrack::cli {

using Args = std::vector<std::string>;

/// Exit statuses shared by every verb.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;     // no daemon, refused command, wrong state
inline constexpr int kExitBadInput = 2;    // unreadable or malformed input, usage errors
inline constexpr int kExitDegenerate = 3;  // geometry cannot determine the solution

/// Prints `fieldtrack: error: <reason>` (one line) to standard error and returns \p status.
int fail(int status, std::string_view reason);

int run_solve(const Args& args);
int run_status(const Args& args);
int run_calib(const Args& args);
int run_calibrate(const Args& args);
int run_watch(const Args& args);

}  // namespace fieldtrack::cli
