// What the daemon verbs print for a person: the daemon's JSON results (docs/protocol.md §9) as
// short aligned text, and a progress display for sights. Every function tolerates missing or
// wrong-typed members (printing `?`), so a newer or older daemon never crashes the CLI.
#pragma once

#include <nlohmann/json.hpp>
#include <ostream>
#include <string>

namespace fieldtrack::cli {

using Json = nlohmann::json;

/// Requirement of the guided calibration (calibration-session.md): heading 1σ and relative
/// distance 1σ.
inline constexpr double kHeadingRequirementDeg = 0.1;
inline constexpr double kRelativeDistanceRequirement = 0.008;

/// \brief `status` result (§9.1) as a compact summary, one topic per line.
std::string format_status(const Json& status);
/// \brief The live part of a `status` result on one line, for `status --follow` off a terminal:
/// where the turntable points, the link, sample rate and age, the clock-tracking figures.
std::string format_status_line(const Json& status);
/// \brief The advice's predicted accuracy against the requirement (two lines, or one saying why
/// there is no prediction yet).
std::string format_accuracy(const Json& advice);
/// \brief format_accuracy(), the advice's summary and its warnings.
std::string format_advice(const Json& advice);
/// \brief The averaged angles of a sight or check (`averaged` of §9.3), one line with \p point.
std::string format_averaged(const std::string& point, const Json& averaged);
/// \brief A §1 solution as a table: station, heading, 1σ, residual per sighting, warnings.
std::string format_solution(const Json& solution);
/// \brief A `calib.check` result: residual, its σ, and whether it is within 3σ.
std::string format_check(const Json& check);
/// \brief A `calib.commit` or `calib.rollback` result.
std::string format_committed(const Json& committed);
/// \brief A `calib.show` result: the live calibration, the session, the history.
std::string format_show(const Json& show);

/// Draws the progress events of a sight (§9.3). On a terminal: one line redrawn in place with a
/// bar. Otherwise: a plain line when the phase changes or averaging restarts, nothing else.
class SightProgressDisplay {
 public:
  SightProgressDisplay(std::ostream& out, bool terminal) : out_(out), terminal_(terminal) {}
  void update(const Json& event);
  /// \brief Ends the display (a finished bar stays on screen when \p completed).
  void finish(bool completed);

 private:
  std::ostream& out_;
  bool terminal_;
  bool drawn_ = false;
  std::string phase_;
  long long restarts_ = 0;
  Json last_;
};

}  // namespace fieldtrack::cli
