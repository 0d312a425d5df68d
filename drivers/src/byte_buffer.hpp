// A growable FIFO of received bytes for the parsers: push at the back, consume at the front, and
// an absolute stream offset so a decoded frame can say where on the wire its last byte was (the
// driver turns that into the frame's receive time).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace fieldtrack::drivers {

class ByteBuffer {
 public:
  void push(std::span<const std::uint8_t> bytes) {
    if (head_ > 4096 && head_ * 2 > data_.size()) {
      data_.erase(data_.begin(), data_.begin() + static_cast<std::ptrdiff_t>(head_));
      head_ = 0;
    }
    data_.insert(data_.end(), bytes.begin(), bytes.end());
  }
  std::size_t size() const { return data_.size() - head_; }
  std::uint8_t operator[](std::size_t i) const { return data_[head_ + i]; }
  const std::uint8_t* data() const { return data_.data() + head_; }
  void consume(std::size_t n) {
    head_ += n;
    consumed_ += n;
    if (head_ == data_.size()) {
      data_.clear();
      head_ = 0;
    }
  }
  /// \brief Absolute offset (bytes since construction or reset) of the front byte.
  std::uint64_t front_offset() const { return consumed_; }
  void clear() {
    consumed_ += size();
    data_.clear();
    head_ = 0;
  }

 private:
  std::vector<std::uint8_t> data_;
  std::size_t head_ = 0;
  std::uint64_t consumed_ = 0;
};

}  // namespace fieldtrack::drivers
