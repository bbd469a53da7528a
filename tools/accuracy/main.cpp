// SPDX-License-Identifier: MIT
// sora-accuracy: the project's accuracy claim, measured.
//
// Feeds one quantised gyro stream to each integrator and to the double
// reference (sora/sim/accuracy.hpp) and prints, per integrator, the final,
// maximum and RMS orientation error against the reference of the same
// samples; then the constant-rate check (1000 whole turns, closed form).
// Exit status: 0 when every target is met, 1 when one is missed, 2 for bad
// arguments or a scenario that could not be built.
//
//   sora-accuracy [--samples N] [--seed S]
// --samples and --seed change the varied run only (default 10^6 samples and
// the project's fixed seed); the constant-rate check is always 10^6 samples.
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "sora/sim/accuracy.hpp"
#include "sora/sim/motion.hpp"

namespace {

using sora::sim::AccuracyReport;
using sora::sim::CandidateResult;
using sora::sim::SampleFormat;

constexpr std::uint64_t default_seed = 0x50A4'2024'0001ULL;
constexpr double rad_to_deg = 180.0 / sora::Constants<double>::pi;

bool parse_u64(const char* text, std::uint64_t& value) {
  char* end = nullptr;
  const unsigned long long v = std::strtoull(text, &end, 0);
  if (end == text || *end != '\0') return false;
  value = static_cast<std::uint64_t>(v);
  return true;
}

void print_target(double target_rad) {
  if (target_rad > 0.0) {
    std::printf("  %9.1e", target_rad);
  } else {
    std::printf("  %9s", "-");
  }
}

template <std::size_t N>
void print_varied(const AccuracyReport<N>& r, const char* title) {
  std::printf("%s\n", title);
  std::printf("  peak rate %.1f deg/s, peak |count| %" PRId32 ", clipped samples %" PRIu64
              ", rotation turned %.0f rad\n\n",
              r.peak_rate_rad_s * rad_to_deg, r.peak_abs_counts, r.clipped_samples,
              r.rotation_angle_rad);
  std::printf("  %-12s %11s %11s %11s  %9s  %s\n", "integrator", "final", "max", "rms", "target",
              "vs double reference of the same samples [rad]");
  for (const CandidateResult& c : r.candidates) {
    std::printf("  %-12s %11.3e %11.3e %11.3e", c.name, c.vs_reference.final_rad,
                c.vs_reference.max_rad, c.vs_reference.rms_rad());
    print_target(c.target_rad);
    std::printf("  %s", c.meets_target() ? (c.target_rad > 0.0 ? "ok" : "") : "MISSED");
    if (c.failed_updates != 0) {
      std::printf(" (%" PRIu64 " updates failed, first: %s)", c.failed_updates,
                  sora::to_string(c.first_failure));
    }
    std::printf("\n");
  }
  std::printf("\n  %-12s %11.3e %11.3e %11.3e  %9s  %s\n", "reference",
              r.reference_vs_truth.final_rad, r.reference_vs_truth.max_rad,
              r.reference_vs_truth.rms_rad(), "", "vs generator truth:");
  std::printf("  %-12s %47s  %s\n", "", "", "quantisation + sampling, not integrator error");
}

template <std::size_t N>
void print_constant(const AccuracyReport<N>& r, const sora::sim::ConstantRateCheck& check) {
  std::printf("  %-12s %20s %20s  %9s\n", "integrator", "final vs closed form",
              "final vs reference", "target");
  std::printf("  %-12s %20.3e %20s\n", "reference", r.reference_vs_truth.final_rad, "-");
  for (const CandidateResult& c : r.candidates) {
    std::printf("  %-12s %20.3e %20.3e", c.name, c.vs_truth.final_rad, c.vs_reference.final_rad);
    print_target(c.target_rad);
    const char* verdict = c.target_rad > 0.0 ? "ok" : "";
    std::printf("  %s\n", c.meets_target_vs_exact_truth() ? verdict : "MISSED");
  }
  std::printf(
      "  (rad; closed form: after %.0f whole turns the attitude is the start attitude,\n"
      "   exact for these counts, so the first column is the integrator's own error)\n",
      check.turns);
}

}  // namespace

