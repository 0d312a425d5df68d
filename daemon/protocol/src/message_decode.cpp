// Decoders of the §2 datagrams (messages.hpp): each one a schema for the flat-object reader plus the
// checks JSON types cannot express (non-empty target, non-zero quaternion, known status).
#include <algorithm>
#include <cmath>

#include "fieldtrack/protocol/messages.hpp"
#include "flat_object_reader.hpp"

namespace fieldtrack::daemon {

namespace {

using wire::FieldKind;
using wire::FieldSpec;
using wire::FieldValue;

WireError bad_value(std::string detail) {
  return {DropReason::bad_value, std::move(detail)};
}

std::optional<WireError> check_target(const std::string& target) {
  if (target.empty()) return bad_value("target: must not be empty");
  return std::nullopt;
}

// A quaternion with a usable norm, normalised; zero (or denormal-small) norms carry no rotation.
WireResult<std::array<double, 4>> unit_quaternion(const std::array<double, 4>& q, std::string_view name) {
  const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (!(norm > 1e-150) || !std::isfinite(norm))
    return bad_value(std::string(name) + ": quaternion norm must be finite and non-zero");
  return std::array<double, 4>{q[0] / norm, q[1] / norm, q[2] / norm, q[3] / norm};
}

// A covariance as the wire packs it (xx, xy, xz, yy, yz, zz) that is a covariance: non-negative
// variances and every principal minor non-negative (positive semi-definite), up to rounding.
std::optional<WireError> check_covariance(const std::array<double, 6>& c, std::string_view name) {
  const double xx = c[0], xy = c[1], xz = c[2], yy = c[3], yz = c[4], zz = c[5];
  if (xx < 0 || yy < 0 || zz < 0) return bad_value(std::string(name) + ": a variance is negative");
  const auto not_psd = [&] { return bad_value(std::string(name) + ": not positive semi-definite"); };
  // Each pair: a correlation within ±1 of its own two variances (1e-9 absorbs the rounding of ±1
  // written in decimal), so a tiny variance cannot hide behind a large one.
  const double sx = std::sqrt(xx), sy = std::sqrt(yy), sz = std::sqrt(zz);
  constexpr double kTolerance = 1e-9;
  if (std::abs(xy) > sx * sy * (1 + kTolerance) || std::abs(xz) > sx * sz * (1 + kTolerance) ||
      std::abs(yz) > sy * sz * (1 + kTolerance))
    return not_psd();
  if (sx == 0 || sy == 0 || sz == 0) return std::nullopt;  // a zero variance with zero covariances
  // The whole: the determinant of the correlation matrix.
  const double r_xy = xy / (sx * sy), r_xz = xz / (sx * sz), r_yz = yz / (sy * sz);
  const double det = 1 + 2 * r_xy * r_xz * r_yz - r_xy * r_xy - r_xz * r_xz - r_yz * r_yz;
  if (det < -kTolerance) return not_psd();
  return std::nullopt;
}

template <std::size_t N>
std::array<double, N> take(const FieldValue& value) {
  std::array<double, N> out{};
  for (std::size_t i = 0; i < N; ++i) out[i] = value.numbers[i];
  return out;
}

}  // namespace

std::string_view drop_reason_name(DropReason reason) {
  switch (reason) {
    case DropReason::oversize:
      return "oversize";
    case DropReason::not_json:
      return "not_json";
    case DropReason::not_object:
      return "not_object";
    case DropReason::wrong_class:
      return "wrong_class";
    case DropReason::missing_field:
      return "missing_field";
    case DropReason::wrong_type:
      return "wrong_type";
    case DropReason::non_finite:
      return "non_finite";
    case DropReason::bad_value:
      return "bad_value";
  }
  return "unknown";
}

std::string_view track_status_name(TrackStatus status) {
  switch (status) {
    case TrackStatus::ok:
      return "ok";
    case TrackStatus::uncalibrated:
      return "uncalibrated";
    case TrackStatus::stale_encoder:
      return "stale_encoder";
    case TrackStatus::extrapolated:
      return "extrapolated";
    case TrackStatus::no_encoder:
      return "no_encoder";
    case TrackStatus::time_uncertain:
      return "time_uncertain";
  }
  return "unknown";
}

std::optional<TrackStatus> parse_track_status(std::string_view name) {
  for (const auto s : {TrackStatus::ok, TrackStatus::uncalibrated, TrackStatus::stale_encoder,
                       TrackStatus::extrapolated, TrackStatus::no_encoder, TrackStatus::time_uncertain}) {
    if (track_status_name(s) == name) return s;
  }
  return std::nullopt;
}

WireResult<PoseMessage> decode_pose(std::string_view datagram) {
  static constexpr FieldSpec kSpecs[] = {
      {"target", FieldKind::string, true, kMaxTargetBytes},
      {"seq", FieldKind::uint64, true},
      {"t_ns", FieldKind::int64, true},
      {"position_m", FieldKind::numbers, true, 3},
      {"orientation_wxyz", FieldKind::numbers, false, 4},
      {"position_cov_m2", FieldKind::numbers, false, 6},
  };
  std::array<FieldValue, std::size(kSpecs)> v;
  if (auto error = wire::read_flat_object(datagram, "POSE", kSpecs, v)) return std::move(*error);
  if (auto error = check_target(v[0].text)) return std::move(*error);

  PoseMessage pose;
  pose.target = std::move(v[0].text);
  pose.seq = v[1].u64;
  pose.t_ns = v[2].i64;
  pose.position_m = take<3>(v[3]);
  if (v[4].present) {
    auto q = unit_quaternion(take<4>(v[4]), "orientation_wxyz");
    if (!q) return q.error();
    pose.orientation_wxyz = q.value();
  }
  if (v[5].present) {
    const auto c = take<6>(v[5]);
    if (auto error = check_covariance(c, "position_cov_m2")) return std::move(*error);
    pose.position_cov_m2 = c;
  }
  return pose;
}

WireResult<TrackMessage> decode_track(std::string_view datagram) {
  static constexpr FieldSpec kSpecs[] = {
      {"target", FieldKind::string, true, kMaxTargetBytes},
      {"seq", FieldKind::uint64, true},
      {"source_seq", FieldKind::uint64, true},
      {"t_ns", FieldKind::int64, true},
      {"position_m", FieldKind::numbers, true, 3},
      {"orientation_wxyz", FieldKind::numbers, false, 4},
      {"azimuth_deg", FieldKind::number, true},
      {"elevation_deg", FieldKind::number, true},
      {"encoder_age_ms", FieldKind::number, true},
      {"calibration", FieldKind::string, true, kMaxCalibrationIdBytes},
      {"status", FieldKind::string, true, 32},
      {"position_cov_m2", FieldKind::numbers, false, 6},
      {"position_sigma_m", FieldKind::numbers, false, 3},
  };
  std::array<FieldValue, std::size(kSpecs)> v;
  if (auto error = wire::read_flat_object(datagram, "TRACK", kSpecs, v)) return std::move(*error);
  if (auto error = check_target(v[0].text)) return std::move(*error);
  const auto status = parse_track_status(v[10].text);
  if (!status) return bad_value("status: unknown value \"" + v[10].text + "\"");

  TrackMessage track;
  track.target = std::move(v[0].text);
  track.seq = v[1].u64;
  track.source_seq = v[2].u64;
  track.t_ns = v[3].i64;
  track.position_m = take<3>(v[4]);
  if (v[5].present) track.orientation_wxyz = take<4>(v[5]);  // as sent: the daemon wrote it unit
  track.azimuth_deg = v[6].numbers[0];
  track.elevation_deg = v[7].numbers[0];
  track.encoder_age_ms = v[8].numbers[0];
  track.calibration = std::move(v[9].text);
  track.status = *status;
  if (v[11].present != v[12].present)
    return bad_value("position_cov_m2 and position_sigma_m: one without the other");
  if (v[11].present) {
    const auto c = take<6>(v[11]);
    if (auto error = check_covariance(c, "position_cov_m2")) return std::move(*error);
    track.position_cov_m2 = c;
    track.position_sigma_m = take<3>(v[12]);
  }
  return track;
}

WireResult<WatchRequest> decode_watch(std::string_view datagram) {
  static constexpr FieldSpec kSpecs[] = {
      {"enable", FieldKind::boolean, true},
      {"cookie", FieldKind::string, false, kMaxCookieBytes},
  };
  std::array<FieldValue, std::size(kSpecs)> v;
  if (auto error = wire::read_flat_object(datagram, "WATCH", kSpecs, v)) return std::move(*error);
  WatchRequest watch;
  watch.enable = v[0].flag;
  if (v[1].present) watch.cookie = std::move(v[1].text);
  return watch;
}

WireResult<ChallengeMessage> decode_challenge(std::string_view datagram) {
  static constexpr FieldSpec kSpecs[] = {{"cookie", FieldKind::string, true, kMaxCookieBytes}};
  std::array<FieldValue, std::size(kSpecs)> v;
  if (auto error = wire::read_flat_object(datagram, "CHALLENGE", kSpecs, v)) return std::move(*error);
  if (v[0].text.empty()) return bad_value("cookie: must not be empty");
  return ChallengeMessage{std::move(v[0].text)};
}

WireResult<VersionMessage> decode_version(std::string_view datagram) {
  static constexpr FieldSpec kSpecs[] = {
      {"release", FieldKind::string, true, 64},
      {"proto_major", FieldKind::int64, true},
      {"proto_minor", FieldKind::int64, true},
      {"lease_s", FieldKind::number, false},
  };
  std::array<FieldValue, std::size(kSpecs)> v;
  if (auto error = wire::read_flat_object(datagram, "VERSION", kSpecs, v)) return std::move(*error);
  VersionMessage version;
  version.release = std::move(v[0].text);
  if (v[1].i64 < 0 || v[1].i64 > 1000 || v[2].i64 < 0 || v[2].i64 > 1000)
    return bad_value("proto_major/proto_minor: expected 0..1000");
  version.proto_major = static_cast<int>(v[1].i64);
  version.proto_minor = static_cast<int>(v[2].i64);
  if (v[3].present) version.lease_s = v[3].numbers[0];
  return version;
}

WireResult<ErrorMessage> decode_error(std::string_view datagram) {
  static constexpr FieldSpec kSpecs[] = {{"message", FieldKind::string, true, 256}};
  std::array<FieldValue, std::size(kSpecs)> v;
  if (auto error = wire::read_flat_object(datagram, "ERROR", kSpecs, v)) return std::move(*error);
  return ErrorMessage{std::move(v[0].text)};
}

}  // namespace fieldtrack::daemon
