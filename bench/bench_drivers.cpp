// Driver benchmarks: parser throughput per protocol (frames/s, the items_per_second column), and the
// CPU the driver's io_context thread uses while 1000 samples/s stream through a pty from the
// simulator (the cpu_percent counter; target under 2% of one core).
//   build/bench/bench_drivers
//   build/bench/bench_drivers --benchmark_filter=Cpu
#include <benchmark/benchmark.h>
#include <time.h>

#include <boost/asio/io_context.hpp>
#include <string>
#include <vector>

#include "fieldtrack/drivers/driver.hpp"
#include "fieldtrack/drivers/simulator.hpp"
#include "flir_ptu.hpp"
#include "pelco_d.hpp"
#include "stream_protocol.hpp"

namespace {

using namespace fieldtrack::drivers;
constexpr int kFrames = 10000;

std::vector<std::uint8_t> pelco_stream() {
  std::vector<std::uint8_t> out;
  for (int i = 0; i < kFrames; ++i) {
    const auto f = pelco::encode(1, 0, i % 2 ? pelco::kReplyTilt : pelco::kReplyPan,
                                 static_cast<std::uint16_t>(i % 36000));
    out.insert(out.end(), f.begin(), f.end());
  }
  return out;
}

std::vector<std::uint8_t> flir_stream() {
  std::string s;
  for (int i = 0; i < kFrames; ++i)
    s += "* " + std::to_string(i % 2 ? -1234 - i % 977 : 3000 + i % 811) + "\r\n";
  return {s.begin(), s.end()};
}

std::vector<std::uint8_t> stream_stream() {
  std::vector<std::uint8_t> out;
  for (int i = 0; i < kFrames; ++i) {
    stream::encode_into(
        stream::SampleMsg{static_cast<std::uint32_t>(i), 1000ull * static_cast<std::uint64_t>(i),
                          0x12345678u * static_cast<std::uint32_t>(i), -i * 1000, 0x8000},
        out);
  }
  return out;
}

// Fed in 64-byte chunks, as reads from a serial line arrive.
template <class Parser>
void run_parser(benchmark::State& state, const std::vector<std::uint8_t>& bytes) {
  std::int64_t frames = 0;
  for (auto _ : state) {
    Parser p;
    for (std::size_t i = 0; i < bytes.size(); i += 64) {
      p.push({bytes.data() + i, std::min<std::size_t>(64, bytes.size() - i)});
      while (auto f = p.next()) {
        benchmark::DoNotOptimize(*f);
        ++frames;
      }
    }
  }
  state.SetItemsProcessed(frames);
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes.size()));
}

void BM_PelcoDParse(benchmark::State& state) {
  run_parser<pelco::Parser>(state, pelco_stream());
}
void BM_FlirPtuParse(benchmark::State& state) {
  run_parser<flir::ReplyParser>(state, flir_stream());
}
void BM_StreamParse(benchmark::State& state) {
  run_parser<stream::Parser>(state, stream_stream());
}
BENCHMARK(BM_PelcoDParse);
BENCHMARK(BM_FlirPtuParse);
BENCHMARK(BM_StreamParse);

double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

// The driver runs on this thread's io_context; the simulator on its own thread, not counted.
void BM_StreamCpuAt1000Hz(benchmark::State& state) {
  SimulatorConfig sc;
  sc.stream_rate_hz = 1000.0;
  Simulator sim(sc);
  DriverConfig dc;
  dc.protocol = Protocol::kStream;
  dc.serial.device_path = sim.path();
  dc.serial.baud = 921600;
  std::uint64_t samples = 0;
  boost::asio::io_context io;
  Driver driver(io, dc, [&](const Sample&) { ++samples; });
  driver.start();
  io.run_for(std::chrono::milliseconds(500));  // connect and settle
  double cpu = 0, wall = 0;
  std::uint64_t counted = 0;
  for (auto _ : state) {
    const std::uint64_t s0 = samples;
    const double c0 = thread_cpu_s();
    const auto w0 = std::chrono::steady_clock::now();
    io.run_for(std::chrono::seconds(5));
    cpu += thread_cpu_s() - c0;
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    counted += samples - s0;
  }
  driver.shutdown();
  state.counters["cpu_percent"] = 100.0 * cpu / wall;
  state.counters["samples_per_s"] = static_cast<double>(counted) / wall;
}
BENCHMARK(BM_StreamCpuAt1000Hz)->Iterations(1)->Unit(benchmark::kSecond);

// The sample rate a polled protocol reaches over the pty when the driver polls as fast as the line
// allows (the simulator paces replies to the baud and answers after 200 us). Args: baud.
template <Protocol P>
void BM_PolledRate(benchmark::State& state) {
  SimulatorConfig sc;
  sc.protocol = P;
  sc.baud = static_cast<std::uint32_t>(state.range(0));
  Simulator sim(sc);
  DriverConfig dc;
  dc.protocol = P;
  dc.serial.device_path = sim.path();
  dc.serial.baud = sc.baud;
  dc.fixed_latency = sc.latency;
  std::uint64_t samples = 0;
  boost::asio::io_context io;
  Driver driver(io, dc, [&](const Sample&) { ++samples; });
  driver.start();
  io.run_for(std::chrono::milliseconds(800));
  double wall = 0;
  std::uint64_t counted = 0;
  for (auto _ : state) {
    const std::uint64_t s0 = samples;
    const auto w0 = std::chrono::steady_clock::now();
    io.run_for(std::chrono::seconds(3));
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    counted += samples - s0;
  }
  state.counters["samples_per_s"] = static_cast<double>(counted) / wall;
  state.counters["nominal_per_s"] = driver.capabilities().nominal_rate_hz;
  driver.shutdown();
}
BENCHMARK(BM_PolledRate<Protocol::kPelcoD>)
    ->Arg(2400)
    ->Arg(9600)
    ->Arg(38400)
    ->Arg(115200)
    ->Iterations(1)
    ->Unit(benchmark::kSecond);
BENCHMARK(BM_PolledRate<Protocol::kFlirPtu>)
    ->Arg(9600)
    ->Arg(38400)
    ->Arg(115200)
    ->Iterations(1)
    ->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
