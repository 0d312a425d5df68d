// The soak programs' fixture (see rig.hpp).
#include "rig.hpp"

#include <fstream>
#include <stdexcept>
#include <system_error>

#include "fieldtrack/transforms/angles.hpp"

namespace fieldtrack::soak {

namespace fs = std::filesystem;

ProcReading read_proc(pid_t pid) {
  const fs::path proc = fs::path("/proc") / std::to_string(pid);
  ProcReading reading;
  std::ifstream status(proc / "status");
  if (!status) throw std::runtime_error("cannot read " + (proc / "status").string());
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmRSS:", 0) == 0) reading.rss_kib = std::stoul(line.substr(6));
  }
  std::error_code error;
  for (fs::directory_iterator it(proc / "fd", error), end; !error && it != end; it.increment(error)) {
    ++reading.fds;
  }
  if (error) throw std::runtime_error("cannot list " + (proc / "fd").string() + ": " + error.message());
  return reading;
}

std::string describe(const ProcReading& reading) {
  return "RSS " + std::to_string(reading.rss_kib) + " KiB, " + std::to_string(reading.fds) + " fds";
}

fs::path default_daemon_path() {
  std::error_code error;
  const fs::path self = fs::read_symlink("/proc/self/exe", error);
  if (error) return "fieldtrackd";
  return (self.parent_path() / ".." / "bin" / "fieldtrackd").lexically_normal();
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

Rig::Rig(fs::path daemon_binary, const std::string& name) : binary_(std::move(daemon_binary)), dir_(name) {
  drivers::SimulatorConfig config;
  config.protocol = drivers::Protocol::kStream;
  config.baud = 921600;
  config.stream_rate_hz = 1000.0;
  // interfaces.md's example station, 48 m left of the centerline, the marks of kMarks in view.
  config.station.position_m = {-48.2, 305.0, 3.9};
  config.station.heading_rad = transforms::deg_to_rad(-35.0);
  config.link_dir = (dir_.path() / "dev").string();
  fs::create_directories(config.link_dir);
  simulator_ = std::make_unique<drivers::Simulator>(config);
}

Rig::~Rig() {
  control_.reset();
  if (daemon_) daemon_->kill();
}

void Rig::start_daemon(const Json& patch) {
  control_.reset();
  // Port 0: the kernel picks the POSE and publish ports, read back from status after each start.
  Json config = {{"device",
                  {{"protocol", "stream"},
                   {"serial", {{"device_path", simulator_->path()}, {"baud", 921600}}},
                   {"fixed_latency_us", simulator_->config().latency.count()}}},
                 {"pose", {{"address", "127.0.0.1"}, {"port", 0}}},
                 {"publish",
                  {{"address", "127.0.0.1"},
                   {"port", 0},
                   {"destinations", {{{"address", "127.0.0.1"}, {"port", tracks_.port()}}}}}},
                 {"control", {{"socket_path", socket_path().string()}}},
                 {"state_dir", state_dir().string()},
                 {"log", {{"target", "console"}, {"level", "warn"}}}};
  config.merge_patch(patch);
  const fs::path config_file = dir_.path() / "fieldtrackd.json";
  std::ofstream(config_file) << config.dump(2) << "\n";
  launch::DaemonOptions options;
  options.binary = binary_;
  options.arguments = {"--config", config_file.string()};
  options.log_file = log_file();
  options.notify_socket = dir_.path() / "notify.sock";
  daemon_ = std::make_unique<launch::DaemonProcess>(std::move(options));
  daemon_->start();
  control_ = std::make_unique<daemon::control::ControlClient>(socket_path().string());
  pose_port_ = status()["pose"]["port"].get<std::uint16_t>();
}

int Rig::kill_daemon() {
  control_.reset();
  return daemon_ ? daemon_->kill() : -1;
}

int Rig::stop_daemon() {
  control_.reset();
  return daemon_ ? daemon_->terminate() : -1;
}

Json Rig::status() {
  const auto reply = control_->call("status");
  if (!reply.ok) throw std::runtime_error("status failed: " + reply.error_code + ": " + reply.error_message);
  return reply.result;
}

}  // namespace fieldtrack::soak
