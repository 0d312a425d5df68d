// Bad input and faults: malformed and oversize POSEs and control requests are refused and counted
// without disturbing the stream, and what they hold reaches the log only escaped; WATCH subscriptions through
// the daemon's track port, with spoofed requests earning only the small CHALLENGE; the device unplugged and
// replugged under load.
#include <atomic>
#include <filesystem>
#include <functional>
#include <set>

#include "fixture.hpp"

namespace fieldtrack::integration {
namespace {

std::string valid_pose(std::uint64_t seq) {
  return pose_datagram("A1", seq, to_ns(drivers::host_now()), {0.0, 0.0, 100.0});
}

TEST_F(FieldtrackdTest, MalformedPosesAndControlRequestsAreCountedAndTheStreamGoesOn) {
  start_simulator(20.0);
  start_daemon();
  const std::vector<std::string> bad = {
      "not json at all",
      "[1, 2, 3]",
      R"({"class":"TRACK","target":"A1","seq":1,"t_ns":1,"position_m":[0,0,0]})",
      R"({"class":"POSE","target":"A1","seq":1,"t_ns":1})",
      R"({"class":"POSE","target":"A1","seq":1,"t_ns":1,"position_m":[0,1e999,0]})",
      R"({"class":"POSE","target":"A1","seq":"one","t_ns":1,"position_m":[0,0,0]})",
      std::string(9000, 'x'),
  };
  std::uint64_t seq = 0;
  for (const auto& b : bad) {
    sender_.send_to(pose_port_, valid_pose(++seq));
    sender_.send_to(pose_port_, b);
  }
  sender_.send_to(pose_port_, valid_pose(++seq));
  const auto tracks = receiver_->drain();
  ASSERT_EQ(tracks.size(), seq) << "every good POSE gives exactly one TRACK";
  for (std::size_t i = 0; i < tracks.size(); ++i) {
    EXPECT_EQ(tracks[i]["source_seq"].get<std::uint64_t>(), i + 1);
    EXPECT_EQ(tracks[i]["seq"].get<std::uint64_t>(), i + 1) << "no gap in the daemon's own numbering";
  }

  // The control socket: a too-deep request, an unknown command and bad arguments are answered and
  // the connection goes on; an oversize line is answered too_large and that connection is closed.
  std::string deep = R"({"id":1,"cmd":"status","args":{"a":)";
  for (int i = 0; i < 40; ++i) deep += "[";
  for (int i = 0; i < 40; ++i) deep += "]";
  deep += "}}";
  control_->send_line(deep);
  EXPECT_EQ(Json::parse(*control_->read_line())["error"]["code"], "bad_request");
  control_->send_line("{not json");
  EXPECT_EQ(Json::parse(*control_->read_line())["error"]["code"], "bad_request");
  EXPECT_EQ(control_->request("calib.dance")["error"]["code"], "unknown_command");
  const Json missing = control_->request("calib.start", {{"points", {{{"id", "P1"}, {"x", 0}, {"y", 1}}}}});
  EXPECT_EQ(missing["error"]["code"], "bad_args");
  EXPECT_EQ(missing["error"]["message"], "args.points[0].z: missing");
  {
    ControlClient big(socket_path());
    big.send_line(R"({"id":2,"cmd":"status","args":{"pad":")" + std::string(70000, 'p') + "\"}}");
    EXPECT_EQ(Json::parse(*big.read_line())["error"]["code"], "too_large");
    EXPECT_FALSE(big.read_line(2s).has_value()) << "closed after too_large";
  }

  const Json status = control_->result("status");
  const Json& dropped = status["pose"]["dropped"];
  EXPECT_EQ(dropped["not_json"], 1);
  EXPECT_EQ(dropped["not_object"], 1);
  EXPECT_EQ(dropped["wrong_class"], 1);
  EXPECT_EQ(dropped["missing_field"], 1);
  EXPECT_EQ(dropped["non_finite"], 1);
  EXPECT_EQ(dropped["wrong_type"], 1);
  EXPECT_EQ(dropped["oversize"], 1);
  EXPECT_EQ(status["pose"]["accepted"], seq);
  const Json& errors = status["control"]["errors"];
  EXPECT_EQ(errors["bad_request"], 2);
  EXPECT_EQ(errors["unknown_command"], 1);
  EXPECT_EQ(errors["bad_args"], 1);
  EXPECT_EQ(errors["too_large"], 1);

