// `fieldtrack calibrate --points FILE`: the guided calibration for a person at a terminal. It drives
// calib.start, calib.sight, calib.solve and calib.commit (docs/protocol.md §9): names the next point
// and why, waits for the operator's Enter, shows the sight's progress, the predicted accuracy
// against the requirement after each sighting, the solution as a table, and commits only when the
// operator confirms. On a terminal the progress bar redraws in place; otherwise every line is plain.
// A session left open (by 'n' at the confirmation, or input ending) is resumed by the next run
// with the same points.
#include <unistd.h>

#include <cmath>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "commands.hpp"
#include "human_output.hpp"
#include "verb_support.hpp"

namespace fieldtrack::cli {

namespace {

const Json& member(const Json& object, std::string_view key) {
  static const Json kNull;
  if (!object.is_object()) return kNull;
  const auto it = object.find(key);
  return it == object.end() ? kNull : *it;
}

std::string trim(const std::string& line) {
  const auto first = line.find_first_not_of(" \t\r");
  if (first == std::string::npos) return "";
  return line.substr(first, line.find_last_not_of(" \t\r") - first + 1);
}

// The points of an open session match the file's: same ids in order, same coordinates.
bool same_points(const Json& a, const Json& b) {
  if (!a.is_array() || !b.is_array() || a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (member(a[i], "id") != member(b[i], "id")) return false;
    for (const char* axis : {"x", "y", "z"}) {
      const Json& u = member(a[i], axis);
      const Json& v = member(b[i], axis);
      if (!u.is_number() || !v.is_number() || std::abs(u.get<double>() - v.get<double>()) > 1e-9)
        return false;
    }
  }
  return true;
}

class GuidedCalibration {
 public:
  GuidedCalibration(ControlClient& client, Json points, std::optional<double> seconds, bool yes)
      : client_(client),
        points_(std::move(points)),
        seconds_(seconds),
        yes_(yes),
        terminal_(is_capable_terminal(STDOUT_FILENO)) {}

  int run();

 private:
  enum class Action { sight, solve, quit, end_of_input };
  struct Choice {
    Action action = Action::quit;
    std::string point;
  };

  std::optional<int> begin();
  Choice ask();
  std::optional<Choice> interpret(const std::string& answer) const;
  std::optional<int> sight(const std::string& point);
  std::optional<int> solve_and_confirm();
  int commit(bool force);
  int quit();
  void show_next() const;
  std::string next_point() const;
  bool done() const;
  std::string heading(const std::string& text) const;

