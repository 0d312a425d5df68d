// The live path fed by a real driver reading the simulated turntable through a pty, as the daemon
// wires them, with POSEs flowing every 5 ms at a vision latency of 30 ms: whatever the line does
// (a delivery stall released in a burst, 1 % corrupted Pelco-D replies), every TRACK that says
// `ok` has the angles of its t_ns, and the others say they are not to be trusted.
#include <gtest/gtest.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <cmath>
#include <functional>

#include "fieldtrack/drivers/driver.hpp"
#include "fieldtrack/drivers/host_clock.hpp"
#include "fieldtrack/drivers/simulator.hpp"
#include "fieldtrack/transforms/angles.hpp"
#include "live_path.hpp"

namespace fieldtrack::daemon {
namespace {

using namespace std::chrono_literals;
using transforms::deg_to_rad;

constexpr auto kPosePeriod = 5ms;
constexpr auto kVisionLatency = 30ms;

struct Track {
  drivers::UnixTime t;
  TrackStatus status;
  double azimuth_deg;
  double elevation_deg;
};

// One simulator, one driver and a live path on one io_context, run on the test's thread for a
// scripted time; \p at_start runs when the POSEs begin, \p events at their offsets after it.
class Rig {
 public:
  Rig(const drivers::SimulatorConfig& sc, const std::function<void(drivers::DriverConfig&)>& adjust = {})
      : sim_(sc), live_(LivePathConfig{}) {
    drivers::DriverConfig dc;
    dc.protocol = sc.protocol;
    dc.serial.device_path = sim_.path();
    dc.serial.baud = sc.baud;
    dc.azimuth = sc.azimuth;
    dc.elevation = sc.elevation;
    dc.pelco = sc.pelco;
    dc.fixed_latency = sc.latency;
    dc.reconnect.initial_delay = 2ms;
    dc.reconnect.max_delay = 20ms;
    if (adjust) adjust(dc);
    driver_ = std::make_unique<drivers::Driver>(io_, dc, [this](const drivers::Sample& s) {
      live_.set_time_uncertainty(s.time_uncertainty);
      live_.on_sample({s.host_time, s.angles});
      samples_.push_back({s.host_time, s.angles});
    });
    auto station = std::make_shared<LiveStation>();
    station->id = "cal";
    station->station = sc.station;
    live_.set_calibration(station);
  }

  drivers::Simulator& sim() { return sim_; }
  const LivePath& live() const { return live_; }

  /// \brief The statuses the run's POSE times get against every sample the driver delivered, once
  /// all have arrived: what the samples themselves allow (gaps, lost replies), whatever the
  /// machine's load did to when they arrived.
  std::vector<TrackStatus> statuses_afterwards(const std::vector<Track>& tracks) const {
    LivePath live(LivePathConfig{});
    live.set_calibration(live_.calibration());
    for (const auto& s : samples_) live.on_sample(s);
    std::vector<TrackStatus> out;
    for (const Track& t : tracks) {
      PoseMessage p;
      p.target = "A1";
      p.t_ns = t.t.time_since_epoch().count();
      p.position_m = {0.0, 0.0, 100.0};
      out.push_back(live.convert(p).status);
    }
    return out;
  }

  /// \brief Opens the device, lets it settle for \p settle, then sends POSEs for \p duration;
  /// \p events run on the io_context at their offsets from the first POSE.
  std::vector<Track> run(
      std::chrono::milliseconds settle, std::chrono::milliseconds duration,
      std::vector<std::pair<std::chrono::milliseconds, std::function<void()>>> events = {}) {
    driver_->start();
    boost::asio::steady_timer start(io_);
    std::vector<std::unique_ptr<boost::asio::steady_timer>> timers;
    start.expires_after(settle);
    start.async_wait([&](const boost::system::error_code&) {
      const auto begin = std::chrono::steady_clock::now();
      for (auto& [offset, f] : events) {
        timers.push_back(std::make_unique<boost::asio::steady_timer>(io_, begin + offset));
        timers.back()->async_wait([f = f](const boost::system::error_code& e) {
          if (!e) f();
        });
      }
      pose_timer_.expires_at(begin);
      pose(begin + duration);
    });
    io_.run_for(settle + duration + 5s);  // the POSEs end it sooner; this only bounds a failure
    driver_->shutdown();
    io_.restart();
    io_.run_for(1s);
    return tracks_;
  }

 private:
  void pose(std::chrono::steady_clock::time_point end) {
    pose_timer_.async_wait([this, end](const boost::system::error_code& e) {
      if (e) return;
      const drivers::UnixTime t = drivers::host_now() - kVisionLatency;
      PoseMessage p;
      p.target = "A1";
      p.t_ns = t.time_since_epoch().count();
      p.position_m = {0.0, 0.0, 100.0};
      const TrackMessage track = live_.convert(p);
      tracks_.push_back({t, track.status, track.azimuth_deg, track.elevation_deg});
      if (std::chrono::steady_clock::now() >= end) {
        driver_->shutdown();
        return;
      }
      pose_timer_.expires_at(pose_timer_.expiry() + kPosePeriod);
      pose(end);
    });
  }

