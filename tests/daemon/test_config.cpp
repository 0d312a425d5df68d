// The daemon's config file: defaults, every key read into its struct, errors that name the key,
// and docs/config.md listing exactly the keys the parser accepts with the ranges validate() applies.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "config.hpp"

namespace fieldtrack::daemon {
namespace {

using namespace std::chrono_literals;

constexpr const char* kMinimal = R"({"device": {"serial": {"device_path": "/dev/turntable"}}})";

TEST(Config, MinimalFileTakesTheDefaults) {
  const DaemonConfig c = parse_config(kMinimal);
  EXPECT_EQ(c.device.serial.device_path, "/dev/turntable");
  EXPECT_EQ(c.device.protocol, drivers::Protocol::kStream);
  EXPECT_EQ(c.pose.address, "127.0.0.1");
  EXPECT_EQ(c.pose.port, 47800);
  EXPECT_EQ(c.publish.port, 47801);
  EXPECT_EQ(c.publish.watch.lease, 30s);
  EXPECT_EQ(c.live.limits.max_extrapolation, 20ms);
  EXPECT_EQ(c.state_dir, "/var/lib/fieldtrack");
  EXPECT_LT((c.live.T_E_C.rotation() - transforms::default_T_E_C().rotation()).norm(), 1e-15);
}

TEST(Config, ReadsEveryKindOfValue) {
  const DaemonConfig c = parse_config(R"({
    "device": {"protocol": "pelco-d", "serial": {"device_path": "/dev/ttyUSB0", "baud": 2400, "parity": "even",
               "stop_bits": 2, "flow_control": "hardware"},
               "azimuth": {"sign": -1, "zero_offset_deg": 12.5}, "poll_period_us": 30000,
               "reconnect": {"initial_delay_ms": 50, "max_delay_ms": 1500}, "pelco": {"address": 7, "pan_clockwise": false}},
    "pose": {"address": "::1", "port": 0},
    "publish": {"destinations": [{"address": "239.1.2.3", "port": 5000}, {"address": "127.0.0.1", "port": 5001}],
                "multicast_ttl": 3, "watch": {"lease_s": 2.5, "max_subscribers": 4}},
    "live": {"max_extrapolation_ms": 5, "max_gap_ms": 300, "history_samples": 1024},
    "camera": {"mount_rotation_wxyz": [0.7071067811865476, 0, 0, 0.7071067811865476], "lever_arm_m": [0, 0.1, 0.2]},
    "state_dir": "/tmp/ft-state",
    "log": {"level": "debug", "target": "console", "throttle_ms": 100}})");
  EXPECT_EQ(c.device.protocol, drivers::Protocol::kPelcoD);
  EXPECT_EQ(c.device.serial.baud, 2400u);
  EXPECT_EQ(c.device.serial.parity, drivers::Parity::kEven);
  EXPECT_EQ(c.device.serial.stop_bits, 2);
  EXPECT_EQ(c.device.serial.flow_control, drivers::FlowControl::kHardware);
  EXPECT_EQ(c.device.azimuth.sign, -1);
  EXPECT_DOUBLE_EQ(c.device.azimuth.zero_offset_deg, 12.5);
  EXPECT_EQ(c.device.poll_period, 30ms);
  EXPECT_EQ(c.device.reconnect.initial_delay, 50ms);
  EXPECT_EQ(c.device.pelco.address, 7);
  EXPECT_FALSE(c.device.pelco.pan_clockwise);
  EXPECT_EQ(c.pose.address, "::1");
  ASSERT_EQ(c.publish.destinations.size(), 2u);
  EXPECT_EQ(c.publish.destinations[0].address, "239.1.2.3");
  EXPECT_EQ(c.publish.destinations[1].port, 5001);
  EXPECT_EQ(c.publish.watch.lease, 2500ms);
  EXPECT_EQ(c.publish.watch.max_subscribers, 4u);
  EXPECT_EQ(c.live.limits.max_gap, 300ms);
  EXPECT_EQ(c.live.history_capacity, 1024u);
  // 90 deg about z_C after the default mount: x_C then points along y_C's default, -z_E.
  EXPECT_LT((c.live.T_E_C.rotate({1, 0, 0}) - Eigen::Vector3d(0, 0, -1)).norm(), 1e-12);
  EXPECT_LT((c.live.T_E_C.translation_m() - Eigen::Vector3d(0, 0.1, 0.2)).norm(), 1e-15);
  EXPECT_EQ(c.state_dir, "/tmp/ft-state");
  EXPECT_EQ(c.log.level, "debug");
  EXPECT_EQ(c.log.target, LogTarget::console);
}

TEST(Config, ReadsTheControlAndCalibrationSections) {
  const DaemonConfig c = parse_config(R"({"device": {"serial": {"device_path": "/dev/x"}},
    "control": {"socket_path": "/tmp/ft/control.sock", "allowed_uids": [1000, 1001], "allowed_gids": [20],
                "allowed_groups": ["root"], "max_clients": 4, "idle_timeout_s": 0},
    "calibration": {"stationary_time_ms": 500, "average_samples": 50, "sight_timeout_s": 5, "aim_sigma_arcsec": 10,
                    "model": "tilt", "stationary_tolerance_arcsec": 4.5, "sample_gap_timeout_ms": 300}})");
  EXPECT_EQ(c.control.socket_path, "/tmp/ft/control.sock");
  EXPECT_EQ(c.control.allowed_uids, (std::vector<uid_t>{1000, 1001}));
  // The group name is resolved when the config is read: root is gid 0 on every Linux system.
  EXPECT_EQ(c.control.allowed_gids, (std::vector<gid_t>{20, 0}));
  EXPECT_EQ(c.control.max_clients, 4);
  EXPECT_EQ(c.control.idle_timeout, 0s);
  EXPECT_EQ(c.calibration.stationary_time, 500ms);
  EXPECT_EQ(c.calibration.average_samples, 50);
  EXPECT_EQ(c.calibration.sight_timeout, 5s);
  EXPECT_DOUBLE_EQ(c.calibration.aim_sigma_arcsec, 10.0);
  EXPECT_DOUBLE_EQ(c.calibration.encoder_sigma_arcsec, 20.0);  // device.encoder_sigma_arcsec's default
  EXPECT_EQ(c.calibration.model, calib::Model::tilt);
  EXPECT_DOUBLE_EQ(c.calibration.stationary_tolerance_arcsec, 4.5);
  EXPECT_EQ(c.calibration.sample_gap_timeout, 300ms);