  // And the stream is as it was.
  sender_.send_to(pose_port_, valid_pose(++seq));
  const auto more = receiver_->drain();
  ASSERT_EQ(more.size(), 1u);
  EXPECT_EQ(more[0]["seq"].get<std::uint64_t>(), seq);
  stop_daemon();
}

// docs/protocol.md §9 documents each command under a heading "### 9.n `cmd`[, `cmd`]"; the daemon
// names the commands it has in its unknown_command answer. The two sets must be the same.
TEST_F(FieldtrackdTest, ProtocolDocsDocumentExactlyTheCommandsTheDaemonHas) {
  start_simulator(20.0);
  start_daemon();
  const std::string message = control_->request("no.such.command")["error"]["message"];
  const std::string marker = "(known: ";
  const auto begin = message.find(marker);
  ASSERT_NE(begin, std::string::npos) << message;
  std::set<std::string> served;
  std::stringstream list(message.substr(begin + marker.size(), message.size() - begin - marker.size() - 1));
  for (std::string name; std::getline(list, name, ',');)
    served.insert(name.substr(name.find_first_not_of(' ')));

  std::ifstream docs(FIELDTRACK_SOURCE_DIR "/docs/protocol.md");
  ASSERT_TRUE(docs);
  std::set<std::string> documented;
  for (std::string line; std::getline(docs, line);) {
    if (line.rfind("### 9.", 0) != 0) continue;
    for (auto open = line.find('`'); open != std::string::npos; open = line.find('`', open + 1)) {
      const auto close = line.find('`', open + 1);
      documented.insert(line.substr(open + 1, close - open - 1));
      open = close;
    }
  }
  EXPECT_EQ(served, documented);
  EXPECT_GE(served.size(), 9u);
  stop_daemon();
}

// docs/drivers.md lists the driver's counters in a table under "### Counters"; status.device.counters
// must carry exactly those, so a counter the driver keeps (writes_dropped among them) is reported.
TEST_F(FieldtrackdTest, StatusReportsEveryDriverCounterTheDocsList) {
  start_simulator(20.0);
  start_daemon();
  const Json counters = control_->result("status")["device"]["counters"];
  std::set<std::string> reported;
  for (const auto& [name, value] : counters.items()) {
    EXPECT_TRUE(value.is_number_unsigned()) << name;
    reported.insert(name);
  }

  std::ifstream docs(FIELDTRACK_SOURCE_DIR "/docs/drivers.md");
  ASSERT_TRUE(docs);
  std::set<std::string> documented;
  bool in_table = false;
  for (std::string line; std::getline(docs, line);) {
    if (line.rfind("### ", 0) == 0) in_table = line.rfind("### Counters", 0) == 0;
    if (!in_table || line.rfind("| `", 0) != 0) continue;
    const std::string names = line.substr(1, line.find('|', 1) - 1);  // the first cell
    for (auto open = names.find('`'); open != std::string::npos; open = names.find('`', open + 1)) {
      const auto close = names.find('`', open + 1);
      documented.insert(names.substr(open + 1, close - open - 1));
      open = close;
    }
  }
  EXPECT_EQ(reported, documented);
  EXPECT_TRUE(reported.contains("writes_dropped"));
  EXPECT_EQ(counters["writes_dropped"].get<std::uint64_t>(), 0u) << "a healthy line drops no command";
  stop_daemon();
}

TEST_F(FieldtrackdTest, WatchSubscribersGetTracksAfterTheHandshakeAndSpoofersOnlyAChallenge) {
  start_simulator(20.0);
  start_daemon({{"publish", {{"watch", {{"lease_s", 1.0}, {"max_subscribers", 1}}}}}});
  UdpSocket subscriber;
  const std::string watch = R"({"class":"WATCH","enable":true})";
  subscriber.send_to(track_port_, watch);
  const Json challenge = Json::parse(*subscriber.receive(2s));
  ASSERT_EQ(challenge["class"], "CHALLENGE");
  EXPECT_LE(challenge.dump().size(), 3 * watch.size()) << "amplification bounded";
  const std::string cookie = challenge["cookie"];

  // A spoofer replaying the cookie from another port gets a fresh challenge, never tracks.
  UdpSocket spoofer;
  const std::string with_cookie = Json{{"class", "WATCH"}, {"enable", true}, {"cookie", cookie}}.dump();
  spoofer.send_to(track_port_, with_cookie);
  const auto spoof_reply = spoofer.receive(1s);
  ASSERT_TRUE(spoof_reply.has_value());
  EXPECT_EQ(Json::parse(*spoof_reply)["class"], "CHALLENGE");

  subscriber.send_to(track_port_, with_cookie);
  EXPECT_EQ(Json::parse(*subscriber.receive(2s))["class"], "VERSION");
  sender_.send_to(pose_port_, valid_pose(1));
  sender_.send_to(pose_port_, valid_pose(2));
  auto got = subscriber.drain();
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0]["seq"], 1);
  EXPECT_EQ(got[1]["seq"], 2);
  EXPECT_FALSE(spoofer.receive(200ms).has_value()) << "the spoofer saw no track";

  // The cap: one subscriber; a second one completing its handshake is refused.
  UdpSocket second;
  second.send_to(track_port_, watch);
  const std::string second_cookie = Json::parse(*second.receive(2s))["cookie"];
  second.send_to(track_port_, Json{{"class", "WATCH"}, {"enable", true}, {"cookie", second_cookie}}.dump());
  EXPECT_EQ(Json::parse(*second.receive(2s))["class"], "ERROR");

  // The lease runs out without renewal.
  std::this_thread::sleep_for(1300ms);
  sender_.send_to(pose_port_, valid_pose(3));
  EXPECT_TRUE(subscriber.drain().empty()) << "lease expired";
  EXPECT_EQ(control_->result("status")["publish"]["subscriptions"]["expired"], 1);

  // Subscribing again, then enable:false ends it at once.
  subscriber.send_to(track_port_, with_cookie);
  EXPECT_EQ(Json::parse(*subscriber.receive(2s))["class"], "VERSION");
  sender_.send_to(pose_port_, valid_pose(4));
  EXPECT_EQ(subscriber.drain().size(), 1u);
  subscriber.send_to(track_port_, Json{{"class", "WATCH"}, {"enable", false}, {"cookie", cookie}}.dump());
  ASSERT_TRUE(status_becomes([](const Json& status) {
    return status["publish"]["subscriptions"]["unsubscribed"] == 1;
  })) << "the daemon did not count the unsubscribe: "
      << control_->result("status")["publish"].dump();
  sender_.send_to(pose_port_, valid_pose(5));
  EXPECT_TRUE(subscriber.drain().empty()) << "unsubscribed";
  stop_daemon();
}

