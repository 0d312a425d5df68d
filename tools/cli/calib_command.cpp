// `fieldtrack calib <start|sight|solve|commit|abort|show|check|rollback>`: one control command each
// (docs/protocol.md §9.2-§9.8), for scripts and for an operator who wants each step by hand.
// `fieldtrack calibrate` (calibrate_command.cpp) is the guided flow over the same commands.
#include <unistd.h>

#include <fmt/format.h>

#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>

#include "calibration_map.hpp"
#include "commands.hpp"
#include "human_output.hpp"
#include "verb_support.hpp"

namespace fieldtrack::cli {

namespace {

constexpr const char* kExitHelp =
    "exit status: 0 ok, 1 no daemon, refused or wrong state, 2 bad input or usage";

// What the steps' options fill in; each step uses its own few.
struct StepOptions {
  std::string socket;
  bool json = false;
  std::string points;
  std::string point;  // POINT of sight and check
  std::string id;     // ID of rollback
  std::string note;
  bool force = false;  // commit a model-misfit solution anyway
  std::string svg;
  std::optional<double> seconds;
};

ControlClient connect(const StepOptions& o) {
  return ControlClient(socket_path(o.socket));
}

// The `args` of calib.sight / calib.check from POINT and --seconds.
Json sight_args(const StepOptions& o) {
  Json args = {{"point", o.point}};
  if (o.seconds) args["seconds"] = *o.seconds;
  return args;
}

// Runs a sight or a check with its progress on standard error when that is a terminal.
DaemonReply run_sight(ControlClient& client, std::string_view cmd, const Json& args) {
  const bool terminal = is_capable_terminal(STDERR_FILENO);
  SightProgressDisplay display(std::cerr, terminal);
  ControlClient::ProgressHandler on_progress;
  if (terminal) on_progress = [&display](const Json& event) { display.update(event); };
  auto reply = client.call(cmd, args, on_progress);
  display.finish(reply.ok);
  return reply;
}

int calib_start(const StepOptions& o) {
  std::string error;
  const auto points = load_control_points(o.points, error);
  if (!points) return fail(kExitBadInput, "calib start: " + error);
  return guarded([&] {
    auto client = connect(o);
    const auto reply = client.call("calib.start", {{"points", *points}});
    if (!reply.ok) return fail_reply(reply);
    if (o.json) return print_json(reply.result);
    std::cout << "session started with " << reply.result.value("points", Json(points->size())).dump()
              << " control points\n"
              << format_advice(reply.result.value("advice", Json()));
    return kExitOk;
  });
}

int calib_sight(const StepOptions& o) {
  return guarded([&] {
    auto client = connect(o);
    const auto reply = run_sight(client, "calib.sight", sight_args(o));
    if (!reply.ok) return fail_reply(reply);
    if (o.json) return print_json(reply.result);
    const auto& r = reply.result;
    std::cout << format_averaged(r.value("point", o.point), r.value("averaged", Json()));
    if (r.contains("sighting_index") && r["sighting_index"].is_number_integer()) {
      std::cout << "recorded as sighting " << r["sighting_index"].get<long long>() + 1 << '\n';
    }
    std::cout << format_advice(r.value("advice", Json()));
    return kExitOk;
  });
}

int calib_solve(const StepOptions& o) {
  return guarded([&] {
    auto client = connect(o);
    const auto reply = client.call("calib.solve");
    if (!reply.ok) return fail_reply(reply);
    if (o.json) return print_json(reply.result);
    std::cout << format_solution(reply.result);
    return kExitOk;
  });
}

int commit_like(const StepOptions& o, std::string_view cmd) {
  Json request = Json::object();
  if (!o.note.empty()) request["note"] = o.note;
  if (!o.id.empty()) request["id"] = o.id;
  if (o.force) request["force"] = true;
  return guarded([&] {
    auto client = connect(o);
    const auto reply = client.call(cmd, request);
    if (!reply.ok) return fail_reply(reply);
    if (o.json) return print_json(reply.result);
    std::cout << format_committed(reply.result);
    return kExitOk;
  });
}

int calib_commit(const StepOptions& o) {
  return commit_like(o, "calib.commit");
}

int calib_rollback(const StepOptions& o) {
  return commit_like(o, "calib.rollback");
}

int calib_abort(const StepOptions& o) {
  return guarded([&] {
    auto client = connect(o);
    const auto reply = client.call("calib.abort");
    if (!reply.ok) return fail_reply(reply);
    if (o.json) return print_json(reply.result);
    const bool ended = reply.result.value("ended_session", false);
    const bool cancelled = reply.result.value("cancelled_sight", false);
    std::cout << (ended ? "session ended" : "no session was active")
              << (cancelled ? "; a sight was cancelled" : "") << "; the live calibration is unchanged\n";
    return kExitOk;
  });
}

int write_svg(const Json& show, const std::string& path) {
  const Json live = show.value("live", Json());
  if (!live.is_object())
    return fail(kExitFailure, "calib show --svg: no live calibration yet (calibrate first)");
  std::string svg;
  try {
    svg = render_calibration_map(live);
  } catch (const std::invalid_argument& e) {
    return fail(kExitFailure,
                std::string("calib show --svg: the daemon's calibration cannot be drawn: ") + e.what());
  }
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  if (!file) return fail(kExitBadInput, "--svg: cannot create " + path);
  file << svg;
  file.close();
  if (!file) return fail(kExitFailure, "--svg: cannot write " + path);
  return kExitOk;
}

int calib_show(const StepOptions& o) {
  return guarded([&] {
    auto client = connect(o);
    const auto reply = client.call("calib.show");
    if (!reply.ok) return fail_reply(reply);
    if (!o.svg.empty()) {
      const int written = write_svg(reply.result, o.svg);
      if (written != kExitOk) return written;
    }
    if (o.json) return print_json(reply.result);
    std::cout << format_show(reply.result);
    return kExitOk;
  });
}

int calib_check(const StepOptions& o) {
  return guarded([&] {
    auto client = connect(o);
    const auto reply = run_sight(client, "calib.check", sight_args(o));
    if (!reply.ok) return fail_reply(reply);
    if (o.json) {
      const int printed = print_json(reply.result);
      if (printed != kExitOk) return printed;
    } else {
      std::cout << format_check(reply.result);
    }
    if (reply.result.value("within_3_sigma", false)) return kExitOk;
    const Json normalized = reply.result.value("normalized", Json());
    const std::string sigmas =
        normalized.is_number() ? fmt::format("{:.1f}", normalized.get<double>()) : std::string("?");
    return fail(kExitFailure, "calib check " + o.point + ": the residual is outside 3σ (" + sigmas +
                                  "σ): the turntable may have moved; calibrate again");
  });
}

using AddOptions = std::function<void(CLI::App&, StepOptions&)>;

// The step \p name under `calib`: its own options (\p own), then --json and --socket. Its runner
// calls \p run with the options.
void add_step(program_options::CommandLine& line, CLI::App& calib, VerbRunners& runners,
              const std::string& name, std::string summary, std::string description,
              int (*run)(const StepOptions&), const AddOptions& own = {},
              std::string json_help = "print the daemon's result as JSON") {
  CLI::App& step = line.add_verb(calib, name, std::move(summary), std::move(description), kExitHelp);
  auto o = std::make_shared<StepOptions>();
  if (own) own(step, *o);
  step.add_flag("--json", o->json, std::move(json_help));
  add_socket_option(step, o->socket);
  runners[&step] = [run, o] { return run(*o); };
}

// POINT and --seconds of a sight or a check.
void add_sight_options(CLI::App& step, StepOptions& o) {
  step.add_option("POINT", o.point, "the control point's id")->required();
  step.add_option("--seconds", o.seconds, "give up after S seconds (default: calibration.sight_timeout_s)")
      ->type_name("S")
      ->check(program_options::positive_number("seconds"));
}

}  // namespace

void add_calib(program_options::CommandLine& line, VerbRunners& runners) {
  CLI::App& calib = line.add_verb(
      line.app(), "calib", "one calibration step: start, sight, solve, commit, abort, show, check, rollback",
      "The steps of a calibration session in the running fieldtrackd, one at a time\n"
      "('fieldtrack calibrate' guides a person through all of them).");
  add_step(line, calib, runners, "start", "begin a session with these control points",
           "Begins a guided calibration session with the control points of FILE: a JSON file\n"
           "with a \"control_points\" array (interfaces.md §1; a whole solve problem will do)\n"
           "or the array itself. Prints the advice on what to sight first.",
           calib_start, [](CLI::App& step, StepOptions& o) {
             step.add_option("--points", o.points, "the control points (field coordinates in metres)")
                 ->type_name("FILE")
                 ->required();
           });
  add_step(line, calib, runners, "sight", "wait for stillness, average the encoders, record a sighting",
           "With the line of sight on control point POINT: waits until the turntable is\n"
           "stationary, averages its readings and records the sighting. Prints the averaged\n"
           "angles, their spread, and advice on what to sight next. Progress goes to standard\n"
           "error when it is a terminal. Interrupting the command cancels the sight.",
           calib_sight, add_sight_options);
  add_step(line, calib, runners, "solve", "solve the session's sightings",
           "Solves the session's sightings: station, heading, their 1σ, the residual of each\n"
           "sighting and warnings about weak geometry. Does not change the live calibration.",
           calib_solve, {}, "print the solution as interfaces.md §1 JSON");
  add_step(line, calib, runners, "commit", "make the solution the live calibration, persisted",
           "Makes the session's fresh solution the live calibration and persists it; the\n"
           "session ends. Needs a solve after the last sighting.",
           calib_commit, [](CLI::App& step, StepOptions& o) {
             step.add_option("--note", o.note, "kept with the calibration (e.g. \"runway 27 morning\")")
                 ->type_name("TEXT");
             step.add_flag("--force", o.force,
                           "install a solution the global test calls a model misfit (refused otherwise)");
           });
  add_step(line, calib, runners, "abort", "end the session, keep the live calibration",
           "Ends the calibration session (cancelling a sight in progress) and keeps the live\n"
           "calibration. Succeeds when there is no session too.",
           calib_abort);
  add_step(
      line, calib, runners, "show", "the live calibration, the session and the history",
      "Shows the live calibration (its problem and solution), the session if one is\n"
      "active, and the history of committed calibrations, newest first.",
      calib_show,
      [](CLI::App& step, StepOptions& o) {
        step.add_option("--svg", o.svg, "also write a top-down map of the live calibration to FILE")
            ->type_name("FILE");
      },
      "print the daemon's result as JSON (docs/protocol.md §9.7)");
  add_step(line, calib, runners, "check", "sight a known point against the live calibration",
           "Sights control point POINT of the live calibration (no session needed) and\n"
           "compares the averaged angles with what the calibration predicts. Exit status 1\n"
           "when the residual is outside 3σ: the turntable may have been moved.",
           calib_check, add_sight_options);
  add_step(line, calib, runners, "rollback", "make an older calibration live again",
           "Makes an older calibration live again by committing a copy of it as the newest\n"
           "record. Without ID: the one before the live one ('calib show' lists the ids).",
           calib_rollback, [](CLI::App& step, StepOptions& o) {
             step.add_option("ID", o.id, "the calibration to make live again");
             step.add_option("--note", o.note, "kept with the new record")->type_name("TEXT");
           });
}

}  // namespace fieldtrack::cli