  const DaemonConfig defaults = parse_config(kMinimal);
  EXPECT_EQ(defaults.control.socket_path, "/run/fieldtrack/control.sock");
  EXPECT_TRUE(defaults.control.allowed_gids.empty());
  EXPECT_EQ(defaults.calibration.average_samples, 200);
  EXPECT_EQ(defaults.calibration.model, calib::Model::automatic);
}

struct BadConfig {
  const char* text;
  const char* message;  // the whole error, or its start
};

TEST(Config, TheEncoderSigmaIsTheDevicesAndReachesTheCalibrationSession) {
  const DaemonConfig c =
      parse_config(R"({"device": {"serial": {"device_path": "/dev/x"}, "encoder_sigma_arcsec": 3.5},
    "calibration": {"aim_sigma_arcsec": 0}})");
  EXPECT_DOUBLE_EQ(c.device.encoder_sigma_arcsec, 3.5);
  EXPECT_DOUBLE_EQ(c.calibration.encoder_sigma_arcsec, 3.5);
  EXPECT_DOUBLE_EQ(c.calibration.aim_sigma_arcsec, 0.0);
  const DaemonConfig defaults = parse_config(kMinimal);
  EXPECT_DOUBLE_EQ(defaults.device.encoder_sigma_arcsec, 20.0);
  EXPECT_DOUBLE_EQ(defaults.calibration.aim_sigma_arcsec, 15.0);
}

