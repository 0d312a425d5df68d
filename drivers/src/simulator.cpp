// The virtual turntable (see simulator.hpp). One thread runs the device: it integrates the motion
// at 1 kHz, latches encoder readings at the instants the protocol dictates, and writes each reply
// or frame when its last byte would have left a real line at the configured baud. Commands from
// other threads (unplug, replug) are handed to that thread through a wake-up eventfd, so no other
// thread ever touches the pty descriptors.
//
// This file is the protocol-independent core: the thread, the plug state, the queue of owed
// replies and the latch record. What the protocol says is the device's (sim_device.hpp); the head
// is sim_motion.hpp, the faults sim_faults.hpp, the paced writes sim_line.hpp.
#include "fieldtrack/drivers/simulator.hpp"

#include <poll.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <algorithm>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <random>
#include <thread>

#include "fieldtrack/drivers/host_clock.hpp"
#include "fieldtrack/transforms/angles.hpp"
#include "protocols.hpp"
#include "pty_link.hpp"
#include "sim_faults.hpp"
#include "sim_line.hpp"
#include "sim_motion.hpp"

namespace fieldtrack::drivers {
namespace {

using namespace std::chrono_literals;

std::string default_link_name(Protocol p) {
  std::string n(to_string(p));
  std::replace(n.begin(), n.end(), '-', '_');
  return "usb-fieldtrack_sim_" + n + "-if00-port0";
}

}  // namespace

class Simulator::Impl final : public sim::DeviceHost {
 public:
  explicit Impl(SimulatorConfig config)
      : config_(std::move(config)),
        link_(config_.link_dir,
              config_.link_name.empty() ? default_link_name(config_.protocol) : config_.link_name),
        rng_(config_.seed),
        char_time_(SerialConfig{"-", config_.baud}.character_time()),
        start_(std::chrono::steady_clock::now()),
        motion_(config_, device_azimuth_sign(config_.protocol, config_.azimuth, config_.pelco), start_),
        clock_(start_, config_.clock_offset, config_.clock_drift_ppm),
        faults_(rng_, stats_, char_time_),
        device_(protocol_entry(config_.protocol).make_device(config_, *this)) {
    device_->power_on(start_);
    wake_ = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
    if (wake_ < 0) throw std::runtime_error("eventfd failed");
    link_.plug();
    thread_ = std::thread([this] { run(); });
  }

  ~Impl() {
    {
      std::lock_guard lock(mutex_);
      stopping_ = true;
    }
    wake();
    thread_.join();
    ::close(wake_);
  }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  // --- API (any thread) ---
  std::string path() const { return link_.link_path(); }
  std::string pty_path() const {
    std::lock_guard lock(mutex_);
    return link_.slave_path();
  }
  void slew_to(transforms::AzEl t) {
    std::lock_guard lock(mutex_);
    motion_.slew_to(t);
  }
  void follow(std::function<transforms::AzEl(UnixTime)> f) {
    std::lock_guard lock(mutex_);
    motion_.follow(std::move(f));
  }
  void hold() {
    std::lock_guard lock(mutex_);
    motion_.halt();
  }
  void set_plugged(bool plugged) {
    std::unique_lock lock(mutex_);
    want_plugged_ = plugged;
    const auto done = ++plug_request_;
    wake();
    cv_.wait(lock, [&] { return plug_done_ >= done || stopping_; });
  }
  bool plugged() const {
    std::lock_guard lock(mutex_);
    return link_.plugged();
  }
  // Faults and motion are reached under the one mutex; the device thread holds it while it works.
  void stall(std::chrono::nanoseconds d) {
    std::lock_guard lock(mutex_);
    line_.hold_until(std::chrono::steady_clock::now() + d);
    wake();
  }
  void inject_second_controller(int count) {
    std::lock_guard lock(mutex_);
    second_controller_ += count;
  }
  template <class F>
  void with_faults(F f) {
    std::lock_guard lock(mutex_);
    f(faults_);
  }
  transforms::AzEl true_angles(UnixTime t) {
    std::lock_guard lock(mutex_);
    motion_.advance(std::chrono::steady_clock::now());
    const auto truth = motion_.truth_at(to_steady_time(t));
    return {transforms::wrap_pi(truth.azimuth_rad), truth.elevation_rad};
  }
  std::optional<UnixTime> latch_time(std::uint32_t seq) const {
    std::lock_guard lock(mutex_);
    if (latches_.empty()) return std::nullopt;
    const std::uint32_t i = seq - latches_.front().first;
    if (i >= latches_.size() || latches_[i].first != seq) return std::nullopt;
    return to_host_time(latches_[i].second);
  }
  SimulatorStats stats() const {
    std::lock_guard lock(mutex_);
    return stats_;
  }
  const SimulatorConfig& config() const { return config_; }

