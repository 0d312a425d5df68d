// The daemon as a child process (see daemon_process.hpp).
#include "fieldtrack/launch/daemon_process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <thread>

namespace fieldtrack::launch {

namespace {

std::system_error errno_error(const std::string& what) {
  return {errno, std::generic_category(), what};
}

int exit_status(int wait_status) {
  return WIFEXITED(wait_status) ? WEXITSTATUS(wait_status) : 128 + WTERMSIG(wait_status);
}

std::string_view name_of(std::string_view setting) {
  return setting.substr(0, setting.find('='));
}

/// The child's environment: the caller's, without the settings that belong to the caller's own
/// service manager or that \p extra replaces, then \p extra.
std::vector<std::string> child_environment(const std::vector<std::string>& extra) {
  std::vector<std::string> settings;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string_view setting(*e);
    const std::string_view name = name_of(setting);
    if (name == "NOTIFY_SOCKET" || name.starts_with("WATCHDOG_")) continue;
    const bool replaced =
        std::any_of(extra.begin(), extra.end(), [name](const std::string& x) { return name_of(x) == name; });
    if (!replaced) settings.emplace_back(setting);
  }
  settings.insert(settings.end(), extra.begin(), extra.end());
  return settings;
}

std::vector<char*> pointers(std::vector<std::string>& strings) {
  std::vector<char*> out;
  out.reserve(strings.size() + 1);
  for (auto& s : strings) out.push_back(s.data());
  out.push_back(nullptr);
  return out;
}

bool holds_line(std::string_view message, std::string_view line) {
  std::size_t start = 0;
  while (start <= message.size()) {
    const std::size_t end = std::min(message.find('\n', start), message.size());
    if (message.substr(start, end - start) == line) return true;
    start = end + 1;
  }
  return false;
}

}  // namespace

DaemonProcess::DaemonProcess(DaemonOptions options) : options_(std::move(options)) {}

DaemonProcess::~DaemonProcess() {
  if (pid_ > 0 && !exit_status_) {
    ::kill(pid_, SIGKILL);
    reap(true);
  }
  close_notify_socket();
}

void DaemonProcess::bind_notify_socket() {
  const std::string path = options_.notify_socket.string();
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  if (path.empty() || path.size() >= sizeof(address.sun_path))
    throw std::runtime_error("notify socket path must have 1.." +
                             std::to_string(sizeof(address.sun_path) - 1) + " bytes, got \"" + path + "\"");
  std::memcpy(address.sun_path, path.c_str(), path.size() + 1);
  ::unlink(path.c_str());
  notify_fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (notify_fd_ < 0 ||
      ::bind(notify_fd_, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) != 0) {
    const std::system_error why = errno_error("notify socket " + path);
    close_notify_socket();
    throw why;
  }
}

void DaemonProcess::close_notify_socket() {
  if (notify_fd_ < 0) return;
  ::close(notify_fd_);
  notify_fd_ = -1;
  // Gone, not merely unread: the daemon's later sd_notify calls fail at once instead of blocking.
  ::unlink(options_.notify_socket.c_str());
}

void DaemonProcess::start(std::chrono::milliseconds timeout) {
  const std::string name = options_.binary.filename().string();
  if (::access(options_.binary.c_str(), X_OK) != 0)
    throw errno_error("cannot run " + options_.binary.string());
  bind_notify_socket();
  std::vector<std::string> argv_text{options_.binary.string()};
  argv_text.insert(argv_text.end(), options_.arguments.begin(), options_.arguments.end());
  std::vector<std::string> extra = options_.environment;
  extra.push_back("NOTIFY_SOCKET=" + options_.notify_socket.string());
  std::vector<std::string> env_text = child_environment(extra);
  std::vector<char*> argv = pointers(argv_text);
  std::vector<char*> envp = pointers(env_text);
  // A signal the calling thread blocks would stay blocked in the daemon after execve: SIGTERM
  // would then never stop it.
  sigset_t no_signals;
  ::sigemptyset(&no_signals);
  const int log = ::open(options_.log_file.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (log < 0) {
    const std::system_error why = errno_error("cannot open " + options_.log_file.string());
    close_notify_socket();
    throw why;
  }
  const pid_t parent = ::getpid();

  pid_ = ::fork();
  if (pid_ == 0) {
    // The child: async-signal-safe calls only, up to execve.
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(127);  // the parent died before prctl took effect
    ::sigprocmask(SIG_SETMASK, &no_signals, nullptr);
    ::dup2(log, STDOUT_FILENO);
    ::dup2(log, STDERR_FILENO);
    ::execve(argv[0], argv.data(), envp.data());
    static constexpr char kMessage[] = "launch: execve failed\n";
    [[maybe_unused]] const auto ignored = ::write(STDERR_FILENO, kMessage, sizeof(kMessage) - 1);
    ::_exit(127);
  }
  const std::system_error fork_error = errno_error("fork");
  ::close(log);
  if (pid_ < 0) {
    close_notify_socket();
    throw fork_error;
  }

  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (!running()) {
      close_notify_socket();
      throw std::runtime_error(name + " exited before READY=1 (" + describe_exit(*exit_status_) +
                               "); its log:\n" + log_tail());
    }
    if (const auto message = receive_notification(std::chrono::milliseconds(50))) {
      unread_.push_back(*message);
      if (holds_line(*message, "READY=1")) {
        if (!options_.keep_notify_socket) close_notify_socket();
        return;
      }
    }
  }
  close_notify_socket();
  throw std::runtime_error(name + " sent no READY=1 within " + std::to_string(timeout.count()) +
                           " ms; its log:\n" + log_tail());
}