TEST(Config, ErrorsNameTheKeyAndTheValue) {
  const BadConfig cases[] = {
      {"{", "config: not valid JSON"},
      {"[]", "config: expected an object, got array"},
      {"{}", "config: device.serial.device_path: expected a path"},
      {R"({"device": {"serail": {}}})", "config: device.serail: unknown key"},
      {R"({"device": {"serial": {"device_path": "/dev/x"}}, "calibration": {"sigma_arcsec": 20}})",
       "config: calibration.sigma_arcsec: removed; set device.encoder_sigma_arcsec (1σ of one encoder "
       "reading, the old meaning) and calibration.aim_sigma_arcsec (1σ of centring a mark), docs/config.md"},
      {R"({"device": {"serial": {"device_path": "/dev/x"}, "encoder_sigma_arcsec": -1}})",
       "config: device.encoder_sigma_arcsec: expected 0..3600, got -1"},
      {R"({"device": {"serial": {"device_path": "/dev/x"}}, "calibration": {"aim_sigma_arcsec": 4000}})",
       "config: calibration.aim_sigma_arcsec: expected 0..3600, got 4000"},
      {R"({"device": {"serial": {"device_path": "/dev/x", "baud": 1234}}})",
       "config: device.serial.baud: expected one of"},
      {R"({"device": {"serial": {"device_path": "/dev/x", "baud": "fast"}}})",
       "config: device.serial.baud: expected an integer, got string"},
      {R"({"device": {"protocol": "visca", "serial": {"device_path": "/dev/x"}}})",
       R"(config: device.protocol: expected "pelco-d", "flir-ptu" or "stream", got "visca")"},
      {R"({"device": {"serial": {"device_path": "/dev/x"}, "azimuth": {"sign": 0}}})",
       "config: device.azimuth.sign: expected +1 or -1, got 0"},
      {R"({"device": {"serial": {"device_path": "/dev/x"}},
           "publish": {"destinations": [{"address": "127.0.0.1", "port": 5000}, {"address": "127.0.0.1", "port": 70000}]}})",
       "config: publish.destinations[1].port: expected 1..65535, got 70000"},
      {R"({"device": {"serial": {"device_path": "/dev/x"}}, "publish": {"watch": {"lease_s": -1}}})",
       "config: publish.watch.lease_s: expected 0.1..86400, got -1"},
      {R"({"device": {"serial": {"device_path": "/dev/x"}}, "camera": {"mount_rotation_wxyz": [1, 0, 0]}})",
       "config: camera.mount_rotation_wxyz: expected 4 numbers"},
      {R"({"device": {"serial": {"device_path": "/dev/x"}}, "state_dir": "relative/dir"})",
       "config: state_dir: expected an absolute path"},
      {R"({"device": {"serial": {"device_path": "/dev/x"}}, "log": {"level": "loud"}})",
       "config: log.level: expected one of \"trace\""},
      {R"({"device": {"serial": {"device_path": "/dev/x"}}, "pose": {"address": "not-an-ip"}})",
       "config: pose.address"},
      {R"({"device": {"serial": {"device_path": "/dev/x"}}, "control": {"max_clients": 0}})",
       "config: control.max_clients: expected 1..256, got 0"},
      {R"({"device": {"serial": {"device_path": "/dev/x"}}, "control": {"socket_path": "run/x.sock"}})",
       "config: control.socket_path: expected an absolute file path"},
      {R"({"device": {"serial": {"device_path": "/dev/x"}}, "control": {"allowed_groups": ["no-such-group-ft"]}})",
       "config: control.allowed_groups[0]: no such group \"no-such-group-ft\""},
      {R"({"device": {"serial": {"device_path": "/dev/x"}}, "calibration": {"model": "wobbly"}})",
       "config: calibration.model: expected one of \"level\", \"tilt\", \"auto\", got \"wobbly\""},
      {R"({"device": {"serial": {"device_path": "/dev/x"}}, "calibration": {"sight_timeout_s": 1}})",
       "config: calibration.sight_timeout_s: must exceed stationary_time_ms"},
      // The reader and validate() once disagreed on these two; validate() is now the only word.
      {R"({"device": {"serial": {"device_path": "/dev/x"}}, "publish": {"watch": {"max_subscribers": 0}}})",
       "config: publish.watch.max_subscribers: expected 1..1024, got 0"},
      {R"({"device": {"serial": {"device_path": "/dev/x"}}, "pose": {"max_datagram_bytes": 100}})",
       "config: pose.max_datagram_bytes: expected 256..65507, got 100"},
      {R"({"device": {"serial": {"device_path": "/dev/x"}, "pelco": {"address": 256}}})",
       "config: device.pelco.address: expected an integer in 0..255, got 256"},
      // One lost reply must not open a gap: at 9600 baud a poll cycle is 14 characters, 14.58 ms.
      {R"({"device": {"protocol": "pelco-d", "serial": {"device_path": "/dev/x"}, "reply_timeout_ms": 250}})",
       "config: device.reply_timeout_ms, device.poll_period_us and live.max_gap_ms: one lost reply would "
       "open a gap of 279.167 ms (max(device.reply_timeout_ms 250, device.poll_period_us 0) + 2 poll cycles "
       "of 14.5833 ms at 9600 baud), expected less than live.max_gap_ms 250"},
      {R"({"device": {"protocol": "flir-ptu", "serial": {"device_path": "/dev/x"}, "poll_period_us": 200000}})",
       "config: device.reply_timeout_ms, device.poll_period_us and live.max_gap_ms: one lost reply would "
       "open a gap of 600 ms"},
      {R"({"device": {"protocol": "pelco-d", "serial": {"device_path": "/dev/x", "baud": 2400}, "reply_timeout_ms": 50}})",
       "config: device.reply_timeout_ms: expected more than a query's round trip (58.3333 ms at 2400 baud "
       "with "
       "fixed_latency_us), got 50"},
  };
  for (const auto& c : cases) {
    try {
      parse_config(c.text);
      ADD_FAILURE() << "accepted: " << c.text;
    } catch (const ConfigError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(c.message, 0), 0u) << "got: " << e.what();
    }
  }
}

