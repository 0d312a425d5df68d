// Drives one protocol session (drivers/src/session.hpp) the way the driver core does, from one fuzz
// input: the input is a sequence of records, each a header byte and up to 31 bytes the device
// sends. The header's low 5 bits are the record's length; its high 3 bits pick a pause before it
// (0: none, 1: none and the read returns at once, as after a read that returned late, 2: none,
// 3: 1 ms, 4: 10 ms, 5: 100 ms, 6: 300 ms, 7: 3 s), during which the session's timers fire. The
// bytes otherwise arrive at the line's speed, and each record is one read.
//
// The host records what the session sends and delivers, and after every read the harness checks
// what holds for any protocol: the parser's counters only grow, a sample is no more than the frames
// that decoded, and every sample is finite and latched no later than its last byte arrived, which
// is no later than the read that returned it.
#pragma once

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "fuzz_check.hpp"
#include "session.hpp"

namespace fieldtrack::fuzz {

using namespace std::chrono_literals;
using drivers::SteadyTime;

class RecordingHost final : public drivers::SessionHost {
 public:
  void send(std::span<const std::uint8_t> bytes) override { sent.emplace_back(bytes.begin(), bytes.end()); }
  void deliver(const drivers::RawSample& sample) override { samples.push_back(sample); }
  drivers::Counters& counters() override { return counters_; }
  void device_message(const std::string& text) override { messages.push_back(text); }

  std::vector<std::vector<std::uint8_t>> sent;
  std::vector<drivers::RawSample> samples;
  std::vector<std::string> messages;
  drivers::Counters counters_;
};

struct Record {
  std::chrono::nanoseconds pause{0};
  bool at_once = false;  // the read returns when the previous one did: that one was late
  std::span<const std::uint8_t> bytes;
};

inline std::vector<Record> records_of(std::span<const std::uint8_t> input) {
  static constexpr std::array<std::chrono::nanoseconds, 8> kPauses = {0ms,  0ms,   0ms,   1ms,
                                                                      10ms, 100ms, 300ms, 3s};
  std::vector<Record> records;
  for (std::size_t at = 0; at < input.size();) {
    const std::uint8_t header = input[at++];
    const std::size_t n = std::min<std::size_t>(header & 0x1fu, input.size() - at);
    records.push_back({kPauses[header >> 5], header >> 5 == 1, input.subspan(at, n)});
    at += n;
  }
  return records;
}

/// \brief Every device byte of \p input's records, in order (what a bare parser would see).
inline std::vector<std::uint8_t> device_bytes(std::span<const std::uint8_t> input) {
  std::vector<std::uint8_t> out;
  for (const auto& r : records_of(input)) out.insert(out.end(), r.bytes.begin(), r.bytes.end());
  return out;
}

/// How far a stamped sample's latch time may lie after its arrival: the clock tracker maps device
/// time through doubles, whose rounding at nanoseconds of host time is far below this.
inline constexpr std::chrono::nanoseconds kMappingRounding = 1us;

class SessionHarness {
 public:
  explicit SessionHarness(drivers::DriverConfig config) : config_(std::move(config)) {}

  template <class Make>
  void run(std::span<const std::uint8_t> input, Make&& make) {
    session_ = make(config_, host_);
    session_->on_open(now_);
    fire_timers();
    for (const Record& r : records_of(input)) {
      now_ += r.pause;
      fire_timers();
      if (!r.at_once) now_ += config_.serial.character_time() * static_cast<std::int64_t>(r.bytes.size());
      const std::size_t delivered = host_.samples.size();
      session_->on_bytes(r.bytes, now_);
      check_after_read(delivered);
    }
    // The line reopens: a fresh conversation on the same session.
    session_->on_open(now_);
    check_stats_grew();
  }

  drivers::Session& session() { return *session_; }
  RecordingHost& host() { return host_; }
  const drivers::DriverConfig& config() const { return config_; }
  SteadyTime now() const { return now_; }

 private:
  void fire_timers() {
    // A deadline in the past fires at once; a session that keeps asking is bounded here.
    for (int i = 0; i < 64; ++i) {
      const auto deadline = session_->deadline();
      if (!deadline || *deadline > now_) return;
      session_->on_timer(now_);
    }
  }

  void check_after_read(std::size_t delivered_before) {
    check_stats_grew();
    const drivers::ParseStats stats = session_->parse_stats();
    FUZZ_CHECK(host_.samples.size() <= stats.frames_ok);
    for (std::size_t i = delivered_before; i < host_.samples.size(); ++i) {
      const drivers::RawSample& s = host_.samples[i];
      FUZZ_CHECK(std::isfinite(s.azimuth_deg) && std::isfinite(s.elevation_deg));
      FUZZ_CHECK(s.received <= now_);
      FUZZ_CHECK(s.latched <= s.received + kMappingRounding);
    }
  }

  void check_stats_grew() {
    const drivers::ParseStats s = session_->parse_stats();
    FUZZ_CHECK(s.frames_ok >= last_.frames_ok && s.checksum_errors >= last_.checksum_errors &&
               s.framing_errors >= last_.framing_errors && s.bytes_skipped >= last_.bytes_skipped);
    last_ = s;
  }

  drivers::DriverConfig config_;
  RecordingHost host_;
  std::unique_ptr<drivers::Session> session_;
  SteadyTime now_{std::chrono::hours(1)};
  drivers::ParseStats last_;
};

}  // namespace fieldtrack::fuzz