std::optional<std::string> DaemonProcess::receive_notification(std::chrono::milliseconds timeout) {
  if (notify_fd_ < 0) return std::nullopt;
  pollfd ready{notify_fd_, POLLIN, 0};
  if (::poll(&ready, 1, static_cast<int>(timeout.count())) <= 0) return std::nullopt;
  char buffer[4096];
  const ssize_t n = ::recv(notify_fd_, buffer, sizeof(buffer), 0);
  if (n <= 0) return std::nullopt;
  return std::string(buffer, static_cast<std::size_t>(n));
}

void DaemonProcess::require_notify_socket(const char* caller) const {
  if (!options_.keep_notify_socket)
    throw std::logic_error(std::string("DaemonProcess::") + caller +
                           " needs DaemonOptions::keep_notify_socket");
}

std::vector<std::string> DaemonProcess::notifications(std::chrono::milliseconds window) {
  require_notify_socket("notifications");
  std::vector<std::string> out = std::move(unread_);
  unread_.clear();
  const auto end = std::chrono::steady_clock::now() + window;
  while (true) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(end - std::chrono::steady_clock::now());
    if (left.count() <= 0) return out;
    if (auto message = receive_notification(left)) out.push_back(std::move(*message));
  }
}

bool DaemonProcess::wait_for_notification(std::string_view line, std::chrono::milliseconds timeout) {
  require_notify_socket("wait_for_notification");
  std::vector<std::string> unread = std::move(unread_);
  unread_.clear();
  if (std::any_of(unread.begin(), unread.end(), [line](const std::string& m) { return holds_line(m, line); }))
    return true;
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (true) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(end - std::chrono::steady_clock::now());
    if (left.count() <= 0) return false;
    if (const auto message = receive_notification(left); message && holds_line(*message, line)) return true;
  }
}

std::optional<int> DaemonProcess::reap(bool block) {
  if (exit_status_) return exit_status_;
  if (pid_ <= 0) return std::nullopt;
  int status = 0;
  if (::waitpid(pid_, &status, block ? 0 : WNOHANG) != pid_) return std::nullopt;
  exit_status_ = exit_status(status);
  return exit_status_;
}

bool DaemonProcess::running() {
  return pid_ > 0 && !reap(false);
}

void DaemonProcess::signal(int signal) const {
  if (pid_ > 0 && !exit_status_) ::kill(pid_, signal);
}

int DaemonProcess::terminate(std::chrono::milliseconds grace) {
  if (pid_ <= 0) return -1;
  signal(SIGTERM);
  return wait_exit(grace);
}

int DaemonProcess::wait_exit(std::chrono::milliseconds grace) {
  if (pid_ <= 0) return -1;
  const auto deadline = std::chrono::steady_clock::now() + grace;
  while (std::chrono::steady_clock::now() < deadline) {
    if (const auto status = reap(false)) return *status;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return kill();
}

int DaemonProcess::kill() {
  if (pid_ <= 0) return -1;
  signal(SIGKILL);
  return reap(true).value_or(-1);
}

std::string DaemonProcess::log() const {
  std::ifstream in(options_.log_file);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string DaemonProcess::log_tail(std::size_t bytes) const {
  const std::string all = log();
  return all.size() <= bytes ? all : "..." + all.substr(all.size() - bytes);
}

std::string DaemonProcess::describe_exit(int status) {
  return status >= 128 ? "signal " + std::to_string(status - 128) : "exit " + std::to_string(status);
}

}  // namespace fieldtrack::launch
