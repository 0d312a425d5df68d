// The per-pose cost of the live chain T_G_P = T_G_R * T_R_E(az, el) * T_E_C * T_C_P.
// Target on the 2-core vehicle computer: <= 100 ns per pose. Run: build/bench/bench_transforms
#include <benchmark/benchmark.h>

#include <vector>

#include "fieldtrack/transforms/angles.hpp"
#include "fieldtrack/transforms/chain.hpp"

namespace {

using namespace fieldtrack::transforms;

void BM_ChainPerPose(benchmark::State& state) {
  FieldChain chain;
  chain.station.position_m = {-66.0, 250.0, 4.5};
  chain.station.heading_rad = deg_to_rad(-35.0);
  chain.refresh();
  // A sweep of angles and poses so neither trig nor the branch predictor sees one value.
  std::vector<AzEl> angles;
  std::vector<RigidTransform> poses;
  for (int i = 0; i < 1024; ++i) {
    angles.push_back({deg_to_rad(-60.0 + 0.1 * i), deg_to_rad(1.0 + 0.01 * i)});
    poses.push_back(RigidTransform::from_quaternion(Eigen::Quaterniond(1.0, 0.001 * i, 0.0, 0.01),
                                                    Eigen::Vector3d(0.1, -0.4, 800.0 + i)));
  }
  std::size_t i = 0;
  for (auto _ : state) {
    const RigidTransform T_G_P = chain.T_G_P(angles[i & 1023], poses[i & 1023]);
    benchmark::DoNotOptimize(T_G_P);
    ++i;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ChainPerPose);

void BM_Observe(benchmark::State& state) {
  StationPose station;
  station.position_m = {-66.0, 250.0, 4.5};
  station.heading_rad = deg_to_rad(-35.0);
  Eigen::Vector3d point(0.0, 200.0, 0.0);
  for (auto _ : state) {
    point.y() += 1e-6;
    benchmark::DoNotOptimize(observe(station, point));
  }
}
BENCHMARK(BM_Observe);

}  // namespace

BENCHMARK_MAIN();
