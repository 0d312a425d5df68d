// `fieldtrack watch` as a user runs it, against the daemon's real TRACK publisher (daemon/service) on
// loopback: the WATCH handshake, every TRACK printed as published, the subscription ended by
// `enable: false` (after --seconds and after SIGINT/SIGTERM), the plain view, an ERROR reply, no
// answer, and a scripted daemon that sends malformed datagrams and seq gaps.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <csignal>
#include <cstdio>
#include <future>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include "fake_daemon.hpp"
#include "fieldtrack/launch/loopback_udp.hpp"
#include "fieldtrack/protocol/messages.hpp"
#include "subprocess.hpp"
#include "track_publisher.hpp"
#include "watch_view.hpp"

namespace fieldtrack {
namespace {

using namespace std::chrono_literals;
using daemon::TrackMessage;
using testing::run_process;

const std::string kCli = FIELDTRACK_BINARY_DIR "/bin/fieldtrack";
constexpr daemon::SipHashKey kKey = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16};

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

bool is_one_error_line(const std::string& err) {
  return err.rfind("fieldtrack: error: ", 0) == 0 && err.find('\n') == err.size() - 1;
}

TrackMessage track(std::uint64_t n) {
  TrackMessage t;
  t.target = "A1";
  t.source_seq = 1000 + n;
  t.t_ns = 1765620000123456789 + static_cast<std::int64_t>(n) * 10'000'000;
  t.position_m = {12.3 + 0.001 * static_cast<double>(n), 845.1, 41.7 + 0.5 * static_cast<double>(n)};
  t.azimuth_deg = -3.51;
  t.elevation_deg = 2.94;
  t.encoder_age_ms = 1.2;
  t.calibration = "cal-1";
  return t;
}

// The daemon's TrackPublisher on its own io_context thread, publishing one TRACK every 10 ms and
// keeping those that reached a subscriber. The destructor's join needs the io thread to run out of
// work, so the tick must not re-arm once stopped, and timer_.cancel() alone does not ensure that: a
// wait already due may have its completion queued behind the stop, where cancel() cannot take it
// back and it runs with success (Asio's note on basic_waitable_timer::cancel). The tick checks
// stopped_, as Daemon's timers check running_.
class LivePublisher {
 public:
  explicit LivePublisher(std::size_t max_subscribers = 16)
      : guard_(io_.get_executor()), publisher_(io_, config(max_subscribers), "0.1.0", kKey), timer_(io_) {
    publisher_.start();
    arm();
    thread_ = std::thread([this] { io_.run(); });
  }
  ~LivePublisher();
  LivePublisher(const LivePublisher&) = delete;
  LivePublisher& operator=(const LivePublisher&) = delete;

  std::string port() const { return std::to_string(publisher_.local_port()); }
  /// Only from within on_io().
  daemon::TrackPublisher& publisher() { return publisher_; }

  // Runs \p f on the io thread and returns its result (the publisher is not thread-safe).
  template <typename F>
  auto on_io(F f) {
    std::packaged_task<decltype(f())()> task(std::move(f));
    auto result = task.get_future();
    boost::asio::post(io_, [&task] { task(); });
    return result.get();
  }
  /// Queues \p f on the io thread and returns at once.
  template <typename F>
  void post(F f) {
    boost::asio::post(io_, std::move(f));
  }

  /// On the io thread: no more ticks, the publisher closed. The waits timer_.cancel() took back:
  /// 0 when the next tick was already due and its completion queued (or nothing was armed).
  std::size_t stop() {
    stopped_ = true;
    const std::size_t cancelled = timer_.cancel();
    publisher_.stop();
    return cancelled;
  }
  /// On the io thread: when the next tick is due.
  std::chrono::steady_clock::time_point next_tick() const { return timer_.expiry(); }

  /// The TRACKs sent so far, read on the io thread: one the watch printed was sent by a tick that
  /// has finished (and recorded it) by then, even when the io thread was preempted between the
  /// send and the record.
  std::vector<TrackMessage> sent() {
    return on_io([this] { return sent_; });
  }

