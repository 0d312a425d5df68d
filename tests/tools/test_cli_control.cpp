// The control-socket verbs of `fieldtrack` (status, calib *) as a user runs them: the real binary
// against a scripted fake daemon (a real ControlServer with canned §9 answers). Checks the JSON the
// CLI sends, --json output equal to the daemon's result, exit codes and the one error line.
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>
#include <thread>

#include "cli_fixtures.hpp"
#include "command_line.hpp"

namespace fieldtrack::testing {
namespace {

using daemon::control::ErrorCode;

std::string write_file(const std::string& dir, const std::string& name, const std::string& text) {
  const std::string path = dir + "/" + name;
  std::ofstream(path) << text;
  return path;
}

json status_result() {
  return json::parse(R"({"version": "0.1.0", "uptime_s": 812.4, "pid": 4242,
    "device": {"path": "/dev/turntable", "protocol": "stream", "state": "connected", "connected": true,
               "sample_rate_hz": 999.8, "last_sample_age_ms": 0.7,
               "angles_deg": {"azimuth": -98.0335, "elevation": -3.3847}, "last_error": "",
               "counters": {"frames_ok": 812000, "checksum_errors": 3, "framing_errors": 0, "bytes_skipped": 0,
                            "reconnects": 0, "samples": 812000, "frames_lost": 0, "timeouts": 0,
                            "device_errors": 0, "open_failures": 0},
               "clock": {"uncertainty_ms": 0.004, "drift_ppm": -12.3, "delayed_samples": 41, "tracker_resets": 0,
                         "realtime_steps": 1, "last_realtime_step": "2026-12-13T11:02:00.512345678Z"}},
    "calibration": null, "calibration_problem": "no calibration committed yet",
    "session": {"state": "collecting", "sightings": 2, "sight": null},
    "pose": {"address": "127.0.0.1", "port": 47800, "datagrams": 12000, "accepted": 11998, "rate_hz": 1000.1,
             "dropped": {"not_json": 1, "oversize": 1, "bad_field": 0}, "last_drop": "oversize: 9000 bytes"},
    "tracks": {"published": 11998, "rate_hz": 1000.1, "datagrams_sent": 11998, "would_block": 0, "send_errors": 0,
               "by_status": {"ok": 0, "uncalibrated": 11998}, "encode_failures": 0},
    "publish": {"address": "127.0.0.1", "port": 47801, "requests": 3, "requests_dropped": {}, "subscriptions": {}},
    "destinations": [{"peer": "127.0.0.1:47900", "subscriber": true, "next_seq": 812, "sent": 811,
                      "send_errors": 0, "lease_left_s": 21.5}],
    "store": {"directory": "/var/lib/fieldtrack/calibrations", "commits": 0, "rejected_files": 0, "io_errors": 0,
              "last_problem": ""},
    "control": {"clients": 1, "requests": 40, "errors": {"bad_args": 2}, "dropped_slow": 0},
    "log": {"suppressed": 0}})");
}

class CliControl : public ::testing::Test {
 protected:
  FakeDaemon fake_;
};

TEST_F(CliControl, NoDaemonIsOneClearLineAndExitOne) {
  const std::string path = fake_.directory() + "/absent.sock";
  const auto r = run_process({kCli, "status", "--socket", path});
  EXPECT_EQ(r.exit_status, 1);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, "fieldtrack: error: cannot connect to " + path +
                       ": No such file or directory (is fieldtrackd running?)\n");
}

TEST_F(CliControl, SocketFromTheEnvironmentUnlessGiven) {
  fake_.answer("status", status_result());
  fake_.start();
  ::setenv("FIELDTRACK_SOCKET", fake_.socket_path().c_str(), 1);
  const auto from_env = run_process({kCli, "status", "--json"});
  const auto flag_wins = run_process({kCli, "status", "--socket", fake_.directory() + "/other.sock"});
  ::unsetenv("FIELDTRACK_SOCKET");
  EXPECT_EQ(from_env.exit_status, 0) << from_env.err;
  EXPECT_EQ(json::parse(from_env.out), status_result());
  EXPECT_EQ(flag_wins.exit_status, 1);
  EXPECT_NE(flag_wins.err.find("other.sock"), std::string::npos) << flag_wins.err;
}

