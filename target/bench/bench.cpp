// SPDX-License-Identifier: MIT
// sora benchmark image — executed instructions per update under QEMU -icount.
//
// With -icount shift=5 every executed instruction advances QEMU's virtual
// clock by a fixed step, so SysTick deltas count instructions exactly (up to
// a constant ticks-per-instruction ratio, 0.8 on mps2 and 0.512 on microbit,
// which the image measures itself on a loop of 120,000 known instructions).
// These are executed instructions, not cycles: QEMU models no pipeline,
// cache, flash wait states or multi-cycle instructions.
//
// Every implementation is called through a noinline wrapper over the same
// 64-sample input ring; a wrapper that does nothing is measured the same way
// and subtracted, so a figure is the work inside one update, without the
// benchmark loop or the call itself.
//
// The higher-order step (ConingIntegrator<float, 4>, ConingIntegratorFixed<4>)
// is measured on the same ring (so its cross terms are far from zero) in an
// image of its own (built with SORA_BENCH_CONING=1): in one image with the
// single-sample wrappers, GCC stops inlining the shared exp-map step into
// them, and their figures would move by ~30 instructions for a reason that
// has nothing to do with them.
//
// Baselines, compiled here with the same flags:
//   naive_libm:   exact float step with libm (newlib-nano) sqrtf/sinf/cosf and a
//                 divide, then normalise (sqrtf, 1/n).
//   first_order:  q += 1/2 dt q (x) (0, w), then normalise (sqrtf, 1/n).
// Output: one line per implementation,
//   core=<core> impl=<name> insn_per_update=<x.y> stack_bytes=<n>
// (stack_bytes: measured high-water mark of one call on these inputs, from a
// painted stack, libgcc/libm frames included).
#include <math.h>

#ifndef SORA_BENCH_CONING
#define SORA_BENCH_CONING 0  // 1: the coning image (see above)
#endif

#include <cstdint>

#include "scenario.hpp"
#include "semihost.hpp"
#include "sora/coning_integrator.hpp"
#include "sora/fixed/coning_integrator_fixed.hpp"
#include "sora/fixed/integrator_fixed.hpp"
#include "sora/integrator.hpp"
#include "sora/quat.hpp"
#include "sora/vec3.hpp"

