// The demo's child process, temporary directory and sockets (see the header).
#include "processes.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <thread>

#include "demo_error.hpp"

namespace fieldtrack::demo {

namespace {

sockaddr_in loopback(std::uint16_t port) {
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(port);
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  return address;
}

int exit_status(int wait_status) {
  return WIFEXITED(wait_status) ? WEXITSTATUS(wait_status) : 128 + WTERMSIG(wait_status);
}

}  // namespace

TempDir::TempDir() {
  std::string pattern = (std::filesystem::temp_directory_path() / "fieldtrack-demo-XXXXXX").string();
  if (::mkdtemp(pattern.data()) == nullptr)
    throw DemoError("cannot create a temporary directory " + pattern + ": " + std::strerror(errno));
  path_ = pattern;
}

TempDir::~TempDir() {
  if (!keep_) remove();
}

bool TempDir::remove() {
  std::error_code error;
  std::filesystem::remove_all(path_, error);
  return !std::filesystem::exists(path_, error);
}

DaemonProcess::DaemonProcess(std::filesystem::path binary, std::filesystem::path config,
                             std::filesystem::path log)
    : binary_(std::move(binary)), config_(std::move(config)), log_(std::move(log)) {}

DaemonProcess::~DaemonProcess() {
  if (pid_ > 0) {
    ::kill(pid_, SIGKILL);
    reap(true);
  }
}

void DaemonProcess::start() {
  if (::access(binary_.c_str(), X_OK) != 0)
    throw DemoError("cannot run " + binary_.string() + ": " + std::strerror(errno) +
                    " (build it: cmake --build BUILD --target fieldtrackd, or pass --daemon PATH)");
  const int log = ::open(log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (log < 0) throw DemoError("cannot create " + log_.string() + ": " + std::strerror(errno));
  pid_ = ::fork();
  if (pid_ < 0) {
    ::close(log);
    throw DemoError(std::string("fork: ") + std::strerror(errno));
  }
  if (pid_ == 0) {
    ::dup2(log, STDOUT_FILENO);
    ::dup2(log, STDERR_FILENO);
    ::execl(binary_.c_str(), binary_.c_str(), "--config", config_.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::close(log);
}

std::optional<int> DaemonProcess::reap(bool block) {
  if (pid_ <= 0) return std::nullopt;
  int status = 0;
  const pid_t done = ::waitpid(pid_, &status, block ? 0 : WNOHANG);
  if (done != pid_) return std::nullopt;
  pid_ = -1;
  return exit_status(status);
}

bool DaemonProcess::running() {
  reap(false);
  return pid_ > 0;
}

int DaemonProcess::terminate(std::chrono::milliseconds grace) {
  if (pid_ <= 0) return -1;
  ::kill(pid_, SIGTERM);
  const auto deadline = std::chrono::steady_clock::now() + grace;
  while (std::chrono::steady_clock::now() < deadline) {
    if (const auto status = reap(false)) return *status;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ::kill(pid_, SIGKILL);
  return reap(true).value_or(-1);
}

std::string DaemonProcess::log_tail(std::size_t bytes) const {
  std::ifstream in(log_);
  std::stringstream text;
  text << in.rdbuf();
  const std::string all = text.str();
  return all.size() <= bytes ? all : "..." + all.substr(all.size() - bytes);
}

UdpSocket::UdpSocket() {
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd_ < 0) throw DemoError(std::string("socket(AF_INET, SOCK_DGRAM): ") + std::strerror(errno));
  const int buffer_bytes = 8 << 20;
  ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &buffer_bytes, sizeof(buffer_bytes));
  sockaddr_in address = loopback(0);
  socklen_t length = sizeof(address);
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) != 0 ||
      ::getsockname(fd_, reinterpret_cast<sockaddr*>(&address), &length) != 0) {
    const int error = errno;
    ::close(fd_);
    throw DemoError(std::string("cannot bind a UDP socket on 127.0.0.1: ") + std::strerror(error));
  }
  port_ = ntohs(address.sin_port);
}

UdpSocket::~UdpSocket() {
  ::close(fd_);
}

bool UdpSocket::send_to(std::uint16_t port, const std::string& datagram) const {
  const sockaddr_in address = loopback(port);
  return ::sendto(fd_, datagram.data(), datagram.size(), 0, reinterpret_cast<const sockaddr*>(&address),
                  sizeof(address)) == static_cast<ssize_t>(datagram.size());
}

std::optional<std::string> UdpSocket::receive_now() const {
  std::string buffer(65536, '\0');
  const ssize_t n = ::recv(fd_, buffer.data(), buffer.size(), 0);
  if (n < 0) return std::nullopt;
  buffer.resize(static_cast<std::size_t>(n));
  return buffer;
}

}  // namespace fieldtrack::demo
