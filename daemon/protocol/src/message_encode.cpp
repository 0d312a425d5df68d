// Encoders of the §2 datagrams (messages.hpp), members in the order §2 lists them.
#include <charconv>

#include "fieldtrack/protocol/messages.hpp"
#include "fieldtrack/protocol/track_encoding.hpp"
#include "json_writer.hpp"

namespace fieldtrack::daemon {

namespace {

using wire::JsonWriter;

constexpr std::size_t kMaxUint64Digits = 20;

WireError not_finite(std::string_view name) {
  return {DropReason::non_finite, std::string(name) + ": not a finite number"};
}

// Appends `"name":[a,b,...]`; the name of the first non-finite element on failure.
template <std::size_t N>
std::optional<WireError> numbers(JsonWriter& w, std::string_view name, const std::array<double, N>& values) {
  w.key(name);
  w.raw("[");
  for (std::size_t i = 0; i < N; ++i) {
    if (i != 0) w.raw(",");
    if (!w.number(values[i])) return not_finite(std::string(name) + "[" + std::to_string(i) + "]");
  }
  w.raw("]");
  return std::nullopt;
}

std::optional<WireError> number(JsonWriter& w, std::string_view name, double value) {
  w.key(name);
  if (!w.number(value)) return not_finite(name);
  return std::nullopt;
}

std::optional<WireError> check_string(std::string_view name, const std::string& text, std::size_t max_bytes,
                                      bool non_empty) {
  if (non_empty && text.empty())
    return WireError{DropReason::bad_value, std::string(name) + ": must not be empty"};
  if (text.size() > max_bytes)
    return WireError{DropReason::bad_value,
                     std::string(name) + ": longer than " + std::to_string(max_bytes) + " bytes"};
  return std::nullopt;
}

}  // namespace

namespace wire {

void TrackTemplate::assemble(std::uint64_t seq, std::string& out) const {
  out.clear();
  out.append(head);
  JsonWriter(out).integer(seq);
  out.append(tail);
}

std::optional<WireError> encode_track_template(const TrackMessage& track, TrackTemplate& out) {
  if (auto e = check_string("target", track.target, kMaxTargetBytes, true)) return e;
  if (auto e = check_string("calibration", track.calibration, kMaxCalibrationIdBytes, false)) return e;
  for (const char c : track.calibration) {
    if (c < 0x20 || c > 0x7e || c == '"' || c == '\\')
      return WireError{DropReason::bad_value, "calibration: a character that would need escaping"};
  }
  if (track.position_cov_m2.has_value() != track.position_sigma_m.has_value())
    return WireError{DropReason::bad_value, "position_cov_m2 and position_sigma_m: one without the other"};

  out.head.clear();
  JsonWriter h(out.head);
  h.open();
  h.key("class");
  h.string("TRACK");
  h.key("target");
  h.string(track.target);
  h.key("seq");

  out.tail.clear();
  JsonWriter w(out.tail);
  w.raw(",");  // the tail continues the head's object after `seq`
  w.key("source_seq");
  w.integer(track.source_seq);
  w.key("t_ns");
  w.integer(track.t_ns);
  if (auto e = numbers(w, "position_m", track.position_m)) return e;
  if (track.position_cov_m2) {
    if (auto e = numbers(w, "position_cov_m2", *track.position_cov_m2)) return e;
    if (auto e = numbers(w, "position_sigma_m", *track.position_sigma_m)) return e;
  }
  if (track.orientation_wxyz) {
    if (auto e = numbers(w, "orientation_wxyz", *track.orientation_wxyz)) return e;
  }
  if (auto e = number(w, "azimuth_deg", track.azimuth_deg)) return e;
  if (auto e = number(w, "elevation_deg", track.elevation_deg)) return e;
  if (auto e = number(w, "encoder_age_ms", track.encoder_age_ms)) return e;
  w.key("calibration");
  w.string(track.calibration);
  w.key("status");
  w.string(track_status_name(track.status));
  w.close();

  if (out.head.size() + kMaxUint64Digits + out.tail.size() > kMaxTrackBytes)
    return WireError{DropReason::oversize, "TRACK: longer than " + std::to_string(kMaxTrackBytes) + " bytes"};
  return std::nullopt;
}

}  // namespace wire

WireResult<std::string> encode_track(const TrackMessage& track) {
  wire::TrackTemplate parts;
  if (auto e = wire::encode_track_template(track, parts)) return std::move(*e);
  std::string datagram;
  parts.assemble(track.seq, datagram);
  return datagram;
}

WireResult<std::string> encode_pose(const PoseMessage& pose) {
  if (auto e = check_string("target", pose.target, kMaxTargetBytes, true)) return std::move(*e);
  std::string out;
  JsonWriter w(out);
  w.open();
  w.key("class");
  w.string("POSE");
  w.key("target");
  w.string(pose.target);
  w.key("seq");
  w.integer(pose.seq);
  w.key("t_ns");
  w.integer(pose.t_ns);
  if (auto e = numbers(w, "position_m", pose.position_m)) return std::move(*e);
  if (pose.position_cov_m2) {
    if (auto e = numbers(w, "position_cov_m2", *pose.position_cov_m2)) return std::move(*e);
  }
  if (pose.orientation_wxyz) {
    if (auto e = numbers(w, "orientation_wxyz", *pose.orientation_wxyz)) return std::move(*e);
  }
  w.close();
  return out;
}

std::string encode_watch(const WatchRequest& watch) {
  std::string out;
  JsonWriter w(out);
  w.open();
  w.key("class");
  w.string("WATCH");
  w.key("enable");
  w.boolean(watch.enable);
  if (watch.cookie) {
    w.key("cookie");
    w.string(*watch.cookie);
  }
  w.close();
  return out;
}

std::string encode_challenge(const ChallengeMessage& challenge) {
  std::string out;
  JsonWriter w(out);
  w.open();
  w.key("class");
  w.string("CHALLENGE");
  w.key("cookie");
  w.string(challenge.cookie);
  w.close();
  return out;
}

std::string encode_version(const VersionMessage& version) {
  std::string out;
  JsonWriter w(out);
  w.open();
  w.key("class");
  w.string("VERSION");
  w.key("release");
  w.string(version.release);
  w.key("proto_major");
  w.integer(version.proto_major);
  w.key("proto_minor");
  w.integer(version.proto_minor);
  w.key("lease_s");
  if (!w.number(version.lease_s)) w.raw("null");
  w.close();
  return out;
}

std::string encode_error(const ErrorMessage& error) {
  std::string out;
  JsonWriter w(out);
  w.open();
  w.key("class");
  w.string("ERROR");
  w.key("message");
  w.string(error.message);
  w.close();
  return out;
}

}  // namespace fieldtrack::daemon