int main(int argc, char** argv) {
  std::uint64_t samples = sora::sim::claim_samples;
  std::uint64_t seed = default_seed;
  for (int i = 1; i < argc; ++i) {
    const bool has_value = i + 1 < argc;
    if (std::strcmp(argv[i], "--samples") == 0 && has_value && parse_u64(argv[i + 1], samples)) {
      ++i;
    } else if (std::strcmp(argv[i], "--seed") == 0 && has_value && parse_u64(argv[i + 1], seed)) {
      ++i;
    } else {
      std::fprintf(stderr, "usage: %s [--samples N] [--seed S]\n", argv[0]);
      return 2;
    }
  }

  const SampleFormat format{};  // 16.4 LSB/dps, 1 kHz
  std::printf("sora-accuracy: SORA integrators vs a double-precision reference, same samples\n");
  std::printf(
      "gyro: 16-bit, %.1f LSB/(deg/s), clips above %.2f deg/s; point samples at %.0f Hz,\n"
      "      each held over the next interval; k = rad/LSB * dt = %.6e rad\n\n",
      format.gyro.sensitivity_lsb_per_dps(), format.gyro.max_unclipped_rate_rad_s() * rad_to_deg,
      1.0 / format.dt_s, format.rad_per_count());

  // The integrators under test. Every run below starts each one afresh.
  sora::sim::SoraCandidate<float> float32("float32", sora::sim::float32_target_rad);
  // The float32 target is the varied run's; after 1000 turns it is reported
  // only (the constant-rate target is the fixed integrator's).
  sora::sim::SoraCandidate<float> float32_report("float32", 0.0);
  sora::sim::SoraCandidate<double> float64("float64", 0.0);
  sora::sim::FixedCandidate q30("q2.30", sora::sim::fixed_q30_target_rad);

  bool all_met = true;

  sora::sim::Scenario varied;
  if (sora::sim::make_varied_scenario(seed, varied) != sora::Status::ok) {
    std::fprintf(stderr, "could not build the varied scenario\n");
    return 2;
  }
  {
    sora::sim::MotionStream stream(varied, format.dt_s);
    const auto report = sora::sim::run_accuracy(stream, samples, format, q30, float32, float64);
    char title[160];
    std::snprintf(title, sizeof title,
                  "1. Varied motion: %" PRIu64 " samples (%.0f s), seed 0x%" PRIx64
                  "\n  %d segments: spins to 2000 deg/s, classical coning, smooth random",
                  samples, static_cast<double>(samples) * format.dt_s, seed, varied.size());
    print_varied(report, title);
    all_met = all_met && report.all_targets_met() && report.clipped_samples == 0;
    if (report.clipped_samples != 0) std::printf("  CLIPPED: the comparison with truth is void\n");
  }

  const sora::sim::ConstantRateCheck check{};
  sora::sim::Scenario spin;
  if (check.scenario(format, spin) != sora::Status::ok) {
    std::fprintf(stderr, "could not build the constant-rate scenario\n");
    return 2;
  }
  {
    sora::sim::MotionStream stream(spin, format.dt_s);
    const auto report =
        sora::sim::run_accuracy(stream, check.samples, format, q30, float32_report, float64);
    std::printf(
        "\n2. Constant rate: %.0f turns about (1,4,8)/9 at 360 deg/s, counts (%d, %d, %d),"
        " %" PRIu64 " samples\n",
        check.turns, check.counts[0], check.counts[1], check.counts[2], check.samples);
    print_constant(report, check);
    for (const CandidateResult& c : report.candidates) {
      all_met = all_met && c.meets_target_vs_exact_truth();
    }
  }

  std::printf("\n%s\n", all_met ? "all targets met" : "TARGET MISSED");
  return all_met ? 0 : 1;
}
