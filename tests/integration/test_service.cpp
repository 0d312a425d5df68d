// fieldtrackd as a service: sd_notify READY=1 once the sockets answer, WATCHDOG=1 pings at half the
// interval systemd asks for, STOPPING=1 and exit 0 on SIGTERM; SIGHUP applies what can change while
// running, says what needs a restart, and keeps the running config when the new file is bad; a bad
// config at start exits 78 (EX_CONFIG) naming the key; a bad command line exits 2.
#include "command_line.hpp"
#include "fixture.hpp"
#include "subprocess.hpp"

namespace fieldtrack::integration {
namespace {

TEST_F(FieldtrackdTest, TellsSystemdReadyPingsTheWatchdogAndStopsCleanly) {
  start_simulator(20.0);
  // WATCHDOG_PID must name the daemon for sd_watchdog_enabled to accept it; unset, any pid is fine.
  start_daemon(Json::object(), {"WATCHDOG_USEC=400000"}, true);
  const auto first = daemon_->notifications(0ms);
  ASSERT_FALSE(first.empty());
  EXPECT_EQ(first.front().rfind("READY=1\nSTATUS=", 0), 0u) << first.front();
  EXPECT_NE(first.front().find("STATUS=device "), std::string::npos) << first.front();
  // Pings every 200 ms, so three must come; the deadline only stops a daemon that never pings, and the
  // machine's load cannot make it fail.
  for (int ping = 0; ping < 3; ++ping)
    ASSERT_TRUE(daemon_->wait_for_notification("WATCHDOG=1", 10s)) << "ping " << ping << "\n"
                                                                   << daemon_->log();
  control_.reset();
  daemon_->signal(SIGTERM);
  EXPECT_TRUE(daemon_->wait_for_notification("STOPPING=1", 10s)) << daemon_->log();
  // The SIGTERM above is the one a unit gets; a second could find the handler gone mid-exit (an ASan
  // run ended with 143 that way).
  EXPECT_EQ(daemon_->wait_exit(), 0);
  daemon_.reset();
}

TEST_F(FieldtrackdTest, SighupAppliesWhatItCanAndKeepsRunningOnABadFile) {
  start_simulator(20.0);
  start_daemon(Json::object(), {}, true);
  ASSERT_TRUE(daemon_->wait_for_notification("READY=1", 0ms)) << "the start's READY=1";
  // A reload ends with READY=1 again, after its log line.
  write_config({{"log", {{"level", "debug"}}}, {"device", {{"reconnect", {{"max_delay_ms", 500}}}}}});
  daemon_->signal(SIGHUP);
  ASSERT_TRUE(daemon_->wait_for_notification("READY=1", 10s)) << daemon_->log();
  EXPECT_NE(daemon_->log().find("reload: applied log; not applied, needs a restart: device"),
            std::string::npos)
      << daemon_->log();

  std::ofstream(config_file()) << R"({"device": {"serial": {"device_path": "/dev/x", "baud": 1234}}})";
  daemon_->signal(SIGHUP);
  ASSERT_TRUE(daemon_->wait_for_notification("READY=1", 10s)) << daemon_->log();
  EXPECT_NE(daemon_->log().find("reload refused, running config kept: config: " + config_file().string() +
                                ": device.serial.baud"),
            std::string::npos)
      << daemon_->log();
  EXPECT_TRUE(control_->result("status")["device"]["connected"].get<bool>()) << "still running, same device";
  stop_daemon();
}

TEST_F(FieldtrackdTest, BadConfigAtStartExitsWithExConfigNamingTheKey) {
  const auto file = dir_.path() / "bad.json";
  std::ofstream(file) << R"({"device": {"serial": {"device_path": "/dev/x"}}, "pose": {"port": 70000}})";
  const auto result =
      testing::run_process({FIELDTRACK_BINARY_DIR "/bin/fieldtrackd", "--config", file.string()});
  EXPECT_EQ(result.exit_status, 78);
  EXPECT_EQ(result.err,
            "fieldtrackd: error: config: " + file.string() + ": pose.port: expected 0..65535, got 70000\n");
  const auto check = testing::run_process(
      {FIELDTRACK_BINARY_DIR "/bin/fieldtrackd", "--check-config", "--config", file.string()});
  EXPECT_EQ(check.exit_status, 78);
}

// --config=FILE and --config FILE alike: the file's own error shows it was the one read.
TEST_F(FieldtrackdTest, CommandLineTakesEitherSpellingRefusesMistakesWithStatusTwoAndNamesItsVersion) {
  const std::string daemon = FIELDTRACK_BINARY_DIR "/bin/fieldtrackd";
  const auto file = dir_.path() / "bad.json";
  std::ofstream(file) << R"({"device": {"serial": {"device_path": "/dev/x"}}, "pose": {"port": 70000}})";
  const auto spelt = testing::spell_both_ways({daemon, "--check-config"}, {{"--config", file.string()}});
  for (const auto& args : {spelt.joined, spelt.apart}) {
    const auto r = testing::run_process(args);
    EXPECT_EQ(r.exit_status, 78) << r.err;
    EXPECT_EQ(r.err,
              "fieldtrackd: error: config: " + file.string() + ": pose.port: expected 0..65535, got 70000\n");
  }
  testing::expect_usage_error(testing::run_process({daemon, "--config"}), "fieldtrackd",
                              "--config needs a value (see --help)");
  testing::expect_usage_error(testing::run_process({daemon, "--check-config=yes"}), "fieldtrackd",
                              "--check-config takes no value");
  testing::expect_usage_error(testing::run_process({daemon, "--conf", file.string()}), "fieldtrackd",
                              "unknown option --conf (see --help)");
  testing::expect_usage_error(testing::run_process({daemon, file.string()}), "fieldtrackd",
                              "unexpected argument \"" + file.string() + "\" (see --help)");
  testing::expect_version(daemon, "fieldtrackd");
  const auto help = testing::run_process({daemon, "--help"});
  EXPECT_EQ(help.exit_status, 0);
  EXPECT_EQ(help.out.rfind("usage: fieldtrackd [--config FILE] [--check-config]\n", 0), 0u) << help.out;
  EXPECT_NE(help.out.find("\n  --config FILE   the JSON config (default /etc/fieldtrack/fieldtrackd.json;"),
            std::string::npos)
      << help.out;
}

}  // namespace
}  // namespace fieldtrack::integration