  boost::asio::io_context io_;
  drivers::Simulator sim_;
  LivePath live_;
  std::unique_ptr<drivers::Driver> driver_;
  boost::asio::steady_timer pose_timer_{io_};
  std::vector<Track> tracks_;
  std::vector<transforms::TimedAngles> samples_;
};

double angle_error_deg(const Track& t, const transforms::AzEl& truth) {
  const double az = std::abs(transforms::wrap_pi(deg_to_rad(t.azimuth_deg) - truth.azimuth_rad));
  const double el = std::abs(deg_to_rad(t.elevation_deg) - truth.elevation_rad);
  return transforms::rad_to_deg(std::max(az, el));
}

drivers::SimulatorConfig stream_sim() {
  drivers::SimulatorConfig sc;
  sc.protocol = drivers::Protocol::kStream;
  sc.baud = 921600;
  sc.stream_rate_hz = 1000.0;
  sc.noise_arcsec = 1.0;  // quiet: what is judged is timing
  sc.initial = {0.0, deg_to_rad(5.0)};
  sc.station.position_m = {-48.2, 305.0, 3.9};
  return sc;
}

class Stall : public ::testing::TestWithParam<int> {};

// A 20 deg/s slew; the line stalls 1.5 s into the POSEs for the given time, then bursts.
TEST_P(Stall, EveryOkTrackHasTheAnglesOfItsTimeAndOkComesBackWithinASecond) {
  const auto stall = std::chrono::milliseconds(GetParam());
  Rig rig(stream_sim());
  const drivers::UnixTime t0 = drivers::host_now();
  rig.sim().follow([t0](drivers::UnixTime t) {
    return transforms::AzEl{deg_to_rad(20.0) * std::chrono::duration<double>(t - t0).count(),
                            deg_to_rad(5.0)};
  });
  drivers::UnixTime stalled{};
  const auto tracks = rig.run(1500ms, 1500ms + stall + 2000ms, {{1500ms, [&] {
                                                                   stalled = drivers::host_now();
                                                                   rig.sim().stall(stall);
                                                                 }}});
  ASSERT_GT(tracks.size(), 500u);
  const drivers::UnixTime released = stalled + stall;
  std::size_t ok = 0, after = 0, ok_after = 0, in_stall = 0, ok_in_stall = 0;
  double worst_ok = 0.0;
  for (const Track& t : tracks) {
    const double error = angle_error_deg(t, rig.sim().true_angles(t.t));
    if (t.status == TrackStatus::ok) {
      ++ok;
      worst_ok = std::max(worst_ok, error);
      EXPECT_LT(error, 0.005) << "ok TRACK "
                              << std::chrono::duration<double, std::milli>(t.t - stalled).count()
                              << " ms after the stall began";
    }
    // POSEs taken while the line was held: none can be interpolated when it is converted.
    if (t.t > stalled + kVisionLatency && t.t + kVisionLatency < released) {
      ++in_stall;
      ok_in_stall += t.status == TrackStatus::ok;
    }
    if (t.t >= released + 1s) {
      ++after;
      ok_after += t.status == TrackStatus::ok;
    }
  }
  std::printf(
      "stall %lld ms: %zu tracks, %zu ok (worst %.5f deg), %zu of %zu ok from 1 s after the release\n",
      static_cast<long long>(stall.count()), tracks.size(), ok, worst_ok, ok_after, after);
  EXPECT_EQ(ok_in_stall, 0u) << in_stall;
  ASSERT_GT(after, 100u);
  // A loaded machine may hold a single sample past a POSE, which then honestly says so.
  EXPECT_GE(ok_after * 10, after * 9) << ok_after << " of " << after;
}

INSTANTIATE_TEST_SUITE_P(LinkIntegrity, Stall, ::testing::Values(50, 300, 1000, 2000),
                         [](const auto& param_info) { return std::to_string(param_info.param) + "ms"; });

// Pelco-D at 9600 baud with 1 % of the replies corrupted: each costs one reply, asked again at
// once, never a gap, so at most 1 % of the TRACKs go stale. The TRACKs are judged against the samples
// once all have arrived: on a loaded machine (an ASan build under CI) a sample read late makes a
// live TRACK extrapolated or stale for reasons that are not the line's; those the live path flags
// honestly, and this test is about what corruption costs.
TEST(LinkIntegrity, OnePercentCorruptedPelcoRepliesCostAtMostOnePercentOfTracks) {
  drivers::SimulatorConfig sc = stream_sim();
  sc.protocol = drivers::Protocol::kPelcoD;
  sc.baud = 9600;
  sc.noise_arcsec = 20.0;
  Rig rig(sc);
  rig.sim().set_fault_rates({0.01, 0.0, 0.0});
  const auto tracks = rig.run(1000ms, 8000ms);
  ASSERT_GT(tracks.size(), 1000u);
  std::size_t stale = 0;
  for (const TrackStatus status : rig.statuses_afterwards(tracks))
    stale += status == TrackStatus::stale_encoder;
  const auto corrupted = rig.sim().stats().corrupted_frames;
  std::printf("%zu tracks, %zu stale_encoder; %llu corrupted replies\n", tracks.size(), stale,
              static_cast<unsigned long long>(corrupted));
  EXPECT_GT(corrupted, 0u);
  EXPECT_LE(stale * 100, tracks.size());
}

}  // namespace
}  // namespace fieldtrack::daemon