TEST_F(FieldtrackdTest, UnpluggedDeviceFlagsTracksDuringTheGapAndTheyResumeAfterIt) {
  start_simulator(20.0);
  start_daemon({{"device", {{"reconnect", {{"initial_delay_ms", 50}, {"max_delay_ms", 200}}}}}});
  std::this_thread::sleep_for(500ms);
  std::atomic<bool> sending{true};
  std::uint64_t sent = 0;
  std::thread poses([&] {
    while (sending) {
      sender_.send_to(pose_port_, valid_pose(++sent));
      std::this_thread::sleep_for(5ms);
    }
  });
  std::this_thread::sleep_for(700ms);
  const std::int64_t unplugged = to_ns(drivers::host_now());
  sim_->unplug();
  std::this_thread::sleep_for(1000ms);
  const std::int64_t replugged = to_ns(drivers::host_now());
  sim_->replug();
  // Back when the daemon says so: reconnected (backoff ≤ 200 ms) and samples fresh again. On a loaded
  // machine that can take a second; what is tested is that the tracks follow it, not how fast.
  std::int64_t recovered = 0;
  const auto give_up = std::chrono::steady_clock::now() + 10s;
  while (recovered == 0 && std::chrono::steady_clock::now() < give_up) {
    const Json device = control_->result("status")["device"];
    if (device["connected"].get<bool>() && device["counters"]["reconnects"].get<int>() >= 1 &&
        !device["last_sample_age_ms"].is_null() && device["last_sample_age_ms"].get<double>() < 10.0) {
      recovered = to_ns(drivers::host_now());
    }
    std::this_thread::sleep_for(20ms);
  }
  ASSERT_NE(recovered, 0) << "the device did not come back within 10 s: " << daemon_->log();
  std::printf("samples fresh again %.0f ms after the replug\n",
              static_cast<double>(recovered - replugged) / 1e6);
  std::this_thread::sleep_for(700ms);
  sending = false;
  poses.join();

  const auto tracks = receiver_->drain();
  ASSERT_EQ(tracks.size(), sent) << "a TRACK for every POSE, through the gap too";
  // In the gap every TRACK must say stale_encoder. Outside it the encoder is fine, so a TRACK says
  // uncalibrated (no calibration here), or, where a loaded machine held the encoder's bytes longer
  // than the extrapolation limit, honestly stale_encoder; nine in ten must be the former.
  int before = 0, during = 0, after = 0, before_fine = 0, after_fine = 0;
  for (const auto& t : tracks) {
    const std::int64_t t_ns = t["t_ns"];
    const std::string status = t["status"];
    const bool fine = status == "uncalibrated";
    if (t_ns < unplugged - 50'000'000) {
      EXPECT_TRUE(fine || status == "stale_encoder") << "before the unplug: " << status;
      ++before;
      before_fine += fine ? 1 : 0;
    } else if (t_ns > unplugged + 50'000'000 && t_ns < replugged) {
      EXPECT_EQ(status, "stale_encoder") << "in the gap";
      ++during;
    } else if (t_ns > recovered + 100'000'000) {
      EXPECT_TRUE(fine || status == "stale_encoder") << "resumed after the replug: " << status;
      ++after;
      after_fine += fine ? 1 : 0;
    }
  }
  EXPECT_GT(before, 50);
  EXPECT_GT(during, 100);
  EXPECT_GT(after, 50);
  EXPECT_GE(10 * before_fine, 9 * before) << before_fine << " of " << before << " before the unplug";
  EXPECT_GE(10 * after_fine, 9 * after) << after_fine << " of " << after << " after the replug";
  const Json status = control_->result("status");
  EXPECT_TRUE(status["device"]["connected"].get<bool>());
  EXPECT_GE(status["device"]["counters"]["reconnects"].get<int>(), 1);
  EXPECT_EQ(status["device"]["last_error"], "") << "the link is back";
  stop_daemon();
}

