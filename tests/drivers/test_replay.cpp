// Replay (gpsfake-style): a recorded device byte stream with leading garbage, split frames and bad
// checksums is played into the master side of a pty, answering the driver's queries in order; the
// driver decodes it through the real transport, and what it delivers is compared with a golden
// file produced by an independent model (tests/drivers/data/make_replays.py).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <fstream>
#include <sstream>

#include <ostream>

#include "pty_pair.hpp"
#include "rig.hpp"

namespace fieldtrack::drivers::test {
namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

std::vector<std::string> read_lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::vector<std::uint8_t> unescape(const std::string& s) {
  std::vector<std::uint8_t> out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '\\' || i + 1 == s.size()) {
      out.push_back(static_cast<std::uint8_t>(s[i]));
      continue;
    }
    const char c = s[++i];
    if (c == 'r')
      out.push_back('\r');
    else if (c == 'n')
      out.push_back('\n');
    else if (c == 'x' && i + 2 < s.size()) {
      out.push_back(static_cast<std::uint8_t>(std::stoi(s.substr(i + 1, 2), nullptr, 16)));
      i += 2;
    } else
      out.push_back(static_cast<std::uint8_t>(c));
  }
  return out;
}

// The fake device: plays the replay into the pty master, answering one host command per "wait".
class Player {
 public:
  Player(int master, Protocol protocol, std::vector<std::string> script, std::chrono::nanoseconds char_time)
      : master_(master), protocol_(protocol), script_(std::move(script)), char_time_(char_time) {}

  /// \brief Plays the whole script; false if the driver stopped asking (a wait timed out).
  bool play() {
    for (const std::string& line : script_) {
      if (line.empty() || line[0] == '#') continue;
      if (line == "wait") {
        if (!wait_command()) return false;
      } else if (line.rfind("pause ", 0) == 0) {
        std::this_thread::sleep_for(std::chrono::milliseconds(std::stoi(line.substr(6))));
      } else if (line.rfind("hex ", 0) == 0) {
        std::vector<std::uint8_t> bytes;
        std::istringstream in(line.substr(4));
        for (std::string h; in >> h;) bytes.push_back(static_cast<std::uint8_t>(std::stoi(h, nullptr, 16)));
        write_all(bytes);
      } else if (line.rfind("text ", 0) == 0) {
        write_all(unescape(line.substr(5)));
      }
    }
    return true;
  }

 private:
  // A command's last byte reaches a real device only its transmission time after the host wrote
  // it (the pty delivers it at once): the answer cannot begin before that, and the driver checks.
  bool wait_command() {
    for (;;) {
      if (protocol_ == Protocol::kPelcoD && pending_.size() >= 7) {
        pending_.erase(0, 7);
        std::this_thread::sleep_for(char_time_ * 7);
        return true;
      }
      if (protocol_ == Protocol::kFlirPtu) {
        const auto space = pending_.find(' ');
        if (space != std::string::npos) {
          pending_.erase(0, space + 1);
          std::this_thread::sleep_for(char_time_ * static_cast<std::int64_t>(space + 1));
          return true;
        }
      }
      pollfd p{master_, POLLIN, 0};
      if (::poll(&p, 1, 3000) <= 0) return false;
      char buf[256];
      const ssize_t n = ::read(master_, buf, sizeof buf);
      if (n <= 0) return false;
      pending_.append(buf, static_cast<std::size_t>(n));
    }
  }
  // Paced like a real line: the bytes take their transmission time before they are all there.
  void write_all(const std::vector<std::uint8_t>& bytes) {
    std::this_thread::sleep_for(char_time_ * static_cast<std::int64_t>(bytes.size()));
    std::size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n = ::write(master_, bytes.data() + done, bytes.size() - done);
      if (n > 0) done += static_cast<std::size_t>(n);
    }
  }

  int master_;
  Protocol protocol_;
  std::vector<std::string> script_;
  std::chrono::nanoseconds char_time_;
  std::string pending_;
};

