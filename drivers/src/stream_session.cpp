// The streaming conversation: the device pushes samples; each is stamped by mapping its device
// time through the clock tracker, which follows the lower envelope of the receive times.
#include <cmath>

#include "clock_tracker.hpp"
#include "parsed_session.hpp"
#include "stream_protocol.hpp"

namespace fieldtrack::drivers {
namespace {

constexpr auto kMaxDeviceTime =
    std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::nanoseconds::max());

class StreamSession final : public ParsedSession<stream::Parser> {
 public:
  StreamSession(const DriverConfig& config, SessionHost& host)
      : ParsedSession(config, host), tracker_(config.stream.window, config.stream.windows) {}

  void on_open(SteadyTime) override {
    parser_.reset();
    tracker_.reset();
    have_sequence_ = false;
  }

  void on_timer(SteadyTime) override {}
  std::optional<SteadyTime> deadline() const override { return std::nullopt; }

  CommandResult move_to(double azimuth_deg, double elevation_deg) override {
    if (std::abs(elevation_deg) > 90.0) return CommandResult::kOutOfRange;
    const auto bytes = stream::encode(
        stream::MoveMsg{stream::azimuth_from_deg(azimuth_deg), stream::elevation_from_deg(elevation_deg)});
    host_.send(bytes);
    return CommandResult::kAccepted;
  }

  CommandResult stop() override {
    host_.send(stream::encode(stream::StopMsg{}));
    return CommandResult::kAccepted;
  }

  Capabilities capabilities() const override {
    Capabilities c;
    c.azimuth_resolution_rad = c.elevation_resolution_rad = 2.0 * std::numbers::pi / 4294967296.0;
    // The device sets its own rate; this is what the line could carry.
    c.nominal_rate_hz =
        1.0 / std::chrono::duration<double>(static_cast<std::int64_t>(stream::kSampleFrameSize) *
                                            timing_.character_time)
                  .count();
    return c;
  }

  std::optional<ClockStatus> clock_status(SteadyTime now) const override {
    ClockStatus c;
    c.uncertainty = tracker_.uncertainty(now.time_since_epoch());
    c.drift_ppm = tracker_.drift() * 1e6;
    c.delayed_samples = tracker_.delayed();
    c.tracker_resets = tracker_.resets();
    return c;
  }

 private:
  void handle(const stream::Frame& frame, SteadyTime rx) override {
    const auto* m = std::get_if<stream::SampleMsg>(&frame.message);
    if (m == nullptr) return reject();  // a command frame has no business coming from the device
    if (have_sequence_ && m->sequence != last_sequence_ + 1) {
      const std::uint32_t gap = m->sequence - last_sequence_ - 1;
      if (gap < 1000000u) host_.counters().frames_lost += gap;
    }
    have_sequence_ = true;
    last_sequence_ = m->sequence;
    // Nanoseconds in 64 bits end at 2^63 ns (292 years of device time): a larger stamp, however
    // CRC-valid, is no time this device can have had, and would overflow on conversion.
    if (m->device_time_us > static_cast<std::uint64_t>(kMaxDeviceTime.count())) {
      ++host_.counters().bad_device_times;
      return discard();
    }
    const SteadyTime end = frame_end(rx, frame.end_offset);
    const SteadyTime observed = timing_.latched(end, frame.length);
    const std::chrono::microseconds device(static_cast<std::int64_t>(m->device_time_us));
    const auto host = tracker_.update(device, observed.time_since_epoch());
    RawSample s;
    s.azimuth_deg = stream::azimuth_to_deg(m->azimuth);
    s.elevation_deg = stream::elevation_to_deg(m->elevation);
    s.latched = SteadyTime(std::chrono::duration_cast<SteadyTime::duration>(host));
    s.received = end;
    s.device_time = device;
    s.sequence = m->sequence;
    s.status_bits = m->status;
    s.time_uncertainty = tracker_.uncertainty(observed.time_since_epoch());
    host_.deliver(s);
  }

  ClockTracker tracker_;
  bool have_sequence_ = false;
  std::uint32_t last_sequence_ = 0;
};

}  // namespace

std::unique_ptr<Session> make_stream_session(const DriverConfig& config, SessionHost& host) {
  return std::make_unique<StreamSession>(config, host);
}

}  // namespace fieldtrack::drivers