  ControlClient& client_;
  Json points_;
  std::optional<double> seconds_;
  bool yes_;
  bool terminal_;
  Json advice_;
};

std::string GuidedCalibration::heading(const std::string& text) const {
  return terminal_ ? "\033[1m" + text + "\033[0m" : text;
}

// The point to sight next, or "" when no further sighting helps (the daemon may still name its best
// candidate then).
std::string GuidedCalibration::next_point() const {
  if (member(advice_, "another_point_helps") == Json(false)) return "";
  const Json& next = member(advice_, "next");
  const Json& point = member(next, "point");
  return point.is_string() ? point.get<std::string>() : "";
}

bool GuidedCalibration::done() const {
  return member(advice_, "meets_requirement") == Json(true) &&
         member(advice_, "another_point_helps") == Json(false);
}

// Starts the session, or resumes an open one with the same points. A value is the exit status.
std::optional<int> GuidedCalibration::begin() {
  const auto reply = client_.call("calib.start", {{"points", points_}});
  if (reply.ok) {
    advice_ = member(reply.result, "advice");
    std::cout << "Calibration session started with " << points_.size() << " control points.\n";
    return std::nullopt;
  }
  if (reply.error_code != "wrong_state") return fail_reply(reply);
  const auto show = client_.call("calib.show");
  const Json& session = show.ok ? member(show.result, "session") : Json();
  if (!session.is_object() || !same_points(member(session, "points"), points_)) {
    return fail(kExitFailure, reply.error_message +
                                  " (a session with other points is open: "
                                  "'fieldtrack calib abort' discards it)");
  }
  advice_ = member(session, "advice");
  std::cout << "Resuming the open calibration session (" << member(session, "sightings").size()
            << " sightings so far).\n";
  return std::nullopt;
}

void GuidedCalibration::show_next() const {
  std::cout << '\n' << "Points:";
  const Json& counts = member(advice_, "sightings_per_point");
  if (counts.is_array()) {
    for (const auto& c : counts) {
      const Json& id = member(c, "point");
      std::cout << "  " << (id.is_string() ? id.get<std::string>() : id.dump()) << " ×"
                << member(c, "sightings").dump();
    }
  }
  std::cout << '\n';
  const std::string next = next_point();
  if (!next.empty()) {
    std::cout << heading("Next: sight " + next) << '\n';
  } else {
    std::cout << heading("No further point helps.") << '\n';
  }
  const Json& summary = member(advice_, "summary");
  if (summary.is_string()) std::cout << "Why:  " << summary.get<std::string>() << '\n';
}

std::optional<GuidedCalibration::Choice> GuidedCalibration::interpret(const std::string& answer) const {
  if (answer.empty()) {
    const std::string next = next_point();
    if (next.empty()) return Choice{Action::solve, ""};
    return Choice{Action::sight, next};
  }
  if (answer == "s" || answer == "solve") return Choice{Action::solve, ""};
  if (answer == "q" || answer == "quit" || answer == "abort") return Choice{Action::quit, ""};
  for (const auto& p : points_) {
    if (member(p, "id") == Json(answer)) return Choice{Action::sight, answer};
  }
  std::string known;
  for (const auto& p : points_) known += (known.empty() ? "" : ", ") + member(p, "id").dump();
  std::cout << "Unknown point \"" << answer << "\"; the points are " << known << ".\n";
  return std::nullopt;
}

GuidedCalibration::Choice GuidedCalibration::ask() {
  for (;;) {
    const std::string next = next_point();
    if (!next.empty()) {
      std::cout << "Put the line of sight on " << next
                << " and press Enter (or type a point id; s = solve now, q = abort): ";
    } else {
      std::cout << "Press Enter to solve (or type a point id to sight it; q = abort): ";
    }
    std::cout.flush();
    std::string line;
    if (!std::getline(std::cin, line)) {
      std::cout << '\n';
      return Choice{Action::end_of_input, ""};
    }
    if (!terminal_) std::cout << '\n';  // the typed line is not echoed into a pipe
    if (const auto choice = interpret(trim(line))) return *choice;
  }
}

// Sights \p point. A value is the exit status (the flow ends); nullopt continues it.
std::optional<int> GuidedCalibration::sight(const std::string& point) {
  Json args = {{"point", point}};
  if (seconds_) args["seconds"] = *seconds_;
  std::cout << "Sighting " << point << ": hold the turntable still.\n";
  SightProgressDisplay display(std::cout, terminal_);
  const auto reply = client_.call("calib.sight", args, [&display](const Json& e) { display.update(e); });
  display.finish(reply.ok);
  if (!reply.ok) {
    if (reply.error_code != "failed" && reply.error_code != "busy" && reply.error_code != "bad_args") {
      return fail_reply(reply);
    }
    std::cout << "The sight of " << point << " failed: " << reply.error_message
              << "\nNothing was recorded.\n";
    return std::nullopt;
  }
  std::cout << format_averaged(point, member(reply.result, "averaged"));
  advice_ = member(reply.result, "advice");
  std::cout << format_accuracy(advice_);
  const Json& warnings = member(advice_, "warnings");
  if (warnings.is_array()) {
    for (const auto& w : warnings)
      std::cout << "warning       " << (w.is_string() ? w.get<std::string>() : w.dump()) << '\n';
  }
  if (done()) {
    std::cout << "\nThe requirement is met and no further point helps: solving.\n";
    return solve_and_confirm();
  }
  return std::nullopt;
}

std::optional<int> GuidedCalibration::solve_and_confirm() {
  const auto reply = client_.call("calib.solve");
  if (!reply.ok) {
    if (reply.error_code != "failed" && reply.error_code != "busy") return fail_reply(reply);
    std::cout << "Cannot solve yet: " << reply.error_message << '\n';
    return std::nullopt;
  }
  std::cout << '\n'
            << heading("Solution") << '\n'
            << format_solution(reply.result) << '\n'
            << format_accuracy(advice_);
  if (member(advice_, "meets_requirement") != Json(true)) {
    std::cout << "The requirement is NOT met: sight more points unless you accept this.\n";
  }
  // A misfit is never committed unasked, not even with --yes: the operator must type "force".
  const bool misfit = member(reply.result, "status") == Json("model_misfit");
  if (misfit) {
    std::cout << "\nThe sightings do not fit the model: this solution is not supported by the data.\n"
                 "The first warning above names the likely cause (for a turntable that is not level:\n"
                 "set calibration.model to \"tilt\" or \"auto\" and calibrate again). Type force to\n"
                 "commit it anyway; anything else keeps the session: sight more points, s, or q.\n> ";
  } else {
    if (yes_) return commit(false);
    std::cout << "\nCommit this calibration? It becomes the live one. [y/N] ";
  }
  std::cout.flush();
  std::string answer;
  if (!std::getline(std::cin, answer)) answer.clear();
  if (!terminal_) std::cout << '\n';
  answer = trim(answer);
  if (misfit && answer == "force") return commit(true);
  if (!misfit && (answer == "y" || answer == "Y" || answer == "yes")) return commit(false);
  std::cout << "Not committed. Sight more points, s to solve again, or q to abort.\n";
  return std::nullopt;
}

int GuidedCalibration::commit(bool force) {
  const auto reply = client_.call("calib.commit", force ? Json{{"force", true}} : Json::object());
  if (!reply.ok) return fail_reply(reply);
  std::cout << '\n' << heading("Committed.") << '\n' << format_committed(reply.result);
  return kExitOk;
}

int GuidedCalibration::quit() {
  const auto reply = client_.call("calib.abort");
  if (!reply.ok) return fail_reply(reply);
  return fail(kExitFailure,
              "calibration aborted: the session is discarded, the live calibration is unchanged");
}

int GuidedCalibration::run() {
  if (const auto status = begin()) return *status;
  for (;;) {
    show_next();
    const Choice choice = ask();
    std::optional<int> status;
    switch (choice.action) {
      case Action::sight:
        status = sight(choice.point);
        break;
      case Action::solve:
        status = solve_and_confirm();
        break;
      case Action::quit:
        return quit();
      case Action::end_of_input:
        return fail(kExitFailure,
                    "input ended: the session is left open ('fieldtrack calibrate' resumes it, "
                    "'fieldtrack calib abort' discards it)");
    }
    if (status) return *status;
  }
}

}  // namespace

void add_calibrate(program_options::CommandLine& line, VerbRunners& runners) {
  CLI::App& verb = line.add_verb(
      line.app(), "calibrate", "guided calibration at a terminal: prompts, progress, result, confirm",
      "Guides a calibration of the running fieldtrackd: starts a session with the control points\n"
      "of FILE (as for 'calib start'), then for each sighting names the point to sight next and\n"
      "why, waits for Enter with the line of sight on it, shows the progress while the turntable\n"
      "settles and the readings are averaged, and the predicted accuracy against the requirement\n"
      "(heading 1σ ≤ 0.1°, relative distance 1σ ≤ 0.8%). Once the requirement is met and no\n"
      "further point helps (or on 's'), it solves, shows the solution and asks before committing.\n"
      "\n"
      "At the prompt: Enter sights the named point; a point id sights that point instead;\n"
      "s solves now; q aborts the session (the live calibration is kept).",
      "exit status: 0 committed, 1 no daemon, refused, aborted or not committed, 2 bad input");
  struct Options {
    std::string points;
    bool yes = false;
    std::optional<double> seconds;
    std::string socket;
  };
  auto o = std::make_shared<Options>();
  verb.add_option("--points", o->points, "the control points (a \"control_points\" array, interfaces.md §1)")
      ->type_name("FILE")
      ->required();
  verb.add_flag("--yes", o->yes, "commit without asking (for scripts)");
  verb.add_option("--seconds", o->seconds, "timeout of each sight (default: calibration.sight_timeout_s)")
      ->type_name("S")
      ->check(program_options::positive_number("seconds"));
  add_socket_option(verb, o->socket);
  runners[&verb] = [o] {
    std::string error;
    const auto points = load_control_points(o->points, error);
    if (!points) return fail(kExitBadInput, "calibrate: " + error);
    return guarded([&] {
      ControlClient client(socket_path(o->socket));
      GuidedCalibration flow(client, *points, o->seconds, o->yes);
      return flow.run();
    });
  };
}

}  // namespace fieldtrack::cli
