// The Pelco-D conversation: poll pan and tilt alternately, one query in flight, as fast as the
// line allows (or at the configured poll period), and pair the replies into samples.
#include <utility>

#include "fieldtrack/transforms/angles.hpp"
#include "pelco_d.hpp"
#include "polled_session.hpp"

namespace fieldtrack::drivers {
namespace {

using Axis = PolledPairing::Axis;

class PelcoSession final : public PolledSession<pelco::Parser, Axis> {
 public:
  PelcoSession(const DriverConfig& config, SessionHost& host) : PolledSession(config, host) {}

  void on_open(SteadyTime now) override {
    restart(now);
    foreign_query_seen_ = false;
    poll_pan_next();
    on_timer(now);
  }

  void on_timer(SteadyTime now) override {
    expired(now);
    if (!in_flight()) send_poll(now);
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
    c.azimuth_resolution_rad = c.elevation_resolution_rad = 0.01 * transforms::kRadPerDeg;
    c.nominal_rate_hz = nominal_rate_hz(
        2 * static_cast<std::int64_t>(pelco::kFrameSize) * timing_.character_time + timing_.fixed_latency);
    return c;
  }

 private:
  void send_poll(SteadyTime now) {
    const auto axis = poll_due(now);
    if (!axis) return;
    const std::uint8_t a = config_.pelco.address;
    send(*axis, *axis == Axis::kPan ? pelco::query_pan(a) : pelco::query_tilt(a), now);
  }

  // Only the reply to the query in flight is a reading. Anything else well-formed (another
  // head's reply, a second controller's traffic, a reply after its query timed out) is
  // unsolicited. A query on the line is a second controller's (this driver's own are not echoed
  // back by an RS-485 adapter), and the reply after it is its answer, not ours. A reply to the
  // query in flight whose value is garbled is a framing error; the next query then goes out at
  // once, as it does after a reply that failed its checksum.
  void handle(const pelco::Frame& f, SteadyTime rx) override {
    const bool pan = f.cmd2 == pelco::kReplyPan;
    const bool position =
        f.address == config_.pelco.address && f.cmd1 == 0 && (pan || f.cmd2 == pelco::kReplyTilt);
    const bool foreign_query = f.cmd1 == 0 && (f.cmd2 == pelco::kQueryPan || f.cmd2 == pelco::kQueryTilt);
    const bool foreign_reply = std::exchange(foreign_query_seen_, foreign_query) && position;
    const Axis axis = pan ? Axis::kPan : Axis::kTilt;
    if (!position || foreign_reply || !answers_in_flight(rx, f.end_offset, pelco::kFrameSize) ||
        in_flight() != axis) {
      unsolicited();
      if (!in_flight()) send_poll(rx);
      return;
    }
    answered();
    const auto deg = f.data() >= 36000 ? std::nullopt
                     : pan             ? std::optional<double>(pelco::pan_from_centideg(f.data()))
                                       : pelco::tilt_from_centideg(f.data(), config_.pelco.max_down_deg);
    if (deg) {
      reading(axis, *deg, rx, f.end_offset, pelco::kFrameSize);
    } else {
      reject();
      ask_again();
    }
    send_poll(rx);
  }

  void corrupted(SteadyTime rx) override {
    if (!in_flight()) return;
    answered();  // its reply is lost: ask again now rather than at the deadline
    ask_again();
    send_poll(rx);
  }

  bool foreign_query_seen_ = false;  // the last frame was another controller's query
};

}  // namespace

std::unique_ptr<Session> make_pelco_session(const DriverConfig& config, SessionHost& host) {
  return std::make_unique<PelcoSession>(config, host);
}

}  // namespace fieldtrack::drivers
