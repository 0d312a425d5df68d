// The config file as a table of keys: each section lists its keys with their readers; unknown keys
// are refused with their path. A reader checks only the JSON type and that the value fits the C++
// field (an integer that fits an int, a unit quaternion for a rotation); every range is the
// component's own validate(), which runs over the result. So each rule is stated once, and
// `--check-config` and a component built in code refuse a value with the same message.
#include "config.hpp"

#include <grp.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <utility>

#include "fieldtrack/protocol/json_fields.hpp"
#include "fieldtrack/transforms/angles.hpp"

namespace fieldtrack::daemon {

namespace {

using json::Json;

template <typename T>
struct Field {
  using Reader = std::function<void(const Json&, const std::string&, T&)>;
  using Lister = std::function<std::vector<std::string>()>;
  Field(std::string_view n, Reader r) : name(n), read(std::move(r)) {}
  Field(std::string_view n, Reader r, Lister l) : name(n), read(std::move(r)), subkeys(std::move(l)) {}

  std::string_view name;
  Reader read;
  Lister subkeys;  // a nested object's keys; empty for a leaf
};

template <typename T>
using Fields = std::vector<Field<T>>;

template <typename T>
void read_object(const Json& value, const std::string& path, T& out, const Fields<T>& fields) {
  json::expect_object(value, path.empty() ? "config" : path);
  for (auto member = value.begin(); member != value.end(); ++member) {
    const std::string& key = member.key();
    const auto it =
        std::find_if(fields.begin(), fields.end(), [&](const Field<T>& f) { return f.name == key; });
    if (it == fields.end()) throw json::FieldError(json::join(path, key) + ": unknown key");
    it->read(*member, json::join(path, key), out);
  }
}

template <typename T>
std::vector<std::string> keys_of(const Fields<T>& fields) {
  std::vector<std::string> keys;
  for (const auto& f : fields) {
    if (!f.subkeys) {
      keys.emplace_back(f.name);
      continue;
    }
    for (const auto& sub : f.subkeys())
      keys.push_back(std::string(f.name) + (sub.front() == '[' ? "" : ".") + sub);
  }
  return keys;
}

template <typename T, typename Sub>
Field<T> section(std::string_view name, Sub T::*member, Fields<Sub> (*fields)()) {
  return {
      name,
      [member, fields](const Json& v, const std::string& p, T& c) { read_object(v, p, c.*member, fields()); },
      [fields] { return keys_of(fields()); }};
}

std::string shown(const Json& v) {
  return v.dump();
}

// A JSON integer that the field's type T holds exactly; its range is the component's.
template <typename T>
T integer(const Json& v, const std::string& path) {
  using Limits = std::numeric_limits<T>;
  using Wide = std::numeric_limits<std::int64_t>;
  const std::int64_t min =
      std::cmp_less(Limits::min(), Wide::min()) ? Wide::min() : std::int64_t{Limits::min()};
  const std::int64_t max =
      std::cmp_greater(Limits::max(), Wide::max()) ? Wide::max() : static_cast<std::int64_t>(Limits::max());
  return static_cast<T>(json::expect_integer(v, path, min, max));
}

// A key in decimal seconds or milliseconds, stored as an integer count of finer units (lease_s as
// milliseconds). Bounded here only so that the conversion cannot overflow.
template <typename Duration>
Duration decimal_duration(const Json& v, const std::string& path, double units_per_key_unit) {
  constexpr double kMaxMagnitude = 1e12;
  const double x = json::expect_number(v, path);
  if (std::abs(x) > kMaxMagnitude)
    throw json::FieldError(path + ": expected a magnitude of at most 1e12, got " + shown(v));
  return Duration(std::llround(x * units_per_key_unit));
}

template <typename E>
E one_of(const Json& v, const std::string& path,
         std::initializer_list<std::pair<std::string_view, E>> names) {
  const std::string s = json::expect_string(v, path);
  std::string expected;
  for (const auto& [name, value] : names) {
    if (name == s) return value;
    expected += (expected.empty() ? "\"" : ", \"") + std::string(name) + "\"";
  }
  throw json::FieldError(path + ": expected one of " + expected + ", got " + shown(v));
}

// An integer key in the member's own unit (reply_timeout_ms into milliseconds, ...).
template <typename T, typename Rep, typename Period>
Field<T> duration(std::string_view name, std::chrono::duration<Rep, Period> T::*member) {
  return {name, [member](const Json& v, const std::string& p, T& c) {
            c.*member = std::chrono::duration<Rep, Period>(integer<Rep>(v, p));
          }};
}

// ---- device ------------------------------------------------------------------------------------

Fields<drivers::SerialConfig> serial_fields() {
  using drivers::FlowControl;
  using drivers::Parity;
  using S = drivers::SerialConfig;
  return {
      {"device_path",
       [](const Json& v, const std::string& p, S& c) { c.device_path = json::expect_string(v, p); }},
      {"baud", [](const Json& v, const std::string& p, S& c) { c.baud = integer<std::uint32_t>(v, p); }},
      {"parity",
       [](const Json& v, const std::string& p, S& c) {
         c.parity =
             one_of<Parity>(v, p, {{"none", Parity::kNone}, {"even", Parity::kEven}, {"odd", Parity::kOdd}});
       }},
      {"stop_bits", [](const Json& v, const std::string& p, S& c) { c.stop_bits = integer<int>(v, p); }},
      {"flow_control",
       [](const Json& v, const std::string& p, S& c) {
         c.flow_control = one_of<FlowControl>(v, p,
                                              {{"none", FlowControl::kNone},
                                               {"hardware", FlowControl::kHardware},
                                               {"software", FlowControl::kSoftware}});
       }},
  };
}

Fields<drivers::AxisConfig> axis_fields() {
  using A = drivers::AxisConfig;
  return {
      {"sign", [](const Json& v, const std::string& p, A& c) { c.sign = integer<int>(v, p); }},
      {"zero_offset_deg",
       [](const Json& v, const std::string& p, A& c) { c.zero_offset_deg = json::expect_number(v, p); }},
  };
}

Fields<drivers::ReconnectConfig> reconnect_fields() {
  using R = drivers::ReconnectConfig;
  return {duration("initial_delay_ms", &R::initial_delay), duration("max_delay_ms", &R::max_delay)};
}

Fields<drivers::PelcoConfig> pelco_fields() {
  using P = drivers::PelcoConfig;
  return {
      {"address", [](const Json& v, const std::string& p, P& c) { c.address = integer<std::uint8_t>(v, p); }},
      {"pan_clockwise",
       [](const Json& v, const std::string& p, P& c) { c.pan_clockwise = json::expect_bool(v, p); }},
      {"max_down_deg",
       [](const Json& v, const std::string& p, P& c) { c.max_down_deg = json::expect_number(v, p); }},
  };
}

Fields<drivers::StreamConfig> stream_fields() {
  using S = drivers::StreamConfig;
  return {duration("window_ms", &S::window),
          {"windows", [](const Json& v, const std::string& p, S& c) { c.windows = integer<int>(v, p); }}};
}

Fields<drivers::DriverConfig> device_fields() {
  using D = drivers::DriverConfig;
  return {
      {"protocol",
       [](const Json& v, const std::string& p, D& c) {
         const std::string name = json::expect_string(v, p);
         const auto protocol = drivers::protocol_from_string(name);
         if (!protocol)
           throw json::FieldError(p + ": expected \"pelco-d\", \"flir-ptu\" or \"stream\", got " + shown(v));
         c.protocol = *protocol;
       }},
      section("serial", &D::serial, serial_fields),
      section("azimuth", &D::azimuth, axis_fields),
      section("elevation", &D::elevation, axis_fields),
      duration("poll_period_us", &D::poll_period),
      duration("reply_timeout_ms", &D::reply_timeout),
      duration("fixed_latency_us", &D::fixed_latency),
      section("reconnect", &D::reconnect, reconnect_fields),
      section("pelco", &D::pelco, pelco_fields),
      section("stream", &D::stream, stream_fields),
      {"encoder_sigma_arcsec",
       [](const Json& v, const std::string& p, D& c) { c.encoder_sigma_arcsec = json::expect_number(v, p); }},
  };
}

// ---- UDP -----------------------------------------------------------------------------------------

Fields<PoseReceiverConfig> pose_fields() {
  using P = PoseReceiverConfig;
  return {
      {"address", [](const Json& v, const std::string& p, P& c) { c.address = json::expect_string(v, p); }},
      {"port", [](const Json& v, const std::string& p, P& c) { c.port = integer<std::int64_t>(v, p); }},
      {"max_datagram_bytes",
       [](const Json& v, const std::string& p, P& c) { c.max_datagram_bytes = integer<std::size_t>(v, p); }},
      {"receive_buffer_bytes", [](const Json& v, const std::string& p,
                                  P& c) { c.receive_buffer_bytes = integer<std::int64_t>(v, p); }},
  };
}

Fields<SubscriptionConfig> watch_fields() {
  using W = SubscriptionConfig;
  using std::chrono::milliseconds;
  return {
      {"lease_s", [](const Json& v, const std::string& p,
                     W& c) { c.lease = decimal_duration<milliseconds>(v, p, 1000); }},
      {"max_subscribers",
       [](const Json& v, const std::string& p, W& c) { c.max_subscribers = integer<std::size_t>(v, p); }},
      {"cookie_period_s", [](const Json& v, const std::string& p,
                             W& c) { c.cookie_period = decimal_duration<milliseconds>(v, p, 1000); }},
      {"replies_per_source_per_s", [](const Json& v, const std::string& p,
                                      W& c) { c.replies_per_source_per_s = integer<unsigned>(v, p); }},
      {"replies_per_s",
       [](const Json& v, const std::string& p, W& c) { c.replies_per_s = integer<unsigned>(v, p); }},
      {"max_tracked_sources",
       [](const Json& v, const std::string& p, W& c) { c.max_tracked_sources = integer<std::size_t>(v, p); }},
  };
}

Destination read_destination(const Json& v, const std::string& path) {
  json::expect_object(v, path);
  json::reject_unknown(v, path, {"address", "port"});
  Destination d;
  d.address = json::expect_string(json::require(v, path, "address"), json::join(path, "address"));
  d.port = integer<std::int64_t>(json::require(v, path, "port"), json::join(path, "port"));
  return d;
}

Fields<TrackPublisherConfig> publish_fields() {
  using T = TrackPublisherConfig;
  return {
      {"address", [](const Json& v, const std::string& p, T& c) { c.address = json::expect_string(v, p); }},
      {"port", [](const Json& v, const std::string& p, T& c) { c.port = integer<std::int64_t>(v, p); }},
      {"destinations",
       [](const Json& v, const std::string& p, T& c) {
         json::expect_array(v, p);
         c.destinations.clear();
         for (std::size_t i = 0; i < v.size(); ++i)
           c.destinations.push_back(read_destination(v[i], json::index(p, i)));
       },
       [] {
         return std::vector<std::string>{"[].address", "[].port"};
       }},
      {"multicast_ttl",
       [](const Json& v, const std::string& p, T& c) { c.multicast_ttl = integer<std::int64_t>(v, p); }},
      {"multicast_loopback",
       [](const Json& v, const std::string& p, T& c) { c.multicast_loopback = json::expect_bool(v, p); }},
      {"multicast_interface",
       [](const Json& v, const std::string& p, T& c) { c.multicast_interface = json::expect_string(v, p); }},
      {"send_buffer_bytes",
       [](const Json& v, const std::string& p, T& c) { c.send_buffer_bytes = integer<std::int64_t>(v, p); }},
      {"max_request_bytes",
       [](const Json& v, const std::string& p, T& c) { c.max_request_bytes = integer<std::size_t>(v, p); }},
      section("watch", &T::watch, watch_fields),
  };
}

// ---- live path, camera, store, log --------------------------------------------------------------

Fields<LivePathConfig> live_fields() {
  using L = LivePathConfig;
  return {
      {"max_extrapolation_ms",
       [](const Json& v, const std::string& p, L& c) {
         c.limits.max_extrapolation = decimal_duration<std::chrono::microseconds>(v, p, 1000);
       }},
      {"max_gap_ms",
       [](const Json& v, const std::string& p, L& c) {
         c.limits.max_gap = decimal_duration<std::chrono::microseconds>(v, p, 1000);
       }},
      {"max_wait_ms", [](const Json& v, const std::string& p,
                         L& c) { c.max_wait = decimal_duration<std::chrono::microseconds>(v, p, 1000); }},
      {"max_time_error_deg",
       [](const Json& v, const std::string& p, L& c) { c.max_time_error_deg = json::expect_number(v, p); }},
      {"max_time_uncertainty_ms",
       [](const Json& v, const std::string& p, L& c) {
         c.max_time_uncertainty = decimal_duration<std::chrono::microseconds>(v, p, 1000);
       }},
      {"time_alignment",
       [](const Json& v, const std::string& p, L& c) {
         c.alignment = one_of<TimeAlignment>(
             v, p, {{"interpolate", TimeAlignment::interpolate}, {"latest", TimeAlignment::latest}});
       }},
      {"history_samples",
       [](const Json& v, const std::string& p, L& c) { c.history_capacity = integer<std::size_t>(v, p); }},
      {"max_angular_acceleration_deg_s2",
       [](const Json& v, const std::string& p, L& c) {
         c.errors.max_acceleration_rad_s2 = transforms::deg_to_rad(json::expect_number(v, p));
       }},
  };
}

std::array<double, 4> read_quaternion(const Json& v, const std::string& path) {
  json::expect_array(v, path);
  if (v.size() != 4)
    throw json::FieldError(path + ": expected 4 numbers [w, x, y, z], got " + std::to_string(v.size()));
  std::array<double, 4> q{};
  for (std::size_t i = 0; i < 4; ++i) q[i] = json::expect_number(v[i], json::index(path, i));
  const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (std::abs(norm - 1.0) > 1e-6)
    throw json::FieldError(path + ": expected a unit quaternion, norm is " + std::to_string(norm));
  return q;
}

Fields<LivePathConfig> camera_fields() {
  using L = LivePathConfig;
  // The camera mount T_E_C: a rotation relative to the default mount (x_C = x_E, y_C = -z_E,
  // z_C = y_E), and the optical centre in E. Identity and zero give the default.
  return {
      {"mount_rotation_wxyz",
       [](const Json& v, const std::string& p, L& c) {
         const auto q = read_quaternion(v, p);
         const Eigen::Matrix3d extra = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).toRotationMatrix();
         c.T_E_C = {transforms::default_T_E_C().rotation() * extra, c.T_E_C.translation_m()};
       }},
      {"lever_arm_m",
       [](const Json& v, const std::string& p, L& c) {
         json::expect_array(v, p);
         if (v.size() != 3)
           throw json::FieldError(p + ": expected 3 numbers [x, y, z] in E, got " + std::to_string(v.size()));
         const Eigen::Vector3d t(json::expect_number(v[0], json::index(p, 0)),
                                 json::expect_number(v[1], json::index(p, 1)),
                                 json::expect_number(v[2], json::index(p, 2)));
         c.T_E_C = {c.T_E_C.rotation(), t};
       }},
      // The vision system's errors when a POSE brings no covariance (docs/config.md).
      {"lateral_sigma_urad",
       [](const Json& v, const std::string& p, L& c) {
         c.errors.pose_lateral_sigma_rad = json::expect_number(v, p) * 1e-6;
       }},
      {"depth_sigma_percent",
       [](const Json& v, const std::string& p, L& c) {
         c.errors.pose_depth_sigma_fraction = json::expect_number(v, p) / 100.0;
       }},
  };
}

// ---- control socket, calibration session ---------------------------------------------------------

template <typename Id>
std::vector<Id> read_ids(const Json& v, const std::string& path) {
  json::expect_array(v, path);
  std::vector<Id> ids;
  for (std::size_t i = 0; i < v.size(); ++i) ids.push_back(integer<Id>(v[i], json::index(path, i)));
  return ids;
}

// Group names are resolved once, when the config is read, never in the event loop (an NSS lookup can
// block); a name the system does not know is a config error, not a silently empty allowlist.
gid_t resolve_group(const std::string& name, const std::string& path) {
  std::vector<char> buffer(4096);
  group entry{};
  group* found = nullptr;
  int error = 0;
  while ((error = getgrnam_r(name.c_str(), &entry, buffer.data(), buffer.size(), &found)) == ERANGE &&
         buffer.size() < (std::size_t{1} << 20)) {
    buffer.resize(buffer.size() * 2);
  }
  if (error != 0)
    throw json::FieldError(path + ": cannot look up group \"" + name + "\": " + std::strerror(error));
  if (found == nullptr) throw json::FieldError(path + ": no such group \"" + name + "\"");
  return found->gr_gid;
}

Fields<ControlConfig> control_fields() {
  using C = ControlConfig;
  return {
      {"socket_path",
       [](const Json& v, const std::string& p, C& c) { c.socket_path = json::expect_string(v, p); }},
      {"allowed_uids",
       [](const Json& v, const std::string& p, C& c) { c.allowed_uids = read_ids<uid_t>(v, p); }},
      {"allowed_gids",
       [](const Json& v, const std::string& p, C& c) {
         const auto gids = read_ids<gid_t>(v, p);
         c.allowed_gids.insert(c.allowed_gids.end(), gids.begin(), gids.end());
       }},
      {"allowed_groups",
       [](const Json& v, const std::string& p, C& c) {
         json::expect_array(v, p);
         for (std::size_t i = 0; i < v.size(); ++i) {
           const std::string item = json::index(p, i);
           c.allowed_gids.push_back(resolve_group(json::expect_string(v[i], item), item));
         }
       }},
      {"max_request_bytes",
       [](const Json& v, const std::string& p, C& c) { c.max_request_bytes = integer<std::size_t>(v, p); }},
      {"max_depth", [](const Json& v, const std::string& p, C& c) { c.max_depth = integer<int>(v, p); }},
      {"max_clients", [](const Json& v, const std::string& p, C& c) { c.max_clients = integer<int>(v, p); }},
      {"max_in_flight",
       [](const Json& v, const std::string& p, C& c) { c.max_in_flight = integer<int>(v, p); }},
      {"max_output_bytes",
       [](const Json& v, const std::string& p, C& c) { c.max_output_bytes = integer<std::size_t>(v, p); }},
      {"idle_timeout_s", [](const Json& v, const std::string& p,
                            C& c) { c.idle_timeout = std::chrono::seconds(integer<std::int64_t>(v, p)); }},
  };
}

Fields<SessionConfig> calibration_fields() {
  using S = SessionConfig;
  return {
      {"stationary_tolerance_arcsec",
       [](const Json& v, const std::string& p, S& c) {
         c.stationary_tolerance_arcsec = json::expect_number(v, p);
       }},
      duration("stationary_time_ms", &S::stationary_time),
      {"average_samples",
       [](const Json& v, const std::string& p, S& c) { c.average_samples = integer<int>(v, p); }},
      duration("sight_timeout_s", &S::sight_timeout),
      duration("sample_gap_timeout_ms", &S::sample_gap_timeout),
      {"aim_sigma_arcsec",
       [](const Json& v, const std::string& p, S& c) { c.aim_sigma_arcsec = json::expect_number(v, p); }},
      {"model",
       [](const Json& v, const std::string& p, S& c) {
         c.model = one_of<calib::Model>(v, p,
                                        {{"level", calib::Model::level},
                                         {"tilt", calib::Model::tilt},
                                         {"auto", calib::Model::automatic}});
       }},
  };
}

Fields<LogConfig> log_fields() {
  using L = LogConfig;
  return {
      {"level",
       [](const Json& v, const std::string& p, L& c) {
         c.level = std::string(one_of<std::string_view>(v, p,
                                                        {{"trace", "trace"},
                                                         {"debug", "debug"},
                                                         {"info", "info"},
                                                         {"warn", "warn"},
                                                         {"error", "error"}}));
       }},
      {"target",
       [](const Json& v, const std::string& p, L& c) {
         c.target = one_of<LogTarget>(v, p,
                                      {{"auto", LogTarget::automatic},
                                       {"console", LogTarget::console},
                                       {"journal", LogTarget::journal}});
       }},
      duration("throttle_ms", &L::throttle),
  };
}

Fields<DaemonConfig> top_fields() {
  using C = DaemonConfig;
  return {
      section("device", &C::device, device_fields),
      section("pose", &C::pose, pose_fields),
      section("publish", &C::publish, publish_fields),
      section("live", &C::live, live_fields),
      section("camera", &C::live, camera_fields),
      section("control", &C::control, control_fields),
      section("calibration", &C::calibration, calibration_fields),
      {"state_dir",
       [](const Json& v, const std::string& p, C& c) { c.state_dir = json::expect_string(v, p); }},
      section("log", &C::log, log_fields),
  };
}

// calibration.sigma_arcsec was one σ for a sighting, divided by √N when averaged: that cannot say how
// a still quantised head rounds, so it was split in two. It is refused rather than taken as either
// part, which would silently change every σ the daemon reports.
void refuse_removed_keys(const Json& doc) {
  if (!doc.is_object()) return;
  const auto calibration = doc.find("calibration");
  if (calibration != doc.end() && calibration->is_object() && calibration->contains("sigma_arcsec")) {
    throw json::FieldError(
        "calibration.sigma_arcsec: removed; set device.encoder_sigma_arcsec (1σ of one encoder reading, "
        "the old meaning) and calibration.aim_sigma_arcsec (1σ of centring a mark), docs/config.md");
  }
}

// A polled head that loses one reply asks again at the reply timeout (or the poll period): the two
// samples around the lost one then lie max(timeout, period) + 2 poll cycles apart, and that must
// not count as the device being away (docs/drivers.md, "Polled protocols: replies and time").
void check_lost_reply_rule(const DaemonConfig& c) {
  if (c.device.protocol == drivers::Protocol::kStream) return;
  const auto gap = c.device.gap_after_lost_reply();
  if (gap < c.live.limits.max_gap) return;
  const auto ms = [](std::chrono::nanoseconds d) {
    return std::chrono::duration<double, std::milli>(d).count();
  };
  std::ostringstream s;
  s << "device.reply_timeout_ms, device.poll_period_us and live.max_gap_ms: one lost reply would open a gap "
       "of "
    << ms(gap) << " ms (max(device.reply_timeout_ms " << c.device.reply_timeout.count()
    << ", device.poll_period_us " << c.device.poll_period.count() << ") + 2 poll cycles of "
    << ms(c.device.poll_cycle()) << " ms at " << c.device.serial.baud
    << " baud), expected less than live.max_gap_ms " << ms(c.live.limits.max_gap)
    << ": lower the timeout or the period, or raise live.max_gap_ms";
  throw json::FieldError(s.str());
}

void validate(const DaemonConfig& c) {
  if (auto e = c.device.validate()) throw json::FieldError("device." + *e);
  if (auto e = c.pose.validate()) throw json::FieldError(*e);
  if (auto e = c.publish.validate()) throw json::FieldError(*e);
  if (auto e = c.live.validate()) throw json::FieldError(*e);
  check_lost_reply_rule(c);
  if (auto e = c.control.validate()) throw json::FieldError(*e);
  if (auto e = c.calibration.validate()) throw json::FieldError(*e);
  if (!c.state_dir.is_absolute())
    throw json::FieldError("state_dir: expected an absolute path, got \"" + c.state_dir.string() + "\"");
  if (auto e = c.log.validate()) throw json::FieldError(*e);
}

}  // namespace

