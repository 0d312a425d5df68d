// fieldtrack-demo: the whole job end to end on one machine, without hardware. It starts a simulated
// turntable on a pty and the real fieldtrackd with a generated config, calibrates through the
// control socket as an operator would, flies an approach with the turntable following the aircraft
// while a simulated vision system sends POSEs, and ends with the daemon's output compared with the
// simulator's truth. Exit 0 when the calibration meets 0.1° / 0.8 %, no TRACK was lost and the
// daemon stopped cleanly; 1 otherwise; 2 for a bad command line.
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "calibration_flow.hpp"
#include "console.hpp"
#include "control.hpp"
#include "demo_error.hpp"
#include "fieldtrack/drivers/simulator.hpp"
#include "fieldtrack/launch/daemon_process.hpp"
#include "fieldtrack/launch/loopback_udp.hpp"
#include "fieldtrack/launch/temp_dir.hpp"
#include "fieldtrack/transforms/angles.hpp"
#include "flight.hpp"
#include "program_options.hpp"
#include "scenario.hpp"
#include "summary.hpp"

namespace fieldtrack::demo {
namespace {

using Json = nlohmann::json;
using namespace std::chrono_literals;

struct Options {
  double flight_s = 20.0;
  bool json = false;
  std::filesystem::path daemon;
  std::uint64_t seed = 1;
  bool keep_temp = false;
};

/// \brief The options into \p o; nullopt to run, else the exit status (0 after --help, 2 usage).
std::optional<int> parse_command_line(int argc, char** argv, Options& o) {
  namespace po = program_options;
  po::CommandLine line(
      "fieldtrack-demo",
      "Runs fieldtrackd against a simulated turntable (a pty) and a simulated vision system (UDP):\n"
      "guided calibration over the control socket, an approach tracked for S seconds, and a summary\n"
      "of the daemon's output against the simulator's truth. No hardware, no root.",
      "exit status: 0 the calibration met 0.1° / 0.8 %, no track was lost and the daemon stopped\n"
      "cleanly; 1 it did not, or the demo could not run; 2 a bad command line.");
  CLI::App& app = line.app();
  o.daemon = std::filesystem::read_symlink("/proc/self/exe").parent_path() / "fieldtrackd";
  std::string daemon;
  app.add_option("--flight-seconds", o.flight_s, "length of the tracked flight, 2..40 (default 20)")
      ->type_name("S")
      ->check(po::number_in(2, 40));
  app.add_flag("--json", o.json, "the summary as one JSON object on standard output (the rest on stderr)");
  app.add_option("--daemon", daemon, "the fieldtrackd to run (default: the one beside this program)")
      ->type_name("PATH");
  app.add_option("--seed", o.seed, "seed of every simulated noise (default 1)")
      ->type_name("N")
      ->check(po::non_negative_integer());
  app.add_flag("--keep-temp", o.keep_temp,
               "keep the temporary directory (config, daemon log, calibration store)");
  if (auto status = line.parse(argc, argv)) return status;
  if (!daemon.empty()) o.daemon = daemon;
  return std::nullopt;
}

Json daemon_config(const drivers::Simulator& simulator, const Scenario& scenario,
                   const std::filesystem::path& dir, std::uint16_t track_port) {
  return {{"device",
           {{"protocol", "stream"},
            {"serial", {{"device_path", simulator.path()}, {"baud", simulator.config().baud}}},
            // The latch-to-wire latency is a property of the device, configured as for a real one.
            {"fixed_latency_us", simulator.config().latency.count()},
            // The sighting σ the daemon assumes is the scenario's: its encoder noise and its operator.
            {"encoder_sigma_arcsec", scenario.encoder_noise_arcsec}}},
          {"pose", {{"port", 0}}},
          // The vision system's noise, as each TRACK's covariance assumes it (its POSEs carry none).
          {"camera",
           {{"lateral_sigma_urad", scenario.vision.lateral_sigma_rad * 1e6},
            {"depth_sigma_percent", scenario.vision.depth_sigma_fraction * 100}}},
          {"publish", {{"port", 0}, {"destinations", {{{"address", "127.0.0.1"}, {"port", track_port}}}}}},
          {"control", {{"socket_path", (dir / "run" / "control.sock").string()}}},
          // Quick sightings for a demo: 0.3 s of stillness, 100 samples (0.1 s at 1 kHz).
          {"calibration",
           {{"stationary_time_ms", 300},
            {"average_samples", 100},
            {"sight_timeout_s", 20},
            {"aim_sigma_arcsec", scenario.operator_pointing_sigma_arcsec}}},
          {"state_dir", (dir / "state").string()},
          {"log", {{"target", "console"}, {"level", "info"}}}};
}

/// fieldtrackd with the demo's config, its console log in the temp dir; returns once it sent READY=1,
/// that is once its control socket listens.
std::unique_ptr<launch::DaemonProcess> start_daemon(const std::filesystem::path& binary,
                                                    const std::filesystem::path& config_file,
                                                    const std::filesystem::path& dir) {
  if (::access(binary.c_str(), X_OK) != 0)
    throw DemoError("cannot run " + binary.string() + ": " + std::strerror(errno) +
                    " (build it: cmake --build BUILD --target fieldtrackd, or pass --daemon PATH)");
  launch::DaemonOptions options;
  options.binary = binary;
  options.arguments = {"--config", config_file.string()};
  options.log_file = dir / "fieldtrackd.log";
  options.notify_socket = dir / "notify.sock";
  auto daemon = std::make_unique<launch::DaemonProcess>(std::move(options));
  daemon->start();
  return daemon;
}

drivers::SimulatorConfig simulator_config(const Scenario& scenario, const std::filesystem::path& dir,
                                          std::uint64_t seed) {
  drivers::SimulatorConfig sc;
  sc.protocol = drivers::Protocol::kStream;
  sc.baud = 921600;
  sc.stream_rate_hz = 1000.0;
  sc.noise_arcsec = scenario.encoder_noise_arcsec;
  sc.station = scenario.station;
  sc.link_dir = (dir / "dev").string();
  sc.seed = seed;
  std::filesystem::create_directories(sc.link_dir);
  return sc;
}

void print_scenario(Console& console, const Scenario& s, std::uint64_t seed) {
  console.line("== fieldtrack demo: fieldtrackd, a simulated turntable and a simulated vision system");
  console.line("  a {:g} s flight, noise seed {}", s.flight_s, seed);
  console.line("  truth (the daemon is not told): station at ({:.1f}, {:.1f}, {:.1f}) m, heading {:.2f}°",
               s.station.position_m.x(), s.station.position_m.y(), s.station.position_m.z(),
               transforms::rad_to_deg(s.station.heading_rad));
  console.line(
      "  encoder: stream protocol, 1 kHz, {:.0f}″ noise per reading; operator centres a mark to {:.0f}″",
      s.encoder_noise_arcsec, s.operator_pointing_sigma_arcsec);
  console.line("  vision: {:.0f} µrad lateral, {:.2f}% of range in depth, {}–{} ms from exposure to POSE",
               s.vision.lateral_sigma_rad * 1e6, 100 * s.vision.depth_sigma_fraction,
               static_cast<long long>(s.vision.min_latency.count()),
               static_cast<long long>(s.vision.max_latency.count()));
}

int run(const Options& options) {
  const auto wall_start = std::chrono::steady_clock::now();
  std::FILE* out = options.json ? stderr : stdout;
  Console console(out, ::isatty(::fileno(out)) != 0);
  const Scenario scenario = make_scenario(options.flight_s);
  std::mt19937_64 rng(options.seed);
  launch::TempDir dir("fieldtrack-demo");
  if (options.keep_temp) dir.keep();
  print_scenario(console, scenario, options.seed);

  auto owned_simulator =
      std::make_unique<drivers::Simulator>(simulator_config(scenario, dir.path(), options.seed));
  drivers::Simulator& simulator = *owned_simulator;
  UdpSocket receiver;
  UdpSocket sender;
  const auto config_file = dir.path() / "fieldtrackd.json";
  const Json config = daemon_config(simulator, scenario, dir.path(), receiver.port());
  std::ofstream(config_file) << config.dump(2) << '\n';
  const auto owned_daemon = start_daemon(options.daemon, config_file, dir.path());
  launch::DaemonProcess& daemon = *owned_daemon;
  Summary summary;
  try {
    auto control = std::make_unique<ControlClient>(config["control"]["socket_path"].get<std::string>());
    const Json status = must_succeed(*control, "status");
    const auto pose_port = status["pose"]["port"].get<std::uint16_t>();
    console.line("  fieldtrackd (pid {}) reads {}; POSE port {}, TRACKs to port {}; files in {}",
                 status.value("pid", 0), simulator.path(), pose_port, receiver.port(), dir.path().string());

    console.line("\n== 1. Guided calibration over the control socket");
    const CalibrationRun calibration = run_guided_calibration(*control, simulator, scenario, console, rng);

    console.line("\n== 2. Tracking: {} and {}, the turntable following {}", scenario.targets[0].description,
                 scenario.targets[1].description, scenario.targets[0].id);
    const FlightRecord flight = fly(simulator, scenario, sender, pose_port, receiver, console, rng);

    const Json live = must_succeed(*control, "calib.show")["live"];
    if (!live.is_object()) throw DemoError("calib.show: no live calibration after the commit");
    summary = summarize(scenario, live, calibration, flight, simulator);
    summary.daemon_counters = must_succeed(*control, "status")["tracks"];
  } catch (const std::exception&) {
    console.line("fieldtrackd's log (last lines):\n{}", daemon.log_tail());
    throw;
  }
  summary.daemon_exit_status = daemon.terminate();
  if (summary.daemon_exit_status != 0) console.line("fieldtrackd's log:\n{}", daemon.log_tail());
  owned_simulator.reset();
  summary.temp_dir_removed = !options.keep_temp && dir.remove();
  summary.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  judge(summary);
  print_summary(console, scenario, summary);
  if (options.json) std::cout << summary_json(scenario, summary).dump(2) << std::endl;
  return summary.failures.empty() ? 0 : 1;
}

}  // namespace
}  // namespace fieldtrack::demo

int main(int argc, char** argv) {
  using namespace fieldtrack::demo;
  Options options;
  if (const auto status = parse_command_line(argc, argv, options)) return *status;
  try {
    return run(options);
  } catch (const std::exception& e) {
    // Not report_error(): the reason may carry the daemon's log, which reads better on its lines.
    std::cerr << "fieldtrack-demo: error: " << e.what() << '\n';
    return 1;
  }
}
