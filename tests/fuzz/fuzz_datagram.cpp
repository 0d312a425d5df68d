// The UDP datagram decoders (POSE in; WATCH, and what a subscriber reads back: TRACK, CHALLENGE,
// VERSION, ERROR) over arbitrary bytes. Invariants: a refused datagram has a known reason and a
// detail line; the reason is not_json exactly when the bytes are no JSON (a number beyond a double
// aside, which is non_finite); the detail, escaped as the daemon logs it, is one line of UTF-8; an
// accepted datagram holds what messages.hpp promises (a target of 1..64 bytes, finite numbers, a
// unit quaternion), and its encoding decodes to the same message, bit for bit (the POSE
// quaternion, normalised on decode, to within rounding).
#include <bit>
#include <cmath>
#include <string>

#include <nlohmann/json.hpp>

#include "fieldtrack/protocol/messages.hpp"
#include "fuzz_check.hpp"
#include "logging.hpp"

namespace {

using namespace fieldtrack::daemon;

// One line of well-formed UTF-8 without control characters, checked byte by byte (RFC 3629).
bool one_printable_line(std::string_view text) {
  for (std::size_t i = 0; i < text.size();) {
    const auto b = static_cast<unsigned char>(text[i]);
    if (b < 0x80) {
      if (b < 0x20 || b == 0x7f) return false;
      ++i;
      continue;
    }
    const std::size_t n = b >= 0xf0 ? 4 : b >= 0xe0 ? 3 : 2;
    if (b < 0xc2 || b > 0xf4 || i + n > text.size()) return false;
    std::uint32_t code = b & (0x3fu >> (n - 1));
    for (std::size_t k = 1; k < n; ++k) {
      const auto c = static_cast<unsigned char>(text[i + k]);
      if ((c & 0xc0) != 0x80) return false;
      code = code << 6 | (c & 0x3fu);
    }
    const std::uint32_t lowest[] = {0, 0, 0x80, 0x800, 0x10000};
    if (code < lowest[n] || code > 0x10ffff || (code >= 0xd800 && code <= 0xdfff)) return false;
    if (code >= 0x80 && code <= 0x9f) return false;  // C1 controls
    i += n;
  }
  return true;
}

std::string_view g_datagram;  // the input of the current run, for refused_well

template <class T>
bool refused_well(const WireResult<T>& result) {
  if (result) return false;
  const WireError& e = result.error();
  if (static_cast<std::size_t>(e.reason) >= kDropReasonCount || drop_reason_name(e.reason) == "unknown" ||
      e.detail.empty())
    return false;
  const bool is_json = nlohmann::json::accept(g_datagram);
  if (e.reason == DropReason::not_json && is_json) return false;
  if (e.reason != DropReason::not_json && !is_json && e.reason != DropReason::non_finite) return false;
  return one_printable_line(escape_log_text(e.detail));
}

// Bit for bit: -0.0 is not 0.0 here, the encoder must keep the sign.
template <std::size_t N>
bool same_bits(const std::array<double, N>& a, const std::array<double, N>& b) {
  for (std::size_t i = 0; i < N; ++i) {
    if (std::bit_cast<std::uint64_t>(a[i]) != std::bit_cast<std::uint64_t>(b[i])) return false;
  }
  return true;
}

template <std::size_t N>
bool finite(const std::array<double, N>& a) {
  for (const double v : a) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

void check_target(const std::string& target) {
  FUZZ_CHECK(!target.empty() && target.size() <= kMaxTargetBytes);
}

void check_pose(std::string_view datagram) {
  const auto pose = decode_pose(datagram);
  if (!pose) return FUZZ_CHECK(refused_well(pose));
  const PoseMessage& p = pose.value();
  check_target(p.target);
  FUZZ_CHECK(finite(p.position_m));
  if (p.orientation_wxyz) {
    const auto& q = *p.orientation_wxyz;
    FUZZ_CHECK(finite(q));
    FUZZ_CHECK(std::abs(std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]) - 1.0) < 1e-12);
  }
  const auto encoded = encode_pose(p);
  FUZZ_CHECK(encoded.ok());
  const auto again = decode_pose(encoded.value());
  FUZZ_CHECK(again.ok());
  const PoseMessage& a = again.value();
  FUZZ_CHECK(a.target == p.target && a.seq == p.seq && a.t_ns == p.t_ns &&
             same_bits(a.position_m, p.position_m));
  FUZZ_CHECK(a.orientation_wxyz.has_value() == p.orientation_wxyz.has_value());
  if (p.orientation_wxyz) {
    for (std::size_t i = 0; i < 4; ++i)
      FUZZ_CHECK(std::abs((*a.orientation_wxyz)[i] - (*p.orientation_wxyz)[i]) < 1e-15);
  }
}

void check_track(std::string_view datagram) {
  const auto track = decode_track(datagram);
  if (!track) return FUZZ_CHECK(refused_well(track));
  const TrackMessage& t = track.value();
  check_target(t.target);
  FUZZ_CHECK(t.calibration.size() <= kMaxCalibrationIdBytes);
  const auto encoded = encode_track(t);
  FUZZ_CHECK(encoded.ok() && encoded.value().size() <= kMaxTrackBytes);
  const auto again = decode_track(encoded.value());
  FUZZ_CHECK(again.ok());
  const TrackMessage& a = again.value();
  FUZZ_CHECK(a.target == t.target && a.seq == t.seq && a.source_seq == t.source_seq && a.t_ns == t.t_ns &&
             a.calibration == t.calibration && a.status == t.status);
  FUZZ_CHECK(same_bits(a.position_m, t.position_m));
  FUZZ_CHECK(same_bits(std::array{a.azimuth_deg, a.elevation_deg, a.encoder_age_ms},
                       std::array{t.azimuth_deg, t.elevation_deg, t.encoder_age_ms}));
  FUZZ_CHECK(a.orientation_wxyz.has_value() == t.orientation_wxyz.has_value());
  if (t.orientation_wxyz) FUZZ_CHECK(same_bits(*a.orientation_wxyz, *t.orientation_wxyz));
}

void check_watch(std::string_view datagram) {
  const auto watch = decode_watch(datagram);
  if (!watch) return FUZZ_CHECK(refused_well(watch));
  const auto again = decode_watch(encode_watch(watch.value()));
  FUZZ_CHECK(again.ok() && again.value().enable == watch.value().enable &&
             again.value().cookie == watch.value().cookie);
}

void check_replies(std::string_view datagram) {
  if (const auto c = decode_challenge(datagram)) {
    const auto again = decode_challenge(encode_challenge(c.value()));
    FUZZ_CHECK(again.ok() && again.value().cookie == c.value().cookie);
  } else {
    FUZZ_CHECK(refused_well(c));
  }
  if (const auto v = decode_version(datagram)) {
    const auto again = decode_version(encode_version(v.value()));
    FUZZ_CHECK(again.ok() && again.value().release == v.value().release &&
               again.value().proto_major == v.value().proto_major &&
               again.value().proto_minor == v.value().proto_minor &&
               same_bits(std::array{again.value().lease_s}, std::array{v.value().lease_s}));
  } else {
    FUZZ_CHECK(refused_well(v));
  }
  if (const auto e = decode_error(datagram)) {
    const auto again = decode_error(encode_error(e.value()));
    FUZZ_CHECK(again.ok() && again.value().message == e.value().message);
  } else {
    FUZZ_CHECK(refused_well(e));
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view datagram = fieldtrack::fuzz::as_text({data, size});
  g_datagram = datagram;
  check_pose(datagram);
  check_watch(datagram);
  check_track(datagram);
  check_replies(datagram);
  return 0;
}
