// The driver core: owns the transport, the protocol session, the timers and the counters; opens and
// reopens the device on a backoff timer; applies the per-axis sign and zero offset (docs/geometry.md:
// the boundary, and nowhere else); delivers samples on the io_context thread.
#include "fieldtrack/drivers/driver.hpp"

#include <spdlog/spdlog.h>
#include <algorithm>
#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <cmath>
#include <deque>
#include <stdexcept>

#include "fieldtrack/transforms/angles.hpp"
#include "protocols.hpp"
#include "realtime_step_watcher.hpp"
#include "serial_transport.hpp"

namespace fieldtrack::drivers {
namespace {

using transforms::kRadPerDeg;
using transforms::wrap_pi;

DriverConfig checked(DriverConfig c) {
  if (auto e = c.validate()) throw std::invalid_argument("driver config: " + *e);
  return c;
}

}  // namespace

class Driver::Impl final : public SessionHost, public std::enable_shared_from_this<Impl> {
 public:
  Impl(boost::asio::io_context& io, DriverConfig config, SampleCallback on_sample, StateCallback on_state)
      : io_(io),
        config_(checked(std::move(config))),
        on_sample_(std::move(on_sample)),
        on_state_(std::move(on_state)),
        transport_(
            io, [this](std::span<const std::uint8_t> b, SteadyTime rx) { on_bytes(b, rx); },
            [this](const std::string& reason) { on_loss(reason); }),
        reconnect_timer_(io),
        session_timer_(io),
        session_(protocol_entry(config_.protocol).make_session(config_, *this)),
        azimuth_sign_(device_azimuth_sign(config_.protocol, config_.azimuth, config_.pelco)),
        backoff_(config_.reconnect.initial_delay) {}

  void start() {
    if (state_ != LinkState::kStopped) return;
    set_state(LinkState::kConnecting, "start");
    watch_realtime_steps();
    try_open();
  }

  void shutdown() {
    reconnect_timer_.cancel();
    session_timer_.cancel();
    step_watcher_.reset();
    armed_ = false;
    transport_.close();
    if (state_ != LinkState::kStopped) set_state(LinkState::kStopped, "shutdown");
  }

  CommandResult move_to(transforms::AzEl target) {
    if (!transport_.is_open()) return CommandResult::kNotConnected;
    if (!std::isfinite(target.azimuth_rad) || !std::isfinite(target.elevation_rad))
      return CommandResult::kOutOfRange;
    const double az = config_.azimuth.zero_offset_deg + azimuth_sign_ * target.azimuth_rad / kRadPerDeg;
    const double el =
        config_.elevation.zero_offset_deg + config_.elevation.sign * target.elevation_rad / kRadPerDeg;
    const auto r = session_->move_to(az, el);
    arm_session_timer();
    return r;
  }

  CommandResult stop() {
    if (!transport_.is_open()) return CommandResult::kNotConnected;
    const auto r = session_->stop();
    arm_session_timer();
    return r;
  }

  Status status() const {
    Status s;
    s.state = state_;
    s.connected = state_ == LinkState::kConnected;
    s.counters = counters_;
    const ParseStats p = session_->parse_stats();
    s.counters.frames_ok = p.frames_ok;
    s.counters.checksum_errors = p.checksum_errors;
    s.counters.framing_errors = p.framing_errors;
    s.counters.bytes_skipped = p.bytes_skipped;
    s.counters.writes_dropped = transport_.writes_dropped();
    const auto now = std::chrono::steady_clock::now();
    if (!recent_.empty()) s.last_sample_age = now - recent_.back();
    // Rate over the samples received in the last second.
    const auto first = std::find_if(recent_.begin(), recent_.end(),
                                    [&](SteadyTime t) { return now - t < std::chrono::seconds(1); });
    const auto n = std::distance(first, recent_.end());
    if (n >= 2) {
      const double span = std::chrono::duration<double>(recent_.back() - *first).count();
      if (span > 0) s.sample_rate_hz = static_cast<double>(n - 1) / span;
    }
    if (auto clock = session_->clock_status(now)) s.clock = *clock;
    const HostClock& host = host_clock();
    s.clock.realtime_steps = host.steps();
    if (const auto step = host.last_step()) s.clock.last_realtime_step = step->at_host;
    s.last_error = last_error_;
    return s;
  }

  Capabilities capabilities() const { return session_->capabilities(); }
  const DriverConfig& config() const { return config_; }

  // SessionHost
  void send(std::span<const std::uint8_t> bytes) override { transport_.write(bytes); }
  Counters& counters() override { return counters_; }
  void device_message(const std::string& text) override {
    spdlog::warn("drivers: {}: device says {}", config_.serial.device_path, text);
  }
  void deliver(const RawSample& raw) override {
    Sample s;
    s.angles.azimuth_rad =
        wrap_pi(azimuth_sign_ * (raw.azimuth_deg - config_.azimuth.zero_offset_deg) * kRadPerDeg);
    s.angles.elevation_rad =
        config_.elevation.sign * (raw.elevation_deg - config_.elevation.zero_offset_deg) * kRadPerDeg;
    s.host_time = to_host_time(raw.latched);
    s.receive_time = to_host_time(raw.received);
    s.device_time = raw.device_time;
    s.sequence = raw.sequence;
    s.status_bits = raw.status_bits;
    s.time_uncertainty = raw.time_uncertainty;
    ++counters_.samples;
    recent_.push_back(raw.received);
    while (recent_.size() > 2 && recent_.back() - recent_.front() > std::chrono::seconds(1))
      recent_.pop_front();
    if (on_sample_) on_sample_(s);
  }