std::string counters_line(const Counters& c) {
  std::ostringstream s;
  s << "counters frames_ok=" << c.frames_ok << " checksum_errors=" << c.checksum_errors
    << " framing_errors=" << c.framing_errors << " bytes_skipped=" << c.bytes_skipped
    << " samples=" << c.samples;
  return s.str();
}

struct ReplayCase {
  const char* name;
  Protocol protocol;
};
void PrintTo(const ReplayCase& c, std::ostream* os) {
  *os << c.name;
}

class Replay : public ::testing::TestWithParam<ReplayCase> {};

TEST_P(Replay, DecodesToGolden) {
  const ReplayCase rc = GetParam();
  const std::string dir = std::string(FIELDTRACK_SOURCE_DIR) + "/tests/drivers/data/";
  const auto script = read_lines(dir + rc.name + ".replay");
  const auto golden = read_lines(dir + rc.name + ".golden");
  ASSERT_GT(script.size(), 10u);
  ASSERT_GT(golden.size(), 10u);

  const PtyPair pty;

  DriverConfig config;
  config.protocol = rc.protocol;
  config.serial.device_path = pty.slave_path();
  config.serial.baud = rc.protocol == Protocol::kStream ? 921600 : 9600;
  config.reply_timeout = std::chrono::milliseconds(150);
  std::vector<Sample> samples;
  Counters counters;
  {
    DriverRig rig(config);
    ASSERT_TRUE(DriverRig::wait_until([&] { return rig.status().connected; }, 2s));
    Player player(pty.master(), rc.protocol, script, config.serial.character_time());
    ASSERT_TRUE(player.play()) << "the driver stopped querying";
    const std::size_t expected = golden.size() - 1;
    rig.wait_samples(expected, 3s);
    std::this_thread::sleep_for(100ms);  // nothing more may arrive
    samples = rig.samples();
    counters = rig.status().counters;
  }

  ASSERT_EQ(samples.size(), golden.size() - 1) << counters_line(counters);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const Sample& s = samples[i];
    std::istringstream g(golden[i]);
    const double az = s.angles.azimuth_rad * kDegPerRad;
    const double el = s.angles.elevation_rad * kDegPerRad;
    if (rc.protocol == Protocol::kStream) {
      std::uint32_t seq = 0;
      std::int64_t device_us = 0;
      double gaz = 0, gel = 0;
      int status = 0;
      g >> seq >> device_us >> gaz >> gel >> status;
      EXPECT_EQ(s.sequence.value_or(0), seq) << "line " << i + 1;
      EXPECT_EQ(s.device_time.value_or(std::chrono::microseconds(0)).count(), device_us) << "line " << i + 1;
      EXPECT_NEAR(az, gaz, 1e-8) << "line " << i + 1;
      EXPECT_NEAR(el, gel, 1e-8) << "line " << i + 1;
      EXPECT_EQ(s.status_bits, status) << "line " << i + 1;
    } else {
      double az_lo = 0, az_hi = 0, el_lo = 0, el_hi = 0;
      g >> az_lo >> az_hi >> el_lo >> el_hi;
      EXPECT_GE(az, az_lo - 1e-6) << "line " << i + 1;
      EXPECT_LE(az, az_hi + 1e-6) << "line " << i + 1;
      EXPECT_GE(el, el_lo - 1e-6) << "line " << i + 1;
      EXPECT_LE(el, el_hi + 1e-6) << "line " << i + 1;
    }
  }
  EXPECT_EQ(counters_line(counters), golden.back());
}

INSTANTIATE_TEST_SUITE_P(Drivers, Replay,
                         ::testing::Values(ReplayCase{"pelco_d", Protocol::kPelcoD},
                                           ReplayCase{"flir_ptu", Protocol::kFlirPtu},
                                           ReplayCase{"stream", Protocol::kStream}),
                         [](const auto& param_info) { return std::string(param_info.param.name); });

}  // namespace
}  // namespace fieldtrack::drivers::test
