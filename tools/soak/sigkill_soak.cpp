// fieldtrack-soak-sigkill: the real fieldtrackd SIGKILLed N times while it commits calibrations.
// Each round starts the daemon on the same state directory, checks that it loaded the calibration
// the store held when the last one died (status.calibration.id, nothing rejected), then commits
// back to back from another thread (calib.rollback, each a full commit of the store: temp file,
// fsync, rename, directory fsync, prune; every --session-every'th round first a real calib.commit
// of a fresh session) and kills the daemon a random time after the first answer. The store is then
// read as the daemon reads it (CalibrationStore): it must load a complete record and reject none;
// the last acknowledged commit must be there and be the newest, or only the one commit that was in
// flight may be newer. What lay in the directory at each kill (a temp file, a new record that was
// never acknowledged) is counted to show where the kills landed. Exit status 0 when all holds.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <mutex>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "fieldtrack/service/calibration_store.hpp"
#include "program_options.hpp"
#include "rig.hpp"

namespace {

namespace fs = std::filesystem;
namespace po = fieldtrack::program_options;
using namespace std::chrono_literals;
using fieldtrack::soak::Json;
using Clock = std::chrono::steady_clock;

struct Options {
  int rounds = 1000;
  std::string daemon = fieldtrack::soak::default_daemon_path().string();
  int session_every = 25;
  int max_delay_us = 40000;
  std::uint64_t seed = 1;
};

// An acknowledged commit: its id and its seq (from the file name the reply gives).
struct Acked {
  std::uint64_t seq = 0;
  std::string id;
};

std::uint64_t seq_of_file(const std::string& file) {
  return std::stoull(fs::path(file).filename().string());
}

Json points() {
  Json out = Json::array();
  for (const auto& m : fieldtrack::soak::kMarks)
    out.push_back({{"id", m.id}, {"x", m.x}, {"y", m.y}, {"z", m.z}});
  return out;
}

Json must(fieldtrack::daemon::control::ControlClient& client, const std::string& cmd,
          const Json& args = Json::object()) {
  const auto reply = client.call(cmd, args);
  if (!reply.ok) throw std::runtime_error(cmd + " failed: " + reply.error_code + ": " + reply.error_message);
  return reply.result;
}

// calib.start and a sighting of each mark, up to a solved session (calib.commit is the caller's).
void solve_session(fieldtrack::soak::Rig& rig) {
  must(rig.control(), "calib.start", {{"points", points()}});
  for (const auto& m : fieldtrack::soak::kMarks) {
    rig.simulator().point_at({m.x, m.y, m.z});
    must(rig.control(), "calib.sight", {{"point", m.id}});
  }
  must(rig.control(), "calib.solve");
}

int run(const Options& o) {
  const auto started = Clock::now();
  fieldtrack::soak::Rig rig(o.daemon, "fieldtrack-soak-sigkill");
  const Json config = {
      {"calibration", {{"stationary_time_ms", 300}, {"average_samples", 100}, {"sight_timeout_s", 20}}},
      {"log", {{"level", "error"}}}};
  std::vector<std::string> failures;
  const auto fail = [&failures](std::string what) {
    std::printf("FAIL %s\n", what.c_str());
    std::fflush(stdout);
    failures.push_back(std::move(what));
  };

  // Two calibrations to roll back and forth between.
  rig.start_daemon(config);
  Acked acked;
  for (int i = 0; i < 2; ++i) {
    solve_session(rig);
    const Json committed = must(rig.control(), "calib.commit", {{"note", "seed"}});
    acked = {seq_of_file(committed["file"]), committed["id"]};
  }
  if (rig.stop_daemon() != 0) fail("the seeding daemon did not stop cleanly");

  std::mt19937_64 random(o.seed);
  std::uniform_int_distribution<int> delay_us(0, o.max_delay_us);
  // Where the kills landed: with the temp file written but not renamed, after the rename but before
  // the reply arrived, or elsewhere (before the temp file: listing, encoding, decoding it back; after
  // the rename's reply: pruning, the reply, the next request).
  std::uint64_t acked_total = 0, temp_at_kill = 0, unacked_new = 0, sessions = 0, session_kills_unacked = 0;
  std::string expected_live = acked.id;
  for (int round = 1; round <= o.rounds && failures.size() < 20; ++round) {
    const std::string r = "round " + std::to_string(round) + ": ";
    rig.start_daemon(config);
    const Json status = rig.status();
    if (status["calibration"].is_null() || status["calibration"]["id"] != expected_live)
      fail(fmt::format("{}the restarted daemon loaded {}, the store held {}", r, status["calibration"].dump(),
                       expected_live));
    if (status["store"]["rejected_files"] != 0)
      fail(fmt::format("{}rejected files at start: {}", r, status["store"].dump()));

    const bool session = o.session_every > 0 && round % o.session_every == 0;
    if (session) {
      solve_session(rig);
      ++sessions;
    }
    std::mutex mutex;
    Acked last = acked;
    std::atomic<int> answers{0};
    std::atomic<bool> in_flight{false};
    std::string refusal;  // a commit the daemon answered with an error (none expected)
    std::thread committer([&, path = rig.socket_path().string()] {
      try {
        fieldtrack::daemon::control::ControlClient client(path);
        for (bool first = true;; first = false) {
          in_flight = true;
          const auto reply = client.call(session && first ? "calib.commit" : "calib.rollback");
          if (!reply.ok) {
            const std::lock_guard lock(mutex);
            refusal = reply.error_code + ": " + reply.error_message;
            break;
          }
          {
            const std::lock_guard lock(mutex);
            last = {seq_of_file(reply.result["file"]), reply.result["id"]};
          }
          in_flight = false;
          ++answers;
        }
      } catch (const std::exception&) {
        // the daemon died under the request: the point of the round
      }
    });
    // The first answer shows the loop running; the kill then lands anywhere in the commits after it.
    // A session round's kill is timed from the calib.commit request instead, so that it can land
    // inside that commit too.
    const auto give_up = Clock::now() + 10s;
    while ((session ? !in_flight : answers == 0) && Clock::now() < give_up)
      std::this_thread::sleep_for(200us);
    std::this_thread::sleep_for(std::chrono::microseconds(delay_us(random)));
    const int killed = rig.kill_daemon();
    committer.join();
    if (killed != 128 + 9)
      fail(fmt::format("{}fieldtrackd ended with {}", r,
                       fieldtrack::launch::DaemonProcess::describe_exit(killed)));
    if (session && answers == 0) ++session_kills_unacked;
    acked_total += static_cast<std::uint64_t>(answers.load());
    {
      const std::lock_guard lock(mutex);
      acked = last;
      if (!refusal.empty()) fail(fmt::format("{}a commit was refused: {}", r, refusal));
    }

    // What the kill left, before the store's open removes temp files.
    const fs::path dir = rig.state_dir() / "calibrations";
    for (const auto& entry : fs::directory_iterator(dir)) {
      if (entry.path().filename().string().starts_with(".")) {
        ++temp_at_kill;
        break;
      }
    }
    fieldtrack::daemon::CalibrationStore store(rig.state_dir());
    const auto latest = store.latest();
    for (const auto& rejected : latest.rejected) fail(fmt::format("{}rejected: {}", r, rejected.reason));
    if (!latest.calibration) {
      fail(fmt::format("{}no valid calibration in the store", r));
      continue;
    }
    const auto& live = *latest.calibration;
    if (live.record.problem.sightings.size() != live.record.solution.residuals.size())
      fail(fmt::format("{}a record whose residuals do not match its sightings", r));
    if (live.seq == acked.seq && live.record.id != acked.id) {
      fail(fmt::format("{}seq {} holds {}, acknowledged as {}", r, live.seq, live.record.id, acked.id));
    } else if (live.seq < acked.seq) {
      fail(fmt::format("{}the acknowledged commit {} (seq {}) is lost; newest {}", r, acked.id, acked.seq,
                       live.record.id));
    } else if (live.seq > acked.seq + 1) {
      fail(fmt::format("{}seq {} is newer than the one commit in flight", r, live.seq));
    } else if (live.seq == acked.seq + 1) {
      ++unacked_new;  // the commit in flight had renamed its file into place: the new record
      acked = {live.seq, live.record.id};
    }
    bool acked_present = false;
    for (const auto& entry : store.history()) acked_present |= entry.valid && entry.id == acked.id;
    if (!acked_present)
      fail(fmt::format("{}the acknowledged {} is not a valid record of the store", r, acked.id));
    expected_live = live.record.id;
    if (round % 50 == 0 || round == o.rounds) {
      std::printf("round %d: %llu commits acknowledged, live %s (seq %llu)\n", round,
                  static_cast<unsigned long long>(acked_total), expected_live.c_str(),
                  static_cast<unsigned long long>(live.seq));
      std::fflush(stdout);
    }
  }
  // One more start: the last kill's store loads too.
  rig.start_daemon(config);
  if (rig.status()["calibration"].value("id", "") != expected_live)
    fail("the final start loaded another calibration");
  if (rig.stop_daemon() != 0) fail("the final daemon did not stop cleanly");

  std::printf(
      "sigkill soak: %d rounds, %zu failures, %.0f s; %llu commits acknowledged; %llu rounds committed a "
      "fresh session with calib.commit (%llu of them killed before its reply); the kill left a temp file "
      "%llu times, a new record never acknowledged %llu times, neither %llu times\n",
      o.rounds, failures.size(), fieldtrack::soak::seconds_since(started),
      static_cast<unsigned long long>(acked_total), static_cast<unsigned long long>(sessions),
      static_cast<unsigned long long>(session_kills_unacked), static_cast<unsigned long long>(temp_at_kill),
      static_cast<unsigned long long>(unacked_new),
      static_cast<unsigned long long>(static_cast<std::uint64_t>(o.rounds) - temp_at_kill - unacked_new));
  if (!failures.empty()) {
    rig.keep();
    std::printf("kept %s\n", rig.path().c_str());
  }
  return failures.empty() ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  po::CommandLine line("fieldtrack-soak-sigkill",
                       "SIGKILLs the real fieldtrackd COUNT times during calibration commits and checks\n"
                       "that each restart loads the old or the new calibration and loses no\n"
                       "acknowledged commit (docs/soak.md).",
                       "exit status: 0 all held, 1 something failed (printed), 2 usage");
  CLI::App& app = line.app();
  app.add_option("count", o.rounds, "rounds (default 1000)")->check(po::number_in(1, 1e7, true));
  app.add_option("--daemon", o.daemon, "the fieldtrackd binary (default: build/bin/fieldtrackd)")
      ->type_name("PATH");
  app.add_option("--session-every", o.session_every,
                 "every Nth round commits a fresh session with calib.commit (default 25; 0: never)")
      ->type_name("N")
      ->check(po::number_in(0, 1e7, true));
  app.add_option("--max-delay-us", o.max_delay_us,
                 "the kill comes 0..N µs after the first answer (default 40000)")
      ->type_name("N")
      ->check(po::number_in(0, 1e7, true));
  app.add_option("--seed", o.seed, "seed of the kill delays (default 1)")
      ->type_name("N")
      ->check(po::non_negative_integer());
  if (auto status = line.parse(argc, argv)) return *status;
  try {
    return run(o);
  } catch (const std::exception& e) {
    return po::report_error("fieldtrack-soak-sigkill", 1, e.what());
  }
}