// The device section of status names a missing device path as such, forgets it once the device is
// there, and says how far the device's sample times can be trusted.
TEST_F(FieldtrackdTest, StatusNamesAMissingDeviceAndShowsTheDeviceClock) {
  start_simulator(20.0);
  const std::filesystem::path missing = dir_.path() / "dev" / "not-yet";
  start_daemon({{"device",
                 {{"serial", {{"device_path", missing.string()}}},
                  {"reconnect", {{"initial_delay_ms", 50}, {"max_delay_ms", 200}}}}}});
  const auto status_until = [&](const std::function<bool(const Json&)>& done) {
    const auto give_up = std::chrono::steady_clock::now() + 10s;
    Json device = control_->result("status")["device"];
    while (!done(device) && std::chrono::steady_clock::now() < give_up) {
      std::this_thread::sleep_for(20ms);
      device = control_->result("status")["device"];
    }
    return device;
  };
  Json device = status_until([](const Json& d) { return d["counters"]["open_failures"].get<int>() >= 1; });
  EXPECT_EQ(device["last_error"], "open " + missing.string() + ": No such file or directory");
  const Json& idle = device["clock"];
  EXPECT_TRUE(idle["uncertainty_ms"].is_null()) << "no device clock seen yet";
  EXPECT_TRUE(device["angles_deg"].is_null()) << "no sample to point with yet";
  EXPECT_EQ(idle["delayed_samples"], 0);
  EXPECT_EQ(idle["tracker_resets"], 0);
  EXPECT_TRUE(idle["drift_ppm"].is_number());
  EXPECT_TRUE(idle["realtime_steps"].is_number_unsigned());
  EXPECT_TRUE(idle["last_realtime_step"].is_null() || idle["last_realtime_step"].is_string());

  std::filesystem::create_symlink(sim_->path(), missing);
  device = status_until([](const Json& d) {
    return d["connected"].get<bool>() && !d["last_sample_age_ms"].is_null() &&
           d["last_sample_age_ms"].get<double>() < 10.0 && !d["clock"]["uncertainty_ms"].is_null();
  });
  ASSERT_TRUE(device["connected"].get<bool>()) << daemon_->log();
  EXPECT_EQ(device["last_error"], "") << "the link is back";
  const Json& clock = device["clock"];
  ASSERT_TRUE(clock["uncertainty_ms"].is_number()) << clock.dump();
  EXPECT_GE(clock["uncertainty_ms"].get<double>(), 0.0);
  EXPECT_TRUE(clock["delayed_samples"].is_number_unsigned());
  EXPECT_EQ(device["counters"]["bad_device_times"], 0);
  EXPECT_TRUE(device["angles_deg"]["azimuth"].is_number()) << device.dump();
  EXPECT_TRUE(device["angles_deg"]["elevation"].is_number()) << device.dump();
  stop_daemon();
}

