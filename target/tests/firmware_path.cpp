// SPDX-License-Identifier: MIT
// sora target image — the whole firmware path inside the emulated core:
// mocked ICM-42688-P (compiled for the target) -> SpiRegisterBus -> the
// ICM-42688-P driver's FIFO reads -> GyroPipeline -> SoraIntegratorFixed.
// The final quaternion words and every counter must equal the host's run of
// the same cases (firmware_reference.hpp, generated on the host by
// gen_firmware_reference.cpp) bit for bit.
#include <cstdint>

#include "firmware_cases.hpp"
#include "firmware_reference.hpp"
#include "semihost.hpp"

using namespace sora_target;

namespace {

int g_failures = 0;

void check_u64(const char* what, std::uint64_t got, std::uint64_t want) {
  if (got == want) return;
  ++g_failures;
  write("  MISMATCH ");
  write(what);
  write(": target ");
  write_i64(static_cast<std::int64_t>(got));
  write(", host ");
  write_i64(static_cast<std::int64_t>(want));
  write("\n");
}

}  // namespace

int main() {
  write("sora firmware path (" SORA_TARGET_CPU
        "): ICM-42688-P model -> SPI -> driver FIFO -> "
        "pipeline -> fixed integrator\n");
  for (int i = 0; i < firmware_case_count; ++i) {
    const FirmwareCase& c = firmware_cases[i];
    const FirmwareExpected& e = firmware_expected[i];
    const sora::sim::chip::FirmwareRunResult r = run_firmware_case(c);
    write("case: ");
    write(c.name);
    write(": integrated ");
    write_u32(r.counters.integrated);
    write(", lost ");
    write_u32(r.counters.lost);
    write(", polls ");
    write_u32(r.polls);
    write(", q = ");
    for (int k = 0; k < 4; ++k) {
      write_hex(static_cast<std::uint32_t>(r.q_raw[k]));
      write(k < 3 ? " " : "\n");
    }
    if (r.status != sora::Status::ok) {
      ++g_failures;
      write("  FAILED at step ");
      write(r.step);
      write("\n");
      continue;
    }
    for (int k = 0; k < 4; ++k) {
      check_u64("q word", static_cast<std::uint32_t>(r.q_raw[k]),
                static_cast<std::uint32_t>(e.q_raw[k]));
    }
    check_u64("integrated", r.counters.integrated, e.integrated);
    check_u64("lost", r.counters.lost, e.lost);
    check_u64("skipped", r.counters.skipped, e.skipped);
    check_u64("chip samples", r.chip_samples, e.chip_samples);
    check_u64("chip dropped", r.chip_dropped, e.chip_dropped);
    check_u64("bus transactions", r.bus_transactions, e.bus_transactions);
    check_u64("polls", r.polls, e.polls);
  }
  write(g_failures == 0 ? "PASS: " : "FAIL: ");
  write("firmware path bit-identical to the host run\n");
  sora_target::exit(g_failures == 0);
}