std::optional<std::string> LogConfig::validate() const {
  if (throttle.count() < 0 || throttle.count() > 3'600'000)
    return "log.throttle_ms: expected 0..3600000, got " + std::to_string(throttle.count());
  return std::nullopt;
}

DaemonConfig parse_config(std::string_view json_text) {
  try {
    const Json doc = json::parse(json_text, "config", 16);
    refuse_removed_keys(doc);
    DaemonConfig config;
    read_object(doc, "", config, top_fields());
    // One key, three users: the sightings, the drift check and every TRACK's covariance.
    config.calibration.encoder_sigma_arcsec = config.device.encoder_sigma_arcsec;
    config.live.errors.encoder_sigma_rad = transforms::arcsec_to_rad(config.device.encoder_sigma_arcsec);
    validate(config);
    return config;
  } catch (const json::FieldError& e) {
    // Whole-document errors already name the config ("config: not valid JSON: ...").
    const std::string what = e.what();
    throw ConfigError(what.rfind("config: ", 0) == 0 ? what : "config: " + what);
  }
}

DaemonConfig load_config(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ConfigError("config: cannot open " + file.string());
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ConfigError("config: cannot read " + file.string());
  try {
    return parse_config(text.str());
  } catch (const ConfigError& e) {
    throw ConfigError(
        std::string(e.what()).insert(std::string_view("config: ").size(), file.string() + ": "));
  }
}

std::vector<std::string> config_keys() {
  return keys_of(top_fields());
}

}  // namespace fieldtrack::daemon