// Text from the network reaches the log only escaped: a POSE whose class holds a line break and a
// forged time stamp and level, and one whose bytes are not UTF-8, each give one warning line whose
// escapes show the bytes that were sent.
TEST_F(FieldtrackdTest, ANetworkStringNeverForgesALogLineNorPutsRawBytesInIt) {
  start_simulator(20.0);
  start_daemon({{"log", {{"throttle_ms", 0}}}});
  const auto log_shows = [&](const std::string& text) {
    const auto give_up = std::chrono::steady_clock::now() + 10s;
    while (daemon_->log().find(text) == std::string::npos) {
      if (std::chrono::steady_clock::now() > give_up) return false;
      std::this_thread::sleep_for(20ms);
    }
    return true;
  };
  sender_.send_to(pose_port_,
                  "{\"class\":\"X\\n2026-12-15T00:00:00.000 info  \",\"target\":\"A1\",\"seq\":1,\"t_ns\":1,"
                  "\"position_m\":[0,0,0]}");
  ASSERT_TRUE(log_shows(R"(got "X\x0a2026-12-15T00:00:00.000 info  ")")) << daemon_->log();
  sender_.send_to(pose_port_, "{\"class\":\"\xff\xfe\"}");
  ASSERT_TRUE(log_shows("\\xff")) << daemon_->log();

  const std::string log = daemon_->log();
  EXPECT_EQ(log.find("\n2026-12-15T00:00:00.000"), std::string::npos) << "a forged line: " << log;
  EXPECT_EQ(log.find('\xff'), std::string::npos) << "a raw byte that is not UTF-8";
  const Json status = control_->result("status");
  EXPECT_EQ(status["pose"]["dropped"]["wrong_class"], 1);
  EXPECT_EQ(status["pose"]["dropped"]["not_json"], 1);
  stop_daemon();
}

}  // namespace
}  // namespace fieldtrack::integration