  // --- sim::DeviceHost (device thread, mutex held) ---
  void owe(sim::Job job) override { jobs_.push_back(std::move(job)); }
  void echo(std::span<const std::uint8_t> bytes, SteadyTime now) override {
    line_.queue({now, {bytes.begin(), bytes.end()}});
  }
  void command() override { ++stats_.commands; }
  void move(std::optional<double> azimuth_deg, std::optional<double> elevation_deg) override {
    motion_.move_device_deg(azimuth_deg, elevation_deg);
    ++stats_.moves;
  }
  void halt() override { motion_.halt(); }
  sim::Reading read_encoders(SteadyTime t) override { return motion_.read_encoders(t, rng_); }
  bool moving() const override { return motion_.moving(); }
  std::uint64_t device_time_us(SteadyTime t) const override { return clock_.micros_at(t); }

 private:
  void wake() {
    const std::uint64_t one = 1;
    [[maybe_unused]] const auto n = ::write(wake_, &one, sizeof one);
  }

  // --- the device thread ---
  void run();
  void service_plug();
  void read_host(SteadyTime now);
  void produce(SteadyTime now);
  std::optional<SteadyTime> next_wake() const;

  SimulatorConfig config_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  PtyLink link_;
  std::mt19937_64 rng_;
  std::chrono::nanoseconds char_time_;
  SteadyTime start_;
  SimulatorStats stats_;
  sim::Motion motion_;
  sim::DeviceClock clock_;
  sim::Faults faults_;
  sim::LineOutput line_;
  std::unique_ptr<sim::Device> device_;
  std::deque<sim::Job> jobs_;
  std::deque<std::pair<std::uint32_t, SteadyTime>> latches_;
  int second_controller_ = 0;  // second-controller exchanges still owed
  bool want_plugged_ = true;
  std::uint64_t plug_request_ = 0;
  std::uint64_t plug_done_ = 0;
  bool stopping_ = false;
  int wake_ = -1;
  std::thread thread_;
};

void Simulator::Impl::run() {
  std::unique_lock lock(mutex_);
  while (!stopping_) {
    const SteadyTime now = std::chrono::steady_clock::now();
    motion_.advance(now);
    service_plug();
    if (link_.plugged()) {
      read_host(now);
      produce(now);
      line_.flush(link_.master(), now, stats_);
    }
    const auto wake_at = next_wake();
    const int master = link_.master();
    const bool want_out = line_.mid_write();
    lock.unlock();
    pollfd fds[2] = {{wake_, POLLIN, 0}, {master, static_cast<short>(POLLIN | (want_out ? POLLOUT : 0)), 0}};
    timespec ts{0, 50'000'000};
    if (wake_at) {
      const auto d = std::max<std::chrono::nanoseconds>(*wake_at - std::chrono::steady_clock::now(), 0ns);
      ts = {static_cast<time_t>(d.count() / 1'000'000'000), static_cast<long>(d.count() % 1'000'000'000)};
    }
    ::ppoll(fds, master >= 0 ? 2 : 1, &ts, nullptr);
    if (fds[0].revents & POLLIN) {
      std::uint64_t v;
      [[maybe_unused]] const auto n = ::read(wake_, &v, sizeof v);
    }
    lock.lock();
  }
}

void Simulator::Impl::service_plug() {
  if (plug_done_ == plug_request_) return;
  if (want_plugged_ && !link_.plugged()) {
    link_.plug();
    ++stats_.plug_cycles;
    jobs_.clear();
    line_.clear();
    device_->power_on(std::chrono::steady_clock::now());  // a power cycle restores the factory state
  } else if (!want_plugged_ && link_.plugged()) {
    link_.unplug();
    jobs_.clear();
    line_.clear();
  }
  plug_done_ = plug_request_;
  cv_.notify_all();
}

std::optional<SteadyTime> Simulator::Impl::next_wake() const {
  std::optional<SteadyTime> t;
  auto earliest = [&t](std::optional<SteadyTime> x) {
    if (x) t = t ? std::min(*t, *x) : *x;
  };
  if (!link_.plugged()) return t;
  earliest(device_->next_tick());
  for (const sim::Job& j : jobs_) earliest(j.latch);
  earliest(line_.next_due());
  return t;
}

void Simulator::Impl::read_host(SteadyTime now) {
  std::uint8_t buf[1024];
  for (;;) {
    const ssize_t n = ::read(link_.master(), buf, sizeof buf);
    if (n <= 0) return;
    // On a real line the last of these bytes arrives only after its transmission time.
    device_->on_host_bytes({buf, static_cast<std::size_t>(n)}, now, now + char_time_ * n);
  }
}

void Simulator::Impl::produce(SteadyTime now) {
  device_->tick(now);
  while (!jobs_.empty() && jobs_.front().latch <= now) {
    const sim::Job job = std::move(jobs_.front());
    jobs_.pop_front();
    sim::DeviceFrame frame = device_->encode(job);
    if (frame.sequence) {
      latches_.emplace_back(*frame.sequence, job.latch);
      while (latches_.size() > 200000) latches_.pop_front();
    }
    const SteadyTime due =
        job.latch + config_.latency + char_time_ * static_cast<std::int64_t>(frame.bytes.size());
    faults_.emit(std::move(frame), due, *device_, line_);
    if (second_controller_ > 0) {
      if (auto foreign = device_->second_controller(due)) {
        --second_controller_;
        const auto length = static_cast<std::int64_t>(foreign->bytes.size());
        line_.queue({due + char_time_ * length, std::move(foreign->bytes)});
      }
    }
  }
}

Simulator::Simulator(SimulatorConfig config) : impl_(std::make_unique<Impl>(std::move(config))) {}
Simulator::~Simulator() = default;
std::string Simulator::path() const {
  return impl_->path();
}
std::string Simulator::pty_path() const {
  return impl_->pty_path();
}
void Simulator::slew_to(transforms::AzEl target) {
  impl_->slew_to(target);
}
void Simulator::point_at(const Eigen::Vector3d& point_G) {
  impl_->slew_to(transforms::observe(impl_->config().station, point_G));
}
void Simulator::follow(std::function<transforms::AzEl(UnixTime)> trajectory) {
  impl_->follow(std::move(trajectory));
}
void Simulator::hold() {
  impl_->hold();
}
void Simulator::unplug() {
  impl_->set_plugged(false);
}
void Simulator::replug() {
  impl_->set_plugged(true);
}
bool Simulator::plugged() const {
  return impl_->plugged();
}
void Simulator::inject_garbage(std::size_t bytes) {
  impl_->with_faults([&](sim::Faults& f) { f.inject_garbage(bytes); });
}
void Simulator::inject_split_frames(int count) {
  impl_->with_faults([&](sim::Faults& f) { f.inject_split(count); });
}
void Simulator::inject_corrupted_frames(int count) {
  impl_->with_faults([&](sim::Faults& f) { f.inject_corrupt(count); });
}
void Simulator::set_fault_rates(FaultRates rates) {
  impl_->with_faults([&](sim::Faults& f) { f.set_rates(rates); });
}
void Simulator::stall(std::chrono::nanoseconds duration) {
  impl_->stall(duration);
}
void Simulator::inject_second_controller(int count) {
  impl_->inject_second_controller(count);
}
transforms::AzEl Simulator::true_angles(UnixTime t) const {
  return impl_->true_angles(t);
}
std::optional<UnixTime> Simulator::latch_time(std::uint32_t sequence) const {
  return impl_->latch_time(sequence);
}
SimulatorStats Simulator::stats() const {
  return impl_->stats();
}
const SimulatorConfig& Simulator::config() const {
  return impl_->config();
}

}  // namespace fieldtrack::drivers
