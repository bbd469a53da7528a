// SPDX-License-Identifier: MIT
// sora-trig-error: prints the error table of the fixed-point sin/cos
// (sora/fixed/trig.hpp) against double std::sin/std::cos, in LSB of Q1.31.
//
//   sora-trig-error          2^24 evenly spaced 32-bit angles + all 16-bit angles
//   sora-trig-error --all    every one of the 2^32 32-bit angles (slow: minutes)
#include <cstdio>
#include <cstring>

#include "trig_error.hpp"

namespace {

void print_row(const char* name, const char* output, const sora_tools::ErrorStats& e) {
  std::printf("%-34s %-4s %10.4f %9.4f %12llu  0x%08X %11d %+.17f\n", name, output, e.max_lsb,
              e.rms_lsb, static_cast<unsigned long long>(e.count), e.worst_angle, e.worst_raw,
              e.worst_reference);
}

}  // namespace

int main(int argc, char** argv) {
  const bool all = argc > 1 && std::strcmp(argv[1], "--all") == 0;
  if (argc > 1 && !all) {
    std::fprintf(stderr, "usage: %s [--all]\n", argv[0]);
    return 2;
  }
  std::printf("error of sora::sincos_bam32/16 vs double std::sin/std::cos, LSB of Q1.31 (2^-31)\n");
  std::printf("%-34s %-4s %10s %9s %12s  %-10s %11s %s\n", "sweep", "out", "max LSB", "rms LSB",
              "angles", "worst at", "raw there", "reference there");
  const auto e32 = all ? sora_tools::measure_bam32(0, 1, std::uint64_t{1} << 32)
                       : sora_tools::measure_bam32(0, 256, std::uint64_t{1} << 24);
  const char* name32 = all ? "bam32, all 2^32 angles" : "bam32, 2^24 angles (k * 256)";
  print_row(name32, "sin", e32.sin);
  print_row(name32, "cos", e32.cos);
  const auto e16 = sora_tools::measure_bam16();
  print_row("bam16, all 65536 angles", "sin", e16.sin);
  print_row("bam16, all 65536 angles", "cos", e16.cos);
  const auto min_count = e32.sin.int32_min_count + e32.cos.int32_min_count +
                         e16.sin.int32_min_count + e16.cos.int32_min_count;
  std::printf("results equal to INT32_MIN: %llu\n", static_cast<unsigned long long>(min_count));
  return 0;
}
