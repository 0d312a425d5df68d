// The Pelco-D conversation: poll pan and tilt alternately, one query in flight, as fast as the
// line allows (or at the configured poll period), and pair the replies into samples.
#include <cmath>

#include "pelco_d.hpp"
#include "polled_pairing.hpp"
#include "session.hpp"

namespace fieldtrack::drivers {
namespace {

using Axis = PolledPairing::Axis;

class PelcoSession final : public Session {
 public:
  PelcoSession(const DriverConfig& config, SessionHost& host)
      : config_(config),
        host_(host),
        timing_{config.serial.character_time(), config.fixed_latency},
        pairing_(std::chrono::milliseconds(500) + 4 * config.reply_timeout) {}

  void on_open(SteadyTime now) override {
    parser_.reset();
    pairing_.reset();
    in_flight_.reset();
    next_axis_ = Axis::kPan;
    next_query_ = now;
    on_timer(now);
  }

  void on_bytes(std::span<const std::uint8_t> bytes, SteadyTime rx) override {
    parser_.push(bytes);
    pushed_ += bytes.size();
    while (auto frame = parser_.next()) handle(*frame, rx);
  }

  void on_timer(SteadyTime now) override {
    if (in_flight_ && now >= in_flight_->deadline) {
      ++host_.counters().timeouts;
      in_flight_.reset();
    }
    if (!in_flight_ && now >= next_query_) send_query(now);
  }

  std::optional<SteadyTime> deadline() const override {
    return in_flight_ ? in_flight_->deadline : next_query_;
  }

  CommandResult move_to(double azimuth_deg, double elevation_deg) override {
    if (elevation_deg > 90.0 || elevation_deg < -config_.pelco.max_down_deg)
      return CommandResult::kOutOfRange;
    const auto pan =
        pelco::encode(config_.pelco.address, 0, pelco::kSetPan, pelco::pan_to_centideg(azimuth_deg));
    const auto tilt =
        pelco::encode(config_.pelco.address, 0, pelco::kSetTilt, pelco::tilt_to_centideg(elevation_deg));
    host_.send(pan);
    host_.send(tilt);
    return CommandResult::kAccepted;
  }

  CommandResult stop() override {
    host_.send(pelco::stop(config_.pelco.address));
    return CommandResult::kAccepted;
  }

  Capabilities capabilities() const override {
    Capabilities c;
    c.pushes_samples = false;
    c.absolute_move = true;
    c.stop = true;
    c.azimuth_resolution_rad = c.elevation_resolution_rad = 0.01 * std::numbers::pi / 180.0;
    const auto cycle =
        2 * static_cast<std::int64_t>(pelco::kFrameSize) * timing_.character_time + timing_.fixed_latency;
    const auto period = std::max<std::chrono::nanoseconds>(cycle, config_.poll_period);
    c.nominal_rate_hz = 1.0 / std::chrono::duration<double>(period).count();
    return c;
  }

  ParseStats parse_stats() const override {
    ParseStats s = parser_.stats();
    s.frames_ok -= rejected_;
    s.framing_errors += rejected_;
    return s;
  }

 private:
  struct InFlight {
    Axis axis;
    SteadyTime deadline;
  };

  void send_query(SteadyTime now) {
    const std::uint8_t a = config_.pelco.address;
    host_.send(next_axis_ == Axis::kPan ? pelco::query_pan(a) : pelco::query_tilt(a));
    in_flight_ = InFlight{next_axis_, now + config_.reply_timeout};
    next_axis_ = next_axis_ == Axis::kPan ? Axis::kTilt : Axis::kPan;
    next_query_ = now + config_.poll_period;
  }

  void handle(const pelco::Frame& f, SteadyTime rx) {
    const bool pan = f.cmd2 == pelco::kReplyPan;
    if (f.address != config_.pelco.address || f.cmd1 != 0 || !(pan || f.cmd2 == pelco::kReplyTilt) ||
        f.data() >= 36000) {
      ++rejected_;
      return;
    }
    const auto deg = pan ? std::optional<double>(pelco::pan_from_centideg(f.data()))
                         : pelco::tilt_from_centideg(f.data(), config_.pelco.max_down_deg);
    if (!deg) {
      ++rejected_;
      return;
    }
    const Axis axis = pan ? Axis::kPan : Axis::kTilt;
    const SteadyTime end = timing_.last_byte(rx, pushed_ - f.end_offset);
    const SteadyTime latched = timing_.latched(end, pelco::kFrameSize);
    if (in_flight_ && in_flight_->axis == axis) {
      in_flight_.reset();
      if (next_query_ <= rx) send_query(rx);
    }
    if (auto sample = pairing_.push(axis, latched, end, *deg)) host_.deliver(*sample);
  }

  const DriverConfig& config_;
  SessionHost& host_;
  LineTiming timing_;
  pelco::Parser parser_;
  PolledPairing pairing_;
  std::optional<InFlight> in_flight_;
  Axis next_axis_ = Axis::kPan;
  SteadyTime next_query_{};
  std::uint64_t pushed_ = 0;
  std::uint64_t rejected_ = 0;
};

}  // namespace

std::unique_ptr<Session> make_pelco_session(const DriverConfig& config, SessionHost& host) {
  return std::make_unique<PelcoSession>(config, host);
}

}  // namespace fieldtrack::drivers
