// SPDX-License-Identifier: MIT
// sora-sim-bench: samples per second of trace reader + gyro path +
// integrators + metrics, on a generated trace (or a given one).
//
//   sora-sim-bench [TRACE]
// Without TRACE it writes 10^6 samples of constant-rate motion to a
// temporary file first (not timed). A benchmark, not a test: run it alone.
//
// The headline figure (issue: >= 2 M samples/s on one core) is "memory +
// chip (ICM-42688-P FIFO over SPI) + driver + fixed + metrics": samples
// already in memory, so it times the mocked firmware path and the replay's
// metrics, not the CSV parser (which has its own line).
#include <chrono>
#include <cstdio>
#include <ctime>
#include <memory>
#include <string>
#include <vector>

#include "sora/sim/motion.hpp"
#include "sora/sim_io/chip_path.hpp"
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

// One timed replay of `run`'s lanes from source through gyro, its rate
// printed as `what`. Returns false, the replay's error printed, when it fails.
template <typename Source, typename Gyro>
bool timed_replay(const char* what, Source& source, Gyro& gyro,
                  const std::array<bool, integrator_kinds>& run, bool start_from_truth) {
  ReplayConfig config;
  config.run = run;
  config.start_from_truth = start_from_truth;
  ReplayReport report;
  const Clock::time_point t0 = Clock::now();
  const std::clock_t c0 = std::clock();
  if (run_replay(source, gyro, config, report) != sora::Status::ok) {
    std::fprintf(stderr, "sora-sim-bench: %s\n", report.error.to_string().c_str());
    return false;
  }
  print_rate(what, report.samples, seconds_since(t0), cpu_seconds_since(c0));
  return true;
}

// A trace held in memory (filled before timing starts).
class MemorySource final : public TraceSource {
 public:
  explicit MemorySource(std::vector<TraceSample> samples) : samples_(std::move(samples)) {}
  TraceRead next(TraceSample& out) override {
    if (i_ >= samples_.size()) return TraceRead::end_of_trace;
    out = samples_[i_++];
    return TraceRead::sample;
  }
  const TraceError& error() const override { return error_; }
  bool has_truth_columns() const override { return true; }
  double progress() const override {
    return static_cast<double>(i_) / static_cast<double>(samples_.size());
  }
  std::string description() const override { return "memory"; }

 private:
  std::vector<TraceSample> samples_;
  std::size_t i_ = 0;
  TraceError error_;
};

std::unique_ptr<ChipGyroPath> icm_path() {
  std::unique_ptr<ChipGyroPath> path;
  std::string why;
  if (make_chip_path(ChipPathConfig{}, path, why) != sora::Status::ok) {
    std::fprintf(stderr, "sora-sim-bench: %s\n", why.c_str());
  }
  return path;
}

// Samples in memory through the mocked chip path: the figure.
int bench_memory_chip_path() {
  {
    sora::sim::Scenario scenario;
    if (sora::sim::make_varied_scenario(1, scenario) != sora::Status::ok) return 1;
    MotionSource generator(scenario, 1e-3, 1000000, "bench");
    std::vector<TraceSample> samples;
    samples.reserve(1000000);
    TraceSample s;
    while (generator.next(s) == TraceRead::sample) samples.push_back(s);
    for (int lanes = 0; lanes < 2; ++lanes) {
      MemorySource memory(samples);
      std::unique_ptr<ChipGyroPath> gyro = icm_path();
      if (!gyro) return 1;
      const bool ok =
          lanes == 0
              ? timed_replay("memory + firmware path (chip, driver, GyroPipeline): fixed + metrics",
                             memory, *gyro, {{true, false, false}}, true)
              : timed_replay("memory + firmware path, a chip per lane: fixed + float + metrics",
                             memory, *gyro, {{true, true, false}}, true);
      if (!ok) return 1;
    }
    // The same samples on the bare-quantiser path: what the chip, bus,
    // driver and pipeline cost on top.
    MemorySource memory(samples);
    QuantizerPath gyro;
    if (!timed_replay("memory + bare-quantiser path: fixed + metrics", memory, gyro,
                      {{true, false, false}}, true)) {
      return 1;
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string path;
  const bool memory_only = argc == 2 && std::string(argv[1]) == "--memory";
  if (argc > 2) {
    std::fprintf(stderr, "usage: sora-sim-bench [TRACE | --memory]\n");
    return 2;
  }
  if (memory_only) return bench_memory_chip_path();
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
    while (reader.next(s) == TraceRead::sample) ++n;
    print_rate("reader only", n, seconds_since(t0), cpu_seconds_since(c0));
  }
  const char* names[] = {"fixed", "float", "fixed + float + double"};
  const std::array<bool, integrator_kinds> runs[] = {
      {{true, false, false}}, {{false, true, false}}, {{true, true, true}}};
  for (int i = 0; i < 3; ++i) {
    TraceReader reader;
    if (reader.open(path) != sora::Status::ok) return 1;
    QuantizerPath gyro;
    const std::string what = std::string("reader + ") + names[i] + " + metrics";
    if (!timed_replay(what.c_str(), reader, gyro, runs[i], reader.has_truth_columns())) return 1;
  }
  // Reader + the mocked chip path (the default chip, 1 kHz = the trace's rate).
  {
    TraceReader reader;
    if (reader.open(path) != sora::Status::ok) return 1;
    std::unique_ptr<ChipGyroPath> gyro = icm_path();
    if (!gyro) return 1;
    if (!timed_replay("reader + chip + driver + fixed + metrics", reader, *gyro,
                      {{true, false, false}}, reader.has_truth_columns())) {
      return 1;
    }
  }
  if (bench_memory_chip_path() != 0) return 1;
  // Without the file: an in-memory constant-rate source (closed-form truth),
  // so the figure is quantiser + integrator + metrics alone.
  {
    sora::sim::Scenario scenario;
    if (scenario.add(sora::sim::Segment::spin({0.3, -0.2, 1.1}, 1000.0)) != sora::Status::ok) {
      return 1;
    }
    MotionSource source(scenario, 1e-3, 1000000, "bench");
    QuantizerPath gyro;
    if (!timed_replay("generator + fixed + metrics", source, gyro, {{true, false, false}}, true)) {
      return 1;
    }
  }
  return 0;
}
