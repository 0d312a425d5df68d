// fieldtrack-demo in its fast mode (a 5 s flight): the real fieldtrackd calibrated through its
// control socket against the pty simulator, then POSEs of two targets turned into TRACKs. Judged from
// the demo's --json summary, which compares the daemon's output with the simulator's truth. And its
// command line, which is refused or taken before the demo starts anything lasting.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "command_line.hpp"
#include "subprocess.hpp"

namespace {

using Json = nlohmann::json;

struct DemoRun {
  int exit_status = -1;
  Json summary;
};

DemoRun run_demo(const std::string& arguments) {
  const std::string command = std::string(FIELDTRACK_BINARY_DIR) + "/bin/fieldtrack-demo " + arguments;
  DemoRun run;
  std::FILE* pipe = ::popen(command.c_str(), "r");  // its progress goes to stderr, into the test's log
  if (pipe == nullptr) return run;
  std::string out;
  char chunk[4096];
  for (std::size_t n; (n = std::fread(chunk, 1, sizeof chunk, pipe)) > 0;) out.append(chunk, n);
  const int status = ::pclose(pipe);
  run.exit_status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  run.summary = Json::parse(out, nullptr, false);
  return run;
}

TEST(Demo, FastRunCalibratesWithinThreeSigmaAndTracksBothTargetsWithoutLoss) {
  const DemoRun run = run_demo("--flight-seconds 5 --seed 7 --json");
  ASSERT_TRUE(run.summary.is_object()) << "no JSON summary on standard output";
  const Json& s = run.summary;
  EXPECT_EQ(run.exit_status, 0) << s["failures"].dump();
  EXPECT_TRUE(s["passed"].get<bool>()) << s["failures"].dump();

  // The daemon's calibration against the station the simulator stands on, in the daemon's own σ.
  const Json& cal = s["calibration"];
  EXPECT_GE(cal["sightings"].get<int>(), 3);
  EXPECT_LE(std::abs(cal["heading"]["error_sigmas"].get<double>()), 3.0) << cal.dump();
  for (const char* axis : {"x", "y", "z"})
    EXPECT_LE(std::abs(cal["station"]["error_sigmas"][axis].get<double>()), 3.0)
        << axis << ": " << cal.dump();
  EXPECT_LE(std::abs(cal["heading"]["error_deg"].get<double>()), 0.1);
  EXPECT_LE(cal["relative_distance_error"].get<double>(), 0.008);

  // Every POSE became exactly one TRACK, none lost by the daemon's seq.
  const Json& t = s["traffic"];
  const auto poses = t["poses_sent"].get<std::size_t>();
  EXPECT_GT(poses, 700u);  // 5 s of 100 Hz + 50 Hz
  EXPECT_EQ(t["tracks_received"].get<std::size_t>(), poses);
  EXPECT_EQ(t["lost_by_seq"].get<std::size_t>(), 0u);
  EXPECT_EQ(t["poses_without_track"].get<std::size_t>(), 0u);
  EXPECT_EQ(t["tracks_unmatched"].get<std::size_t>(), 0u);
  // Interpolated (ok), or, where a loaded machine held the encoder's bytes past the POSE's arrival,
  // extrapolated, or time_uncertain where it held them long enough to blur their time: the daemon
  // must say so, never ok, and nothing else is a healthy daemon's answer.
  const auto ok = t["statuses"].value("ok", std::size_t{0});
  EXPECT_EQ(ok + t["statuses"].value("extrapolated", std::size_t{0}) +
                t["statuses"].value("time_uncertain", std::size_t{0}),
            poses)
      << t["statuses"].dump();
  EXPECT_GE(ok, poses * 9 / 10) << "most tracks are interpolated between two encoder samples: "
                                << t["statuses"].dump();
  // The angles each `ok` TRACK used, against the turntable's true angles at its t_ns: the noise of one
  // interpolated 20″ reading. The turntable turns at about 0.7°/s here, so angles taken 30 ms off
  // (the vision latency) would be 75″ off. An extrapolated TRACK says it may be off, so it is not judged.
  EXPECT_EQ(t["angle_rms_arcsec"]["tracks"].get<std::size_t>(), ok);
  EXPECT_LT(t["angle_rms_arcsec"]["azimuth"].get<double>(), 30.0);
  EXPECT_LT(t["angle_rms_arcsec"]["elevation"].get<double>(), 30.0);

  // Track position error, over the TRACKs that say `ok`. Two parts: per-track noise (vision: 0.1 % of range
  // in depth, 30 µrad across; encoder: 20″ per axis), whose RMS over hundreds of independent tracks is within
  // a few percent of its expectation; and the calibration's error, one draw shared by every track, within 3σ
  // of the daemon's own 1σ (station position, and heading times the horizontal range). 15 % on top covers the
  // linearisation and the finite sample.
  ASSERT_EQ(s["targets"].size(), 2u);
  for (const Json& target : s["targets"]) {
    SCOPED_TRACE(target.dump());
    EXPECT_EQ(target["tracks"], target["poses"]);
    EXPECT_GE(target["judged"].get<std::size_t>(), target["tracks"].get<std::size_t>() * 9 / 10);
    const double noise = target["expected_noise_rms_m"].get<double>();
    const double calibration = target["calibration_sigma_rms_m"].get<double>();
    EXPECT_GT(noise, 0.0);
    const double bound = 1.15 * std::hypot(noise, 3 * calibration);
    EXPECT_LT(target["rms_m"].get<double>(), bound);
    // In range terms: the mission's 0.8 % relative-distance requirement holds for every track.
    EXPECT_LT(target["max_fraction_of_range"].get<double>(), 0.008);
  }
  EXPECT_EQ(s["daemon"]["exit_status"], 0);
  EXPECT_TRUE(s["temp_dir_removed"].get<bool>());
}

TEST(Demo, BadCommandLineIsRefusedWithExitTwo) {
  const DemoRun run = run_demo("--flight-seconds 0.5 2>/dev/null");
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_FALSE(run.summary.is_object());
}

// With a daemon that does not exist, the demo stops right after saying what it would have run.
TEST(Demo, OptionsTakeEitherSpellingBadNumbersAreRefusedNamingTheOptionAndItNamesItsVersion) {
  const std::string demo = FIELDTRACK_BINARY_DIR "/bin/fieldtrack-demo";
  const auto spelt = fieldtrack::testing::spell_both_ways(
      {demo}, {{"--flight-seconds", "2.5"}, {"--seed", "9"}, {"--daemon", "/nonexistent/fieldtrackd"}});
  for (const auto& args : {spelt.joined, spelt.apart}) {
    const auto r = fieldtrack::testing::run_process(args);
    EXPECT_EQ(r.exit_status, 1) << r.err;
    EXPECT_NE(r.out.find("\n  a 2.5 s flight, noise seed 9\n"), std::string::npos) << r.out;
    EXPECT_EQ(r.err.rfind("fieldtrack-demo: error: cannot run /nonexistent/fieldtrackd: ", 0), 0u) << r.err;
  }
  using fieldtrack::testing::expect_refused_both_ways;
  expect_refused_both_ways({demo}, "fieldtrack-demo", "--flight-seconds", "1",
                           "--flight-seconds: expected 2..40, got \"1\"");
  expect_refused_both_ways({demo}, "fieldtrack-demo", "--flight-seconds", "20s",
                           "--flight-seconds: expected 2..40, got \"20s\"");
  expect_refused_both_ways({demo}, "fieldtrack-demo", "--seed", "-1",
                           "--seed: expected a non-negative integer, got \"-1\"");
  fieldtrack::testing::expect_usage_error(fieldtrack::testing::run_process({demo, "--json=yes"}),
                                          "fieldtrack-demo", "--json takes no value");
  fieldtrack::testing::expect_version(demo, "fieldtrack-demo");
}

}  // namespace
