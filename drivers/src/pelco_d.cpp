// Pelco-D framing and angle words (see pelco_d.hpp for the frame layout).
#include "pelco_d.hpp"

#include <cmath>

namespace fieldtrack::drivers::pelco {
namespace {

std::uint8_t checksum(const std::uint8_t* body) {
  unsigned sum = 0;
  for (int i = 0; i < 5; ++i) sum += body[i];
  return static_cast<std::uint8_t>(sum & 0xFFu);
}

}  // namespace

Bytes encode(std::uint8_t address, std::uint8_t cmd1, std::uint8_t cmd2, std::uint16_t data) {
  Bytes b{kSync,
          address,
          cmd1,
          cmd2,
          static_cast<std::uint8_t>(data >> 8),
          static_cast<std::uint8_t>(data & 0xFF),
          0};
  b[6] = checksum(&b[1]);
  return b;
}

std::uint16_t pan_to_centideg(double pan_deg) {
  long c = std::lround(pan_deg * 100.0) % 36000;
  if (c < 0) c += 36000;
  return static_cast<std::uint16_t>(c);
}

double pan_from_centideg(std::uint16_t centideg) {
  return centideg / 100.0;
}

std::uint16_t tilt_to_centideg(double elevation_deg) {
  const long c = std::lround(elevation_deg * 100.0);
  if (c > 0) return static_cast<std::uint16_t>(36000 - c);
  return static_cast<std::uint16_t>(-c);
}

std::optional<double> tilt_from_centideg(std::uint16_t centideg, double max_down_deg) {
  const double deg = centideg / 100.0;
  if (deg <= max_down_deg) return -deg;
  if (deg >= 270.0 && deg < 360.0) return 360.0 - deg;
  return std::nullopt;
}

void Parser::skip(std::size_t n) {
  buffer_.consume(n);
  stats_.bytes_skipped += n;
}

std::optional<Frame> Parser::next() {
  while (buffer_.size() > 0) {
    if (buffer_[0] != kSync) {
      std::size_t n = 1;
      while (n < buffer_.size() && buffer_[n] != kSync) ++n;
      skip(n);
      continue;
    }
    if (buffer_.size() < kFrameSize) return std::nullopt;
    const std::uint8_t* p = buffer_.data();
    if (checksum(p + 1) != p[6]) {
      const std::uint64_t start = buffer_.front_offset();
      if (start >= suppress_until_) {
        ++stats_.checksum_errors;
        suppress_until_ = start + kFrameSize;
      }
      skip(1);
      continue;
    }
    Frame f{p[1], p[2], p[3], p[4], p[5], buffer_.front_offset() + kFrameSize};
    buffer_.consume(kFrameSize);
    ++stats_.frames_ok;
    return f;
  }
  return std::nullopt;
}

void Parser::reset() {
  stats_.bytes_skipped += buffer_.size();
  buffer_.clear();
  suppress_until_ = buffer_.front_offset();
}

}  // namespace fieldtrack::drivers::pelco