TEST_F(CliControl, PermissionDeniedAndNotPermittedAreExplained) {
  if (::geteuid() != 0 || ::access("/usr/bin/setpriv", X_OK) != 0) GTEST_SKIP() << "needs root and setpriv";
  fake_.answer("status", status_result());
  fake_.start();
  const std::vector<std::string> as_nobody = {
      "/usr/bin/setpriv", "--reuid=65534", "--regid=65534",    "--clear-groups", kCli,
      "status",           "--socket",      fake_.socket_path()};
  ::chmod(fake_.directory().c_str(), 0755);  // the temp dir; run/ stays 0750, owned by root
  const auto denied = run_process(as_nobody);
  EXPECT_EQ(denied.exit_status, 1);
  EXPECT_TRUE(is_one_error_line(denied.err)) << denied.err;
  EXPECT_NE(denied.err.find("cannot connect to " + fake_.socket_path() + ": Permission denied (only root"),
            std::string::npos)
      << denied.err;

  // Past the file system, the daemon's credential check answers one not_permitted line.
  ::chmod((fake_.directory() + "/run").c_str(), 0755);
  ::chmod(fake_.socket_path().c_str(), 0666);
  const auto refused = run_process(as_nobody);
  EXPECT_EQ(refused.exit_status, 1);
  EXPECT_TRUE(is_one_error_line(refused.err)) << refused.err;
  EXPECT_NE(refused.err.find("uid 65534"), std::string::npos) << refused.err;
  EXPECT_TRUE(fake_.calls().empty());
}

TEST_F(CliControl, StatusJsonIsTheResultAndTextSummarises) {
  fake_.answer("status", status_result());
  fake_.start();
  const auto as_json = run_cli(fake_, {"status", "--json"});
  ASSERT_EQ(as_json.exit_status, 0) << as_json.err;
  EXPECT_EQ(json::parse(as_json.out), status_result());
  EXPECT_EQ(fake_.args_of("status"), std::vector<json>{json::object()});

  const auto text = run_cli(fake_, {"status"});
  ASSERT_EQ(text.exit_status, 0) << text.err;
  EXPECT_EQ(text.err, "");
  for (const char* expected :
       {"pointing      azimuth -98.0335°, elevation -3.3847°\n",
        "/dev/turntable (stream): connected, 999.8 Hz, last sample 0.7 ms ago", "checksum 3",
        "clock         ±0.004 ms, drift -12.3 ppm; 41 delayed samples, 0 device clock resets, 1 wall-clock "
        "steps "
        "(last 2026-12-13T11:02:00.512Z)\n",
        "calibration   none: no calibration committed yet", "session       collecting, 2 sightings",
        "11998 of 12000 accepted, 2 dropped (not_json 1, oversize 1)", "(uncalibrated 11998)",
        "subscribers   1: 127.0.0.1:47900 (lease 22 s)", "40 requests, 2 error replies", "up 13 min 32 s"}) {
    EXPECT_NE(text.out.find(expected), std::string::npos) << expected << "\n" << text.out;
  }
}

