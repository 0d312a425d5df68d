// The datagrams of interfaces.md §2 as plain structs, with their decoders and encoders: POSE in,
// TRACK out, and the WATCH / CHALLENGE / VERSION / ERROR handshake. One JSON object per datagram.
// The decoders never throw and never half-use a datagram: they return the whole message or a typed
// reason (DropReason) with a line naming the field. The JSON library stays in the .cpp files.
//
// Wire details this project fixes beyond §2:
// - Unknown members are skipped whatever they hold; a known member given twice is bad_value.
// - Integers are read exactly (never through a double): `seq`, `source_seq` unsigned 64-bit,
//   `t_ns` signed 64-bit; `1234.0` or `1e3` for an integer is wrong_type.
// - A number too large for a double (`1e999`) is non_finite; JSON has no NaN, so `null` or the
//   string "NaN" in place of a number is wrong_type.
// - TRACK omits `orientation_wxyz` when the POSE had none. Doubles are written in the shortest form
//   that reads back to the same bits (std::to_chars), always with a '.' or an exponent.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "fieldtrack/transforms/result.hpp"

namespace fieldtrack::daemon {

/// Bound on `target` (bytes of UTF-8), so a TRACK always fits one datagram.
inline constexpr std::size_t kMaxTargetBytes = 64;
/// Bound on TRACK's `calibration` id, whose characters are printable ASCII other than `"` and `\`
/// (the daemon's ids are letters, digits, `.`, `_`, `-`), so it is never escaped. With
/// kMaxTargetBytes, even a target made of control characters (6 bytes each when escaped) leaves the
/// largest TRACK, covariance included, under kMaxTrackBytes.
inline constexpr std::size_t kMaxCalibrationIdBytes = 64;
/// Bound on a WATCH cookie.
inline constexpr std::size_t kMaxCookieBytes = 64;
/// A TRACK never exceeds this: one datagram below a 1500-byte MTU, IPv6 and UDP headers included.
inline constexpr std::size_t kMaxTrackBytes = 1400;

/// Why a datagram was dropped (or a message could not be encoded). Values index counter arrays.
enum class DropReason : std::uint8_t {
  oversize,       ///< longer than the configured maximum datagram (also when truncated on receipt)
  not_json,       ///< empty, not UTF-8 JSON, or bytes after the object
  not_object,     ///< valid JSON, but not an object
  wrong_class,    ///< `class` is a string but not the class this socket accepts
  missing_field,  ///< a required member (`class` included) is absent
  wrong_type,     ///< a member has the wrong JSON type (`null` for a number, 1.5 for an integer, ...)
  non_finite,     ///< a number that is not finite (1e999)
  bad_value,      ///< right type, unusable value: empty or too long string, wrong array length,
                  ///< zero-norm quaternion, integer out of range, duplicate member, unknown status
};
inline constexpr std::size_t kDropReasonCount = 8;

/// \brief The counter / log name of a reason, e.g. "non_finite".
std::string_view drop_reason_name(DropReason reason);

/// A rejected datagram: the typed reason and a line naming the field, e.g.
/// `position_m[1]: expected a number, got string`.
struct WireError {
  DropReason reason;
  std::string detail;
};

/// Either a message or the WireError that prevented it.
template <typename T>
using WireResult = fieldtrack::Result<T, WireError>;

/// POSE: the target's pose in the camera frame C, as the vision system sent it.
struct PoseMessage {
  std::string target;                  ///< non-empty, at most kMaxTargetBytes
  std::uint64_t seq = 0;               ///< the sender's sequence number
  std::int64_t t_ns = 0;               ///< exposure time, UNIX nanoseconds
  std::array<double, 3> position_m{};  ///< p_C of the target, finite
  /// The vision system's covariance of position_m (m², camera frame): xx, xy, xz, yy, yz, zz, a
  /// positive semi-definite matrix. Absent: the daemon's default model (docs/config.md, `camera`).
  std::optional<std::array<double, 6>> position_cov_m2;
  std::optional<std::array<double, 4>> orientation_wxyz;  ///< unit quaternion (normalised on decode)
};

/// Why a TRACK is not to be trusted; `ok` when it is.
enum class TrackStatus : std::uint8_t {
  ok,
  uncalibrated,   ///< no live calibration: position_m is in R, not G
  stale_encoder,  ///< the newest encoder sample is too old for t_ns
  extrapolated,   ///< t_ns lies outside the encoder history; angles extrapolated
  no_encoder,     ///< no encoder samples at all
  /// the encoder samples' time stamps may be off by more than the live path's bounds allow
  time_uncertain,
};

/// \brief "ok", "uncalibrated", "stale_encoder", "extrapolated", "no_encoder", "time_uncertain".
std::string_view track_status_name(TrackStatus status);
/// \brief The status with that wire name, or nullopt.
std::optional<TrackStatus> parse_track_status(std::string_view name);

/// TRACK: the same target in the field frame G.
struct TrackMessage {
  std::string target;
  std::uint64_t seq = 0;  ///< per destination; the publisher fills it in
  std::uint64_t source_seq = 0;
  std::int64_t t_ns = 0;
  std::array<double, 3> position_m{};
  /// Covariance of position_m (m², frame G, or R when uncalibrated): xx, xy, xz, yy, yz, zz; and the
  /// square roots of its diagonal. Absent in a TRACK without a covariance (no_encoder).
  std::optional<std::array<double, 6>> position_cov_m2;
  std::optional<std::array<double, 3>> position_sigma_m;
  std::optional<std::array<double, 4>> orientation_wxyz;
  double azimuth_deg = 0.0;    ///< encoder azimuth interpolated at t_ns
  double elevation_deg = 0.0;  ///< encoder elevation interpolated at t_ns
  double encoder_age_ms = 0.0;
  std::string calibration;  ///< id of the calibration used; at most kMaxCalibrationIdBytes
  TrackStatus status = TrackStatus::ok;
};

/// WATCH: a subscription request (`enable` required, `cookie` optional).
struct WatchRequest {
  bool enable = true;
  std::optional<std::string> cookie;
};

/// CHALLENGE: the daemon's answer to a WATCH without a valid cookie.
struct ChallengeMessage {
  std::string cookie;
};

/// VERSION: sent once to a new subscriber. `lease_s` is this project's addition: how long a
/// subscription lasts without a renewing WATCH.
struct VersionMessage {
  std::string release;
  int proto_major = 1;
  int proto_minor = 0;
  double lease_s = 30.0;
};

/// ERROR: a short refusal sent only to a source that proved its address (valid cookie).
struct ErrorMessage {
  std::string message;
};

/// \brief Decodes a POSE datagram. Orientation, when present, must have a non-zero norm and comes
/// back normalised.
WireResult<PoseMessage> decode_pose(std::string_view datagram);
/// \brief Decodes a TRACK datagram (for `fieldtrack watch` and tests).
WireResult<TrackMessage> decode_track(std::string_view datagram);
WireResult<WatchRequest> decode_watch(std::string_view datagram);
WireResult<ChallengeMessage> decode_challenge(std::string_view datagram);
WireResult<VersionMessage> decode_version(std::string_view datagram);
WireResult<ErrorMessage> decode_error(std::string_view datagram);

/// \brief The TRACK datagram, fields in the order of §2. Fails (non_finite, bad_value, oversize)
/// when a number is not finite, a string is over its bound, or the datagram would exceed
/// kMaxTrackBytes.
WireResult<std::string> encode_track(const TrackMessage& track);
/// \brief A POSE datagram (for the simulator, tests and benchmarks).
WireResult<std::string> encode_pose(const PoseMessage& pose);
std::string encode_watch(const WatchRequest& watch);
std::string encode_challenge(const ChallengeMessage& challenge);
std::string encode_version(const VersionMessage& version);
std::string encode_error(const ErrorMessage& error);

}  // namespace fieldtrack::daemon