 private:
  void set_state(LinkState s, const std::string& reason) {
    state_ = s;
    if (on_state_) on_state_(s, reason);
  }

  void try_open() {
    if (state_ == LinkState::kStopped) return;
    if (auto error = transport_.open(config_.serial)) {
      ++counters_.open_failures;
      last_error_ = *error;
      schedule_reopen();
      return;
    }
    if (opened_once_) ++counters_.reconnects;
    opened_once_ = true;
    last_error_.clear();
    backoff_ = config_.reconnect.initial_delay;
    spdlog::info("drivers: {} open ({}, {} baud)", config_.serial.device_path, to_string(config_.protocol),
                 config_.serial.baud);
    set_state(LinkState::kConnected, "open");
    session_->on_open(std::chrono::steady_clock::now());
    arm_session_timer();
  }

  // Host time stamps follow wall-clock steps while the driver runs; without a timerfd the driver
  // still works, with the offset of its start.
  void watch_realtime_steps() {
    std::string error;
    auto source = make_timerfd_step_source(error);
    if (source) {
      step_watcher_ = std::make_unique<RealtimeStepWatcher>(io_, host_clock(), std::move(source));
      if (auto e = step_watcher_->start()) error = *e;
    }
    if (!error.empty()) {
      step_watcher_.reset();
      spdlog::warn("drivers: wall-clock steps will not be followed: {}", error);
    }
  }

  void schedule_reopen() {
    reconnect_timer_.expires_after(backoff_);
    backoff_ = std::min(backoff_ * 2, config_.reconnect.max_delay);
    reconnect_timer_.async_wait([weak = weak_from_this()](const boost::system::error_code& ec) {
      if (auto self = weak.lock(); self && !ec) self->try_open();
    });
  }

  void on_loss(const std::string& reason) {
    session_timer_.cancel();
    armed_ = false;
    last_error_ = reason;
    spdlog::warn("drivers: {} lost: {}; reopening", config_.serial.device_path, reason);
    set_state(LinkState::kDisconnected, reason);
    schedule_reopen();
  }

  void on_bytes(std::span<const std::uint8_t> bytes, SteadyTime rx) {
    session_->on_bytes(bytes, rx);
    arm_session_timer();
  }

  void arm_session_timer() {
    const auto deadline = session_->deadline();
    if (!deadline || !transport_.is_open()) return;
    if (armed_ && *deadline == armed_at_) return;
    armed_ = true;
    armed_at_ = *deadline;
    session_timer_.expires_at(*deadline);
    session_timer_.async_wait([weak = weak_from_this()](const boost::system::error_code& ec) {
      auto self = weak.lock();
      if (!self || ec) return;
      self->armed_ = false;
      if (!self->transport_.is_open()) return;
      self->session_->on_timer(std::chrono::steady_clock::now());
      self->arm_session_timer();
    });
  }

  boost::asio::io_context& io_;
  DriverConfig config_;
  SampleCallback on_sample_;
  StateCallback on_state_;
  SerialTransport transport_;
  boost::asio::steady_timer reconnect_timer_;
  boost::asio::steady_timer session_timer_;
  std::unique_ptr<Session> session_;
  int azimuth_sign_;
  Counters counters_;
  LinkState state_ = LinkState::kStopped;
  std::chrono::milliseconds backoff_;
  bool opened_once_ = false;
  bool armed_ = false;
  SteadyTime armed_at_{};
  std::deque<SteadyTime> recent_;
  std::string last_error_;
  std::unique_ptr<RealtimeStepWatcher> step_watcher_;
};

Driver::Driver(boost::asio::io_context& io, DriverConfig config, SampleCallback on_sample,
               StateCallback on_state)
    : impl_(std::make_shared<Impl>(io, std::move(config), std::move(on_sample), std::move(on_state))) {}

Driver::~Driver() {
  try {
    impl_->shutdown();
  } catch (...) {  // a destructor must not throw; shutdown() only closes descriptors and timers
  }
}

void Driver::start() {
  impl_->start();
}
void Driver::shutdown() {
  impl_->shutdown();
}
CommandResult Driver::move_to(transforms::AzEl target) {
  return impl_->move_to(target);
}
CommandResult Driver::stop() {
  return impl_->stop();
}
Status Driver::status() const {
  return impl_->status();
}
Capabilities Driver::capabilities() const {
  return impl_->capabilities();
}
const DriverConfig& Driver::config() const {
  return impl_->config();
}

}  // namespace fieldtrack::drivers