TEST_F(CliControl, StatusSaysWhenThereIsNoSampleToPointWith) {
  json result = status_result();
  result["device"]["angles_deg"] = nullptr;
  result["device"]["connected"] = false;
  result["device"]["state"] = "connecting";
  result["device"]["clock"]["uncertainty_ms"] = nullptr;
  fake_.answer("status", result);
  fake_.start();
  const auto text = run_cli(fake_, {"status"});
  ASSERT_EQ(text.exit_status, 0) << text.err;
  EXPECT_NE(text.out.find("pointing      no sample yet\n"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("clock         uncertainty unknown, drift -12.3 ppm;"), std::string::npos)
      << text.out;

  // A device that went away: the angles are the newest sample's, and the line says so.
  result["device"]["angles_deg"] = {{"azimuth", 12.5}, {"elevation", -0.25}};
  result["device"]["state"] = "disconnected";
  fake_.answer("status", result);
  const auto away = run_cli(fake_, {"status"});
  ASSERT_EQ(away.exit_status, 0) << away.err;
  EXPECT_NE(away.out.find("pointing      azimuth 12.5000°, elevation -0.2500° (the newest sample; device "
                          "disconnected)\n"),
            std::string::npos)
      << away.out;
}

// Off a terminal (a pipe here) --follow appends one plain line a second; --seconds 0.5 stops it
// after the first, whatever the machine's speed.
TEST_F(CliControl, StatusFollowPrintsOnePlainLineASecondOffATerminal) {
  fake_.answer("status", status_result());
  fake_.start();
  const auto r = run_cli(fake_, {"status", "--follow", "--seconds", "0.5"});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_EQ(r.err, "");
  // A UTC time to the millisecond, then the figures. (Checked by hand: std::regex trips GCC 12's
  // -Wmaybe-uninitialized in the sanitizer build.)
  const std::string tail =
      "  azimuth -98.0335°, elevation -3.3847°; device connected, 999.8 Hz, last sample 0.7 ms ago; clock "
      "±0.004 ms, drift -12.3 ppm\n";
  const std::string shape = "dddd-dd-ddTdd:dd:dd.dddZ";
  ASSERT_EQ(r.out.size(), shape.size() + tail.size()) << r.out;
  for (std::size_t i = 0; i < shape.size(); ++i) {
    const char c = r.out[i];
    EXPECT_TRUE(shape[i] == 'd' ? c >= '0' && c <= '9' : c == shape[i]) << "at " << i << ": " << r.out;
  }
  EXPECT_EQ(r.out.substr(shape.size()), tail);
  EXPECT_EQ(fake_.commands(), std::vector<std::string>{"status"});
  EXPECT_EQ(r.out.find('\x1b'), std::string::npos) << "no cursor control off a terminal";

  const auto as_json = run_cli(fake_, {"status", "--follow", "--json", "--seconds", "0.5"});
  ASSERT_EQ(as_json.exit_status, 0) << as_json.err;
  ASSERT_EQ(std::count(as_json.out.begin(), as_json.out.end(), '\n'), 1) << as_json.out;
  EXPECT_EQ(json::parse(as_json.out), status_result());
}

TEST_F(CliControl, StatusFollowStopsCleanlyOnSigtermAndSigint) {
  fake_.answer("status", status_result());
  fake_.start();
  for (const int signal_number : {SIGTERM, SIGINT}) {
    // Sent once the first line is out: without --seconds only the signal ends it.
    std::vector<std::string> argv = {kCli, "status", "--follow", "--socket", fake_.socket_path()};
    const auto r = run_process(argv, "", signal_number);
    EXPECT_EQ(r.exit_status, 0) << signal_number << ": " << r.err;
    EXPECT_EQ(r.err, "");
    ASSERT_FALSE(r.out.empty());
    std::istringstream lines(r.out);
    for (std::string line; std::getline(lines, line);)
      EXPECT_NE(line.find("Z  azimuth -98.0335°, elevation -3.3847°; device connected"), std::string::npos)
          << line;
  }
}

TEST_F(CliControl, StatusSecondsNeedsFollowAndANumber) {
  const auto alone = run_process({kCli, "status", "--seconds", "2", "--socket", fake_.socket_path()});
  EXPECT_EQ(alone.exit_status, 2);
  EXPECT_TRUE(is_one_error_line(alone.err)) << alone.err;
  EXPECT_NE(alone.err.find("--follow"), std::string::npos) << alone.err;
  const auto bad =
      run_process({kCli, "status", "--follow", "--seconds", "soon", "--socket", fake_.socket_path()});
  EXPECT_EQ(bad.exit_status, 2);
  EXPECT_TRUE(is_one_error_line(bad.err)) << bad.err;
  EXPECT_NE(bad.err.find("--seconds"), std::string::npos) << bad.err;
  EXPECT_TRUE(fake_.calls().empty());
}

TEST_F(CliControl, CalibStartSendsExactlyTheFilesPoints) {
  const json start_result = {{"points", 3},
                             {"advice", advice("P1", false, false, true, "sight a first point, e.g. P1")}};
  fake_.answer("calib.start", start_result);
  fake_.start();
  const json problem = {
      {"control_points", control_points()},
      {"sightings", json::array({{{"point", "P1"}, {"azimuth_deg", 1.0}, {"elevation_deg", -3.0}}})},
      {"sigma_arcsec", 20.0}};
  const auto whole =
      run_cli(fake_, {"calib", "start", "--points", write_file(fake_.directory(), "p.json", problem.dump())});
  ASSERT_EQ(whole.exit_status, 0) << whole.err;
  EXPECT_NE(whole.out.find("session started with 3 control points"), std::string::npos) << whole.out;
  EXPECT_NE(whole.out.find("advice        sight a first point, e.g. P1"), std::string::npos) << whole.out;

  const auto bare =
      run_cli(fake_, {"calib", "start", "--json",
                      "--points=" + write_file(fake_.directory(), "a.json", control_points().dump())});
  ASSERT_EQ(bare.exit_status, 0) << bare.err;
  EXPECT_EQ(json::parse(bare.out), start_result);
  const json expected = {{"points", control_points()}};
  EXPECT_EQ(fake_.args_of("calib.start"), (std::vector<json>{expected, expected}));
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The word after \p prefix on the first line of \p text that holds it ("" when none).
std::string word_after(const std::string& text, const std::string& prefix) {
  const auto at = text.find(prefix);
  if (at == std::string::npos) return "";
  const auto begin = at + prefix.size();
  return text.substr(begin, text.find_first_of(" \n", begin) - begin);
}

// The README's quick start calibrates with docs/examples/marks.json, which it shows and which is
// operator.md §4's example, and its `calib check` names the spare mark of that file. The CLI sends
// the file's points.
TEST_F(CliControl, ReadmeQuickStartMarksFileIsTheOperatorsExampleAndItsCheckNamesOneOfItsMarks) {
  const std::string readme = read_text(FIELDTRACK_SOURCE_DIR "/README.md");
  const std::string file = word_after(readme, "fieldtrack calibrate --points ");
  ASSERT_EQ(file, "marks.json");
  EXPECT_NE(readme.find("cp /usr/share/doc/fieldtrack/examples/" + file + " ."), std::string::npos)
      << "the quick start copies the installed example";
  const json marks = json::parse(read_text(FIELDTRACK_SOURCE_DIR "/docs/examples/" + file));
  std::set<std::string> ids;
  for (const auto& m : marks["control_points"]) ids.insert(m["id"].get<std::string>());
  EXPECT_EQ(ids.size(), 7u);
  const std::string spare = word_after(readme, "fieldtrack calib check ");
  EXPECT_TRUE(ids.contains(spare)) << "README checks " << spare;

  const std::string operator_md = read_text(FIELDTRACK_SOURCE_DIR "/docs/operator.md");
  const auto section = operator_md.find("## 4. The points file");
  ASSERT_NE(section, std::string::npos);
  const auto block = operator_md.find("```json\n", section) + 8;
  const json documented = json::parse(operator_md.substr(block, operator_md.find("```", block) - block));
  EXPECT_EQ(documented, marks);
  const auto shown = readme.find("```json\n", readme.find("## Quick start")) + 8;
  EXPECT_EQ(json::parse(readme.substr(shown, readme.find("```", shown) - shown)), marks)
      << "the README shows the file it uses";

  fake_.answer("calib.start",
               {{"points", 7}, {"advice", advice("CL250", false, false, true, "sight a first point")}});
  fake_.start();
  const auto r =
      run_cli(fake_, {"calib", "start", "--points", FIELDTRACK_SOURCE_DIR "/docs/examples/" + file});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_EQ(fake_.args_of("calib.start"), (std::vector<json>{{{"points", marks["control_points"]}}}));
}

TEST_F(CliControl, CalibStartRefusesBadFilesWithoutAsking) {
  fake_.answer("calib.start", json::object());
  fake_.start();
  const struct {
    const char* content;
    const char* reason;
  } cases[] = {{"{\"control_points\": [", "is not valid JSON"},
               {"{\"points\": []}", "control_points: missing"},
               {"{\"control_points\": 5}", "control_points: expected an array"}};
  for (const auto& c : cases) {
    const auto r =
        run_cli(fake_, {"calib", "start", "--points", write_file(fake_.directory(), "bad.json", c.content)});
    EXPECT_EQ(r.exit_status, 2) << c.content;
    EXPECT_TRUE(is_one_error_line(r.err)) << r.err;
    EXPECT_NE(r.err.find(c.reason), std::string::npos) << r.err;
  }
  const auto missing = run_cli(fake_, {"calib", "start", "--points", "/nonexistent/points.json"});
  EXPECT_EQ(missing.exit_status, 2);
  EXPECT_NE(missing.err.find("/nonexistent/points.json"), std::string::npos);
  const auto no_option = run_cli(fake_, {"calib", "start"});
  EXPECT_EQ(no_option.exit_status, 2);
  EXPECT_NE(no_option.err.find("--points FILE is required"), std::string::npos);
  EXPECT_TRUE(fake_.calls().empty());
}

TEST_F(CliControl, CalibSightPassesPointAndSecondsAndPrintsTheSighting) {
  const json result =
      sight_result("P1", 0, advice("P2", false, false, true, "sight another point: two are needed"));
  fake_.script("calib.sight", {Script{sight_progress(), result, {}}});
  fake_.start();
  const auto r = run_cli(fake_, {"calib", "sight", "P1", "--seconds", "12.5"});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_EQ(r.err, "");  // standard error is not a terminal: no progress drawn
  EXPECT_NE(r.out.find("P1: azimuth -98.0335°, elevation -3.3847° (spread 19.8″ / 20.3″, 200 samples"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("recorded as sighting 1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("advice        sight another point: two are needed"), std::string::npos) << r.out;

  const auto j = run_cli(fake_, {"calib", "sight", "P3", "--json"});
  ASSERT_EQ(j.exit_status, 0) << j.err;
  EXPECT_EQ(json::parse(j.out), result);
  EXPECT_EQ(fake_.args_of("calib.sight"),
            (std::vector<json>{{{"point", "P1"}, {"seconds", 12.5}}, {{"point", "P3"}}}));
}

TEST_F(CliControl, RefusalsBecomeExitStatusAndTheDaemonsMessage) {
  fake_.refuse("calib.sight", ErrorCode::bad_args, "args.point: unknown point \"P9\" (known: P1, P2, P3)");
  fake_.refuse("calib.solve", ErrorCode::wrong_state, "no calibration session; run calib start");
  fake_.refuse("calib.commit", ErrorCode::failed, "store: cannot write /var/lib/x: No space left on device");
  fake_.refuse("calib.check", ErrorCode::busy, "a sight of P1 is running");
  fake_.start();
  struct Row {
    std::vector<std::string> args;
    int status;
    std::string line;
  };
  const Row rows[] = {
      {{"calib", "sight", "P9"}, 2, "args.point: unknown point \"P9\" (known: P1, P2, P3)"},
      {{"calib", "solve", "--json"}, 1, "no calibration session; run calib start"},
      {{"calib", "commit"}, 1, "store: cannot write /var/lib/x: No space left on device"},
      {{"calib", "check", "P1"}, 1, "a sight of P1 is running"},
      {{"calib", "abort"}, 1, "unknown command"},  // not scripted: the table answers unknown_command
  };
  for (const auto& row : rows) {
    const auto r = run_cli(fake_, row.args);
    EXPECT_EQ(r.exit_status, row.status) << row.args[1];
    EXPECT_EQ(r.out, "") << row.args[1];
    EXPECT_TRUE(is_one_error_line(r.err)) << r.err;
    EXPECT_NE(r.err.find(row.line), std::string::npos) << r.err;
    if (row.args[1] != "abort") {
      EXPECT_EQ(r.err, "fieldtrack: error: " + row.line + "\n");
    }
  }
}

TEST_F(CliControl, CalibSolvePrintsTheTableOrTheSolutionAsJson) {
  fake_.answer("calib.solve", solution());
  fake_.start();
  const auto j = run_cli(fake_, {"calib", "solve", "--json"});
  ASSERT_EQ(j.exit_status, 0) << j.err;
  EXPECT_EQ(json::parse(j.out), solution());
  const auto t = run_cli(fake_, {"calib", "solve"});
  ASSERT_EQ(t.exit_status, 0) << t.err;
  for (const char* expected :
       {"station x          -48.200 m      0.007 m", "station y          305.000 m      0.112 m",
        "heading           -35.0000°     0.0715°   requirement ≤ 0.100°: met",
        "least_squares, rms 12.5″ over 3 sightings",
        "  3  P3                  55.0         0.5        3.10  OUTLIER", "  - azimuth spread 86.1°"}) {
    EXPECT_NE(t.out.find(expected), std::string::npos) << expected << "\n" << t.out;
  }
  EXPECT_EQ(fake_.args_of("calib.solve"), (std::vector<json>{json::object(), json::object()}));
}

TEST_F(CliControl, CommitRollbackAbortSendTheirArguments) {
  fake_.answer("calib.commit", committed());
  json rolled = committed();
  rolled["rollback_of"] = "cal-old";
  fake_.answer("calib.rollback", rolled);
  fake_.answer("calib.abort", {{"ended_session", true}, {"cancelled_sight", true}});
  fake_.start();
  const auto c = run_cli(fake_, {"calib", "commit", "--note", "runway 27 morning"});
  ASSERT_EQ(c.exit_status, 0) << c.err;
  EXPECT_NE(c.out.find("live now      cal-20261213T114502Z-3f2a"), std::string::npos) << c.out;
  EXPECT_NE(c.out.find("0000000007-cal-20261213T114502Z-3f2a.json"), std::string::npos) << c.out;
  EXPECT_EQ(run_cli(fake_, {"calib", "commit"}).exit_status, 0);
  const auto r = run_cli(fake_, {"calib", "rollback", "cal-old", "--json"});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_EQ(json::parse(r.out), rolled);
  EXPECT_EQ(run_cli(fake_, {"calib", "rollback"}).exit_status, 0);
  const auto a = run_cli(fake_, {"calib", "abort"});
  EXPECT_EQ(a.out, "session ended; a sight was cancelled; the live calibration is unchanged\n");

  EXPECT_EQ(fake_.args_of("calib.commit"),
            (std::vector<json>{{{"note", "runway 27 morning"}}, json::object()}));
  EXPECT_EQ(fake_.args_of("calib.rollback"), (std::vector<json>{{{"id", "cal-old"}}, json::object()}));
  EXPECT_EQ(fake_.args_of("calib.abort"), std::vector<json>{json::object()});
}

TEST_F(CliControl, CheckOutsideThreeSigmaFailsAfterPrintingTheResidual) {
  json check = {{"point", "P2"},
                {"averaged", averaged(-11.9, -3.38)},
                {"calibration", "cal-1"},
                {"predicted_azimuth_deg", -11.91},
                {"predicted_elevation_deg", -3.38},
                {"azimuth_residual_arcsec", 36.0},
                {"elevation_residual_arcsec", 1.0},
                {"azimuth_sigma_arcsec", 12.0},
                {"elevation_sigma_arcsec", 9.0},
                {"normalized", 3.0},
                {"within_3_sigma", true}};
  json drifted = check;
  drifted["azimuth_residual_arcsec"] = 120.0;
  drifted["normalized"] = 10.0;
  drifted["within_3_sigma"] = false;
  fake_.script("calib.check", {Script{{}, check, {}}, Script{{}, drifted, {}}});
  fake_.start();
  const auto ok = run_cli(fake_, {"calib", "check", "P2", "--seconds", "30"});
  EXPECT_EQ(ok.exit_status, 0) << ok.err;
  EXPECT_NE(ok.out.find("residual      azimuth 36.0″ ± 12.0″, elevation 1.0″ ± 9.0″"), std::string::npos)
      << ok.out;
  EXPECT_NE(ok.out.find("3.00σ: within 3σ"), std::string::npos) << ok.out;
  const auto bad = run_cli(fake_, {"calib", "check", "P2", "--json"});
  EXPECT_EQ(bad.exit_status, 1);
  EXPECT_EQ(json::parse(bad.out), drifted);
  EXPECT_EQ(bad.err,
            "fieldtrack: error: calib check P2: the residual is outside 3σ (10.0σ): the turntable may have "
            "moved; calibrate again\n");
  EXPECT_EQ(fake_.args_of("calib.check"),
            (std::vector<json>{{{"point", "P2"}, {"seconds", 30.0}}, {{"point", "P2"}}}));
}

TEST_F(CliControl, ShowPrintsLiveSessionHistoryAndRefusesAMapWhenUncalibrated) {
  const json live = {
      {"id", "cal-1"},
      {"created", "2026-12-13T11:45:02.1Z"},
      {"note", "morning"},
      {"rollback_of", ""},
      {"age_s", 7200.0},
      {"problem",
       {{"control_points", control_points()},
        {"sightings", json::array({{{"point", "P1"}, {"azimuth_deg", -98.03}, {"elevation_deg", -3.38}},
                                   {{"point", "P2"}, {"azimuth_deg", -11.97}, {"elevation_deg", -3.38}},
                                   {{"point", "P3"}, {"azimuth_deg", -60.0}, {"elevation_deg", -1.0}}})},
        {"sigma_arcsec", 20.0},
        {"model", "level"}}},
      {"solution", solution()},
      {"covariance_xy_m2", {{4.9e-5, 1.2e-5}, {1.2e-5, 3.4e-4}}}};
  const json history = json::array(
      {{{"seq", 2},
        {"id", "cal-1"},
        {"valid", true},
        {"reason", ""},
        {"created", "2026-12-13T11:45:02.100234567Z"},  // as fieldtrackd stores it, to the ns
        {"heading_deg", -35.0},
        {"rms_arcsec", 12.5},
        {"live", true},
        {"rollback_of", ""}},
       {{"seq", 1}, {"id", "cal-0"}, {"valid", false}, {"reason", "checksum mismatch"}, {"live", false}}});
  const json calibrated = {{"live", live}, {"session", nullptr}, {"history", history}};
  const json uncalibrated = {{"live", nullptr}, {"session", nullptr}, {"history", json::array()}};
  fake_.script("calib.show", {Script{{}, calibrated, {}}, Script{{}, calibrated, {}},
                              Script{{}, calibrated, {}}, Script{{}, uncalibrated, {}}});
  fake_.start();
  const auto j = run_cli(fake_, {"calib", "show", "--json"});
  ASSERT_EQ(j.exit_status, 0) << j.err;
  EXPECT_EQ(json::parse(j.out), calibrated);
  const auto t = run_cli(fake_, {"calib", "show"});
  ASSERT_EQ(t.exit_status, 0) << t.err;
  for (const char* expected :
       {"live          cal-1, created 2026-12-13T11:45:02.1Z (2 h 0 min ago), note: morning",
        "heading           -35.0000°", "*      2  cal-1", "INVALID: checksum mismatch",
        // A person reads the time to the millisecond.
        " 2026-12-13T11:45:02.100Z  heading -35.0000°"}) {
    EXPECT_NE(t.out.find(expected), std::string::npos) << expected << "\n" << t.out;
  }
  const std::string svg = fake_.directory() + "/map.svg";
  const auto drawn = run_cli(fake_, {"calib", "show", "--json", "--svg", svg});
  ASSERT_EQ(drawn.exit_status, 0) << drawn.err;
  EXPECT_EQ(json::parse(drawn.out), calibrated);
  std::ifstream file(svg);
  const std::string document((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  EXPECT_NE(document.find("<svg"), std::string::npos) << document.substr(0, 200);
  EXPECT_NE(document.find("cal-1"), std::string::npos);
  ::unlink(svg.c_str());
  const auto none = run_cli(fake_, {"calib", "show", "--svg", svg});
  EXPECT_EQ(none.exit_status, 1);
  EXPECT_EQ(none.err, "fieldtrack: error: calib show --svg: no live calibration yet (calibrate first)\n");
  EXPECT_NE(::access(svg.c_str(), F_OK), 0);
}

// A listener that is not fieldtrackd: reads the request, answers \p reply (maybe nothing) and closes.
class RawServer {
 public:
  RawServer(const std::string& path, std::string reply) : path_(path) {
    fd_ = ::socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    std::snprintf(address.sun_path, sizeof(address.sun_path), "%s", path.c_str());
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&address), sizeof(address)) != 0 || ::listen(fd_, 4) != 0) {
      throw std::runtime_error("bind " + path);
    }
    thread_ = std::thread([this, reply = std::move(reply)] {
      const int client = ::accept(fd_, nullptr, nullptr);
      if (client < 0) return;
      char buffer[4096];
      std::string got;
      while (got.find('\n') == std::string::npos) {
        const ssize_t n = ::read(client, buffer, sizeof(buffer));
        if (n <= 0) break;
        got.append(buffer, static_cast<std::size_t>(n));
      }
      if (!reply.empty() && ::write(client, reply.data(), reply.size()) < 0) got.clear();
      ::close(client);
    });
  }
  ~RawServer() {
    thread_.join();
    ::close(fd_);
    ::unlink(path_.c_str());
  }

 private:
  std::string path_;
  int fd_ = -1;
  std::thread thread_;
};

TEST_F(CliControl, BrokenDaemonsAreNamed) {
  const std::string path = fake_.directory() + "/raw.sock";
  const struct {
    std::string reply;
    std::string expected;
  } cases[] = {
      {"", "the daemon closed the connection at " + path + " without answering"},
      {"hello there\n", "the reply from " + path + " is not JSON: hello there"},
      {"[1, 2]\n", "the reply from " + path + " is not a JSON object"},
      {"{\"id\": 1, \"ok\": \"yes\"}\n", "unexpected reply from " + path},
  };
  for (const auto& c : cases) {
    RawServer server(path, c.reply);
    const auto r = run_process({kCli, "calib", "abort", "--socket", path});
    EXPECT_EQ(r.exit_status, 1) << c.reply;
    EXPECT_TRUE(is_one_error_line(r.err)) << r.err;
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << r.err;
  }
}

TEST_F(CliControl, UsageErrorsAndHelp) {
  const struct {
    std::vector<std::string> args;
    const char* reason;
  } usage[] = {
      {{"status", "--bogus"}, "status: unknown option --bogus"},
      {{"status", "extra"}, "status: unexpected argument \"extra\""},
      {{"calib", "sight"}, "calib sight: missing argument"},
      {{"calib", "sight", "P1", "P2"}, "calib sight: unexpected argument \"P2\""},
      {{"calib", "sight", "P1", "--seconds", "-1"},
       "--seconds: expected a positive number of seconds, got \"-1\""},
      {{"calib", "sight", "P1", "--seconds"}, "--seconds needs a value"},
      {{"calib", "frob"}, "calib: unknown command \"frob\""},
      {{"calib", "abort", "--json=1"}, "--json takes no value"},
      {{"calibrate"}, "--points FILE is required"},
  };
  for (const auto& u : usage) {
    std::vector<std::string> argv = {kCli};
    argv.insert(argv.end(), u.args.begin(), u.args.end());
    const auto r = run_process(argv);
    EXPECT_EQ(r.exit_status, 2) << u.reason;
    EXPECT_TRUE(is_one_error_line(r.err)) << r.err;
    EXPECT_NE(r.err.find(u.reason), std::string::npos) << r.err;
  }
  const std::vector<std::vector<std::string>> helps = {
      {"status"},          {"calib"},          {"calib", "start"}, {"calib", "sight"}, {"calib", "solve"},
      {"calib", "commit"}, {"calib", "abort"}, {"calib", "show"},  {"calib", "check"}, {"calib", "rollback"},
      {"calibrate"}};
  for (const auto& h : helps) {
    std::vector<std::string> argv = {kCli};
    argv.insert(argv.end(), h.begin(), h.end());
    argv.push_back("--help");
    const auto r = run_process(argv);
    EXPECT_EQ(r.exit_status, 0) << h.back();
    EXPECT_NE(r.out.find("usage: fieldtrack " + h[0]), std::string::npos) << r.out;
    EXPECT_EQ(r.err, "");
  }
  const auto top = run_process({kCli, "--help"});
  for (const char* verb : {"status", "calibrate", "calib"}) EXPECT_NE(top.out.find(verb), std::string::npos);
}

// Every option value may follow an equals sign or a space; the request is the same either way.
TEST_F(CliControl, OptionValuesTakeAnEqualsSignOrASpaceAndBadNumbersAreRefusedNamingTheOption) {
  fake_.script("calib.sight",
               {Script{{}, sight_result("P1", 0, advice("P2", false, false, true, "next")), {}}});
  fake_.answer("calib.commit", committed());
  fake_.start();
  const auto sight = spell_both_ways({kCli, "calib", "sight", "P1"},
                                     {{"--seconds", "12.5"}, {"--socket", fake_.socket_path()}});
  const auto commit = spell_both_ways({kCli, "calib", "commit"},
                                      {{"--note", "runway 27"}, {"--socket", fake_.socket_path()}});
  for (const auto& args : {sight.joined, sight.apart, commit.joined, commit.apart}) {
    const auto r = run_process(args);
    EXPECT_EQ(r.exit_status, 0) << r.err;
  }
  EXPECT_EQ(fake_.args_of("calib.sight"), (std::vector<json>(2, {{"point", "P1"}, {"seconds", 12.5}})));
  EXPECT_EQ(fake_.args_of("calib.commit"), (std::vector<json>(2, {{"note", "runway 27"}})));

  for (const char* verb : {"sight", "check"}) {
    expect_refused_both_ways(
        {kCli, "calib", verb, "P1"}, "fieldtrack", "--seconds", "soon",
        std::string("calib ") + verb + ": --seconds: expected a positive number of seconds, got \"soon\"");
  }
  expect_refused_both_ways({kCli, "calibrate", "--points", "points.json"}, "fieldtrack", "--seconds", "0",
                           "calibrate: --seconds: expected a positive number of seconds, got \"0\"");
  EXPECT_EQ(fake_.commands(),
            (std::vector<std::string>{"calib.sight", "calib.sight", "calib.commit", "calib.commit"}))
      << "a refused command line sends nothing";
  expect_version(kCli, "fieldtrack");
}

}  // namespace
}  // namespace fieldtrack::testing
