// How the verbs that run until stopped (watch, status --follow) stop: SIGINT, SIGTERM and SIGHUP set
// a flag and are blocked except while the verb waits in ppoll(), so a stop request is never missed
// between two checks. SIGHUP is the terminal closing: it stops the verb as SIGTERM does (watch
// cancels its subscription instead of leaving it to the lease), unless the process was started
// with SIGHUP ignored (nohup), which is kept. SIGPIPE is ignored, so a closed standard output ends
// the verb cleanly.
#pragma once

#include <signal.h>

namespace fieldtrack::cli {

class StopSignals {
 public:
  StopSignals();
  // The flag-setting handlers stay: a second stop signal (Ctrl-C twice, or timeout(1) signalling
  // both the process and its group) that comes while the verb is finishing or exiting must not
  // turn a clean exit into death by signal. Stopping is the last thing the process does.
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

  /// \brief The mask to pass to ppoll(): the caller's, with the stop signals let through.
  const sigset_t* wait_mask() const { return &wait_mask_; }
  /// \brief The stop signal received since construction, 0 while none.
  static int received();

 private:
  sigset_t old_mask_{};
  sigset_t wait_mask_{};
  struct sigaction old_pipe_ {};
};

}  // namespace fieldtrack::cli
