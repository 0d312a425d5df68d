// Test rig: one simulator and one driver on its own io_context thread, with thread-safe access to
// what the driver delivered and bounded waits. Every wait has a deadline; nothing sleeps blindly.
#pragma once

#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/post.hpp>
#include <chrono>
#include <functional>
#include <future>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "fieldtrack/drivers/driver.hpp"
#include "fieldtrack/drivers/host_clock.hpp"
#include "fieldtrack/drivers/simulator.hpp"

namespace fieldtrack::drivers::test {

using namespace std::chrono_literals;

inline DriverConfig config_for(const Simulator& sim, Protocol protocol, std::uint32_t baud) {
  DriverConfig c;
  c.protocol = protocol;
  c.serial.device_path = sim.path();
  c.serial.baud = baud;
  c.azimuth = sim.config().azimuth;
  c.elevation = sim.config().elevation;
  c.pelco = sim.config().pelco;
  c.fixed_latency = sim.config().latency;
  c.reply_timeout = 150ms;  // generous: the test machine is shared, and a late reply is an error
  c.reconnect.initial_delay = 2ms;
  c.reconnect.max_delay = 20ms;
  return c;
}

class DriverRig {
 public:
  explicit DriverRig(DriverConfig config) : guard_(io_.get_executor()) {
    driver_ = std::make_unique<Driver>(
        io_, std::move(config),
        [this](const Sample& s) {
          std::lock_guard lock(mutex_);
          samples_.push_back(s);
        },
        [this](LinkState state, const std::string&) {
          std::lock_guard lock(mutex_);
          states_.push_back(state);
        });
    thread_ = std::thread([this] { io_.run(); });
    on_io([this] { driver_->start(); });
  }

  ~DriverRig() {
    on_io([this] { driver_.reset(); });
    guard_.reset();
    io_.stop();
    thread_.join();
  }

  /// \brief Runs \p f on the io_context thread and returns its result.
  template <class F>
  auto on_io(F f) -> decltype(f()) {
    std::packaged_task<decltype(f())()> task(std::move(f));
    auto result = task.get_future();
    boost::asio::post(io_, [&task] { task(); });
    return result.get();
  }

  Status status() {
    return on_io([this] { return driver_->status(); });
  }
  CommandResult move_to(transforms::AzEl t) {
    return on_io([this, t] { return driver_->move_to(t); });
  }
  CommandResult stop() {
    return on_io([this] { return driver_->stop(); });
  }
  Capabilities capabilities() {
    return on_io([this] { return driver_->capabilities(); });
  }

  std::vector<Sample> samples() {
    std::lock_guard lock(mutex_);
    return samples_;
  }
  std::size_t sample_count() {
    std::lock_guard lock(mutex_);
    return samples_.size();
  }
  std::vector<LinkState> states() {
    std::lock_guard lock(mutex_);
    return states_;
  }
  void clear_samples() {
    std::lock_guard lock(mutex_);
    samples_.clear();
  }

  /// \brief Polls \p done every millisecond until it holds or \p timeout passes.
  static bool wait_until(const std::function<bool()>& done, std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (!done()) {
      if (std::chrono::steady_clock::now() > deadline) return false;
      std::this_thread::sleep_for(1ms);
    }
    return true;
  }
  bool wait_samples(std::size_t n, std::chrono::milliseconds timeout) {
    return wait_until([&] { return sample_count() >= n; }, timeout);
  }

 private:
  boost::asio::io_context io_;
  boost::asio::executor_work_guard<boost::asio::io_context::executor_type> guard_;
  std::unique_ptr<Driver> driver_;
  std::thread thread_;
  std::mutex mutex_;
  std::vector<Sample> samples_;
  std::vector<LinkState> states_;
};

/// \brief Angular difference in arc-seconds, azimuth on the circle.
inline double az_error_arcsec(double a_rad, double b_rad) {
  return std::remainder(a_rad - b_rad, 2.0 * std::numbers::pi) * 180.0 / std::numbers::pi * 3600.0;
}
inline double el_error_arcsec(double a_rad, double b_rad) {
  return (a_rad - b_rad) * 180.0 / std::numbers::pi * 3600.0;
}

}  // namespace fieldtrack::drivers::test
