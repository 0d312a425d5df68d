// The serial transport shared by every protocol: libserial opens and configures the line, then
// Boost.Asio does all I/O asynchronously on a duplicate of the descriptor.
//
// Why the duplicate: with Debian's libserial 1.0.0, Close() after a hang-up throws (EIO while
// restoring the old termios) and leaves the port open, and the noexcept destructor then calls
// Close() again and aborts the process. So a LibSerial::SerialPort never outlives the open call:
// it configures the line, the settings are read back, the fd is duplicated, and the SerialPort is
// closed while the line is still healthy; the settings are then re-applied on the duplicate (Close
// restores the old ones). From then on only the duplicate exists, and losing the device only ever
// means closing a plain descriptor. VMIN stays 1 (with O_NONBLOCK, VMIN 0 makes an idle line read
// as end-of-file). End-of-file or any read/write error means the device went away.
#pragma once

#include <array>
#include <boost/asio/io_context.hpp>
#include <boost/asio/posix/stream_descriptor.hpp>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "fieldtrack/drivers/config.hpp"
#include "fieldtrack/drivers/host_clock.hpp"

namespace fieldtrack::drivers {

/// \brief Opens \p path and configures it per \p config; returns a descriptor you own, or -1 and
/// an error message. Never blocks (O_NONBLOCK open, TCSANOW).
int open_serial(const SerialConfig& config, std::string& error);

class SerialTransport {
 public:
  using ReadHandler = std::function<void(std::span<const std::uint8_t>, SteadyTime)>;
  using LossHandler = std::function<void(const std::string& reason)>;

  SerialTransport(boost::asio::io_context& io, ReadHandler on_read, LossHandler on_loss);
  ~SerialTransport();
  SerialTransport(const SerialTransport&) = delete;
  SerialTransport& operator=(const SerialTransport&) = delete;

  /// \brief Opens and starts reading; nullopt on success, else why it failed.
  std::optional<std::string> open(const SerialConfig& config);
  /// \brief Queues bytes; dropped (and counted) when closed or when the queue is full.
  void write(std::span<const std::uint8_t> bytes);
  /// \brief Closes the descriptor at once; pending handlers are silenced.
  void close();
  bool is_open() const { return descriptor_.is_open(); }
  std::uint64_t writes_dropped() const { return writes_dropped_; }

 private:
  void start_read();
  void start_write();
  void lose(const std::string& reason);

  boost::asio::posix::stream_descriptor descriptor_;
  ReadHandler on_read_;
  LossHandler on_loss_;
  std::array<std::uint8_t, 4096> read_buffer_{};
  std::deque<std::vector<std::uint8_t>> write_queue_;
  bool writing_ = false;
  std::uint64_t generation_ = 0;
  std::uint64_t writes_dropped_ = 0;
  std::shared_ptr<int> alive_ = std::make_shared<int>(0);
};

}  // namespace fieldtrack::drivers
