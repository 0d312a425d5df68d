// The conversation of a polled head, whatever its protocol: one query in flight with a deadline
// (an unanswered one is counted as a timeout), position polls that alternate pan and tilt at the
// configured poll period, and the axis readings paired into samples (polled_pairing.hpp). A
// protocol's session keeps only its own words: what a query is on the wire, and which reply
// answers it.
//
// Pairing replies with queries (docs/drivers.md, "Polled protocols: replies and time"): only a
// reply to the query in flight, whose first byte came after the query's last byte left and which
// arrived before the query's deadline, is a reading; anything else well-formed is unsolicited,
// counted and dropped (a second controller on the bus, a reply read after its query timed out).
// A reading's encoders latched after the query's last byte left (lo) and no later than the reply's
// arrival less its transmission time and fixed_latency (hi): it is stamped at the middle of
// [lo, hi], with half the width as its uncertainty, so a reply read late is stamped at most that
// far off and says so.
#pragma once

#include <algorithm>
#include <chrono>
#include <deque>
#include <optional>
#include <span>

#include "parsed_session.hpp"
#include "polled_pairing.hpp"

namespace fieldtrack::drivers {

template <class Parser, class Query>
class PolledSession : public ParsedSession<Parser> {
 public:
  using Axis = PolledPairing::Axis;

  std::optional<SteadyTime> deadline() const override { return in_flight_ ? deadline_ : next_poll_; }

 protected:
  PolledSession(const DriverConfig& config, SessionHost& host)
      : ParsedSession<Parser>(config, host),
        pairing_(std::chrono::milliseconds(500) + 4 * config.reply_timeout) {}

  /// \brief A fresh line: nothing buffered, paired or in flight, and a poll due at once.
  void restart(SteadyTime now) {
    this->parser_.reset();
    pairing_.reset();
    unanswered_.clear();
    in_flight_.reset();
    next_poll_ = now;
  }

  /// \brief Sends \p bytes as \p query, which is then in flight until answered or reply_timeout.
  void send(Query query, std::span<const std::uint8_t> bytes, SteadyTime now) {
    this->host_.send(bytes);
    in_flight_ = std::move(query);
    query_end_ = now + this->timing_.character_time * static_cast<std::int64_t>(bytes.size());
    deadline_ = now + this->config_.reply_timeout;
  }
  const std::optional<Query>& in_flight() const { return in_flight_; }
  /// \brief The query in flight has its reply: returns it, and nothing is in flight any more.
  std::optional<Query> answered() { return std::exchange(in_flight_, std::nullopt); }
  /// \brief If the query in flight has gone unanswered past its deadline, counts the timeout and
  /// returns it; nothing is in flight afterwards.
  std::optional<Query> expired(SteadyTime now) {
    if (!in_flight_ || now < deadline_) return std::nullopt;
    ++this->host_.counters().timeouts;
    unanswered_.push_back(query_end_);  // its reply may still come, late
    ask_again();
    return answered();
  }
  /// \brief Whether a reply of \p length bytes ending at \p end_offset, read at \p rx, can answer
  /// the query in flight: it must have begun after the query's last byte left (a reply that began
  /// earlier answers an older query) and arrived before the query's deadline (checked first, with
  /// expired(), so that a late reply finds nothing in flight).
  bool answers_in_flight(SteadyTime rx, std::uint64_t end_offset, std::size_t length) {
    expired(rx);
    if (!in_flight_) return false;
    const SteadyTime first_byte =
        this->frame_end(rx, end_offset) - this->timing_.character_time * static_cast<std::int64_t>(length);
    return first_byte >= query_end_;
  }
  /// \brief A well-formed frame that answers nothing in flight: counted and dropped.
  void unsolicited() {
    ++this->host_.counters().unsolicited;
    if (!unanswered_.empty()) unanswered_.pop_front();  // most likely one of the late replies
    this->discard();
  }

  /// \brief The axis to poll if a position poll is due at \p now (and then the next is scheduled).
  std::optional<Axis> poll_due(SteadyTime now) {
    if (now < next_poll_) return std::nullopt;
    const Axis axis = next_axis_;
    last_polled_ = axis;
    next_axis_ = axis == Axis::kPan ? Axis::kTilt : Axis::kPan;
    next_poll_ = now + this->config_.poll_period;
    return axis;
  }
  void poll_pan_next() { next_axis_ = Axis::kPan; }
  /// \brief The last position poll got no usable reading: poll that axis again, so that the
  /// pairing still brackets the other axis's last reading and the lost reply costs one poll cycle.
  void ask_again() { next_axis_ = last_polled_; }

  /// \brief One axis reading from the reply (of \p length bytes ending at \p end_offset) to the
  /// query last sent; delivers the sample it completes, if any. Stamped at the middle of the
  /// interval in which the encoders can have latched (see the top of this file).
  void reading(Axis axis, double deg, SteadyTime rx, std::uint64_t end_offset, std::size_t length) {
    const SteadyTime end = this->frame_end(rx, end_offset);
    // Replies carry no tag. While a timed-out query's reply may still come (a stall releases it
    // late), this reply may be that one and not the answer to the query in flight: it is bracketed
    // from the oldest such query, so a late reply widens its bracket instead of narrowing it.
    while (!unanswered_.empty() && end - unanswered_.front() > kLateReplyWindow) unanswered_.pop_front();
    SteadyTime lo = query_end_;
    if (!unanswered_.empty()) {
      lo = std::min(lo, unanswered_.front());
      unanswered_.pop_front();
    }
    // A reply quicker than fixed_latency allows (set too high) leaves lo as the one bound.
    const SteadyTime hi = std::max(this->timing_.latched(end, length), lo);
    const auto half = (hi - lo) / 2;
    if (auto sample = pairing_.push(axis, lo + half, end, deg, half)) this->host_.deliver(*sample);
  }

  /// \brief Samples per second when one poll takes \p cycle on the line, or the poll period if longer.
  double nominal_rate_hz(std::chrono::nanoseconds cycle) const {
    const auto period = std::max<std::chrono::nanoseconds>(cycle, this->config_.poll_period);
    return 1.0 / std::chrono::duration<double>(period).count();
  }

 private:
  /// A timed-out query's reply is expected no later than this; after it, it counts as lost.
  static constexpr std::chrono::seconds kLateReplyWindow{3};

  PolledPairing pairing_;
  std::deque<SteadyTime> unanswered_;  // when each timed-out query left whose reply has not come
  std::optional<Query> in_flight_;
  SteadyTime query_end_{};  // when the last byte of the query last sent left, at the earliest
  SteadyTime deadline_{};
  SteadyTime next_poll_{};
  Axis next_axis_ = Axis::kPan;
  Axis last_polled_ = Axis::kPan;
};

}  // namespace fieldtrack::drivers
