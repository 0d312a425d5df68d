// fieldtrackd's core (see daemon.hpp).
#include "daemon.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <sstream>

#include "fieldtrack/drivers/host_clock.hpp"
#include "fieldtrack/protocol/json_fields.hpp"
#include "fieldtrack/service/calibration_record.hpp"
#include "fieldtrack/transforms/angles.hpp"

#ifndef FIELDTRACK_VERSION
#define FIELDTRACK_VERSION "0.0.0"
#endif

namespace fieldtrack::daemon {

namespace {

using Json = nlohmann::json;
using std::chrono::steady_clock;

constexpr std::chrono::milliseconds kTick{100};
constexpr int kStatusLineTicks = 50;  // STATUS= every 5 s
constexpr auto kRateWindow = std::chrono::seconds(2);

std::string_view link_state_name(drivers::LinkState state) {
  switch (state) {
    case drivers::LinkState::kStopped:
      return "stopped";
    case drivers::LinkState::kConnecting:
      return "connecting";
    case drivers::LinkState::kConnected:
      return "connected";
    case drivers::LinkState::kDisconnected:
      break;
  }
  return "disconnected";
}

Json read_json_file(const std::filesystem::path& file) {
  if (file.empty()) return Json::object();
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return Json::parse(text.str(), nullptr, /*allow_exceptions=*/false);
}

Json section_of(const Json& config, const std::string& key) {
  if (!config.is_object()) return nullptr;
  const auto it = config.find(key);
  return it == config.end() ? Json(nullptr) : *it;
}

Json counters_json(const drivers::Counters& c) {
  return {{"frames_ok", c.frames_ok},           {"checksum_errors", c.checksum_errors},
          {"framing_errors", c.framing_errors}, {"bytes_skipped", c.bytes_skipped},
          {"reconnects", c.reconnects},         {"samples", c.samples},
          {"frames_lost", c.frames_lost},       {"timeouts", c.timeouts},
          {"device_errors", c.device_errors},   {"open_failures", c.open_failures},
          {"writes_dropped", c.writes_dropped}, {"bad_device_times", c.bad_device_times},
          {"unsolicited", c.unsolicited}};
}

Json clock_json(const drivers::ClockStatus& c) {
  return {
      {"uncertainty_ms", c.uncertainty
                             ? Json(std::chrono::duration<double, std::milli>(*c.uncertainty).count())
                             : Json(nullptr)},
      {"drift_ppm", c.drift_ppm},
      {"delayed_samples", c.delayed_samples},
      {"tracker_resets", c.tracker_resets},
      {"realtime_steps", c.realtime_steps},
      {"last_realtime_step", c.last_realtime_step ? Json(format_utc(*c.last_realtime_step)) : Json(nullptr)}};
}

// Where the turntable points, in degrees wrapped into (-180, 180] with docs/geometry.md's signs
// (the driver has applied the per-axis sign and zero offset); null before the first sample.
Json angles_json(const std::optional<transforms::AzEl>& angles) {
  if (!angles) return nullptr;
  return {{"azimuth", transforms::rad_to_deg(transforms::wrap_pi(angles->azimuth_rad))},
          {"elevation", transforms::rad_to_deg(transforms::wrap_pi(angles->elevation_rad))}};
}

Json drops_json(const std::array<std::uint64_t, kDropReasonCount>& dropped) {
  Json out = Json::object();
  for (std::size_t i = 0; i < kDropReasonCount; ++i)
    out[std::string(drop_reason_name(static_cast<DropReason>(i)))] = dropped[i];
  return out;
}

}  // namespace

std::string_view daemon_version() {
  return FIELDTRACK_VERSION;
}

void RateMeter::add(steady_clock::time_point now, std::uint64_t count) {
  points_.emplace_back(now, count);
  while (points_.size() > 2 && now - points_.front().first > kRateWindow) points_.pop_front();
}

double RateMeter::per_second() const {
  if (points_.size() < 2) return 0.0;
  const double dt = std::chrono::duration<double>(points_.back().first - points_.front().first).count();
  return dt > 0 ? static_cast<double>(points_.back().second - points_.front().second) / dt : 0.0;
}

Daemon::Daemon(boost::asio::io_context& io, DaemonConfig config, std::filesystem::path config_file)
    : io_(io),
      config_(std::move(config)),
      config_file_(std::move(config_file)),
      config_json_(read_json_file(config_file_)),
      started_(steady_clock::now()),
      throttle_(config_.log.throttle),
      live_(config_.live),
      calibration_(
          config_.calibration, config_.state_dir,
          [this](std::shared_ptr<const LiveStation> station) { live_.set_calibration(std::move(station)); }),
      poses_(io, config_.pose, [this](const PoseMessage& pose, const PoseArrival&) { on_pose(pose); }),
      tracks_(io, config_.publish, std::string(daemon_version())),
      control_(io, config_.control, commands_),
      driver_(
          io, config_.device, [this](const drivers::Sample& s) { on_sample(s); },
          [this](drivers::LinkState state, const std::string& reason) { on_link_state(state, reason); }),
      tick_timer_(io),
      watchdog_timer_(io),
      pose_wait_(config_.live.max_wait),
      wait_timer_(io) {
  // No arguments, so any is refused (bad_args), as the commands with arguments refuse unknown ones.
  commands_.add("status", [this](const Json& args, const std::shared_ptr<ControlReply>& reply) {
    json::reject_unknown(args, "args", {});
    reply->finish(status());
  });
  calibration_.register_commands(commands_);
  // The count a sighting's readings are rounded to: it does not average down on a still head.
  calibration_.set_encoder_quantum_source([this] {
    const drivers::Capabilities c = driver_.capabilities();
    return std::max(c.azimuth_resolution_rad, c.elevation_resolution_rad);
  });
}

Daemon::~Daemon() {
  try {
    stop();
  } catch (const std::exception&) {
    // Only logging can throw here, while everything is being closed anyway: nothing left to do.
  }
}

void Daemon::start() {
  if (running_) return;
  running_ = true;
  realtime_steps_seen_ = drivers::host_clock().steps();
  poses_.start();
  tracks_.start();
  driver_.start();
  arm_tick();
  spdlog::info("fieldtrackd {} ready: POSE on {}:{}, TRACK on {}:{}, control {}, device {} ({})",
               daemon_version(), config_.pose.address, poses_.local_port(), config_.publish.address,
               tracks_.local_port(), control_.socket_path(), config_.device.serial.device_path,
               drivers::to_string(config_.device.protocol));
  notifier_.ready(status_line());
  arm_watchdog();
}

void Daemon::stop() {
  if (!running_) return;
  running_ = false;
  notifier_.stopping();
  tick_timer_.cancel();
  watchdog_timer_.cancel();
  wait_timer_.cancel();
  driver_.shutdown();
  control_.close();
  poses_.stop();
  tracks_.stop();
  spdlog::info("fieldtrackd stopped: {} POSE in, {} TRACK out", poses_.stats().accepted,
               tracks_.stats().published);
}

void Daemon::on_sample(const drivers::Sample& sample) {
  // Samples are stamped on this thread, so every one after a followed wall-clock step is in the
  // new time scale; the history of the old one starts again.
  if (const std::uint64_t steps = drivers::host_clock().steps(); steps != realtime_steps_seen_) {
    realtime_steps_seen_ = steps;
    live_.time_scale_changed();
  }
  const transforms::TimedAngles timed{sample.host_time, sample.angles};
  newest_angles_ = sample.angles;
  live_.set_time_uncertainty(sample.time_uncertainty);
  const drivers::Capabilities caps = driver_.capabilities();  // FLIR learns its count after connecting
  live_.set_encoder_quantum(std::max(caps.azimuth_resolution_rad, caps.elevation_resolution_rad));
  live_.on_sample(timed);
  calibration_.on_sample(timed);
  if (pose_wait_.waiting() != 0 && !live_.history().empty()) {
    publish(pose_wait_.sample(live_.history().newest().time));
    arm_wait_timer();
  }
}

void Daemon::on_link_state(drivers::LinkState state, const std::string& reason) {
  const std::string message = fmt::format("device {}: {}{}", config_.device.serial.device_path,
                                          link_state_name(state), reason.empty() ? "" : " (" + reason + ")");
  if (state != drivers::LinkState::kDisconnected) {
    spdlog::info("{}", message);
  } else {
    warn_throttled("device", message);
  }
}

void Daemon::on_pose(const PoseMessage& pose) {
  std::optional<transforms::UnixTime> newest;
  if (!live_.history().empty()) newest = live_.history().newest().time;
  publish(pose_wait_.arrive(pose, newest, steady_clock::now()));
  arm_wait_timer();
}

void Daemon::publish(const std::vector<PoseMessage>& poses) {
  for (const PoseMessage& pose : poses) tracks_.publish(live_.convert(pose));
}

// A timer on the io_context, never a sleep: the loop goes on serving samples while POSEs wait.
void Daemon::arm_wait_timer() {
  const auto deadline = pose_wait_.next_deadline();
  if (!deadline || wait_armed_ == deadline) return;
  wait_armed_ = deadline;
  wait_timer_.expires_at(*deadline);
  wait_timer_.async_wait([this](const boost::system::error_code& error) {
    if (error || !running_) return;
    wait_armed_.reset();
    publish(pose_wait_.expire(steady_clock::now()));
    arm_wait_timer();
  });
}

void Daemon::arm_tick() {
  tick_timer_.expires_after(kTick);
  tick_timer_.async_wait([this](const boost::system::error_code& error) {
    if (!error && running_) tick();
  });
}

void Daemon::tick() {
  const auto now = steady_clock::now();
  calibration_.poll(drivers::host_now());
  pose_rate_.add(now, poses_.stats().accepted);
  track_rate_.add(now, tracks_.stats().published);
  const std::uint64_t drops = poses_.stats().dropped_total();
  if (drops != drops_seen_) {
    warn_throttled("pose-drop", fmt::format("dropped {} POSE datagram(s); latest: {}", drops - drops_seen_,
                                            poses_.stats().last_drop));
    drops_seen_ = drops;
  }
  if (++ticks_ % kStatusLineTicks == 0) notifier_.status(status_line());
  arm_tick();
}

void Daemon::arm_watchdog() {
  const auto interval = notifier_.watchdog_interval();
  if (!interval) return;
  // Pinged from the same loop that does the work: if it stalls, the pings stop.
  notifier_.watchdog();
  watchdog_timer_.expires_after(*interval / 2);
  watchdog_timer_.async_wait([this](const boost::system::error_code& error) {
    if (!error && running_) arm_watchdog();
  });
}

void Daemon::warn_throttled(std::string_view key, const std::string& message) {
  std::uint64_t suppressed = 0;
  if (!throttle_.allow(key, steady_clock::now(), suppressed)) return;
  if (suppressed == 0) {
    spdlog::warn("{}", message);
  } else {
    spdlog::warn("{} ({} similar message(s) suppressed)", message, suppressed);
  }
}

std::string Daemon::status_line() {
  const auto device = driver_.status();
  const auto& live = calibration_.live();
  return fmt::format("device {} {:.0f} Hz; {}; {:.0f} POSE/s; {} destination(s)",
                     link_state_name(device.state), device.sample_rate_hz,
                     live ? "calibration " + live->record.id : std::string("uncalibrated"),
                     pose_rate_.per_second(), tracks_.destinations().size());
}

Json Daemon::status() {
  Json out;
  out["version"] = daemon_version();
  out["uptime_s"] = std::chrono::duration<double>(steady_clock::now() - started_).count();
  out["pid"] = static_cast<int>(::getpid());
  const drivers::Status device = driver_.status();
  out["device"] = {
      {"path", config_.device.serial.device_path},
      {"protocol", drivers::to_string(config_.device.protocol)},
      {"state", link_state_name(device.state)},
      {"connected", device.connected},
      {"sample_rate_hz", device.sample_rate_hz},
      {"last_sample_age_ms",
       device.last_sample_age
           ? Json(std::chrono::duration<double, std::milli>(*device.last_sample_age).count())
           : Json(nullptr)},
      {"angles_deg", angles_json(newest_angles_)},
      {"last_error", device.last_error},
      {"counters", counters_json(device.counters)},
      {"clock", clock_json(device.clock)},
  };
  calibration_.add_status(out);
  const auto& pose = poses_.stats();
  out["pose"] = {{"address", config_.pose.address},
                 {"port", poses_.local_port()},
                 {"datagrams", pose.datagrams},
                 {"accepted", pose.accepted},
                 {"rate_hz", pose_rate_.per_second()},
                 {"dropped", drops_json(pose.dropped)},
                 {"dropped_total", pose.dropped_total()},
                 {"receive_errors", pose.receive_errors},
                 {"last_drop", pose.last_drop}};
  const auto& track = tracks_.stats();
  const auto& counters = live_.counters();
  Json by_status = Json::object();
  for (std::size_t i = 0; i < std::size(counters.tracks_by_status); ++i)
    by_status[std::string(track_status_name(static_cast<TrackStatus>(i)))] = counters.tracks_by_status[i];
  out["tracks"] = {{"published", track.published},
                   {"rate_hz", track_rate_.per_second()},
                   {"datagrams_sent", track.datagrams_sent},
                   {"would_block", track.would_block},
                   {"send_errors", track.send_errors},
                   {"encode_failures", track.encode_failures},
                   {"by_status", by_status},
                   {"samples", counters.samples},
                   {"samples_out_of_order", counters.samples_out_of_order},
                   {"time_scale_changes", counters.time_scale_changes},
                   {"waited", pose_wait_.counters().waited},
                   {"wait_expired", pose_wait_.counters().expired}};
  const auto& subs = tracks_.subscription_stats();
  out["publish"] = {{"address", config_.publish.address},
                    {"port", tracks_.local_port()},
                    {"requests", track.requests},
                    {"requests_dropped", drops_json(track.requests_dropped)},
                    {"replies_sent", track.replies_sent},
                    {"subscriptions",
                     {{"challenged", subs.challenged},
                      {"stale_cookies", subs.stale_cookies},
                      {"subscribed", subs.subscribed},
                      {"renewed", subs.renewed},
                      {"unsubscribed", subs.unsubscribed},
                      {"not_subscribed", subs.not_subscribed},
                      {"refused_full", subs.refused_full},
                      {"rate_limited", subs.rate_limited},
                      {"suppressed", subs.suppressed},
                      {"expired", subs.expired}}}};
  Json destinations = Json::array();
  for (const auto& d : tracks_.destinations()) {
    destinations.push_back({{"peer", d.peer},
                            {"subscriber", d.subscriber},
                            {"next_seq", d.next_seq},
                            {"sent", d.sent},
                            {"send_errors", d.send_errors},
                            {"lease_left_s", d.subscriber ? Json(d.lease_left_s) : Json(nullptr)}});
  }
  out["destinations"] = std::move(destinations);
  out["control"] = control_.counters().to_json();
  out["log"] = {{"suppressed", throttle_.suppressed_total()}};
  return out;
}

std::string Daemon::reload() {
  if (config_file_.empty()) return "reload: no config file to read";
  notifier_.reloading();
  std::string line;
  try {
    DaemonConfig fresh = load_config(config_file_);
    const Json fresh_json = read_json_file(config_file_);
    std::vector<std::string> applied;
    std::vector<std::string> restart;
    for (const std::string key :
         {"device", "pose", "publish", "live", "camera", "control", "calibration", "state_dir", "log"}) {
      if (section_of(fresh_json, key) == section_of(config_json_, key)) continue;
      if (key == "log") {
        setup_logging(fresh.log);
        throttle_.set_period(fresh.log.throttle);
        config_.log = fresh.log;
        applied.push_back(key);
      } else if (key == "calibration") {
        const std::string why = calibration_.reconfigure(fresh.calibration);
        if (why.empty()) {
          config_.calibration = fresh.calibration;
          applied.push_back(key);
        } else {
          restart.push_back(key);
          restart.back().append(" (").append(why).append(")");
        }
      } else {
        restart.push_back(key);
      }
    }
    // What was not applied stays as it was, so that the next reload reports it again.
    for (const auto& key : applied) config_json_[key] = section_of(fresh_json, key);
    auto join = [](const std::vector<std::string>& items) {
      std::string s;
      for (const auto& i : items) {
        if (!s.empty()) s += ", ";
        s += i;
      }
      return s;
    };
    line = "reload: " + (applied.empty() ? std::string("nothing to apply") : "applied " + join(applied));
    if (!restart.empty()) line += "; not applied, needs a restart: " + join(restart);
    spdlog::info("{}", line);
  } catch (const std::exception& e) {
    line = std::string("reload refused, running config kept: ") + e.what();
    spdlog::error("{}", line);
  }
  notifier_.ready(status_line());
  return line;
}

}  // namespace fieldtrack::daemon
