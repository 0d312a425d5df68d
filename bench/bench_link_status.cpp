// The fraction of TRACKs that are not `ok` at 1 kHz, with and without a load generator: the
// simulated 1 kHz stream through a pty and the real driver, the live path as the daemon wires it,
// POSEs at 1 kHz with a vision latency of 30 ms, the head slewing at 20 deg/s; with 0 and then with
// 3 and 6 busy loops (more than this machine has cores) running beside it. Per run: TRACKs by status,
// and the worst angle error of an `ok` one against the simulator's truth. Prints a table; not a
// timed benchmark (docs/drivers.md, "Time stamps").
//   build/bench/bench_link_status [seconds per run, default 15]
#include <atomic>
#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <thread>
#include <vector>

#include "fieldtrack/drivers/driver.hpp"
#include "fieldtrack/drivers/host_clock.hpp"
#include "fieldtrack/drivers/simulator.hpp"
#include "fieldtrack/transforms/angles.hpp"
#include "live_path.hpp"

namespace {

using namespace std::chrono_literals;
using namespace fieldtrack;

struct Run {
  std::map<daemon::TrackStatus, std::size_t> by_status;
  std::size_t tracks = 0;
  double worst_ok_deg = 0.0;
};

Run run_once(std::chrono::seconds duration, int busy_loops) {
  std::atomic<bool> stop{false};
  std::vector<std::thread> load;
  for (int i = 0; i < busy_loops; ++i)
    load.emplace_back([&stop] {
      volatile std::uint64_t x = 0;
      while (!stop.load(std::memory_order_relaxed)) x = x + 1;
    });

  drivers::SimulatorConfig sc;
  sc.protocol = drivers::Protocol::kStream;
  sc.baud = 921600;
  sc.stream_rate_hz = 1000.0;
  sc.noise_arcsec = 1.0;
  sc.initial = {0.0, transforms::deg_to_rad(5.0)};
  drivers::Simulator sim(sc);
  const drivers::UnixTime t0 = drivers::host_now();
  sim.follow([t0](drivers::UnixTime t) {
    return transforms::AzEl{transforms::deg_to_rad(20.0) * std::chrono::duration<double>(t - t0).count(),
                            transforms::deg_to_rad(5.0)};
  });

  boost::asio::io_context io;
  daemon::LivePath live(daemon::LivePathConfig{});
  auto station = std::make_shared<daemon::LiveStation>();
  station->id = "bench";
  live.set_calibration(station);
  drivers::DriverConfig dc;
  dc.protocol = sc.protocol;
  dc.serial.device_path = sim.path();
  dc.serial.baud = sc.baud;
  dc.fixed_latency = sc.latency;
  drivers::Driver driver(io, dc, [&live](const drivers::Sample& s) {
    live.set_time_uncertainty(s.time_uncertainty);
    live.on_sample({s.host_time, s.angles});
  });
  driver.start();

  struct Track {
    drivers::UnixTime t;
    daemon::TrackStatus status;
    double azimuth_deg, elevation_deg;
  };
  std::vector<Track> tracks;
  boost::asio::steady_timer timer(io);
  const auto begin = std::chrono::steady_clock::now() + 2s;  // let the slew reach 20 deg/s
  const auto end = begin + duration;
  std::function<void()> pose = [&] {
    timer.async_wait([&](const boost::system::error_code& e) {
      if (e) return;
      const drivers::UnixTime t = drivers::host_now() - 30ms;
      daemon::PoseMessage p;
      p.target = "A1";
      p.t_ns = t.time_since_epoch().count();
      p.position_m = {0.0, 0.0, 100.0};
      const auto track = live.convert(p);
      tracks.push_back({t, track.status, track.azimuth_deg, track.elevation_deg});
      if (std::chrono::steady_clock::now() >= end) return driver.shutdown();
      timer.expires_at(timer.expiry() + 1ms);
      pose();
    });
  };
  timer.expires_at(begin);
  pose();
  io.run_for(duration + 10s);
  driver.shutdown();
  stop = true;
  for (auto& t : load) t.join();

  Run r;
  for (const Track& t : tracks) {
    ++r.tracks;
    ++r.by_status[t.status];
    if (t.status != daemon::TrackStatus::ok) continue;
    const auto truth = sim.true_angles(t.t);
    const double az =
        std::abs(transforms::wrap_pi(transforms::deg_to_rad(t.azimuth_deg) - truth.azimuth_rad));
    const double el = std::abs(transforms::deg_to_rad(t.elevation_deg) - truth.elevation_rad);
    r.worst_ok_deg = std::max(r.worst_ok_deg, transforms::rad_to_deg(std::max(az, el)));
  }
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  const std::chrono::seconds duration(argc > 1 ? std::atoi(argv[1]) : 15);
  std::printf(
      "| busy loops | TRACKs | not ok | ok | extrapolated | stale_encoder | time_uncertain | worst ok error "
      "(deg) |\n");
  std::printf("|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (const int busy : {0, 3, 6}) {
    const Run r = run_once(duration, busy);
    const auto n = [&](daemon::TrackStatus s) {
      const auto it = r.by_status.find(s);
      return it == r.by_status.end() ? std::size_t{0} : it->second;
    };
    const std::size_t ok = n(daemon::TrackStatus::ok);
    std::printf("| %d | %zu | %.2f %% | %zu | %zu | %zu | %zu | %.5f |\n", busy, r.tracks,
                r.tracks ? 100.0 * static_cast<double>(r.tracks - ok) / static_cast<double>(r.tracks) : 0.0,
                ok, n(daemon::TrackStatus::extrapolated), n(daemon::TrackStatus::stale_encoder),
                n(daemon::TrackStatus::time_uncertain), r.worst_ok_deg);
  }
  return 0;
}
