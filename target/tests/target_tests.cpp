// SPDX-License-Identifier: MIT
// sora target tests — the core's target-safe test subset (no GoogleTest, no
// libc): conversions, the sin/cos error sweep, atan2 and isqrt, the fixed,
// float and double integrators against an exact double-precision
// integration, and norm drift over a long run. Results go out over semihosting; the exit
// status (QEMU's) is 0 only when every check passed.
//
// The reference values (reference_data.hpp) come from gen_reference.cpp on
// the host: doubles computed independently with <cmath>, and hashes of the
// host core's fixed-point outputs, which this image must reproduce bit for bit.
#include <cstdint>

#include "fixed_conversions.hpp"
#include "reference_data.hpp"
#include "scenario.hpp"
#include "semihost.hpp"
#include "sora/euler.hpp"
#include "sora/fixed/fixed_math.hpp"
#include "sora/fixed/integrator_fixed.hpp"
#include "sora/fixed/trig.hpp"
#include "sora/integrator.hpp"
#include "sora/rotation.hpp"

namespace {

using namespace sora_target;

int g_failures = 0;
int g_checks = 0;

double dabs(double v) {
  return v < 0 ? -v : v;
}

/// One named check of a measured error against a named tolerance.
void check_error(const char* name, double err, double tol) {
  ++g_checks;
  const bool ok = err <= tol;  // NaN fails
  if (!ok) ++g_failures;
  write(ok ? "  ok    " : "  FAIL  ");
  write(name);
  write(": max error ");
  write_sci(err);
  write(" <= ");
  write_sci(tol);
  write("\n");
}

void check_equal_u32(const char* name, std::uint32_t got, std::uint32_t want) {
  ++g_checks;
  const bool ok = got == want;
  if (!ok) ++g_failures;
  write(ok ? "  ok    " : "  FAIL  ");
  write(name);
  write(": ");
  write_hex(got);
  write(ok ? " == " : " != ");
  write_hex(want);
  write("\n");
}

template <typename T>
double quat_error(const sora::Quat<T>& q, const double* ref) {
  // q and -q are the same rotation: compare with the sign that matches.
  const double s = (static_cast<double>(q.w) * ref[0] + static_cast<double>(q.x) * ref[1] +
                    static_cast<double>(q.y) * ref[2] + static_cast<double>(q.z) * ref[3]) < 0
                       ? -1.0
                       : 1.0;
  const double d[4] = {static_cast<double>(q.w) - s * ref[0], static_cast<double>(q.x) - s * ref[1],
                       static_cast<double>(q.y) - s * ref[2],
                       static_cast<double>(q.z) - s * ref[3]};
  double m = 0;
  for (double v : d) m = dabs(v) > m ? dabs(v) : m;
  return m;
}

template <typename T>
void test_conversions(const char* type_name, double tol) {
  write("conversions<");
  write(type_name);
  write(">\n");
  double e_quat = 0, e_log = 0, e_mat = 0, e_euler = 0, e_back = 0;
  for (int i = 0; i < kConversionCount; ++i) {
    const Phi& p = kConversionPhis[i];
    const sora::Vec3<T> phi{static_cast<T>(p.x), static_cast<T>(p.y), static_cast<T>(p.z)};
    const sora::Quat<T> q = sora::quat_from_rotation_vector(phi);
    const double eq = quat_error(q, ref::conv_quat[i]);
    e_quat = eq > e_quat ? eq : e_quat;

    const sora::Vec3<T> back = sora::rotation_vector_from_quat(q);
    const double pv[3] = {p.x, p.y, p.z};
    const T bv[3] = {back.x, back.y, back.z};
    for (int k = 0; k < 3; ++k) {
      const double e = dabs(static_cast<double>(bv[k]) - pv[k]);
      e_log = e > e_log ? e : e_log;
    }

    const sora::Mat3<T> m = sora::matrix_from_quat(q);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        const double e = dabs(static_cast<double>(m.m[r][c]) - ref::conv_matrix[i][3 * r + c]);
        e_mat = e > e_mat ? e : e_mat;
      }
    }