 private:
  static daemon::TrackPublisherConfig config(std::size_t max_subscribers) {
    daemon::TrackPublisherConfig c;
    c.port = 0;
    c.watch.max_subscribers = max_subscribers;
    return c;
  }
  void arm() {
    timer_.expires_after(10ms);
    timer_.async_wait([this](const boost::system::error_code& ec) {
      if (ec || stopped_) return;
      const TrackMessage t = track(next_++);
      if (publisher_.publish(t) > 0) sent_.push_back(t);
      arm();
    });
  }

  boost::asio::io_context io_;
  boost::asio::executor_work_guard<boost::asio::io_context::executor_type> guard_;
  daemon::TrackPublisher publisher_;
  boost::asio::steady_timer timer_;
  std::thread thread_;
  // Only touched on the io thread.
  bool stopped_ = false;
  std::vector<TrackMessage> sent_;
  std::uint64_t next_ = 1;
};

LivePublisher::~LivePublisher() {
  on_io([this] { return stop(); });
  guard_.reset();
  thread_.join();
}

// The fixture's stop in the order that hung CliWatch tests until the ctest timeout on a loaded
// machine: the next tick due, its completion taken from the timer queue together with the stop
// and queued behind it. Within one io_context handler the tick is made due (it is not a guess at
// a duration: the wait ends at the timer's own expiry); the stop posted from there runs after the
// reactor's next pass, which queues the tick after it. Rarely the reactor misses the expiry by
// microseconds (cancel() then takes the wait back): that attempt proves nothing and is repeated.
TEST(CliWatch, LivePublisherStopsWithItsNextTickAlreadyQueued) {
  bool queued_tick_seen = false;
  for (int attempt = 0; attempt < 20 && !queued_tick_seen; ++attempt) {
    LivePublisher live;
    std::promise<std::size_t> stopped;
    live.on_io([&] {
      std::this_thread::sleep_until(live.next_tick());
      live.post([&] { stopped.set_value(live.stop()); });
      return 0;
    });
    queued_tick_seen = stopped.get_future().get() == 0;
    // Posted after the stop ran, so after the tick queued behind it: nothing may wait any more.
    // (Cancelling here also lets a broken fixture's destructor join instead of hanging.)
    EXPECT_EQ(live.on_io([&] { return live.stop(); }), 0u) << "the tick re-armed after the stop";
  }
  EXPECT_TRUE(queued_tick_seen) << "never saw a tick queued behind the stop: the test checked nothing";
}

// Every stdout line is a TRACK, in order, equal to what was published, none missing but the few
// still in flight when the watch ended.
void expect_printed_as_published(const std::vector<std::string>& lines,
                                 const std::vector<TrackMessage>& sent) {
  ASSERT_GE(lines.size(), 5u);
  ASSERT_LE(lines.size(), sent.size());
  EXPECT_LE(sent.size() - lines.size(), 5u) << "TRACKs the watch did not print";
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const auto t = daemon::decode_track(lines[i]);
    ASSERT_TRUE(t) << lines[i];
    EXPECT_EQ(t.value().seq, i + 1);
    EXPECT_EQ(t.value().source_seq, sent[i].source_seq);
    EXPECT_EQ(t.value().t_ns, sent[i].t_ns);
    EXPECT_EQ(t.value().position_m, sent[i].position_m);
    EXPECT_EQ(t.value().target, "A1");
    EXPECT_EQ(t.value().calibration, "cal-1");
    EXPECT_EQ(t.value().status, daemon::TrackStatus::ok);
  }
}

// One CHALLENGE, one subscription, ended by enable:false (not by the lease: it has 30 s left).
void expect_one_subscription_cancelled(LivePublisher& live) {
  // The last WATCH may still be in the socket when the watch has exited: wait for it, bounded.
  auto stats = live.on_io([&] { return live.publisher().subscription_stats(); });
  for (int i = 0; i < 200 && stats.unsubscribed == 0; ++i) {
    std::this_thread::sleep_for(10ms);
    stats = live.on_io([&] { return live.publisher().subscription_stats(); });
  }
  EXPECT_EQ(stats.challenged, 1u) << "one WATCH without a cookie";
  EXPECT_EQ(stats.subscribed, 1u) << "one WATCH with it";
  EXPECT_EQ(stats.unsubscribed, 1u) << "enable:false on the way out";
  EXPECT_EQ(stats.stale_cookies, 0u);
  EXPECT_EQ(stats.expired, 0u);
  EXPECT_EQ(live.on_io([&] { return live.publisher().destinations().size(); }), 0u) << "no subscriber left";
  EXPECT_EQ(live.on_io([&] { return live.publisher().stats().replies_sent; }), 2u) << "CHALLENGE, VERSION";
}