TEST(Config, TheDefaultsKeepOneLostReplyFromOpeningAGap) {
  // The slowest line with the default reply timeout and max_gap: 100 + 2 x 58.3 ms < 250 ms.
  for (const char* protocol : {"pelco-d", "flir-ptu"}) {
    const DaemonConfig c = parse_config(std::string(R"({"device": {"protocol": ")") + protocol +
                                        R"(", "serial": {"device_path": "/dev/x", "baud": 2400}}})");
    EXPECT_EQ(c.device.reply_timeout, 100ms);
    EXPECT_LT(c.device.gap_after_lost_reply(), c.live.limits.max_gap) << protocol;
  }
  // The rule is the polled heads': a stream never waits for a reply.
  EXPECT_NO_THROW(parse_config(
      R"({"device": {"serial": {"device_path": "/dev/x"}, "reply_timeout_ms": 250}, "live": {"max_gap_ms": 50}})"));
  // A raised max_gap admits a longer timeout.
  EXPECT_NO_THROW(parse_config(
      R"({"device": {"protocol": "pelco-d", "serial": {"device_path": "/dev/x"}, "reply_timeout_ms": 250},
          "live": {"max_gap_ms": 280}})"));
}

TEST(Config, LoadNamesTheFile) {
  try {
    load_config("/nonexistent/fieldtrackd.json");
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "config: cannot open /nonexistent/fieldtrackd.json");
  }
}

// One row of docs/config.md's tables: "| `key` | default | range | meaning |".
struct DocRow {
  std::string key;
  std::string range;
};

std::vector<DocRow> documented_rows() {
  std::ifstream docs(FIELDTRACK_SOURCE_DIR "/docs/config.md");
  EXPECT_TRUE(docs);
  std::vector<DocRow> rows;
  // No <regex>: GCC 12 warns inside it under the sanitizers.
  for (std::string line; std::getline(docs, line);) {
    if (line.rfind("| `", 0) != 0) continue;
    const auto key_end = line.find("` |", 3);
    if (key_end == std::string::npos) continue;
    const auto default_end = line.find(" | ", key_end + 3);
    const auto range_end = default_end == std::string::npos ? default_end : line.find(" |", default_end + 3);
    std::string range =
        range_end == std::string::npos ? "" : line.substr(default_end + 3, range_end - default_end - 3);
    rows.push_back({line.substr(3, key_end - 3), range});
  }
  return rows;
}

TEST(ConfigDocs, ListExactlyTheKeysTheParserAccepts) {
  std::set<std::string> documented;
  for (const DocRow& row : documented_rows()) documented.insert(row.key);
  const auto keys = config_keys();
  const std::set<std::string> accepted(keys.begin(), keys.end());
  for (const auto& k : accepted) EXPECT_TRUE(documented.count(k)) << "not in docs/config.md: " << k;
  for (const auto& k : documented) EXPECT_TRUE(accepted.count(k)) << "documented but not accepted: " << k;
  EXPECT_GT(accepted.size(), 40u);
}

// A bound as written in the docs: its value, and one unit of its last digit ("0.1" -> 0.1, "60000" -> 1).
struct Bound {
  double value = 0.0;
  double step = 1.0;
  int decimals = 0;
};

