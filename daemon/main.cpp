// fieldtrackd: loads the config, builds the daemon on one io_context and runs it until SIGTERM or
// SIGINT; SIGHUP reloads. Exit status: 0 after a clean stop, 78 (EX_CONFIG) for a config error,
// 1 when the daemon cannot start (a port in use, an unusable state directory, ...).
#include <spdlog/spdlog.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/signal_set.hpp>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <string>
#include <string_view>

#include "config.hpp"
#include "daemon.hpp"
#include "logging.hpp"

namespace {

constexpr int kExitConfig = 78;  // sysexits.h EX_CONFIG: systemd's RestartPreventExitStatus names it
constexpr std::string_view kDefaultConfig = "/etc/fieldtrack/fieldtrackd.json";

constexpr std::string_view kUsage =
    "usage: fieldtrackd [--config FILE] [--check-config] [--version]\n"
    "\n"
    "  --config FILE   the JSON config (default /etc/fieldtrack/fieldtrackd.json; keys: docs/config.md)\n"
    "  --check-config  read and validate the config, print the result and exit (0: valid, 78: not)\n"
    "  --version       print the version and exit\n"
    "\n"
    "Signals: SIGTERM/SIGINT stop cleanly, SIGHUP reloads the config (what can change while running).\n";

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

}  // namespace

int main(int argc, char** argv) {
  using namespace fieldtrack::daemon;
  std::string config_file(kDefaultConfig);
  bool check_only = false;
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::cout << kUsage;
      return 0;
    }
    if (arg == "--version") {
      std::cout << "fieldtrackd " << daemon_version() << '\n';
      return 0;
    }
    if (arg == "--check-config") {
      check_only = true;
    } else if (arg == "--config" && i + 1 < argc) {
      config_file = argv[++i];
    } else {
      std::cerr << "fieldtrackd: error: unknown argument \"" << arg << "\"\n" << kUsage;
      return 2;
    }
  }

  DaemonConfig config;
  try {
    config = load_config(config_file);
  } catch (const ConfigError& e) {
    std::cerr << "fieldtrackd: " << e.what() << '\n';
    return kExitConfig;
  }
  if (check_only) {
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
