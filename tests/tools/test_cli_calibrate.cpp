// `fieldtrack calibrate`, the guided flow, against the scripted fake daemon: in a real terminal
// (tmux: a detached session of fixed size, send-keys, capture-pane) where the progress bar redraws
// and the operator confirms, and with standard output a pipe, where every line is plain.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <thread>

#include "cli_fixtures.hpp"

namespace fieldtrack::testing {
namespace {

using namespace std::chrono_literals;

std::string points_file(const FakeDaemon& fake) {
  const std::string path = fake.directory() + "/points.json";
  std::ofstream(path) << json{{"control_points", control_points()}}.dump();
  return path;
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

class CliCalibrate : public ::testing::Test {
 protected:
  void SetUp() override { script_guided_flow(fake_); }
  FakeDaemon fake_;
};

TEST_F(CliCalibrate, PipedRunGivesPlainLinesAndCommitsOnYes) {
  fake_.start();
  // Enter (P1), Enter (P2: requirement met, solves by itself), y.
  const auto r = run_cli(fake_, {"calibrate", "--points", points_file(fake_)}, "\n\ny\n");
  ASSERT_EQ(r.exit_status, 0) << r.err << r.out;
  EXPECT_EQ(r.err, "");
  EXPECT_FALSE(contains(r.out, "\r")) << r.out;
  EXPECT_FALSE(contains(r.out, "\033")) << r.out;
  for (const char* expected :
       {"Calibration session started with 3 control points.",
        "Next: sight P1\nWhy:  sight a first point, e.g. P1", "Put the line of sight on P1 and press Enter",
        "  settling: waiting for 1.0 s of stillness (timeout 60 s)\n", "  averaging 200 samples\n",
        "P1: azimuth -98.0335°", "accuracy      not predicted yet",
        "Next: sight P2\nWhy:  sight another point: two are needed; P2 is the farthest from P1",
        "accuracy      heading 1σ 0.042° (need ≤ 0.100°): met\n              distance 1σ 0.11% (need ≤ "
        "0.80%): met",
        "warning       no redundancy", "The requirement is met and no further point helps: solving.",
        "station x          -48.200 m", "  3  P3 ", "OUTLIER",
        "Commit this calibration? It becomes the live one. [y/N]", "Committed.",
        "live now      cal-20261213T114502Z-3f2a"}) {
    EXPECT_TRUE(contains(r.out, expected)) << expected << "\n---\n" << r.out;
  }
  EXPECT_EQ(fake_.commands(), (std::vector<std::string>{"calib.start", "calib.sight", "calib.sight",
                                                        "calib.solve", "calib.commit"}));
  EXPECT_EQ(fake_.args_of("calib.start"), std::vector<json>{json({{"points", control_points()}})});
  EXPECT_EQ(fake_.args_of("calib.sight"), (std::vector<json>{{{"point", "P1"}}, {{"point", "P2"}}}));
}

TEST_F(CliCalibrate, OperatorChoosesPointsSolvesDeclinesAndAborts) {
  fake_.start();
  // P3 typed instead of P1; an unknown id; 's' (solve now); 'n' (no commit); 'q'.
  const auto r =
      run_cli(fake_, {"calibrate", "--points", points_file(fake_), "--seconds", "20"}, "P3\nP7\ns\nn\nq\n");
  EXPECT_EQ(r.exit_status, 1) << r.out;
  EXPECT_EQ(r.err,
            "fieldtrack: error: calibration aborted: the session is discarded, the live calibration is "
            "unchanged\n");
  EXPECT_TRUE(contains(r.out, "Unknown point \"P7\"; the points are \"P1\", \"P2\", \"P3\".")) << r.out;
  EXPECT_TRUE(contains(r.out, "Commit this calibration?")) << r.out;
  EXPECT_TRUE(contains(r.out, "Not committed.")) << r.out;
  EXPECT_EQ(fake_.commands(),
            (std::vector<std::string>{"calib.start", "calib.sight", "calib.solve", "calib.abort"}));
  EXPECT_EQ(fake_.args_of("calib.sight"), (std::vector<json>{{{"point", "P3"}, {"seconds", 20.0}}}));
}

TEST_F(CliCalibrate, FailedSightIsReportedAndTheFlowGoesOn) {
  fake_.script(
      "calib.sight",
      {Script{{progress("settling", 0.2, 0)},
              {},
              std::make_pair(daemon::control::ErrorCode::failed,
                             "turntable not stationary within 60 s: azimuth moved 27.0″ in the last 1.0 s")},
       Script{{},
              sight_result("P1", 0, advice("", true, true, false, "requirement met: solve and commit")),
              {}}});
  fake_.start();
  const auto r = run_cli(fake_, {"calibrate", "--points", points_file(fake_), "--yes"}, "\n\n");
  EXPECT_EQ(r.exit_status, 0) << r.err << r.out;
  EXPECT_TRUE(contains(r.out, "The sight of P1 failed: turntable not stationary within 60 s")) << r.out;
  EXPECT_FALSE(contains(r.out, "[y/N]")) << r.out;  // --yes
  EXPECT_EQ(fake_.commands(), (std::vector<std::string>{"calib.start", "calib.sight", "calib.sight",
                                                        "calib.solve", "calib.commit"}));
}

TEST_F(CliCalibrate, ResumesAnOpenSessionWithTheSamePointsOnly) {
  fake_.refuse("calib.start", daemon::control::ErrorCode::wrong_state, "a session is active: abort it first");
  json session = {
      {"state", "collecting"},
      {"points", control_points()},
      {"sightings", json::array({{{"point", "P1"}, {"azimuth_deg", 1.0}, {"elevation_deg", -3.0}}})},
      {"advice", advice("P2", false, false, true, "sight P2 next")},
      {"solution", nullptr}};
  json other = session;
  other["points"][0]["x"] = 5.0;
  fake_.script("calib.show",
               {Script{{}, {{"live", nullptr}, {"session", session}, {"history", json::array()}}, {}},
                Script{{}, {{"live", nullptr}, {"session", other}, {"history", json::array()}}, {}}});
  fake_.start();
  const auto resumed = run_cli(fake_, {"calibrate", "--points", points_file(fake_)}, "q\n");
  EXPECT_TRUE(contains(resumed.out, "Resuming the open calibration session (1 sightings so far)."))
      << resumed.out;
  EXPECT_TRUE(contains(resumed.out, "Next: sight P2")) << resumed.out;
  const auto refused = run_cli(fake_, {"calibrate", "--points", points_file(fake_)}, "q\n");
  EXPECT_EQ(refused.exit_status, 1);
  EXPECT_EQ(refused.err,
            "fieldtrack: error: a session is active: abort it first (a session with other points is "
            "open: 'fieldtrack calib abort' discards it)\n");
}

TEST_F(CliCalibrate, EndOfInputLeavesTheSessionOpen) {
  fake_.start();
  const auto r = run_cli(fake_, {"calibrate", "--points", points_file(fake_)}, "");
  EXPECT_EQ(r.exit_status, 1);
  EXPECT_TRUE(contains(r.err, "input ended: the session is left open")) << r.err;
  EXPECT_EQ(fake_.commands(), std::vector<std::string>{"calib.start"});
}

TEST_F(CliCalibrate, ConnectsAgainAfterTheDaemonClosedAnIdleConnection) {
  fake_.set_idle_timeout(1s);
  fake_.start();
  // The operator takes longer at the first prompt than the daemon keeps an idle connection open.
  const std::string command = "(sleep 2.5; echo q) | " + kCli + " calibrate --points " + points_file(fake_) +
                              " --socket " + fake_.socket_path();
  const auto r = run_process({"/bin/sh", "-c", command});
  EXPECT_EQ(r.exit_status, 1) << r.out;
  EXPECT_EQ(r.err,
            "fieldtrack: error: calibration aborted: the session is discarded, the live calibration is "
            "unchanged\n");
  EXPECT_EQ(fake_.commands(), (std::vector<std::string>{"calib.start", "calib.abort"}));
}

// A tmux server of its own (socket in the test's directory), killed at the end.
class Tmux {
 public:
  explicit Tmux(std::string socket) : socket_(std::move(socket)) {}
  ~Tmux() { run({"kill-server"}); }
  Tmux(const Tmux&) = delete;
  Tmux& operator=(const Tmux&) = delete;

  ProcessResult run(std::vector<std::string> args) const {
    std::vector<std::string> argv = {"/usr/bin/tmux", "-S", socket_};
    argv.insert(argv.end(), args.begin(), args.end());
    return run_process(argv);
  }
  std::string screen() const { return run({"capture-pane", "-p", "-t", "cal"}).out; }
  void keys(std::vector<std::string> keys) const {
    std::vector<std::string> args = {"send-keys", "-t", "cal"};
    args.insert(args.end(), keys.begin(), keys.end());
    run(args);
  }
  /// \brief Polls the screen until it shows \p text (bounded); returns the last screen.
  std::string wait_for(const std::string& text, std::chrono::milliseconds timeout = 20s) const {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    std::string shown = screen();
    while (!contains(shown, text) && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(50ms);
      shown = screen();
    }
    return shown;
  }

 private:
  std::string socket_;
};

TEST_F(CliCalibrate, InATerminalTheBarRedrawsAndNoDoesNotCommit) {
  if (::access("/usr/bin/tmux", X_OK) != 0) GTEST_SKIP() << "tmux is not installed";
  // The first sight stops half-way through settling until released, so the live bar can be seen.
  fake_.script(
      "calib.sight",
      {Script{{progress("settling", 0.0, 0), progress("settling", 0.5, 0)},
              sight_result("P1", 0, advice("P2", false, false, true, "sight another point")),
              {}},
       Script{sight_progress(),
              sight_result("P2", 1, advice("", true, true, false, "requirement met: solve and commit")),
              {}}});
  fake_.hold(true);
  fake_.start();
  Tmux tmux(fake_.directory() + "/tmux.sock");
  const std::string command = kCli + " calibrate --points " + points_file(fake_) + " --socket " +
                              fake_.socket_path() + "; echo EXIT=$?; sleep 60";
  const auto started = tmux.run(
      {"new-session", "-d", "-s", "cal", "-x", "120", "-y", "60", "env", "TERM=xterm", "sh", "-c", command});
  ASSERT_EQ(started.exit_status, 0) << started.err;

  auto shown = tmux.wait_for("Put the line of sight on P1 and press Enter");
  ASSERT_TRUE(contains(shown, "Next: sight P1")) << shown;
  tmux.keys({"Enter"});
  const std::string half =
      "  settling  [############------------] still 0.5 of 1.0 s, motion 3.1″/1.2″  (0.6 of 60 s)";
  shown = tmux.wait_for(half);
  EXPECT_TRUE(contains(shown, half)) << shown;
  fake_.hold(false);
  shown = tmux.wait_for("Put the line of sight on P2");
  EXPECT_TRUE(contains(shown, "P1: azimuth -98.0335°, elevation -3.3847°")) << shown;
  // Redrawn in place: the finished bar replaced the settling one on the same line.
  EXPECT_TRUE(
      contains(shown, "hold the turntable still.\n  averaging [########################] 200 of 200 samples"))
      << shown;
  EXPECT_FALSE(contains(shown, "settling  [")) << shown;
  tmux.keys({"Enter"});
  shown = tmux.wait_for("[y/N]");
  for (const char* expected :
       {"heading 1σ 0.042° (need ≤ 0.100°): met", "station x          -48.200 m      0.007 m",
        "  2  P2                  -3.9         2.5        0.20",
        "Commit this calibration? It becomes the live one. [y/N]"}) {
    EXPECT_TRUE(contains(shown, expected)) << expected << "\n---\n" << shown;
  }
  tmux.keys({"n", "Enter"});
  shown = tmux.wait_for("Not committed.");
  EXPECT_TRUE(contains(shown, "Not committed.")) << shown;
  tmux.keys({"q", "Enter"});
  shown = tmux.wait_for("EXIT=");
  EXPECT_TRUE(contains(shown, "EXIT=1")) << shown;
  EXPECT_TRUE(contains(shown, "fieldtrack: error: calibration aborted")) << shown;
  EXPECT_EQ(fake_.args_of("calib.commit").size(), 0u);
  EXPECT_EQ(fake_.commands(), (std::vector<std::string>{"calib.start", "calib.sight", "calib.sight",
                                                        "calib.solve", "calib.abort"}));
}

}  // namespace
}  // namespace fieldtrack::testing
