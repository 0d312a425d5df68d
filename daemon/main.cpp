// fieldtrackd: loads the config, builds the daemon on one io_context and runs it until SIGTERM or
// SIGINT; SIGHUP reloads. Exit status: 0 after a clean stop, 78 (EX_CONFIG) for a config error,
// 1 when the daemon cannot start (a port in use, an unusable state directory, ...), 2 for a usage error.
#include <spdlog/spdlog.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/signal_set.hpp>
#include <csignal>
#include <iostream>
#include <optional>
#include <string>
#include <string_view>

#include "config.hpp"
#include "daemon.hpp"
#include "logging.hpp"
#include "program_options.hpp"

namespace {

constexpr int kExitConfig = 78;  // sysexits.h EX_CONFIG: systemd's RestartPreventExitStatus names it
constexpr std::string_view kDefaultConfig = "/etc/fieldtrack/fieldtrackd.json";

void wait_for_signals(boost::asio::signal_set& signals, fieldtrack::daemon::Daemon& daemon,
                      boost::asio::io_context& io) {
  signals.async_wait([&](const boost::system::error_code& error, int signal) {
    if (error) return;
    if (signal == SIGHUP) {
      daemon.reload();
      wait_for_signals(signals, daemon, io);
      return;
    }
    spdlog::info("received {}, stopping", signal == SIGTERM ? "SIGTERM" : "SIGINT");
    daemon.stop();
    signals.cancel();
    io.stop();
  });
}

struct Options {
  std::string config_file{kDefaultConfig};
  bool check_only = false;
};

// The options into \p o; nullopt to run, else the exit status (0 after --help or --version).
std::optional<int> parse_command_line(int argc, char** argv, Options& o) {
  namespace po = fieldtrack::program_options;
  po::CommandLine line(
      "fieldtrackd",
      "The field-frame tracking daemon: reads the turntable, serves the control socket,\n"
      "turns POSEs into TRACKs.",
      "Signals: SIGTERM/SIGINT stop cleanly, SIGHUP reloads the config (what can change while\n"
      "running).\n"
      "\n"
      "exit status: 0 stopped cleanly, 1 cannot start (a port in use, an unusable state\n"
      "directory, ...), 2 usage, 78 a config error");
  line.app()
      .add_option("--config", o.config_file,
                  "the JSON config (default " + o.config_file + "; keys: docs/config.md)")
      ->type_name("FILE");
  line.app().add_flag("--check-config", o.check_only,
                      "read and validate the config, print the result and exit (0: valid, 78: not)");
  return line.parse(argc, argv);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace fieldtrack::daemon;
  Options options;
  if (const auto status = parse_command_line(argc, argv, options)) return *status;
  const std::string& config_file = options.config_file;

  DaemonConfig config;
  try {
    config = load_config(config_file);
  } catch (const ConfigError& e) {
    // The reason begins "config: FILE: key" and may quote the file's text: escaped like a log line.
    return fieldtrack::program_options::report_error("fieldtrackd", kExitConfig, escape_log_text(e.what()));
  }
  if (options.check_only) {
    std::cout << "fieldtrackd: config " << config_file << " is valid\n";
    return 0;
  }
  setup_logging(config.log);

  try {
    boost::asio::io_context io(1);
    Daemon daemon(io, std::move(config), config_file);
    boost::asio::signal_set signals(io, SIGTERM, SIGINT, SIGHUP);
    wait_for_signals(signals, daemon, io);
    std::signal(SIGPIPE, SIG_IGN);
    daemon.start();
    io.run();
  } catch (const std::exception& e) {
    spdlog::critical("fieldtrackd cannot run: {}", e.what());
    return 1;
  }
  return 0;
}