TEST(CliWatch, JsonPrintsEveryPublishedTrackAndUnsubscribesAfterSeconds) {
  LivePublisher live;
  const auto r = run_process({kCli, "watch", "--json", "--port", live.port(), "--seconds", "1"});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  expect_printed_as_published(lines_of(r.out), live.sent());
  expect_one_subscription_cancelled(live);
  EXPECT_NE(r.err.find(" of 1 target from 127.0.0.1:" + live.port()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("; 0 lost (seq gaps); 0 malformed datagrams\n"), std::string::npos) << r.err;
}

// With --socket, the address and port come from the daemon's status: publish.address 0.0.0.0 (every
// address) is watched on loopback, at publish.port.
TEST(CliWatch, SocketAsksTheDaemonForItsPublishAddressAndPort) {
  LivePublisher live;
  testing::FakeDaemon fake;
  fake.answer("status", {{"publish", {{"address", "0.0.0.0"}, {"port", std::stoi(live.port())}}}});
  fake.start();
  const auto r = run_process({kCli, "watch", "--json", "--socket=" + fake.socket_path(), "--seconds=1"});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_EQ(fake.commands(), std::vector<std::string>{"status"});
  expect_printed_as_published(lines_of(r.out), live.sent());
  expect_one_subscription_cancelled(live);
  EXPECT_NE(r.err.find(" of 1 target from 127.0.0.1:" + live.port()), std::string::npos) << r.err;

  // --port still wins over the daemon's word; nothing listens on the status's port 9.
  testing::FakeDaemon elsewhere;
  elsewhere.answer("status", {{"publish", {{"address", "127.0.0.1"}, {"port", 9}}}});
  elsewhere.start();
  const auto both = run_process({kCli, "watch", "--json", "--socket", elsewhere.socket_path(), "--port",
                                 live.port(), "--seconds", "1"});
  ASSERT_EQ(both.exit_status, 0) << both.err;
  EXPECT_NE(both.err.find(" from 127.0.0.1:" + live.port()), std::string::npos) << both.err;

  const auto none = run_process({kCli, "watch", "--socket", fake.directory() + "/none.sock"});
  EXPECT_EQ(none.exit_status, 1);
  EXPECT_EQ(none.err.rfind("fieldtrack: error: cannot connect to " + fake.directory() + "/none.sock", 0), 0u)
      << none.err;
}

// SIGHUP is what a closed terminal sends: it cancels the subscription as SIGTERM does, rather than
// leaving it to the daemon until the lease runs out.
TEST(CliWatch, SigintSigtermAndSighupEndTheSubscriptionCleanly) {
  for (const char* signal_name : {"INT", "TERM", "HUP"}) {
    SCOPED_TRACE(signal_name);
    LivePublisher live;
    // timeout(1) delivers the signal; --preserve-status gives back the watch's own exit status.
    const auto r = run_process({"/usr/bin/timeout", "--preserve-status", "-s", signal_name, "1", kCli,
                                "watch", "--json", "--port", live.port()});
    ASSERT_EQ(r.exit_status, 0) << r.err;
    expect_printed_as_published(lines_of(r.out), live.sent());
    expect_one_subscription_cancelled(live);
  }
}

// Under nohup(1) SIGHUP starts ignored and stays so: the hangup does not stop the watch, so the
// KILL that timeout(1) sends 2 s after it is what ends it, and the subscription is left to its lease.
TEST(CliWatch, SighupIsIgnoredUnderNohup) {
  LivePublisher live;
  const auto r = run_process({"/usr/bin/timeout", "--preserve-status", "-k", "2", "-s", "HUP", "1",
                              "/usr/bin/nohup", kCli, "watch", "--json", "--port", live.port()});
  EXPECT_EQ(r.exit_status, 128 + SIGKILL) << r.err;
  EXPECT_FALSE(lines_of(r.out).empty()) << "it was watching when the hangup came";
  const auto stats = live.on_io([&] { return live.publisher().subscription_stats(); });
  EXPECT_EQ(stats.subscribed, 1u);
  EXPECT_EQ(stats.unsubscribed, 0u) << "no enable:false: the hangup did not stop it";
}

TEST(CliWatch, PlainViewWhenNotATerminal) {
  LivePublisher live;
  const auto r = run_process({kCli, "watch", "--port", live.port(), "--seconds", "1.5"});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(r.out.find('\x1b'), std::string::npos) << "no cursor movement into a pipe";
  const auto lines = lines_of(r.out);
  ASSERT_GE(lines.size(), 4u) << r.out;
  EXPECT_EQ(lines[0], "subscribed to fieldtrackd 0.1.0 at 127.0.0.1:" + live.port() + " (lease 30.0 s)");
  EXPECT_EQ(lines[1].rfind("t s      target ", 0), 0u) << lines[1];
  // The last row is the newest TRACK printed (or one in flight just after it).
  const std::string& row = lines[lines.size() - 2];
  EXPECT_NE(row.find(" A1 "), std::string::npos) << row;
  EXPECT_NE(row.find(" ok "), std::string::npos) << row;
  EXPECT_NE(row.find(" 845.10 "), std::string::npos) << row;
  EXPECT_NE(row.find(" -3.510 "), std::string::npos) << row;
  const auto sent = live.sent();
  ASSERT_GE(sent.size(), 2u);
  char z[2][32];
  for (int k = 0; k < 2; ++k)
    std::snprintf(z[k], sizeof z[k], " %.2f ", sent[sent.size() - 1 - k].position_m[2]);
  EXPECT_TRUE(row.find(z[0]) != std::string::npos || row.find(z[1]) != std::string::npos)
      << row << "|" << z[0];
  EXPECT_EQ(lines.back().rfind("watch: ", 0), 0u) << lines.back();
  EXPECT_NE(lines.back().find("0 lost (seq gaps); 0 malformed datagrams"), std::string::npos);
  expect_one_subscription_cancelled(live);
}

// The tests' own ends of a conversation.
using TestSocket = launch::LoopbackUdpSocket;

TEST(CliWatch, AnErrorReplyIsReportedWithTheDaemonsReason) {
  LivePublisher live(1);
  TestSocket first;  // takes the only subscriber slot
  const auto port = static_cast<std::uint16_t>(std::stoi(live.port()));
  first.send_to(port, daemon::encode_watch({true, std::nullopt}));
  const auto challenge = daemon::decode_challenge(first.receive(2s).value_or(""));
  ASSERT_TRUE(challenge);
  first.send_to(port, daemon::encode_watch({true, challenge.value().cookie}));
  ASSERT_TRUE(daemon::decode_version(first.receive(2s).value_or("")));

  const auto r = run_process({kCli, "watch", "--json", "--port", live.port(), "--seconds", "5"});
  EXPECT_EQ(r.exit_status, 1);
  EXPECT_EQ(r.out, "");
  EXPECT_TRUE(is_one_error_line(r.err)) << r.err;
  EXPECT_NE(r.err.find("fieldtrackd at 127.0.0.1:" + live.port() +
                       " refused the subscription: too many subscribers"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(live.on_io([&] { return live.publisher().subscription_stats().refused_full; }), 1u);
}

TEST(CliWatch, NoAnswerRetriesThenNamesTheAddress) {
  TestSocket silent;
  std::vector<std::string> heard;
  std::thread listener([&] {
    while (auto d = silent.receive(1500ms)) heard.push_back(*d);
  });
  const auto r = run_process({kCli, "watch", "--port", std::to_string(silent.port()), "--timeout", "2.5"});
  listener.join();
  EXPECT_EQ(r.exit_status, 1);
  EXPECT_EQ(r.out, "");
  EXPECT_TRUE(is_one_error_line(r.err)) << r.err;
  EXPECT_NE(r.err.find("no answer from 127.0.0.1:" + std::to_string(silent.port()) + " within 2.5 s"),
            std::string::npos)
      << r.err;
  ASSERT_GE(heard.size(), 2u) << "the WATCH is repeated while unanswered";
  for (const auto& d : heard) {
    const auto w = daemon::decode_watch(d);
    ASSERT_TRUE(w) << d;
    EXPECT_TRUE(w.value().enable);
    EXPECT_FALSE(w.value().cookie) << "no cookie was ever given";
  }

  TestSocket closed;
  const std::string port = std::to_string(closed.port());
  closed.close();
  const auto refused = run_process({kCli, "watch", "--port", port, "--timeout", "0.5"});
  EXPECT_EQ(refused.exit_status, 1);
  EXPECT_TRUE(is_one_error_line(refused.err)) << refused.err;
  EXPECT_NE(refused.err.find("no answer from 127.0.0.1:" + port + " within 0.5 s (connection refused"),
            std::string::npos)
      << refused.err;
}

// A daemon that follows a script: CHALLENGE, then VERSION and the given datagrams, and records
// every WATCH it gets.
class ScriptedDaemon {
 public:
  ScriptedDaemon(std::vector<std::string> stream, double lease_s)
      : stream_(std::move(stream)), lease_s_(lease_s) {
    thread_ = std::thread([this] { serve(); });
  }
  ~ScriptedDaemon() {
    stop_ = true;
    thread_.join();
  }
  ScriptedDaemon(const ScriptedDaemon&) = delete;
  ScriptedDaemon& operator=(const ScriptedDaemon&) = delete;

  std::string port() const { return std::to_string(socket_.port()); }
  // The WATCHes received, once one cancelled (or after 2 s): the last may still be in flight.
  std::vector<daemon::WatchRequest> watches() {
    for (int i = 0; i < 200; ++i) {
      {
        std::lock_guard lock(mutex_);
        if (!watches_.empty() && !watches_.back().enable) return watches_;
      }
      std::this_thread::sleep_for(10ms);
    }
    std::lock_guard lock(mutex_);
    return watches_;
  }

 private:
  void serve() {
    bool streamed = false;
    while (!stop_) {
      std::uint16_t from = 0;
      const auto d = socket_.receive(20ms, &from);
      if (!d) continue;
      const auto w = daemon::decode_watch(*d);
      if (!w) continue;
      {
        std::lock_guard lock(mutex_);
        watches_.push_back(w.value());
      }
      if (!w.value().cookie) {
        socket_.send_to(from, daemon::encode_challenge({"c-1"}));
      } else if (w.value().enable && !streamed) {
        socket_.send_to(from, daemon::encode_version({"9.9.9", 1, 0, lease_s_}));
        for (const auto& datagram : stream_) socket_.send_to(from, datagram);
        streamed = true;
      }
    }
  }

  TestSocket socket_;
  std::vector<std::string> stream_;
  double lease_s_;
  std::atomic<bool> stop_{false};
  std::mutex mutex_;
  std::vector<daemon::WatchRequest> watches_;
  std::thread thread_;
};

std::string track_datagram(std::uint64_t seq, const std::string& target = "A1") {
  TrackMessage t = track(seq);
  t.seq = seq;
  t.target = target;
  return daemon::encode_track(t).value();
}

TEST(CliWatch, MalformedDatagramsAndSeqGapsAreCountedAndTheLeaseRenewed) {
  ScriptedDaemon fake({track_datagram(1), "garbage", R"({"class":"TRACK","target":"A1"})", track_datagram(2),
                       R"({"class":"HELLO"})", track_datagram(5), "[1,2]"},
                      0.3);
  const auto r = run_process({kCli, "watch", "--json", "--port", fake.port(), "--seconds", "1.2"});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const auto lines = lines_of(r.out);
  ASSERT_EQ(lines.size(), 3u) << r.out;
  EXPECT_EQ(lines[0], track_datagram(1));
  EXPECT_EQ(lines[2], track_datagram(5));
  EXPECT_NE(r.err.find("3 tracks of 1 target"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("; 2 lost (seq gaps); 4 malformed datagrams (last: not_object: "), std::string::npos)
      << r.err;

  const auto watches = fake.watches();
  ASSERT_GE(watches.size(), 5u);
  EXPECT_FALSE(watches[0].cookie);
  EXPECT_TRUE(watches[0].enable);
  for (std::size_t i = 1; i + 1 < watches.size(); ++i) {
    EXPECT_EQ(watches[i].cookie, "c-1") << i;
    EXPECT_TRUE(watches[i].enable) << i;
  }
  // A 0.3 s lease is renewed every 0.1 s: over 1.2 s several renewals, however loaded the machine.
  EXPECT_GE(watches.size() - 3, 3u) << "renewals";
  EXPECT_EQ(watches.back().cookie, "c-1");
  EXPECT_FALSE(watches.back().enable) << "the last WATCH cancels";
}

TEST(CliWatch, TargetNamesCannotDriveTheTerminal) {
  ScriptedDaemon fake({track_datagram(1, "evil\x1b[2J\x1b]0;pwned\a")}, 30.0);
  const auto r = run_process({kCli, "watch", "--port", fake.port(), "--seconds", "1.2"});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_EQ(r.out.find('\x1b'), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" evil?[2J?]0;pwned? "), std::string::npos) << r.out;
}

TEST(CliWatch, UsageErrorsExitTwoWithOneLine) {
  for (const std::vector<std::string>& args : {std::vector<std::string>{"--port", "0"},
                                               {"--port", "x"},
                                               {"--seconds", "-1"},
                                               {"--timeout"},
                                               {"--nope"}}) {
    std::vector<std::string> argv = {kCli, "watch"};
    argv.insert(argv.end(), args.begin(), args.end());
    const auto r = run_process(argv);
    EXPECT_EQ(r.exit_status, 2) << args[0];
    EXPECT_TRUE(is_one_error_line(r.err)) << r.err;
    EXPECT_EQ(r.out, "");
  }
  const auto help = run_process({kCli, "watch", "--help"});
  EXPECT_EQ(help.exit_status, 0);
  EXPECT_EQ(help.out.rfind("usage: fieldtrack watch ", 0), 0u);
}

// The view's bookkeeping in process.
TEST(WatchView, SeqGapsAreLossesUntilTheLateOnesArrive) {
  cli::TrackTable table;
  const auto now = cli::WatchClock::now();
  table.on_version();
  for (std::uint64_t seq : {1, 2, 5, 6, 4}) {
    TrackMessage t = track(seq);
    t.seq = seq;
    table.on_track(t, now);
  }
  EXPECT_EQ(table.counters().tracks, 5u);
  EXPECT_EQ(table.counters().lost, 1u) << "3 is lost; 4 came late";
  EXPECT_EQ(table.counters().out_of_order, 1u);
  table.on_version();  // the daemon restarted: seq starts again
  TrackMessage t = track(1);
  t.seq = 1;
  table.on_track(t, now);
  EXPECT_EQ(table.counters().out_of_order, 1u);
  EXPECT_EQ(table.counters().lost, 1u);
  EXPECT_EQ(table.counters().subscriptions, 2u);
}

TEST(WatchView, RowsAreAlignedAndFitTheWidth) {
  cli::TrackTable table;
  const auto now = cli::WatchClock::now();
  for (const char* name : {"B2", "A1", "a-very-long-target-name-indeed-much-too-long"}) {
    TrackMessage t = track(1);
    t.target = name;
    t.seq = 1;
    table.on_track(t, now);
  }
  const auto rows = table.rows(now + 500ms, 10);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].rfind("A1 ", 0), 0u);
  EXPECT_EQ(rows[1].rfind("B2 ", 0), 0u);
  EXPECT_EQ(rows[2].rfind("a-very-long-target-name~ ", 0), 0u) << rows[2];
  EXPECT_EQ(rows[0].size(), table.column_header().size());
  EXPECT_EQ(rows[2].size(), rows[0].size());
  EXPECT_NE(rows[0].find("     2.0 "), std::string::npos) << "one TRACK in 0.5 s: 2 Hz: " << rows[0];
  EXPECT_EQ(table.rows(now, 1).back(), "... 2 more targets");
  EXPECT_EQ(cli::fit_to_width("h\xC3\xA9llo", 2), "h\xC3\xA9");
  EXPECT_EQ(cli::printable("a\tb\x7f"), "a?b?");
}

}  // namespace
}  // namespace fieldtrack
