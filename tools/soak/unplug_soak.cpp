// fieldtrack-soak-unplug: the turntable's USB adapter unplugged and replugged N times under a
// 200 Hz POSE stream, against the real fieldtrackd. Each cycle must see the daemon notice the loss
// (device.connected false) and come back (connected, reconnects counted, samples fresh again); at
// the end every POSE must have given exactly one TRACK with no gap in the daemon's numbering, the
// daemon's counters must agree with what was sent and with the simulator's plug cycles, and its
// descriptors must not outnumber those after the first cycles (RSS is reported beside them). Exit
// status 0 when all holds, 1 when something did not (each failure is printed), 2 for a usage error.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "fieldtrack/drivers/host_clock.hpp"
#include "program_options.hpp"
#include "rig.hpp"

namespace {

namespace po = fieldtrack::program_options;
using namespace std::chrono_literals;
using fieldtrack::soak::Json;
using Clock = std::chrono::steady_clock;

struct Options {
  int cycles = 1000;
  std::string daemon = fieldtrack::soak::default_daemon_path().string();
  int pose_period_ms = 5;
  int warm_up_cycles = 20;
};

std::int64_t now_ns() {
  return fieldtrack::drivers::host_now().time_since_epoch().count();
}

std::string pose(std::uint64_t seq) {
  return Json{{"class", "POSE"},
              {"target", "A1"},
              {"seq", seq},
              {"t_ns", now_ns()},
              {"position_m", {0.0, 0.0, 100.0}}}
      .dump();
}

// Polls status until \p holds is true of it, up to \p deadline; the last status read, or nullopt.
std::optional<Json> wait_for(fieldtrack::soak::Rig& rig, const std::function<bool(const Json&)>& holds,
                             std::chrono::milliseconds deadline) {
  const auto give_up = Clock::now() + deadline;
  while (true) {
    Json status = rig.status();
    if (holds(status)) return status;
    if (Clock::now() > give_up) return std::nullopt;
    std::this_thread::sleep_for(5ms);
  }
}

int run(const Options& o) {
  const auto started = Clock::now();
  fieldtrack::soak::Rig rig(o.daemon, "fieldtrack-soak-unplug");
  rig.start_daemon({{"device", {{"reconnect", {{"initial_delay_ms", 20}, {"max_delay_ms", 200}}}}}});
  const pid_t pid = rig.daemon().pid();
  std::vector<std::string> failures;
  const auto fail = [&failures](std::string what) {
    std::printf("FAIL %s\n", what.c_str());
    std::fflush(stdout);
    failures.push_back(std::move(what));
  };

  // The TRACK side: every TRACK's daemon seq must follow the one before it, and source_seq too
  // (one POSE sender, loopback, so nothing is reordered).
  std::atomic<bool> running{true};
  std::atomic<std::uint64_t> sent{0}, received{0}, out_of_order{0}, stale{0};
  std::thread receiver([&] {
    std::uint64_t expected = 1;
    while (running || received < sent) {
      const auto datagram = rig.tracks().receive(200ms);
      if (!datagram) {
        if (!running) break;
        continue;
      }
      const Json track = Json::parse(*datagram, nullptr, false);
      if (track.is_discarded() || track.value("seq", std::uint64_t{0}) != expected ||
          track.value("source_seq", std::uint64_t{0}) != expected) {
        ++out_of_order;
      }
      if (!track.is_discarded() && track.value("status", "") == "stale_encoder") ++stale;
      expected = track.is_discarded() ? expected + 1 : track.value("seq", expected) + 1;
      ++received;
    }
  });
  std::thread sender([&] {
    auto next = Clock::now();
    while (running) {
      rig.sender().send_to(rig.pose_port(), pose(sent + 1));
      ++sent;
      next += std::chrono::milliseconds(o.pose_period_ms);
      std::this_thread::sleep_until(next);
    }
  });

  std::mt19937 random(13);
  std::uniform_int_distribution<int> gap_ms(20, 150);
  std::optional<fieldtrack::soak::ProcReading> before;
  double worst_back_ms = 0.0, total_back_ms = 0.0;
  for (int cycle = 1; cycle <= o.cycles && failures.size() < 20; ++cycle) {
    rig.simulator().unplug();
    if (!wait_for(
            rig, [](const Json& s) { return !s["device"]["connected"].get<bool>(); }, 10s)) {
      fail("cycle " + std::to_string(cycle) + ": the daemon did not see the unplug within 10 s");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(gap_ms(random)));
    const auto replugged = Clock::now();
    rig.simulator().replug();
    const auto back = wait_for(
        rig,
        [cycle](const Json& s) {
          const Json& d = s["device"];
          return d["connected"].get<bool>() && d["counters"]["reconnects"].get<int>() >= cycle &&
                 !d["last_sample_age_ms"].is_null() && d["last_sample_age_ms"].get<double>() < 50.0;
        },
        10s);
    if (!back) {
      fail("cycle " + std::to_string(cycle) +
           ": no fresh samples within 10 s of the replug: " + rig.status()["device"].dump());
      continue;
    }
    const double back_ms = std::chrono::duration<double, std::milli>(Clock::now() - replugged).count();
    worst_back_ms = std::max(worst_back_ms, back_ms);
    total_back_ms += back_ms;
    if (const int reconnects = (*back)["device"]["counters"]["reconnects"].get<int>(); reconnects != cycle) {
      fail("cycle " + std::to_string(cycle) + ": reconnects " + std::to_string(reconnects));
    }
    if (cycle == std::min(o.warm_up_cycles, o.cycles)) before = fieldtrack::soak::read_proc(pid);
    if (cycle % 100 == 0 || cycle == o.cycles) {
      std::printf("cycle %d: %s, %llu POSEs sent, back after %.0f ms (worst %.0f ms)\n", cycle,
                  fieldtrack::soak::describe(fieldtrack::soak::read_proc(pid)).c_str(),
                  static_cast<unsigned long long>(sent.load()), back_ms, worst_back_ms);
      std::fflush(stdout);
    }
  }
  std::this_thread::sleep_for(300ms);  // a last stretch of POSEs with the device in place
  running = false;
  sender.join();
  receiver.join();
  const auto after = fieldtrack::soak::read_proc(pid);
  // Descriptors are counted, not sampled: more at the end than after the warm-up is a leak. (Fewer
  // is fine: a connection just closed may still be open on the daemon's side at the first reading.)
  if (before && after.fds > before->fds)
    fail(fmt::format("fieldtrackd holds {} descriptors at the end, {} after the warm-up", after.fds,
                     before->fds));

  const Json status = rig.status();
  const auto pose_accepted = status["pose"]["accepted"].get<std::uint64_t>();
  const auto published = status["tracks"]["published"].get<std::uint64_t>();
  const auto reconnects = status["device"]["counters"]["reconnects"].get<std::uint64_t>();
  const auto plug_cycles = rig.simulator().stats().plug_cycles;
  std::uint64_t dropped = 0, by_status = 0;
  for (const auto& [reason, count] : status["pose"]["dropped"].items()) dropped += count.get<std::uint64_t>();
  for (const auto& [name, count] : status["tracks"]["by_status"].items())
    by_status += count.get<std::uint64_t>();
  if (pose_accepted != sent)
    fail("pose.accepted " + std::to_string(pose_accepted) + " of " + std::to_string(sent));
  if (dropped != 0) fail("pose.dropped " + status["pose"]["dropped"].dump());
  if (published != sent)
    fail("tracks.published " + std::to_string(published) + " of " + std::to_string(sent));
  if (by_status != published) fail("tracks.by_status adds up to " + std::to_string(by_status));
  if (received != sent) fail("TRACKs received " + std::to_string(received) + " of " + std::to_string(sent));
  if (out_of_order != 0) fail(std::to_string(out_of_order) + " TRACKs out of sequence");
  if (reconnects != static_cast<std::uint64_t>(o.cycles))
    fail("device reconnects " + std::to_string(reconnects));
  if (plug_cycles != static_cast<std::uint64_t>(o.cycles))
    fail("simulator plug cycles " + std::to_string(plug_cycles));
  const int exit_status = rig.stop_daemon();
  if (exit_status != 0)
    fail("fieldtrackd ended with " + fieldtrack::launch::DaemonProcess::describe_exit(exit_status));

  std::printf(
      "unplug soak: %d cycles, %zu failures, %.0f s; POSEs sent %llu, TRACKs %llu (stale_encoder %llu), "
      "reconnects %llu; back after %.0f ms on average, %.0f ms at worst\n",
      o.cycles, failures.size(), fieldtrack::soak::seconds_since(started),
      static_cast<unsigned long long>(sent.load()), static_cast<unsigned long long>(received.load()),
      static_cast<unsigned long long>(stale.load()), static_cast<unsigned long long>(reconnects),
      total_back_ms / o.cycles, worst_back_ms);
  std::printf("fieldtrackd after cycle %d: %s; at the end: %s\n", std::min(o.warm_up_cycles, o.cycles),
              before ? fieldtrack::soak::describe(*before).c_str() : "-",
              fieldtrack::soak::describe(after).c_str());
  if (!failures.empty()) rig.keep();
  if (!failures.empty()) std::printf("kept %s\n", rig.path().c_str());
  return failures.empty() ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  po::CommandLine line("fieldtrack-soak-unplug",
                       "Unplugs and replugs a simulated turntable COUNT times under a POSE stream to\n"
                       "the real fieldtrackd and checks that it reconnects every time and that its\n"
                       "counts add up (docs/soak.md).",
                       "exit status: 0 all held, 1 something failed (printed), 2 usage");
  CLI::App& app = line.app();
  app.add_option("count", o.cycles, "unplug/replug cycles (default 1000)")
      ->check(po::number_in(1, 1e7, true));
  app.add_option("--daemon", o.daemon, "the fieldtrackd binary (default: build/bin/fieldtrackd)")
      ->type_name("PATH");
  app.add_option("--pose-period-ms", o.pose_period_ms, "ms between POSEs (default 5: 200 Hz)")
      ->type_name("MS")
      ->check(po::number_in(1, 1000, true));
  if (auto status = line.parse(argc, argv)) return *status;
  try {
    return run(o);
  } catch (const std::exception& e) {
    return po::report_error("fieldtrack-soak-unplug", 1, e.what());
  }
}
