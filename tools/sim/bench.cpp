// sora-sim-bench: samples per second of trace reader + gyro model +
// integrators + metrics, on a generated trace (or a given one).
//
//   sora-sim-bench [TRACE]
// Without TRACE it writes 10^6 samples of constant-rate motion to a
// temporary file first (not timed). A benchmark, not a test: run it alone.
#include <chrono>
#include <cstdio>
#include <ctime>
#include <string>

#include "sora/sim/motion.hpp"
#include "sora/sim_io/motion_source.hpp"
#include "sora/sim_io/outputs.hpp"
#include "sora/sim_io/replay.hpp"
#include "sora/sim_io/trace_reader.hpp"

namespace {

using namespace sora::sim_io;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// CPU time of this process: on a shared machine the wall clock also counts
// other people's work; both are printed.
double cpu_seconds_since(std::clock_t c0) {
  return static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
}

void print_rate(const char* what, std::uint64_t n, double wall_s, double cpu_s) {
  std::printf("%-34s %10.0f samples/s wall, %10.0f samples/s cpu (%llu samples)\n", what,
              static_cast<double>(n) / wall_s, static_cast<double>(n) / cpu_s,
              static_cast<unsigned long long>(n));
}

}  // namespace

int main(int argc, char** argv) {
  std::string path;
  if (argc > 2) {
    std::fprintf(stderr, "usage: sora-sim-bench [TRACE]\n");
    return 2;
  }
  if (argc == 2) {
    path = argv[1];
  } else {
    path = "/tmp/sora_sim_bench_trace.csv";
    sora::sim::Scenario scenario;
    if (scenario.add(sora::sim::Segment::spin({0.3, -0.2, 1.1}, 1000.0)) != sora::Status::ok)
      return 1;
    MotionSource source(scenario, 1e-3, 1000000, "bench");
    std::uint64_t rows = 0;
    std::string why;
    if (write_trace_csv(source, path, rows, why) != sora::Status::ok) {
      std::fprintf(stderr, "sora-sim-bench: %s\n", why.c_str());
      return 1;
    }
  }

  // Reader alone.
  {
    TraceReader reader;
    if (reader.open(path) != sora::Status::ok) {
      std::fprintf(stderr, "sora-sim-bench: %s\n", reader.error().to_string().c_str());
      return 1;
    }
    const Clock::time_point t0 = Clock::now();
    const std::clock_t c0 = std::clock();
    TraceSample s;
    std::uint64_t n = 0;
    while (reader.next(s) == ReadResult::sample) ++n;
    print_rate("reader only", n, seconds_since(t0), cpu_seconds_since(c0));
  }
  const char* names[] = {"fixed", "float", "fixed + float + double"};
  const std::array<bool, integrator_kinds> runs[] = {
      {{true, false, false}}, {{false, true, false}}, {{true, true, true}}};
  for (int i = 0; i < 3; ++i) {
    TraceReader reader;
    if (reader.open(path) != sora::Status::ok) return 1;
    QuantizerPath gyro;
    ReplayConfig config;
    config.run = runs[i];
    config.start_from_truth = reader.has_truth_columns();
    ReplayReport report;
    const Clock::time_point t0 = Clock::now();
    const std::clock_t c0 = std::clock();
    if (run_replay(reader, gyro, config, report) != sora::Status::ok) {
      std::fprintf(stderr, "sora-sim-bench: %s\n", report.error.to_string().c_str());
      return 1;
    }
    const std::string what = std::string("reader + ") + names[i] + " + metrics";
    print_rate(what.c_str(), report.samples, seconds_since(t0), cpu_seconds_since(c0));
  }
  // Without the file: an in-memory constant-rate source (closed-form truth),
  // so the figure is quantiser + integrator + metrics alone.
  {
    sora::sim::Scenario scenario;
    if (scenario.add(sora::sim::Segment::spin({0.3, -0.2, 1.1}, 1000.0)) != sora::Status::ok) {
      return 1;
    }
    MotionSource source(scenario, 1e-3, 1000000, "bench");
    QuantizerPath gyro;
    ReplayConfig config;
    config.run = {{true, false, false}};
    config.start_from_truth = true;
    ReplayReport report;
    const Clock::time_point t0 = Clock::now();
    const std::clock_t c0 = std::clock();
    if (run_replay(source, gyro, config, report) != sora::Status::ok) return 1;
    print_rate("generator + fixed + metrics", report.samples, seconds_since(t0),
               cpu_seconds_since(c0));
  }
  return 0;
}
