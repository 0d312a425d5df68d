// SIGINT/SIGTERM/SIGHUP as a stop request (see stop_signals.hpp).
#include "stop_signals.hpp"

#include <csignal>

namespace fieldtrack::cli {

namespace {

volatile std::sig_atomic_t g_stop_signal = 0;

void on_stop_signal(int signal_number) {
  g_stop_signal = signal_number;
}

}  // namespace

StopSignals::StopSignals() {
  g_stop_signal = 0;
  // nohup(1) starts the process with SIGHUP ignored: then a hangup is not a stop request.
  struct sigaction hangup {};
  sigaction(SIGHUP, nullptr, &hangup);
  const bool hangup_ignored = hangup.sa_handler == SIG_IGN;
  sigset_t stops;
  sigemptyset(&stops);
  sigaddset(&stops, SIGINT);
  sigaddset(&stops, SIGTERM);
  if (!hangup_ignored) sigaddset(&stops, SIGHUP);
  sigprocmask(SIG_BLOCK, &stops, &old_mask_);
  wait_mask_ = old_mask_;
  sigdelset(&wait_mask_, SIGINT);
  sigdelset(&wait_mask_, SIGTERM);
  if (!hangup_ignored) sigdelset(&wait_mask_, SIGHUP);
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  if (!hangup_ignored) sigaction(SIGHUP, &action, nullptr);
  action.sa_handler = SIG_IGN;
  sigaction(SIGPIPE, &action, &old_pipe_);
}

StopSignals::~StopSignals() {
  sigprocmask(SIG_SETMASK, &old_mask_, nullptr);
  sigaction(SIGPIPE, &old_pipe_, nullptr);
}

int StopSignals::received() {
  return g_stop_signal;
}

}  // namespace fieldtrack::cli
