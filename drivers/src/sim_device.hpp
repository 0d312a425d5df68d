// The device side of one protocol in the simulator, behind one small interface: what a turntable
// speaking that protocol does with the bytes the host sends, which replies or frames it owes and
// when their encoders latch, how each is encoded, and what line noise and a corrupted byte look
// like in that protocol. The simulator core (simulator.cpp) owns everything else: the thread, the
// pty, the motion and clock (sim_motion.hpp), the fault injection (sim_faults.hpp) and the pacing of
// writes to the baud (sim_line.hpp). A new protocol's device is one file implementing Device, and
// one row in protocols.cpp.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "fieldtrack/drivers/host_clock.hpp"
#include "fieldtrack/drivers/simulator.hpp"
#include "sim_motion.hpp"

namespace fieldtrack::drivers::sim {

/// \brief A reply or frame the device owes, its encoders latched at \p latch. \p kind and \p text
/// mean what the device that queued it says they do.
struct Job {
  SteadyTime latch;
  int kind = 0;
  std::string text;
};

/// \brief One encoded reply or frame, ready for the fault injector and the line.
struct DeviceFrame {
  std::vector<std::uint8_t> bytes;
  /// Where a corrupted byte may go, [begin, end): bytes whose change the protocol's check catches
  /// (checksummed bytes and the checksum), or a number's digits.
  std::size_t covered_begin = 0;
  std::size_t covered_end = 0;
  /// false for the replies of a line protocol's control commands, which faults leave alone.
  bool faultable = true;
  /// The frame's sequence number, for Simulator::latch_time().
  std::optional<std::uint32_t> sequence;
};

/// \brief What a device may do to the simulated head and the line (implemented by the core).
class DeviceHost {
 public:
  virtual void owe(Job job) = 0;
  /// \brief Bytes on the line at once, untouched by faults (a terminal's echo).
  virtual void echo(std::span<const std::uint8_t> bytes, SteadyTime now) = 0;
  /// \brief Counts one well-formed command from the host.
  virtual void command() = 0;
  /// \brief A move in the device's own degrees (counted); nullopt keeps that axis's target.
  virtual void move(std::optional<double> azimuth_deg, std::optional<double> elevation_deg) = 0;
  virtual void halt() = 0;
  virtual Reading read_encoders(SteadyTime t) = 0;
  virtual bool moving() const = 0;
  virtual std::uint64_t device_time_us(SteadyTime t) const = 0;

 protected:
  ~DeviceHost() = default;
};

class Device {
 public:
  virtual ~Device() = default;
  /// \brief The factory state, at start and after every replug.
  virtual void power_on(SteadyTime now) = 0;
  /// \brief Host bytes read at \p now; on a real line the last of them arrives at \p arrival.
  virtual void on_host_bytes(std::span<const std::uint8_t> bytes, SteadyTime now, SteadyTime arrival) = 0;
  /// \brief A device that sends on its own clock owes what is due by \p now.
  virtual void tick(SteadyTime /*now*/) {}
  /// \brief When tick() next has something to do; nullopt for a device that only answers.
  virtual std::optional<SteadyTime> next_tick() const { return std::nullopt; }
  virtual DeviceFrame encode(const Job& job) = 0;
  /// \brief A second controller's query and the head's answer to it, as both appear on a shared
  /// bus, the answer's encoders read at \p latch and reported 40 degrees off; nullopt for a
  /// protocol without a bus.
  virtual std::optional<DeviceFrame> second_controller(SteadyTime /*latch*/) { return std::nullopt; }
  /// \brief One byte of line noise that cannot start a frame.
  virtual std::uint8_t garbage_byte(std::mt19937_64& rng) const = 0;
  /// \brief \p byte altered so that the frame it is in fails the protocol's check.
  virtual std::uint8_t corrupted(std::uint8_t byte, std::mt19937_64& rng) const = 0;
};

/// \brief A device of a binary protocol: line noise and a corrupted byte are anything but its sync
/// byte, so that neither can start a frame of its own.
class BinaryDevice : public Device {
 public:
  explicit BinaryDevice(std::uint8_t sync) : sync_(sync) {}

  std::uint8_t garbage_byte(std::mt19937_64& rng) const final {
    std::uint8_t b = 0;
    do b = static_cast<std::uint8_t>(std::uniform_int_distribution<int>(0, 255)(rng));
    while (b == sync_);
    return b;
  }
  std::uint8_t corrupted(std::uint8_t byte, std::mt19937_64& rng) const final {
    std::uint8_t b = 0;
    do b = static_cast<std::uint8_t>(byte ^ std::uniform_int_distribution<int>(1, 255)(rng));
    while (b == sync_);
    return b;
  }

 private:
  std::uint8_t sync_;
};

std::unique_ptr<Device> make_pelco_device(const SimulatorConfig& config, DeviceHost& host);
std::unique_ptr<Device> make_flir_device(const SimulatorConfig& config, DeviceHost& host);
std::unique_ptr<Device> make_stream_device(const SimulatorConfig& config, DeviceHost& host);

}  // namespace fieldtrack::drivers::sim
