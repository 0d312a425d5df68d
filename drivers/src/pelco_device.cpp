// A Pelco-D head as the simulator plays it: it answers pan and tilt queries addressed to it, one
// reply per query latched when the query's last byte arrives, and obeys absolute moves and stop.
#include "pelco_d.hpp"
#include "sim_device.hpp"

namespace fieldtrack::drivers::sim {
namespace {

enum Kind { kPan, kTilt };

class PelcoDevice final : public BinaryDevice {
 public:
  PelcoDevice(const SimulatorConfig& config, DeviceHost& host)
      : BinaryDevice(pelco::kSync), config_(config), host_(host) {}

  void power_on(SteadyTime) override {}

  void on_host_bytes(std::span<const std::uint8_t> bytes, SteadyTime, SteadyTime arrival) override {
    parser_.push(bytes);
    while (auto f = parser_.next()) handle(*f, arrival);
  }

  std::optional<DeviceFrame> second_controller(SteadyTime latch) override {
    const Reading r = host_.read_encoders(latch);
    const auto query = pelco::query_pan(config_.pelco.address);
    const auto reply = pelco::encode(config_.pelco.address, 0, pelco::kReplyPan,
                                     pelco::pan_to_centideg(r.azimuth_deg + 40.0));
    DeviceFrame out;
    out.bytes.assign(query.begin(), query.end());
    out.bytes.insert(out.bytes.end(), reply.begin(), reply.end());
    out.faultable = false;
    return out;
  }

  DeviceFrame encode(const Job& job) override {
    const Reading r = host_.read_encoders(job.latch);
    const bool pan = job.kind == kPan;
    const auto word = pan ? pelco::pan_to_centideg(r.azimuth_deg) : pelco::tilt_to_centideg(r.elevation_deg);
    const auto b = pelco::encode(config_.pelco.address, 0, pan ? pelco::kReplyPan : pelco::kReplyTilt, word);
    DeviceFrame out;
    out.bytes.assign(b.begin(), b.end());
    out.covered_begin = 1;  // all but the sync byte: a flip there fails the sum
    out.covered_end = pelco::kFrameSize;
    return out;
  }

 private:
  void handle(const pelco::Frame& f, SteadyTime arrival) {
    if (f.address != config_.pelco.address || f.cmd1 != 0) return;
    host_.command();
    switch (f.cmd2) {
      case pelco::kQueryPan:
        host_.owe({arrival, kPan, {}});
        break;
      case pelco::kQueryTilt:
        host_.owe({arrival, kTilt, {}});
        break;
      case pelco::kSetPan:
        host_.move(pelco::pan_from_centideg(f.data()), std::nullopt);
        break;
      case pelco::kSetTilt:
        if (const auto el = pelco::tilt_from_centideg(f.data(), config_.pelco.max_down_deg))
          host_.move(std::nullopt, *el);
        break;
      case 0x00:
        host_.halt();
        break;
      default:
        break;
    }
  }

  const SimulatorConfig& config_;
  DeviceHost& host_;
  pelco::Parser parser_;
};

}  // namespace

std::unique_ptr<Device> make_pelco_device(const SimulatorConfig& config, DeviceHost& host) {
  return std::make_unique<PelcoDevice>(config, host);
}

}  // namespace fieldtrack::drivers::sim