    const sora::EulerConvention conv{sora::EulerAxes::zyx, sora::EulerFrame::body};
    const sora::EulerAngles<T> e = sora::euler_from_quat(q, conv);
    const T ev[3] = {e.a1, e.a2, e.a3};
    for (int k = 0; k < 3; ++k) {
      const double d = dabs(static_cast<double>(ev[k]) - ref::conv_euler_body_zyx[i][k]);
      e_euler = d > e_euler ? d : e_euler;
    }
    const double eb = quat_error(sora::quat_from_euler(e, conv), ref::conv_quat[i]);
    e_back = eb > e_back ? eb : e_back;
  }
  check_error("quat_from_rotation_vector vs exact", e_quat, tol);
  check_error("rotation_vector_from_quat round trip (rad)", e_log, 4 * tol);
  check_error("matrix_from_quat vs exact", e_mat, 2 * tol);
  check_error("euler_from_quat body zyx vs exact (rad)", e_euler, 4 * tol);
  check_error("quat_from_euler(euler_from_quat) vs exact", e_back, 4 * tol);
}

// The fixed-point conversions (sora/fixed/rotation_fixed.hpp, euler_fixed.hpp)
// against the exact double values of the same phis, and bit for bit against
// the host. Tolerances: the host tests' budgets (tests/fixed_rotation_test.cpp:
// exp map 1.5 LSB of Q2.30, log map 1.6 LSB of Q4.28, matrix 0.5 LSB, Euler 3
// binary-angle LSB, Euler -> quaternion 2 LSB) plus the rounding of each phi
// to Q4.28 (half an LSB, 1.9e-9 rad, which moves q by up to 1 LSB of Q2.30).
void test_fixed_conversions() {
  write("fixed conversions (Q4.28 phi -> Q2.30 q -> log, matrix, Euler binary angles)\n");
  constexpr double lsb30 = 1.0 / 1073741824.0;
  constexpr double lsb28 = 1.0 / 268435456.0;
  constexpr double bam = 6.283185307179586 / 4294967296.0;
  double e_quat = 0, e_log = 0, e_mat = 0, e_euler = 0, e_back = 0;
  for (int i = 0; i < kConversionCount; ++i) {
    const FixedConversion c = fixed_conversion(i);
    const sora::Quat<double> qd{static_cast<double>(c.q.w), static_cast<double>(c.q.x),
                                static_cast<double>(c.q.y), static_cast<double>(c.q.z)};
    const double eq = quat_error(qd, ref::conv_quat[i]);
    e_quat = eq > e_quat ? eq : e_quat;
    const Phi& p = kConversionPhis[i];
    const double pv[3] = {p.x, p.y, p.z};
    const double lv[3] = {static_cast<double>(c.log.x), static_cast<double>(c.log.y),
                          static_cast<double>(c.log.z)};
    for (int k = 0; k < 3; ++k) {
      const double e = dabs(lv[k] - pv[k]);
      e_log = e > e_log ? e : e_log;
    }
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) {
        const double e =
            dabs(static_cast<double>(c.matrix.m[r][k]) - ref::conv_matrix[i][3 * r + k]);
        e_mat = e > e_mat ? e : e_mat;
      }
    }
    const double ev[3] = {c.euler.a1 * bam, c.euler.a2 * bam, c.euler.a3 * bam};
    for (int k = 0; k < 3; ++k) {
      const double d = dabs(ev[k] - ref::conv_euler_body_zyx[i][k]);
      e_euler = d > e_euler ? d : e_euler;
    }
    const sora::Quat<double> qb{
        static_cast<double>(c.from_euler.w), static_cast<double>(c.from_euler.x),
        static_cast<double>(c.from_euler.y), static_cast<double>(c.from_euler.z)};
    const double eb = quat_error(qb, ref::conv_quat[i]);
    e_back = eb > e_back ? eb : e_back;
  }
  check_error("fixed quat_from_rotation_vector vs exact", e_quat, (1.5 + 1.0) * lsb30);
  check_error("fixed rotation_vector_from_quat round trip (rad)", e_log, (1.6 + 4.0) * lsb28);
  check_error("fixed matrix_from_quat vs exact", e_mat, (0.5 + 2.0) * lsb30);
  check_error("fixed euler_bam_from_quat body zyx vs exact (rad)", e_euler,
              3.0 * bam + 4.0 * lsb30);
  check_error("fixed quat_from_euler_bam(euler) vs exact", e_back, (2.0 + 3.0) * lsb30);
  check_equal_u32("fixed conversions bit-identical to host (FNV-1a)", fixed_conversions_hash(),
                  ref::fixed_conversions_hash);
}

