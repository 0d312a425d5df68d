// The FLIR PTU conversation: terse mode and echo off, read both resolutions, then poll PP / TP
// alternately with one command in flight (replies carry no tag, so only order pairs them with
// queries). Moves and halts jump the queue. Limit messages and error replies are counted.
#include <cmath>
#include <deque>

#include "flir_ptu.hpp"
#include "polled_pairing.hpp"
#include "session.hpp"

namespace fieldtrack::drivers {
namespace {

using Axis = PolledPairing::Axis;

enum class Cmd { kTerse, kNoEcho, kPanRes, kTiltRes, kPanPos, kTiltPos, kMove, kHalt };

struct Pending {
  Cmd cmd;
  std::string text;
};

class FlirSession final : public Session {
 public:
  FlirSession(const DriverConfig& config, SessionHost& host)
      : config_(config),
        host_(host),
        timing_{config.serial.character_time(), config.fixed_latency},
        pairing_(std::chrono::milliseconds(500) + 4 * config.reply_timeout) {}

  void on_open(SteadyTime now) override {
    parser_.reset();
    pairing_.reset();
    queue_.clear();
    in_flight_.reset();
    pan_res_arcsec_ = tilt_res_arcsec_ = 0.0;
    queue_.push_back({Cmd::kTerse, flir::command("FT")});
    queue_.push_back({Cmd::kNoEcho, flir::command("ED")});
    queue_.push_back({Cmd::kPanRes, flir::command("PR")});
    queue_.push_back({Cmd::kTiltRes, flir::command("TR")});
    next_poll_ = now;
    on_timer(now);
  }

  void on_bytes(std::span<const std::uint8_t> bytes, SteadyTime rx) override {
    parser_.push(bytes);
    pushed_ += bytes.size();
    while (auto reply = parser_.next()) handle(*reply, rx);
  }

  void on_timer(SteadyTime now) override {
    if (in_flight_ && now >= deadline_) {
      ++host_.counters().timeouts;
      const Cmd cmd = in_flight_->cmd;
      in_flight_.reset();
      if (cmd == Cmd::kTerse || cmd == Cmd::kNoEcho || cmd == Cmd::kPanRes || cmd == Cmd::kTiltRes) {
        on_open(now);  // no usable handshake: start it again
        return;
      }
    }
    pump(now);
  }

  std::optional<SteadyTime> deadline() const override {
    if (in_flight_) return deadline_;
    if (!queue_.empty()) return SteadyTime{};
    return next_poll_;
  }

  CommandResult move_to(double azimuth_deg, double elevation_deg) override {
    if (!ready()) return CommandResult::kNotConnected;
    const long pan = std::lround(azimuth_deg * 3600.0 / pan_res_arcsec_);
    const long tilt = std::lround(elevation_deg * 3600.0 / tilt_res_arcsec_);
    queue_.push_front({Cmd::kMove, flir::move_tilt(tilt)});
    queue_.push_front({Cmd::kMove, flir::move_pan(pan)});
    return CommandResult::kAccepted;
  }

  CommandResult stop() override {
    queue_.push_front({Cmd::kHalt, flir::command("H")});
    return CommandResult::kAccepted;
  }

  Capabilities capabilities() const override {
    Capabilities c;
    c.pushes_samples = false;
    c.absolute_move = true;
    c.stop = true;
    c.azimuth_resolution_rad = pan_res_arcsec_ * std::numbers::pi / (180.0 * 3600.0);
    c.elevation_resolution_rad = tilt_res_arcsec_ * std::numbers::pi / (180.0 * 3600.0);
    // "PP " out, "* -1234\r\n" back: about 11 characters a reply.
    const auto cycle = 11 * timing_.character_time + timing_.fixed_latency;
    const auto period = std::max<std::chrono::nanoseconds>(cycle, config_.poll_period);
    c.nominal_rate_hz = 1.0 / std::chrono::duration<double>(period).count();
    return c;
  }

  ParseStats parse_stats() const override { return parser_.stats(); }

 private:
  bool ready() const { return pan_res_arcsec_ > 0.0 && tilt_res_arcsec_ > 0.0; }

  void pump(SteadyTime now) {
    if (in_flight_) return;
    if (queue_.empty() && ready() && now >= next_poll_) {
      queue_.push_back(next_axis_ == Axis::kPan ? Pending{Cmd::kPanPos, flir::command("PP")}
                                                : Pending{Cmd::kTiltPos, flir::command("TP")});
      next_axis_ = next_axis_ == Axis::kPan ? Axis::kTilt : Axis::kPan;
      next_poll_ = now + config_.poll_period;
    }
    if (queue_.empty()) return;
    in_flight_ = queue_.front();
    queue_.pop_front();
    deadline_ = now + config_.reply_timeout;
    const auto& t = in_flight_->text;
    host_.send({reinterpret_cast<const std::uint8_t*>(t.data()), t.size()});
  }

  void handle(const flir::Reply& r, SteadyTime rx) {
    if (r.kind == flir::ReplyKind::kPanLimit || r.kind == flir::ReplyKind::kTiltLimit) {
      ++host_.counters().device_errors;
      host_.device_message(r.kind == flir::ReplyKind::kPanLimit ? "pan limit" : "tilt limit");
      return;
    }
    if (!in_flight_) {  // a reply to nothing (late after a timeout): order is lost, drop it
      parser_.reject_last();
      return;
    }
    const Pending p = *in_flight_;
    in_flight_.reset();
    if (r.kind == flir::ReplyKind::kError) {
      ++host_.counters().device_errors;
      host_.device_message("'" + p.text + "': " + r.text);
    } else {
      accept(p.cmd, r, rx);
    }
    pump(rx);
  }

  void accept(Cmd cmd, const flir::Reply& r, SteadyTime rx) {
    if (cmd == Cmd::kPanRes || cmd == Cmd::kTiltRes) {
      const auto v = flir::parse_number(r.text);
      if (!v || !(*v > 0.0) || *v > 3600.0) return parser_.reject_last();
      (cmd == Cmd::kPanRes ? pan_res_arcsec_ : tilt_res_arcsec_) = *v;
      return;
    }
    if (cmd != Cmd::kPanPos && cmd != Cmd::kTiltPos) return;
    const auto v = flir::parse_integer(r.text);
    if (!v) return parser_.reject_last();
    const bool pan = cmd == Cmd::kPanPos;
    const double deg = static_cast<double>(*v) * (pan ? pan_res_arcsec_ : tilt_res_arcsec_) / 3600.0;
    if (std::abs(deg) > 360.0) return parser_.reject_last();
    const SteadyTime end = timing_.last_byte(rx, pushed_ - r.end_offset);
    const SteadyTime latched = timing_.latched(end, r.length);
    if (auto s = pairing_.push(pan ? Axis::kPan : Axis::kTilt, latched, end, deg)) host_.deliver(*s);
  }

  const DriverConfig& config_;
  SessionHost& host_;
  LineTiming timing_;
  flir::ReplyParser parser_;
  PolledPairing pairing_;
  std::deque<Pending> queue_;
  std::optional<Pending> in_flight_;
  SteadyTime deadline_{};
  SteadyTime next_poll_{};
  Axis next_axis_ = Axis::kPan;
  double pan_res_arcsec_ = 0.0;
  double tilt_res_arcsec_ = 0.0;
  std::uint64_t pushed_ = 0;
};

}  // namespace

std::unique_ptr<Session> make_flir_session(const DriverConfig& config, SessionHost& host) {
  return std::make_unique<FlirSession>(config, host);
}

}  // namespace fieldtrack::drivers
