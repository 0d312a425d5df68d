// The FLIR PTU conversation: terse mode and echo off, read both resolutions, then poll PP / TP
// alternately with one command in flight (replies carry no tag, so only order pairs them with
// queries). Moves and halts jump the queue. Limit messages and error replies are counted.
#include <cmath>
#include <deque>

#include "fieldtrack/transforms/angles.hpp"
#include "flir_ptu.hpp"
#include "polled_session.hpp"

namespace fieldtrack::drivers {
namespace {

enum class Cmd { kTerse, kNoEcho, kPanRes, kTiltRes, kPanPos, kTiltPos, kMove, kHalt };

struct Pending {
  Cmd cmd;
  std::string text;
};

class FlirSession final : public PolledSession<flir::ReplyParser, Pending> {
 public:
  FlirSession(const DriverConfig& config, SessionHost& host) : PolledSession(config, host) {}

  void on_open(SteadyTime now) override {
    restart(now);
    queue_.clear();
    pan_res_arcsec_ = tilt_res_arcsec_ = 0.0;
    queue_.push_back({Cmd::kTerse, flir::command("FT")});
    queue_.push_back({Cmd::kNoEcho, flir::command("ED")});
    queue_.push_back({Cmd::kPanRes, flir::command("PR")});
    queue_.push_back({Cmd::kTiltRes, flir::command("TR")});
    on_timer(now);
  }

  void on_timer(SteadyTime now) override {
    if (handshake_expired(now)) return;
    pump(now);
  }

  std::optional<SteadyTime> deadline() const override {
    if (!in_flight() && !queue_.empty()) return SteadyTime{};
    return PolledSession::deadline();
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
    c.azimuth_resolution_rad = pan_res_arcsec_ * transforms::kRadPerArcsec;
    c.elevation_resolution_rad = tilt_res_arcsec_ * transforms::kRadPerArcsec;
    // "PP " out, "* -1234\r\n" back: about 11 characters a reply.
    c.nominal_rate_hz = nominal_rate_hz(11 * timing_.character_time + timing_.fixed_latency);
    return c;
  }

 private:
  bool ready() const { return pan_res_arcsec_ > 0.0 && tilt_res_arcsec_ > 0.0; }

  /// \brief If the query in flight expired by \p now and was part of the handshake, starts the
  /// handshake again (there is no usable one) and returns true.
  bool handshake_expired(SteadyTime now) {
    const auto late = expired(now);
    if (!late) return false;
    const Cmd cmd = late->cmd;
    if (cmd != Cmd::kTerse && cmd != Cmd::kNoEcho && cmd != Cmd::kPanRes && cmd != Cmd::kTiltRes)
      return false;
    on_open(now);
    return true;
  }

  void pump(SteadyTime now) {
    if (in_flight()) return;
    if (queue_.empty() && ready()) {
      if (const auto axis = poll_due(now))
        queue_.push_back(*axis == Axis::kPan ? Pending{Cmd::kPanPos, flir::command("PP")}
                                             : Pending{Cmd::kTiltPos, flir::command("TP")});
    }
    if (queue_.empty()) return;
    const Pending next = queue_.front();
    queue_.pop_front();
    send(next, {reinterpret_cast<const std::uint8_t*>(next.text.data()), next.text.size()}, now);
  }

  void handle(const flir::Reply& r, SteadyTime rx) override {
    if (r.kind == flir::ReplyKind::kPanLimit || r.kind == flir::ReplyKind::kTiltLimit) {
      ++host_.counters().device_errors;
      host_.device_message(r.kind == flir::ReplyKind::kPanLimit ? "pan limit" : "tilt limit");
      return;
    }
    // A reply to nothing in flight, one read after its query's deadline or one that began before
    // the query in flight was sent answers an older query: order is lost, drop it.
    if (handshake_expired(rx)) return unsolicited();
    if (!answers_in_flight(rx, r.end_offset, r.length)) {
      unsolicited();
      pump(rx);
      return;
    }
    const auto p = answered();
    if (r.kind == flir::ReplyKind::kError) {
      ++host_.counters().device_errors;
      host_.device_message("'" + p->text + "': " + r.text);
      if (p->cmd == Cmd::kPanPos || p->cmd == Cmd::kTiltPos) ask_again();  // that axis's reading is still due
    } else {
      accept(p->cmd, r, rx);
    }
    pump(rx);
  }

  void accept(Cmd cmd, const flir::Reply& r, SteadyTime rx) {
    if (cmd == Cmd::kPanRes || cmd == Cmd::kTiltRes) {
      const auto v = flir::parse_number(r.text);
      if (!v || !(*v > 0.0) || *v > 3600.0) return reject();
      (cmd == Cmd::kPanRes ? pan_res_arcsec_ : tilt_res_arcsec_) = *v;
      return;
    }
    if (cmd != Cmd::kPanPos && cmd != Cmd::kTiltPos) return;
    const auto v = flir::parse_integer(r.text);
    if (!v) {
      ask_again();
      return reject();
    }
    const bool pan = cmd == Cmd::kPanPos;
    const double deg = static_cast<double>(*v) * (pan ? pan_res_arcsec_ : tilt_res_arcsec_) / 3600.0;
    if (std::abs(deg) > 360.0) {
      ask_again();
      return reject();
    }
    reading(pan ? Axis::kPan : Axis::kTilt, deg, rx, r.end_offset, r.length);
  }

  std::deque<Pending> queue_;
  double pan_res_arcsec_ = 0.0;
  double tilt_res_arcsec_ = 0.0;
};

}  // namespace

std::unique_ptr<Session> make_flir_session(const DriverConfig& config, SessionHost& host) {
  return std::make_unique<FlirSession>(config, host);
}

}  // namespace fieldtrack::drivers