void test_sincos() {
  write("sincos_bam32\n");
  double e = 0;
  for (std::uint32_t k = 0; k < static_cast<std::uint32_t>(kSinCosRefCount); ++k) {
    const sora::SinCosQ31 sc = sora::sincos_bam32(sincos_ref_angle(k));
    const double es = dabs(static_cast<double>(sc.sin.raw()) - ref::sincos_lsb[k][0]);
    const double ec = dabs(static_cast<double>(sc.cos.raw()) - ref::sincos_lsb[k][1]);
    e = es > e ? es : e;
    e = ec > e ? ec : e;
  }
  // trig.hpp states max 1.0068 LSB over all 2^32 inputs; the budget is 2.
  check_error("sin/cos vs std::sin/cos, 1024 angles (LSB of Q1.31)", e, 2.0);
  Fnv1a h;
  for (std::uint32_t j = 0; j < kSinCosHashCount; ++j) {
    const sora::SinCosQ31 sc = sora::sincos_bam32(sincos_hash_angle(j));
    h.add(static_cast<std::uint32_t>(sc.sin.raw()));
    h.add(static_cast<std::uint32_t>(sc.cos.raw()));
  }
  check_equal_u32("sin/cos of 65536 angles bit-identical to host (FNV-1a)", h.h, ref::sincos_hash);
}

void test_atan2_isqrt() {
  write("atan2_bam32, isqrt\n");
  double e = 0;
  Fnv1a h;
  for (std::uint32_t k = 0; k < static_cast<std::uint32_t>(kAtan2RefCount); ++k) {
    const std::uint32_t a = sora::atan2_bam32(atan2_ref_y(k), atan2_ref_x(k));
    h.add(a);
    double d = static_cast<double>(static_cast<std::int32_t>(a)) - ref::atan2_bam[k];
    if (d > 2147483648.0) d -= 4294967296.0;
    if (d < -2147483648.0) d += 4294967296.0;
    e = dabs(d) > e ? dabs(d) : e;
  }
  // fixed_math.hpp states max 0.82 LSB.
  check_error("atan2 vs std::atan2, 64 points (LSB of a 2^32 turn)", e, 1.0);
  check_equal_u32("atan2 bit-identical to host (FNV-1a)", h.h, ref::atan2_hash);
  std::uint32_t bad = 0;
  for (std::uint32_t k = 0; k < 4096; ++k) {
    const std::uint64_t n = (static_cast<std::uint64_t>(mix32(k)) << 32) | mix32(k + 7777u);
    const std::uint64_t r = sora::isqrt64(n);
    if (!(r * r <= n && (r + 1) * (r + 1) > n)) ++bad;  // r < 2^32: (r+1)^2 fits
  }
  check_equal_u32("isqrt64 floor property on 4096 values (failures)", bad, 0);
}

template <typename T>
void test_integrator(const char* type_name, double tol) {
  write("SoraIntegrator<");
  write(type_name);
  write("> update_raw vs exact exp map\n");
  sora::SoraIntegrator<T> integ;
  if (integ.set_raw_scale(static_cast<T>(kRawScaleRadPerLsb)) != sora::Status::ok) {
    check_error("set_raw_scale", 1, 0);
    return;
  }
  double e = 0;
  std::uint32_t not_ok = 0;
  for (std::uint32_t i = 0; i < kIntegratorSamples; ++i) {
    const RawGyro r = scenario_raw(i);
    if (integ.update_raw({r.x, r.y, r.z}) != sora::Status::ok) ++not_ok;
    if ((i + 1) % kCheckpointEvery == 0) {
      const double* rq = ref::integrator_quat[(i + 1) / kCheckpointEvery - 1];
      const sora::Quat<double> qr{rq[0], rq[1], rq[2], rq[3]};
      const sora::Quat<T> q = integ.orientation();
      const sora::Quat<double> qd{static_cast<double>(q.w), static_cast<double>(q.x),
                                  static_cast<double>(q.y), static_cast<double>(q.z)};
      const double a = sora::angle_between(qd, qr);
      e = a > e ? a : e;
    }
  }
  check_equal_u32("update_raw statuses other than ok", not_ok, 0);
  check_error("angle to exact at 5 checkpoints over 5000 samples (rad)", e, tol);
}