namespace {

using namespace sora_target;

// SysTick (ARMv6-M/ARMv7-M system timer): a 24-bit down-counter.
volatile std::uint32_t& syst_csr = *reinterpret_cast<volatile std::uint32_t*>(0xE000E010u);
volatile std::uint32_t& syst_rvr = *reinterpret_cast<volatile std::uint32_t*>(0xE000E014u);
volatile std::uint32_t& syst_cvr = *reinterpret_cast<volatile std::uint32_t*>(0xE000E018u);
constexpr std::uint32_t kMask24 = 0xFFFFFFu;

void systick_start() {
  syst_csr = 0;
  syst_rvr = kMask24;
  syst_cvr = 0;
  syst_csr = 5u;  // ENABLE | CLKSOURCE (processor clock), no interrupt
}
inline std::uint32_t ticks_between(std::uint32_t start, std::uint32_t end) {
  return (start - end) & kMask24;
}

constexpr std::uint32_t kRing = 64;
constexpr std::uint32_t kCalibIterations = 60000;  // 2 instructions each: 120,000
constexpr std::uint32_t kUpdates = 512;  // per measurement; < 2^24 ticks even for naive on M0
constexpr float kDt = 1e-3f;

sora::Vec3<std::int16_t> g_raw[kRing];
sora::Vec3<float> g_rate[kRing];
using RateQ = sora::Q<std::int32_t, 24>;  // Q8.24 rad/s
sora::Vec3<RateQ> g_rate_q[kRing];
constexpr sora::FixedScale kDtFixed = sora::FixedScale::from_double(1e-3);

struct QuatF {
  float w, x, y, z;
};

struct State {
  sora::SoraIntegrator<float> f;
  sora::SoraIntegratorFixed x;
#if SORA_BENCH_CONING
  sora::ConingIntegrator<float, 4> cf;  // the higher-order step (issue 7), order 4
  sora::ConingIntegratorFixed<4> cx;
#endif
  QuatF q{1, 0, 0, 0};
};

// ---- the measured wrappers -------------------------------------------------

__attribute__((noinline)) void impl_empty(State&, std::uint32_t) {
  __asm__ volatile("");
}

[[maybe_unused]] __attribute__((noinline)) void impl_fixed_update(State& s, std::uint32_t i) {
  (void)s.x.update(g_rate_q[i], kDtFixed);
}

[[maybe_unused]] __attribute__((noinline)) void impl_fixed_update_raw(State& s, std::uint32_t i) {
  (void)s.x.update_raw(g_raw[i]);
}

[[maybe_unused]] __attribute__((noinline)) void impl_float_update(State& s, std::uint32_t i) {
  (void)s.f.update(g_rate[i], kDt);
}

[[maybe_unused]] __attribute__((noinline)) void impl_float_update_raw(State& s, std::uint32_t i) {
  (void)s.f.update_raw(g_raw[i]);
}

#if SORA_BENCH_CONING
__attribute__((noinline)) void impl_coning4_fixed_update_raw(State& s, std::uint32_t i) {
  (void)s.cx.update_raw(g_raw[i]);
}

__attribute__((noinline)) void impl_coning4_fixed_update(State& s, std::uint32_t i) {
  (void)s.cx.update(g_rate_q[i], kDtFixed);
}

__attribute__((noinline)) void impl_coning4_float_update_raw(State& s, std::uint32_t i) {
  (void)s.cf.update_raw(g_raw[i]);
}
#endif

// Inlined like hand-written code would be (GCC would otherwise call them).
__attribute__((always_inline)) inline QuatF mul(const QuatF& a, const QuatF& b) {
  return {
      a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
      a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x, a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}

__attribute__((always_inline)) inline void normalise(QuatF& q) {
  const float inv = 1.0f / sqrtf(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
  q = {q.w * inv, q.x * inv, q.y * inv, q.z * inv};
}

[[maybe_unused]] __attribute__((noinline)) void impl_naive_libm(State& s, std::uint32_t i) {
  const sora::Vec3<float>& w = g_rate[i];
  const float wn = sqrtf(w.x * w.x + w.y * w.y + w.z * w.z);
  float c = 1.0f, k = 0.5f * kDt;  // sin(|w| dt / 2) / |w| -> dt / 2 at w = 0
  if (wn > 0.0f) {
    const float half = 0.5f * wn * kDt;
    c = cosf(half);
    k = sinf(half) / wn;
  }
  s.q = mul(s.q, {c, k * w.x, k * w.y, k * w.z});
  normalise(s.q);
}

[[maybe_unused]] __attribute__((noinline)) void impl_first_order(State& s, std::uint32_t i) {
  const sora::Vec3<float>& w = g_rate[i];
  const QuatF d = mul(s.q, {0.0f, w.x, w.y, w.z});
  const float h = 0.5f * kDt;
  s.q = {s.q.w + h * d.w, s.q.x + h * d.x, s.q.y + h * d.y, s.q.z + h * d.z};
  normalise(s.q);
}

using Impl = void (*)(State&, std::uint32_t);

// ---- measurement -----------------------------------------------------------

__attribute__((noinline)) std::uint32_t measure_ticks(Impl f, State& s) {
  const std::uint32_t t0 = syst_cvr;
  for (std::uint32_t n = 0; n < kUpdates; ++n) f(s, n & (kRing - 1));
  const std::uint32_t t1 = syst_cvr;
  return ticks_between(t0, t1);
}

__attribute__((noinline)) std::uint32_t calibration_ticks() {
  std::uint32_t n = kCalibIterations;
  const std::uint32_t t0 = syst_cvr;
  __asm__ volatile(
      ".syntax unified\n"  // GCC assumes divided syntax for Thumb-1 inline asm
      "1:\n\t"
      "subs %0, %0, #1\n\t"
      "bne 1b\n\t"
      : "+l"(n)
      :
      : "cc");
  const std::uint32_t t1 = syst_cvr;
  return ticks_between(t0, t1);
}

__attribute__((noinline)) std::uint32_t empty_interval_ticks() {
  const std::uint32_t t0 = syst_cvr;
  const std::uint32_t t1 = syst_cvr;
  return ticks_between(t0, t1);
}

constexpr std::uint32_t kPattern = 0xA5A5A5A5u;
constexpr std::uint32_t kPaintBytes = 2048;

// Paints kPaintBytes below the stack pointer (registers only, no stack use),
// calls f once, and returns how far below the call site's SP it wrote.
__attribute__((noinline)) std::uint32_t measure_stack(Impl f, State& s) {
  std::uint32_t sp;
  __asm__ volatile(
      ".syntax unified\n\t"
      "mov r2, sp\n\t"
      "subs r1, r2, %[n]\n"
      "1:\n\t"
      "str %[p], [r1]\n\t"
      "adds r1, r1, #4\n\t"
      "cmp r1, r2\n\t"
      "blo 1b\n\t"
      "mov %[sp], r2\n\t"
      : [sp] "=l"(sp)
      : [n] "l"(kPaintBytes), [p] "l"(kPattern)
      : "r1", "r2", "memory", "cc");
  f(s, 5);
  const auto* p = reinterpret_cast<const volatile std::uint32_t*>(sp - kPaintBytes);
  std::uint32_t k = 0;
  while (k < kPaintBytes / 4 && p[k] == kPattern) ++k;
  return kPaintBytes - 4 * k;
}

double g_ticks_per_insn = 1.0;
std::uint32_t g_overhead_ticks = 0;

// Instructions per update, in tenths.
std::uint32_t tenths_per_update(std::uint32_t ticks) {
  const double t = ticks > g_overhead_ticks ? static_cast<double>(ticks - g_overhead_ticks) : 0.0;
  return static_cast<std::uint32_t>(t / g_ticks_per_insn / kUpdates * 10.0 + 0.5);
}

void report(const char* name, Impl f) {
  State s;
  (void)s.f.set_raw_scale(static_cast<float>(kRawScaleRadPerLsb));
  constexpr sora::FixedScale k = sora::FixedScale::from_double(kRawScaleRadPerLsb);
  (void)s.x.set_raw_scale(k);
#if SORA_BENCH_CONING
  (void)s.cf.set_raw_scale(sora::ConingIntegrator<float, 4>::make_raw_scale(kRawScaleRadPerLsb));
  (void)s.cx.set_raw_scale(k);
#endif
  (void)measure_ticks(f, s);  // warm-up (and state off the identity)
  const std::uint32_t ticks = measure_ticks(f, s);
  const std::uint32_t t = tenths_per_update(ticks);
  const std::uint32_t stack = measure_stack(f, s);
  write("core=" SORA_TARGET_CPU " impl=");
  write(name);
  write(" insn_per_update=");
  write_u32(t / 10u);
  write(".");
  write_u32(t % 10u);
  write(" stack_bytes=");
  write_u32(stack);
  write("\n");
}

}  // namespace

int main() {
  for (std::uint32_t i = 0; i < kRing; ++i) {
    const RawGyro r = scenario_raw(i * 37u);
    g_raw[i] = {r.x, r.y, r.z};
    const float k = static_cast<float>(kRawScaleRadPerLsb) / kDt;  // rad/s per LSB
    g_rate[i] = {k * static_cast<float>(r.x), k * static_cast<float>(r.y),
                 k * static_cast<float>(r.z)};
    g_rate_q[i] = {RateQ::from_raw(r.x * kRateQ24PerLsb), RateQ::from_raw(r.y * kRateQ24PerLsb),
                   RateQ::from_raw(r.z * kRateQ24PerLsb)};
  }
  systick_start();
  const std::uint32_t empty = empty_interval_ticks();
  const std::uint32_t calib = calibration_ticks() - empty;
  // The loop is 2 * kCalibIterations instructions; the two CVR reads around it
  // cost the same as in empty_interval_ticks(), already subtracted.
  g_ticks_per_insn = static_cast<double>(calib) / (2.0 * kCalibIterations);
  {
    State s;
    g_overhead_ticks = measure_ticks(impl_empty, s);
  }
  write("calibration: ");
  write_u32(calib);
  write(" ticks for ");
  write_u32(2 * kCalibIterations);
  write(" instructions, ticks_per_insn x 10^4 = ");
  write_u32(static_cast<std::uint32_t>(g_ticks_per_insn * 10000.0 + 0.5));
  write("; empty loop ");
  write_u32(g_overhead_ticks);
  write(" ticks per ");
  write_u32(kUpdates);
  write(" calls\n");
#if SORA_BENCH_CONING
  report("coning4_fixed_update_raw", impl_coning4_fixed_update_raw);
  report("coning4_fixed_update", impl_coning4_fixed_update);
  report("coning4_float_update_raw", impl_coning4_float_update_raw);
#else
  report("fixed_update", impl_fixed_update);
  report("fixed_update_raw", impl_fixed_update_raw);
  report("float_update", impl_float_update);
  report("float_update_raw", impl_float_update_raw);
  report("naive_libm", impl_naive_libm);
  report("first_order", impl_first_order);
#endif
  return 0;
}
