// The UDP data path's costs per datagram: POSE decode (the 50,000/s input), TRACK encode (once per
// POSE per destination in the worst case), and the live path's conversion with the part of it that
// is the TRACK's covariance. Run build/bench/bench_daemon.
#include <benchmark/benchmark.h>

#include "fieldtrack/protocol/messages.hpp"
#include "fieldtrack/transforms/angles.hpp"
#include "fieldtrack/transforms/track_covariance.hpp"
#include "live_path.hpp"

namespace {

using namespace fieldtrack::daemon;

constexpr const char* kPose =
    R"({"class":"POSE","target":"A1","seq":1234,"t_ns":1765620000123456789,)"
    R"("position_m":[0.12,-0.40,812.5],"orientation_wxyz":[0.9987,0.0123,-0.0456,0.0211]})";

void BM_DecodePose(benchmark::State& state) {
  for (auto _ : state) {
    auto pose = decode_pose(kPose);
    benchmark::DoNotOptimize(pose);
  }
}
BENCHMARK(BM_DecodePose);

void BM_DecodePoseRejected(benchmark::State& state) {
  const char* bad =
      R"({"class":"POSE","target":"A1","seq":1234,"t_ns":1765620000123456789,"position_m":[0.12,"x",812.5]})";
  for (auto _ : state) {
    auto pose = decode_pose(bad);
    benchmark::DoNotOptimize(pose);
  }
}
BENCHMARK(BM_DecodePoseRejected);

TrackMessage example_track() {
  TrackMessage t;
  t.target = "A1";
  t.seq = 99;
  t.source_seq = 1234;
  t.t_ns = 1765620000123456789;
  t.position_m = {12.312345678901234, 845.1234567890123, 41.71234567890123};
  t.orientation_wxyz =
      std::array<double, 4>{0.9912345678901234, 0.0012345678901234, 0.0112345678901234, 0.1012345678901234};
  t.azimuth_deg = -3.5112345678901234;
  t.elevation_deg = 2.9412345678901234;
  t.encoder_age_ms = 1.2345;
  t.calibration = "cal-2026-12-13T10:00:00Z";
  return t;
}

void BM_EncodeTrack(benchmark::State& state) {
  const TrackMessage t = example_track();
  for (auto _ : state) {
    auto datagram = encode_track(t);
    benchmark::DoNotOptimize(datagram);
  }
}
BENCHMARK(BM_EncodeTrack);

void BM_EncodeTrackWithCovariance(benchmark::State& state) {
  TrackMessage t = example_track();
  t.position_cov_m2 = std::array<double, 6>{0.0123456789012345, -0.0012345678901234, 0.0001234567890123,
                                            1.0123456789012345, 0.0312345678901234,  0.0212345678901234};
  t.position_sigma_m = std::array<double, 3>{0.1111111111111111, 1.0061483677610455, 0.1457166563190451};
  for (auto _ : state) {
    auto datagram = encode_track(t);
    benchmark::DoNotOptimize(datagram);
  }
}
BENCHMARK(BM_EncodeTrackWithCovariance);

// A live path as the daemon runs it: a tilt calibration with its full covariance, 2 s of 1 kHz samples
// of a slewing head, and a POSE between two of them, 30 ms old.
struct LiveFixture {
  LivePath live{LivePathConfig{}};
  PoseMessage pose;
  LiveFixture() {
    fieldtrack::calib::Solution s;
    s.model = fieldtrack::calib::Model::tilt;
    s.station.position_m = {-66.0, 450.0, 4.5};
    s.station.heading_rad = 0.3;
    s.station.tilt_x_rad = 1e-4;
    s.covariance = Eigen::MatrixXd::Identity(7, 7) * 1e-8;
    live.set_calibration(make_live_station("cal-1", s));
    live.set_encoder_quantum(1e-6);
    live.set_time_uncertainty(std::chrono::microseconds(50));
    constexpr std::int64_t t0 = 1'765'620'000'000'000'000;
    for (int i = 0; i < 2000; ++i) {
      const double t = i * 1e-3;
      live.on_sample({fieldtrack::transforms::UnixTime(std::chrono::nanoseconds(t0 + i * 1'000'000)),
                      {0.2 + 0.1 * t, 0.05 + 0.01 * t}});
    }
    pose.target = "A1";
    pose.t_ns = t0 + 1'970'400'000;
    pose.position_m = {0.12, -0.40, 812.5};
  }
};

void BM_LivePathConvert(benchmark::State& state) {
  LiveFixture f;
  for (auto _ : state) {
    auto track = f.live.convert(f.pose);
    benchmark::DoNotOptimize(track);
  }
}
BENCHMARK(BM_LivePathConvert);

// The covariance's own share of convert: the chain's Jacobians and the three terms, as convert runs
// them for the same POSE.
void BM_TrackCovarianceTerms(benchmark::State& state) {
  namespace tf = fieldtrack::transforms;
  LiveFixture f;
  tf::FieldChain chain;
  chain.station = f.live.calibration()->station;
  chain.refresh();
  const StationCovariance station = f.live.calibration()->covariance;
  const tf::TrackErrorModel model = default_track_errors();
  const tf::UnixTime t{std::chrono::nanoseconds(f.pose.t_ns)};
  const tf::HistoryLookup lookup = f.live.history().at(t, tf::HistoryLimits{});
  const Eigen::Vector3d p_C(f.pose.position_m[0], f.pose.position_m[1], f.pose.position_m[2]);
  for (auto _ : state) {
    const Eigen::Matrix3d c = tf::position_covariance(
        tf::point_jacobians(chain, lookup.angles, p_C), station,
        tf::angle_covariance(model, lookup, {0.1, 0.01}, std::chrono::nanoseconds(28'868)),
        tf::pose_covariance(model, p_C));
    auto packed = tf::pack(c);
    benchmark::DoNotOptimize(packed);
  }
}
BENCHMARK(BM_TrackCovarianceTerms);

void BM_DecodeTrack(benchmark::State& state) {
  const std::string datagram = encode_track(example_track()).value();
  for (auto _ : state) {
    auto track = decode_track(datagram);
    benchmark::DoNotOptimize(track);
  }
}
BENCHMARK(BM_DecodeTrack);

}  // namespace

BENCHMARK_MAIN();