template <typename T>
void test_norm_drift(std::uint32_t samples, double tol) {
  sora::SoraIntegrator<T> integ;
  (void)integ.set_raw_scale(
      static_cast<T>(kRawScaleRadPerLsb * 8));  // 8x faster: up to ~7000 deg/s
  double e = 0;
  for (std::uint32_t i = 0; i < samples; ++i) {
    const RawGyro r = scenario_raw(i * 7u);
    (void)integ.update_raw({r.x, r.y, r.z});
    if (i % 256 == 255) {
      const sora::Quat<T> q = integ.orientation();
      const double n2 = static_cast<double>(q.w) * static_cast<double>(q.w) +
                        static_cast<double>(q.x) * static_cast<double>(q.x) +
                        static_cast<double>(q.y) * static_cast<double>(q.y) +
                        static_cast<double>(q.z) * static_cast<double>(q.z);
      const double d = dabs(n2 - 1.0);
      e = d > e ? d : e;
    }
  }
  check_error("| |q|^2 - 1 | over the run", e, tol);
}

void add_quat(Fnv1a& h, const sora::Quat<sora::Q2_30>& q) {
  h.add(static_cast<std::uint32_t>(q.w.raw()));
  h.add(static_cast<std::uint32_t>(q.x.raw()));
  h.add(static_cast<std::uint32_t>(q.y.raw()));
  h.add(static_cast<std::uint32_t>(q.z.raw()));
}

std::uint32_t words_differ(const sora::Quat<sora::Q2_30>& q, const std::int32_t (&w)[4]) {
  return (q.w.raw() != w[0]) + (q.x.raw() != w[1]) + (q.y.raw() != w[2]) + (q.z.raw() != w[3]);
}

std::int64_t norm_sq_error_lsb(const sora::Quat<sora::Q2_30>& q) {
  // |q|^2 - 1 in LSB of Q2.30: sum of raw^2 (each < 2^62 / 4) is 2^60 at unit.
  const std::int64_t c[4] = {q.w.raw(), q.x.raw(), q.y.raw(), q.z.raw()};
  std::int64_t sum = 0;
  for (std::int64_t v : c) sum += (v * v) >> 30;
  return sum - (std::int64_t{1} << 30);
}

void test_fixed_integrator() {
  write("SoraIntegratorFixed update_raw / update vs exact exp map and the host\n");
  sora::SoraIntegratorFixed fr, fq;
  constexpr sora::FixedScale k = sora::FixedScale::from_double(kRawScaleRadPerLsb);
  constexpr sora::FixedScale dt = sora::FixedScale::from_double(kDtS);
  (void)fr.set_raw_scale(k);
  using Rate = sora::Q<std::int32_t, 24>;
  Fnv1a hr, hq;
  double er = 0, eq = 0;
  std::uint32_t not_ok = 0;
  for (std::uint32_t i = 0; i < kIntegratorSamples; ++i) {
    const RawGyro r = scenario_raw(i);
    if (fr.update_raw({r.x, r.y, r.z}) != sora::Status::ok) ++not_ok;
    if (fq.update(sora::Vec3<Rate>{Rate::from_raw(r.x * kRateQ24PerLsb),
                                   Rate::from_raw(r.y * kRateQ24PerLsb),
                                   Rate::from_raw(r.z * kRateQ24PerLsb)},
                  dt) != sora::Status::ok) {
      ++not_ok;
    }
    if ((i + 1) % kCheckpointEvery == 0) {
      add_quat(hr, fr.orientation());
      add_quat(hq, fq.orientation());
      const double* rq = ref::integrator_quat[(i + 1) / kCheckpointEvery - 1];
      const sora::Quat<double> qr{rq[0], rq[1], rq[2], rq[3]};
      const double ar = sora::angle_between(fr.orientation_as<double>(), qr);
      const double* rr = ref::integrator_rate_quat[(i + 1) / kCheckpointEvery - 1];
      const double aq =
          sora::angle_between(fq.orientation_as<double>(), {rr[0], rr[1], rr[2], rr[3]});
      er = ar > er ? ar : er;
      eq = aq > eq ? aq : eq;
    }
  }
  check_equal_u32("update_raw/update statuses other than ok", not_ok, 0);
  // Issue 3's claim is 1e-5 rad over 10^6 samples; these are 5000.
  check_error("raw path: angle to exact at 5 checkpoints (rad)", er, 1e-6);
  check_error("rate path: angle to exact at 5 checkpoints (rad)", eq, 1e-6);
  check_equal_u32("raw path Q2.30 words bit-identical to host (FNV-1a)", hr.h, ref::fixed_raw_hash);
  check_equal_u32("rate path Q2.30 words bit-identical to host (FNV-1a)", hq.h,
                  ref::fixed_rate_hash);
  check_equal_u32("raw path final words differing from host",
                  words_differ(fr.orientation(), ref::fixed_raw_final), 0);
  check_equal_u32("rate path final words differing from host",
                  words_differ(fq.orientation(), ref::fixed_rate_final), 0);

  write("norm drift, fixed, 100000 samples\n");
  sora::SoraIntegratorFixed fd;
  (void)fd.set_raw_scale(sora::FixedScale::from_double(kRawScaleRadPerLsb * kDriftScaleFactor));
  std::int64_t worst = 0;
  for (std::uint32_t i = 0; i < kFixedDriftSamples; ++i) {
    const RawGyro r = scenario_raw(i * 7u);
    (void)fd.update_raw({r.x, r.y, r.z});
    if (i % 256 == 255) {
      const std::int64_t e = norm_sq_error_lsb(fd.orientation());
      const std::int64_t a = e < 0 ? -e : e;
      worst = a > worst ? a : worst;
    }
  }
  check_error("| |q|^2 - 1 | over the run (LSB of Q2.30)", static_cast<double>(worst), 8.0);
  check_equal_u32("final words differing from host",
                  words_differ(fd.orientation(), ref::fixed_drift_final), 0);
}