std::optional<Bound> parse_bound(const std::string& text) {
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  if (used != text.size()) return std::nullopt;
  const auto dot = text.find('.');
  const int decimals = dot == std::string::npos ? 0 : static_cast<int>(text.size() - dot - 1);
  return Bound{value, std::pow(10.0, -decimals), decimals};
}

// The numbers are written as the docs write them: an integer key gets a JSON integer.
nlohmann::json number(double value, int decimals) {
  if (decimals == 0) return static_cast<std::int64_t>(std::llround(value));
  return value;
}

// A config with \p key set to \p value. The keys other rules depend on sit where those rules do
// not bind (max_delay_ms >= initial_delay_ms, replies_per_s >= replies_per_source_per_s,
// sight_timeout_s > stationary_time_ms), so that each range is tested on its own.
std::string config_with(const std::string& key, const nlohmann::json& value) {
  nlohmann::json config = nlohmann::json::parse(R"({
    "device": {"serial": {"device_path": "/dev/turntable"},
               "reconnect": {"initial_delay_ms": 1, "max_delay_ms": 60000}},
    "publish": {"watch": {"replies_per_source_per_s": 1, "replies_per_s": 100000}},
    "calibration": {"stationary_time_ms": 100, "sight_timeout_s": 3600}})");
  nlohmann::json* at = &config;
  for (std::size_t begin = 0;;) {
    const auto dot = key.find('.', begin);
    at = &(*at)[key.substr(begin, dot == std::string::npos ? std::string::npos : dot - begin)];
    if (dot == std::string::npos) break;
    begin = dot + 1;
  }
  *at = value;
  return config.dump();
}

std::optional<std::string> refusal(const std::string& text) {
  try {
    parse_config(text);
    return std::nullopt;
  } catch (const ConfigError& e) {
    return e.what();
  }
}

// Every documented range "LO..HI" or "> LO and <= HI" is the one validate() applies: the bounds are
// accepted, one step past them is refused with a message quoting the documented range. A value the
// field's C++ type cannot hold (256 for the 8-bit Pelco address) is refused by the reader instead.
TEST(ConfigDocs, RangesAreTheOnesValidateApplies) {
  int checked = 0;
  for (const DocRow& row : documented_rows()) {
    if (row.key.find("[]") != std::string::npos) continue;  // array elements: ErrorsNameTheKey covers one
    std::optional<Bound> lo, hi;
    bool lo_open = false;
    if (const auto dots = row.range.find(".."); dots != std::string::npos) {
      lo = parse_bound(row.range.substr(0, dots));
      hi = parse_bound(row.range.substr(dots + 2));
    } else if (row.range.rfind("> ", 0) == 0) {
      const auto sep = row.range.find(" and <= ");
      if (sep == std::string::npos) continue;
      lo = parse_bound(row.range.substr(2, sep - 2));
      hi = parse_bound(row.range.substr(sep + 8));
      lo_open = true;
    }
    if (!lo || !hi) continue;
    ++checked;
    const std::string refused_prefix = "config: " + row.key + ": expected " + row.range + ", got ";
    const std::string type_prefix = "config: " + row.key + ": expected an integer in ";
    const auto expect_accepted = [&](double value, int decimals) {
      const auto error = refusal(config_with(row.key, number(value, decimals)));
      EXPECT_FALSE(error) << row.key << " = " << value << " (docs: " << row.range << "): " << *error;
    };
    const auto expect_refused = [&](double value, int decimals) {
      const auto error = refusal(config_with(row.key, number(value, decimals)));
      ASSERT_TRUE(error) << row.key << " = " << value << " accepted, docs say " << row.range;
      EXPECT_TRUE(error->rfind(refused_prefix, 0) == 0 || error->rfind(type_prefix, 0) == 0)
          << row.key << " = " << value << ": " << *error;
    };
    if (lo_open) {
      expect_refused(lo->value, lo->decimals);
      expect_accepted(lo->value + lo->step, lo->decimals);
    } else {
      expect_accepted(lo->value, lo->decimals);
      expect_refused(lo->value - lo->step, lo->decimals);
    }
    expect_accepted(hi->value, hi->decimals);
    expect_refused(hi->value + hi->step, hi->decimals);
  }
  EXPECT_GE(checked, 40);
}

}  // namespace
}  // namespace fieldtrack::daemon