// The integrator's exact 32 x 32 -> 64 products as this core forms them
// (SMULL/UMULL, or on ARMv6-M the inline 16-bit-halves sequence) against the
// portable halves form the host tests check against int64: edges and an LCG.
void test_wide_products() {
  write("SoraIntegratorFixed products, 32 x 32 -> 64\n");
  static const std::int32_t edges[] = {
      0,       1,      -1,         0xFFFF,      -0xFFFF,   0x10000,   -0x10000,   0x7FFF,
      -0x8000, 0x8000, 0x40000000, -0x40000000, INT32_MAX, INT32_MIN, 0x12345678, -0x12345678};
  std::uint32_t differ = 0;
  auto one = [&differ](std::int32_t a, std::int32_t b) {
    if (sora::detail::mul_wide(a, b) != sora::detail::mul_wide_halves(a, b)) ++differ;
    const auto ua = static_cast<std::uint32_t>(a), ub = static_cast<std::uint32_t>(b);
    if (sora::detail::mul_wide_u(ua, ub) != sora::detail::mul_wide_halves_u(ua, ub)) ++differ;
  };
  for (const std::int32_t a : edges) {
    for (const std::int32_t b : edges) one(a, b);
  }
  std::uint32_t lcg = 0x2545F491u;
  for (int i = 0; i < 20000; ++i) {
    lcg = lcg * 1664525u + 1013904223u;
    const auto a = static_cast<std::int32_t>(lcg);
    lcg = lcg * 1664525u + 1013904223u;
    one(a, static_cast<std::int32_t>(lcg));
  }
  check_equal_u32("products differing from the portable form", differ, 0);
}

}  // namespace

int main() {
  write("sora target tests (" SORA_TARGET_CPU ")\n");
  test_conversions<float>("float", 1e-6);
  test_conversions<double>("double", 1e-14);
  test_fixed_conversions();
  test_sincos();
  test_atan2_isqrt();
  // Float: k carries a 3e-8 relative rounding error over ~60 rad of total
  // rotation, plus ~sqrt(N) ulps of step rounding; double: ~1e-13 either way.
  test_integrator<float>("float", 2e-5);
  test_integrator<double>("double", 1e-11);
  test_wide_products();
  test_fixed_integrator();
  write("norm drift, float, 100000 samples\n");
  test_norm_drift<float>(100000, 8 * 1.1920929e-7);  // a few ulps of 1
  write("norm drift, double, 20000 samples\n");
  test_norm_drift<double>(20000, 8 * 2.220446e-16);
  write(g_failures == 0 ? "PASS: " : "FAIL: ");
  write_u32(static_cast<std::uint32_t>(g_checks - g_failures));
  write(" of ");
  write_u32(static_cast<std::uint32_t>(g_checks));
  write(" checks passed\n");
  return g_failures == 0 ? 0 : 1;
}
