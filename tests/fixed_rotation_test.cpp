// SPDX-License-Identifier: MIT
// Contract tests for sora/fixed/rotation_fixed.hpp and euler_fixed.hpp.
//
// References: double <cmath> formulas written here (log/exp map, matrix) and
// the double core (sora::euler_from_quat<double>, sora::quat_from_matrix<double>),
// always evaluated on the exact double value of the fixed-point input, so the
// errors measured are those of the conversions alone.
//
// Tolerances are named below with their budget; the measured maxima of the
// sweeps are printed (fixed_tests --gtest_filter='FixedRotation*') and quoted
// in the headers.
#include "sora/fixed/euler_fixed.hpp"
#include "sora/fixed/rotation_fixed.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>

#include "fixed_test_util.hpp"
#include "test_support.hpp"

namespace {

using sora::EulerAngles;
using sora::EulerAxes;
using sora::EulerBam;
using sora::EulerConvention;
using sora::EulerFrame;
using sora::Mat3;
using sora::Q2_30;
using sora::Q4_28;
using sora::Quat;
using sora::Vec3;
using sora_test::raw_str;
using sora_test::show;

constexpr double kPi = 3.14159265358979323846;
constexpr double kQ30 = 0x1p30;  // Q2.30 raw units per 1
constexpr double kQ28 = 0x1p28;  // Q4.28 raw units per rad
constexpr double kBamPerRad = 0x1p32 / (2 * kPi);
constexpr std::int32_t kI32Min = std::numeric_limits<std::int32_t>::min();
constexpr std::int32_t kI32Max = std::numeric_limits<std::int32_t>::max();

// Random cases per sweep: enough to find the maxima quoted in the headers,
// small enough for the sanitized twin (each sweep well under a second).
#ifdef SORA_SANITIZED_BUILD
constexpr int kRandomCases = 4000;
#else
constexpr int kRandomCases = 40000;
#endif

// ---------------------------------------------------------------- tolerances
// In LSB of the output format, each the sum of its error budget:
// log map, Q4.28 LSB: atan2_bam32 0.82 LSB of the half angle, doubled, is
// 1.64 binary-angle LSB = 0.64 LSB of Q4.28; the rounding of (|v|, w) to the
// 31 bits atan2 takes, 0.45 x 2 binary LSB = 0.35; theta to 2^-30 rad 0.13;
// the final rounding 0.5. Sum 1.62.
constexpr double kLogMapTolLsb = 1.6;
// exp map, Q2.30 LSB: sincos_bam32 1.01 LSB of Q1.31 = 0.51; final rounding
// 0.5; the length's rounding (2^-32 relative) 0.25; the half angle's
// fraction is kept (sincos_bam32_fine), < 0.01. Sum 1.27.
constexpr double kExpMapTolLsb = 1.5;
// quaternion -> matrix, Q2.30 LSB: correctly rounded (exact numerators, long
// division), plus 1e-6 LSB for the double reference's own rounding.
constexpr double kMatrixTolLsb = 0.5 + 1e-6;
// matrix -> quaternion, Q2.30 LSB, for a Q2.30-rounded rotation matrix: the
// matrix rounding (0.5 LSB per element) reaches the quaternion divided by
// ~4|q_max| >= 2 (<= 0.5 LSB in all), normalisation 0.25, final rounding 0.5.
constexpr double kMatrixToQuatTolLsb = 1.5;
// Euler angles, binary-angle LSB, away from gimbal lock: middle angle 2 x
// (0.82 atan2 + 0.45 norm rounding) = 2.5; outer angles two atan2 (0.82 +
// 0.45 each) = 2.5, and the conditioning of (a, b) and (c, d), whose norms
// are >= |q| sin and cos of the middle half angle: the sweep keeps
// sin(middle) >= kEulerSweepMinSinMiddle and scales that part by 1/sin.
constexpr double kEulerTolBam = 3.0;
constexpr double kEulerSweepMinSinMiddle = 0.25;
// Euler -> quaternion, Q2.30 LSB: three sincos factors, each off by <= 0.51
// LSB per component (up to 0.72 as a vector), through unit products: <= 2.2
// in the worst alignment, 1.7 measured; intermediate rounding 0.25, final 0.5.
constexpr double kEulerToQuatTolLsb = 2.0;
// Round trips, rad: a few LSB of Q2.30 (9.3e-10) or Q4.28 (3.7e-9).
constexpr double kRoundTripTolRad = 4 * 3.7e-9;

// The conversions are constexpr: a few edge cases evaluated at compile time.
static_assert(sora::rotation_vector_from_quat(Quat<Q2_30>::identity()).x.raw() == 0);
static_assert(sora::rotation_vector_from_quat(Quat<Q2_30>{Q2_30(), Q2_30(), Q2_30(1), Q2_30()}).y ==
              sora::kPiQ4_28);
static_assert(sora::quat_from_rotation_vector(Vec3<Q4_28>{}) == Quat<Q2_30>::identity());
static_assert(sora::matrix_from_quat(Quat<Q2_30>::identity()).m[1][1].raw() == 1 << 30);
static_assert(sora::quat_from_matrix(Mat3<Q2_30>::identity()) == Quat<Q2_30>::identity());
static_assert(
    sora::euler_bam_from_quat(Quat<Q2_30>::identity(), {EulerAxes::zyx, EulerFrame::body}).a2 == 0);
static_assert(sora::quat_from_euler_bam(EulerBam{}, {EulerAxes::zyz, EulerFrame::reference}) ==
              Quat<Q2_30>::identity());

// ----------------------------------------------------------------- helpers

Quat<Q2_30> to_q(const Quat<double>& q) {
  return {Q2_30(q.w), Q2_30(q.x), Q2_30(q.y), Q2_30(q.z)};
}
Quat<double> to_d(const Quat<Q2_30>& q) {
  return {double(q.w), double(q.x), double(q.y), double(q.z)};
}
Vec3<double> to_d(const Vec3<Q4_28>& v) {
  return {double(v.x), double(v.y), double(v.z)};
}
Vec3<Q4_28> to_q(const Vec3<double>& v) {
  return {Q4_28(v.x), Q4_28(v.y), Q4_28(v.z)};
}
Quat<Q2_30> raw_q(std::int32_t w, std::int32_t x, std::int32_t y, std::int32_t z) {
  return {Q2_30::from_raw(w), Q2_30::from_raw(x), Q2_30::from_raw(y), Q2_30::from_raw(z)};
}

std::string show_q(const Quat<Q2_30>& q) {
  return "{" + show(q.w) + ", " + show(q.x) + ", " + show(q.y) + ", " + show(q.z) + "}";
}
std::string show_v(const Vec3<Q4_28>& v) {
  return "{" + show(v.x) + ", " + show(v.y) + ", " + show(v.z) + "}";
}
std::string show_e(const EulerBam& e) {
  return "{" + raw_str(e.a1) + ", " + raw_str(e.a2) + ", " + raw_str(e.a3) + "}";
}

// Reference log map in double with <cmath>, same conventions as the core.
Vec3<double> reference_log(Quat<double> q) {
  const double n = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
  if (n == 0) return {};
  if (q.w < 0) q = {-q.w, -q.x, -q.y, -q.z};
  const double v = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z);
  if (v == 0) return {};
  const double s = 2 * std::atan2(v, q.w) / v;
  return {s * q.x, s * q.y, s * q.z};
}

// Max |got - want| over the components, in units of `lsb`.
double err_lsb(const Vec3<Q4_28>& got, const Vec3<double>& want) {
  double e = 0;
  for (int i = 0; i < 3; ++i) e = std::fmax(e, std::fabs(double(got[i]) - want[i]) * kQ28);
  return e;
}
double err_lsb(const Quat<Q2_30>& got, const Quat<double>& want) {
  const Quat<double> g = to_d(got);
  return std::fmax(std::fmax(std::fabs(g.w - want.w), std::fabs(g.x - want.x)),
                   std::fmax(std::fabs(g.y - want.y), std::fabs(g.z - want.z))) *
         kQ30;
}
// Difference of a binary angle and a rad angle, mod a turn, in binary LSB.
double bam_err(std::int32_t got, double want_rad) {
  double d = double(got) - want_rad * kBamPerRad;
  d -= 0x1p32 * std::round(d / 0x1p32);
  return std::fabs(d);
}

Quat<double> random_q_scaled() {
  // Unit, or scaled into [0.3, 1.9] (non-unit inputs use the direction only).
  const Quat<double> q = sora::test::random_unit_quat();
  const double s = sora::test::uniform(0.0, 1.0) < 0.5 ? 1.0 : sora::test::uniform(0.3, 1.9);
  return {s * q.w, s * q.x, s * q.y, s * q.z};
}

void report(const char* what, double max_err, const char* unit) {
  std::printf("[ measured ] %-40s max %.4g %s\n", what, max_err, unit);
}

// ------------------------------------------------------- binary angle <-> rad

TEST(FixedRotationBam, RadHelpersHaveTheFloatRanges) {
  EXPECT_Q_RAW(sora::rad_q4_28_from_bam(kI32Min), sora::kPiQ4_28.raw());  // +pi, not -pi
  EXPECT_Q_RAW(sora::rad_q4_28_from_bam(0), 0);
  EXPECT_Q_RAW(sora::rad_q4_28_from_bam(1 << 30), std::lround(kPi / 2 * kQ28));
  EXPECT_Q_RAW(sora::rad_q4_28_from_bam(-(1 << 30)), -std::lround(kPi / 2 * kQ28));
  EXPECT_Q_RAW(sora::rad_q4_28_from_bam(kI32Max), std::lround(kI32Max / kBamPerRad * kQ28));
  EXPECT_EQ(sora::kPiQ4_28.raw(), std::lround(kPi * kQ28));
  // kPiQ4_28 is 0.47 LSB above pi: it wraps to just above -pi (1 LSB of angle).
  EXPECT_EQ(sora::bam_from_rad_q4_28(sora::kPiQ4_28), kI32Min + 1);
  EXPECT_EQ(sora::bam_from_rad_q4_28(-sora::kPiQ4_28), kI32Max);
  EXPECT_EQ(sora::bam_from_rad_q4_28(Q4_28::from_raw(843314856)), kI32Max);  // just below pi
  EXPECT_EQ(sora::bam_from_rad_q4_28(Q4_28()), 0);
  double worst_rad = 0, worst_bam = 0;
  for (int n = 0; n < kRandomCases; ++n) {
    const auto a = static_cast<std::int32_t>(sora::test::rng()());
    const Q4_28 r = sora::rad_q4_28_from_bam(a);
    const double want = a == kI32Min ? kPi : a / kBamPerRad;
    worst_rad = std::fmax(worst_rad, std::fabs(double(r) - want) * kQ28);
    ASSERT_LE(std::fabs(double(r) - want) * kQ28, 0.5 + 1e-6) << raw_str(a) << " -> " << show(r);
    const Q4_28 x = Q4_28::from_raw(static_cast<std::int32_t>(sora::test::rng()()));
    const std::int32_t b = sora::bam_from_rad_q4_28(x);
    worst_bam = std::fmax(worst_bam, bam_err(b, double(x)));
    ASSERT_LE(bam_err(b, double(x)), 0.5 + 1e-6) << show(x) << " -> " << raw_str(b);
  }
  report("rad_q4_28_from_bam", worst_rad, "LSB Q4.28");
  report("bam_from_rad_q4_28", worst_bam, "LSB bam");
}

TEST(FixedRotationBam, BamFromRadIsCorrectlyRounded) {
  // Issue 12, item 2: 2^33/pi was held with the fraction of a double
  // quotient (21 good bits), so raw 1376208898, whose binary angle x 8/pi is
  // 3504487181.49999988 (mpmath at 200 bits), came out as ...182: 0.50000012
  // LSB off. The exact values are written out here from mpmath.
  constexpr std::int64_t kTurn = std::int64_t{1} << 32;
  EXPECT_EQ(sora::bam_from_rad_q4_28(Q4_28::from_raw(1376208898)), 3504487181 - kTurn);
  EXPECT_EQ(sora::bam_from_rad_q4_28(Q4_28::from_raw(-1376208898)), kTurn - 3504487181);
  // The closest to a tie of all magnitudes: 170131365.49999999983.
  EXPECT_EQ(sora::bam_from_rad_q4_28(Q4_28::from_raw(66810431)), 170131365);
  // A stride over every raw value against long double: x 8/pi < 2^34 is
  // held to 2^-29 LSB there, so values within kLongDoubleTie of a tie,
  // where the reference itself may round either way, are skipped (counted).
  constexpr long double kLongDoubleTie = 0x1p-20L;
  constexpr std::int64_t kStride = 104729;  // prime: every residue class of low bits
  int skipped = 0;
  for (std::int64_t raw = INT32_MIN; raw <= INT32_MAX; raw += kStride) {
    const long double v = static_cast<long double>(raw < 0 ? -raw : raw) * 8.0L /
                          3.141592653589793238462643383279502884L;
    const long double f = v - std::floor(v);
    if (std::fabs(f - 0.5L) < kLongDoubleTie) {
      ++skipped;
      continue;
    }
    const auto mag = static_cast<std::int64_t>(std::floor(v + 0.5L)) % kTurn;
    std::int64_t want = (raw < 0 ? kTurn - mag : mag) % kTurn;
    if (want >= kTurn / 2) want -= kTurn;
    ASSERT_EQ(sora::bam_from_rad_q4_28(Q4_28::from_raw(static_cast<std::int32_t>(raw))), want)
        << raw;
  }
  EXPECT_LE(skipped, 2);  // 2^-19 of ~41,000 cases: expected none
}

// ------------------------------------------------------------------ log map

void check_log(const Quat<Q2_30>& q, double tol, double* worst) {
  const Vec3<Q4_28> got = sora::rotation_vector_from_quat(q);
  const Vec3<double> want = reference_log(to_d(q));
  const double e = err_lsb(got, want);
  if (worst) *worst = std::fmax(*worst, e);
  ASSERT_LE(e, tol) << "q = " << show_q(q) << " -> " << show_v(got) << ", want (" << want.x << ", "
                    << want.y << ", " << want.z << ")";
}

TEST(FixedRotationLog, MatchesDoubleOnRandomAndScaledQuaternions) {
  double worst = 0;
  for (int n = 0; n < kRandomCases; ++n) check_log(to_q(random_q_scaled()), kLogMapTolLsb, &worst);
  report("log map, random", worst, "LSB Q4.28");
}

TEST(FixedRotationLog, HardCases) {
  double worst = 0;
  // Identity, zero, -identity: the zero vector exactly.
  for (const auto& q : {raw_q(1 << 30, 0, 0, 0), raw_q(0, 0, 0, 0), raw_q(-(1 << 30), 0, 0, 0),
                        raw_q(1, 0, 0, 0), raw_q(kI32Min, 0, 0, 0)}) {
    const Vec3<Q4_28> phi = sora::rotation_vector_from_quat(q);
    EXPECT_Q_RAW(phi.x, 0);
    EXPECT_Q_RAW(phi.y, 0);
    EXPECT_Q_RAW(phi.z, 0);
  }
  // Exactly pi (w = 0): pi along vec(q), its sign kept (no wrap).
  const std::int32_t pi_raw = sora::kPiQ4_28.raw();
  EXPECT_Q_RAW(sora::rotation_vector_from_quat(raw_q(0, 1 << 30, 0, 0)).x, pi_raw);
  EXPECT_Q_RAW(sora::rotation_vector_from_quat(raw_q(0, -(1 << 30), 0, 0)).x, -pi_raw);
  EXPECT_Q_RAW(sora::rotation_vector_from_quat(raw_q(0, 0, 0, 1)).z, pi_raw);  // any length
  EXPECT_Q_RAW(sora::rotation_vector_from_quat(raw_q(0, 0, kI32Min, 0)).y, -pi_raw);
  // Tiny angles: one LSB of vec(q) is 2^-30, an angle of 2^-29 rad = 0.5 LSB of Q4.28.
  for (std::int32_t v : {1, -1, 3, 1000, 1 << 16}) {
    check_log(raw_q(1 << 30, v, 0, 0), kLogMapTolLsb, &worst);
    check_log(raw_q(kI32Max, v, -v, v), kLogMapTolLsb, &worst);
    check_log(raw_q(1, 0, v, 0), kLogMapTolLsb, &worst);  // w tiny: an angle near pi
  }
  check_log(raw_q(3, 1, -2, 0), kLogMapTolLsb, &worst);  // a tiny, coarse direction
  // Near pi and the extremes of the raw range (UBSan: nothing overflows).
  for (const auto& q :
       {raw_q(1, 1 << 30, 0, 0), raw_q(-1, 1 << 30, 0, 0),
        raw_q(kI32Min, kI32Min, kI32Min, kI32Min), raw_q(kI32Max, kI32Max, kI32Max, kI32Max),
        raw_q(kI32Min, kI32Max, kI32Min, kI32Max), raw_q(0, kI32Min, kI32Min, kI32Min),
        raw_q(0, kI32Max, 1, -1)}) {
    check_log(q, kLogMapTolLsb, &worst);
  }
  report("log map, hard cases", worst, "LSB Q4.28");
}

TEST(FixedRotationLog, NegatedQuaternionGivesTheSameVector) {
  for (int n = 0; n < kRandomCases; ++n) {
    const Quat<Q2_30> q = to_q(random_q_scaled());
    if (q.w.raw() == 0) continue;                   // pi: the sign follows vec(q)
    const Quat<Q2_30> neg{-q.w, -q.x, -q.y, -q.z};  // no INT32_MIN here: exact
    const Vec3<Q4_28> a = sora::rotation_vector_from_quat(q),
                      b = sora::rotation_vector_from_quat(neg);
    ASSERT_TRUE(a.x == b.x && a.y == b.y && a.z == b.z)
        << show_q(q) << ": " << show_v(a) << " vs " << show_v(b);
  }
}

// ------------------------------------------------------------------ exp map

void check_exp(const Vec3<Q4_28>& phi, double tol, double* worst) {
  const Quat<Q2_30> got = sora::quat_from_rotation_vector(phi);
  const Quat<double> want = sora::test::reference_exp(to_d(phi));
  const double e = err_lsb(got, want);
  if (worst) *worst = std::fmax(*worst, e);
  ASSERT_LE(e, tol) << "phi = " << show_v(phi) << " -> " << show_q(got) << ", want (" << want.w
                    << ", " << want.x << ", " << want.y << ", " << want.z << ")";
}

TEST(FixedRotationExp, MatchesDoubleOnRandomVectors) {
  double worst = 0;
  for (int n = 0; n < kRandomCases; ++n) {
    // Angles up to pi mostly, some up to 7.9 rad, and some tiny.
    const double u = sora::test::uniform(0.0, 1.0);
    const double angle =
        u < 0.7 ? sora::test::uniform(0.0, kPi)
                : (u < 0.85 ? sora::test::uniform(kPi, 7.9) : std::ldexp(1.0, -int(30 * u)));
    check_exp(to_q(angle * sora::test::random_unit_vec()), kExpMapTolLsb, &worst);
  }
  report("exp map, random", worst, "LSB Q2.30");
}

TEST(FixedRotationExp, HardCases) {
  double worst = 0;
  const Quat<Q2_30> id = sora::quat_from_rotation_vector(Vec3<Q4_28>{});
  EXPECT_TRUE(id == Quat<Q2_30>::identity()) << show_q(id);
  for (const Vec3<double>& phi : sora::test::hard_rotation_vectors())
    check_exp(to_q(phi), kExpMapTolLsb, &worst);
  for (std::int32_t r : {1, -1, 2, 7, kI32Max, kI32Min, 1 << 30}) {
    check_exp({Q4_28::from_raw(r), Q4_28(), Q4_28()}, kExpMapTolLsb, &worst);
    check_exp({Q4_28::from_raw(r), Q4_28::from_raw(r), Q4_28::from_raw(r)}, kExpMapTolLsb, &worst);
  }
  // 2 pi about z: -identity (the same rotation), as in the float core.
  const Quat<Q2_30> m = sora::quat_from_rotation_vector({Q4_28(), Q4_28(), Q4_28(2 * kPi)});
  EXPECT_LE(err_lsb(m, Quat<double>{-1, 0, 0, 0}), kExpMapTolLsb) << show_q(m);
  report("exp map, hard cases", worst, "LSB Q2.30");
}

TEST(FixedRotationExp, RoundTripsWithTheLogMap) {
  double worst_q = 0, worst_phi = 0;
  for (int n = 0; n < kRandomCases; ++n) {
    const Quat<Q2_30> q = to_q(sora::test::random_unit_quat());
    const Quat<Q2_30> back = sora::quat_from_rotation_vector(sora::rotation_vector_from_quat(q));
    const double e = sora::test::reference_angle_between(to_d(q), to_d(back));
    worst_q = std::fmax(worst_q, e);
    ASSERT_LE(e, kRoundTripTolRad) << show_q(q) << " -> " << show_q(back);
    // phi -> q -> phi for |phi| < pi (at pi the sign may flip).
    const Vec3<Q4_28> phi =
        to_q(sora::test::uniform(0.0, kPi - 1e-6) * sora::test::random_unit_vec());
    const Vec3<Q4_28> phi2 = sora::rotation_vector_from_quat(sora::quat_from_rotation_vector(phi));
    const double ep = err_lsb(phi2, to_d(phi)) / kQ28;
    worst_phi = std::fmax(worst_phi, ep);
    ASSERT_LE(ep, kRoundTripTolRad) << show_v(phi) << " -> " << show_v(phi2);
  }
  report("exp(log q) vs q", worst_q, "rad");
  report("log(exp phi) vs phi", worst_phi, "rad");
}

// ---------------------------------------------------------- rotation matrix

Mat3<double> reference_matrix(const Quat<double>& q0) {
  const double n = std::sqrt(q0.w * q0.w + q0.x * q0.x + q0.y * q0.y + q0.z * q0.z);
  const Quat<double> q{q0.w / n, q0.x / n, q0.y / n, q0.z / n};
  Mat3<double> r;
  r.m[0][0] = 1 - 2 * (q.y * q.y + q.z * q.z);
  r.m[0][1] = 2 * (q.x * q.y - q.w * q.z);
  r.m[0][2] = 2 * (q.x * q.z + q.w * q.y);
  r.m[1][0] = 2 * (q.x * q.y + q.w * q.z);
  r.m[1][1] = 1 - 2 * (q.x * q.x + q.z * q.z);
  r.m[1][2] = 2 * (q.y * q.z - q.w * q.x);
  r.m[2][0] = 2 * (q.x * q.z - q.w * q.y);
  r.m[2][1] = 2 * (q.y * q.z + q.w * q.x);
  r.m[2][2] = 1 - 2 * (q.x * q.x + q.y * q.y);
  return r;
}

double err_lsb(const Mat3<Q2_30>& got, const Mat3<double>& want) {
  double e = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      e = std::fmax(e, std::fabs(double(got.m[i][j]) - want.m[i][j]) * kQ30);
  return e;
}

std::string show_m(const Mat3<Q2_30>& m) {
  std::string s = "{";
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) s += show(m.m[i][j]) + (i == 2 && j == 2 ? "}" : ", ");
  return s;
}

TEST(FixedRotationMatrix, MatchesDoubleAndIdentityIsExact) {
  const Mat3<Q2_30> id = sora::matrix_from_quat(Quat<Q2_30>::identity());
  const Mat3<Q2_30> zero = sora::matrix_from_quat(raw_q(0, 0, 0, 0));
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      EXPECT_Q_RAW(id.m[i][j], i == j ? (1 << 30) : 0);
      EXPECT_Q_RAW(zero.m[i][j], i == j ? (1 << 30) : 0);
    }
  }
  double worst = 0;
  auto check = [&worst](const Quat<Q2_30>& q) {
    const Mat3<Q2_30> got = sora::matrix_from_quat(q);
    const double e = err_lsb(got, reference_matrix(to_d(q)));
    worst = std::fmax(worst, e);
    ASSERT_LE(e, kMatrixTolLsb) << show_q(q) << " -> " << show_m(got);
  };
  for (int n = 0; n < kRandomCases; ++n) check(to_q(random_q_scaled()));
  for (const auto& q :
       {raw_q(0, 1 << 30, 0, 0), raw_q(1, 0, 0, 0), raw_q(kI32Min, kI32Min, kI32Min, kI32Min),
        raw_q(kI32Max, 0, kI32Min, 1), raw_q(0, 0, 0, -1)}) {
    check(q);
  }
  report("quat -> matrix", worst, "LSB Q2.30");
}

TEST(FixedRotationMatrix, ShepperdMatchesDoubleAndRoundTrips) {
  double worst = 0, worst_rt = 0;
  auto check = [&](const Quat<double>& qd) {
    const Mat3<Q2_30> m = sora::matrix_from_quat(to_q(qd));
    Mat3<double> md;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) md.m[i][j] = double(m.m[i][j]);
    const Quat<Q2_30> got = sora::quat_from_matrix(m);
    const double e = err_lsb(got, sora::quat_from_matrix(md));  // double core, w >= 0
    worst = std::fmax(worst, e);
    ASSERT_GE(got.w.raw(), 0);
    ASSERT_LE(e, kMatrixToQuatTolLsb) << show_m(m) << " -> " << show_q(got);
    const double rt = sora::test::reference_angle_between(qd, to_d(got));
    worst_rt = std::fmax(worst_rt, rt);
    ASSERT_LE(rt, kRoundTripTolRad) << show_q(to_q(qd)) << " -> " << show_q(got);
  };
  for (int n = 0; n < kRandomCases; ++n) check(sora::test::random_unit_quat());
  // Half turns (trace -1: each of the other three branches), identity, and
  // w < 0 inputs.
  const double h = std::sqrt(0.5);
  for (const Quat<double>& q :
       {Quat<double>{1, 0, 0, 0}, Quat<double>{0, 1, 0, 0}, Quat<double>{0, 0, 1, 0},
        Quat<double>{0, 0, 0, 1}, Quat<double>{0, h, h, 0}, Quat<double>{0, 0, h, -h},
        Quat<double>{-0.5, 0.5, 0.5, 0.5}, Quat<double>{1e-9, 0, 0, 1}}) {
    check(q);
  }
  const Quat<Q2_30> zero = sora::quat_from_matrix(Mat3<Q2_30>{
      {{Q2_30(), Q2_30(), Q2_30()}, {Q2_30(), Q2_30(), Q2_30()}, {Q2_30(), Q2_30(), Q2_30()}}});
  EXPECT_TRUE(zero == Quat<Q2_30>::identity()) << show_q(zero);
  Mat3<Q2_30> extreme;
  for (auto& row : extreme.m)
    for (auto& e : row) e = Q2_30::min();
  const Quat<Q2_30> ex = sora::quat_from_matrix(extreme);  // not a rotation: only defined, sane
  EXPECT_GE(ex.w.raw(), 0) << show_q(ex);
  report("matrix -> quat (Shepperd)", worst, "LSB Q2.30");
  report("quat -> matrix -> quat", worst_rt, "rad");
}

// ------------------------------------------------------------- Euler angles

std::string conv_name(EulerConvention c) {
  return std::string(c.frame == EulerFrame::body ? "body " : "reference ") +
         sora::to_string(c.axes);
}

template <typename F>
void for_each_convention(F f) {
  for (EulerAxes axes : sora::all_euler_axes) {
    for (EulerFrame frame : {EulerFrame::reference, EulerFrame::body})
      f(EulerConvention{axes, frame});
  }
}

TEST(FixedRotationEuler, MatchesTheDoubleCoreAwayFromGimbalLock) {
  double worst = 0;
  for_each_convention([&worst](EulerConvention conv) {
    for (int n = 0; n < kRandomCases / 24; ++n) {
      const Quat<Q2_30> q = to_q(random_q_scaled());
      const EulerAngles<double> want = sora::euler_from_quat(to_d(q), conv);
      const bool proper = sora::axis_indices(conv.axes).proper();
      const double s = proper ? std::sin(want.a2) : std::cos(want.a2);
      if (s < kEulerSweepMinSinMiddle) continue;
      const EulerBam got = sora::euler_bam_from_quat(q, conv);
      const double e = std::fmax(std::fmax(bam_err(got.a1, want.a1), bam_err(got.a2, want.a2)),
                                 bam_err(got.a3, want.a3));
      worst = std::fmax(worst, e * s);
      ASSERT_LE(e * s, kEulerTolBam)
          << conv_name(conv) << ": " << show_q(q) << " -> " << show_e(got) << ", want (" << want.a1
          << ", " << want.a2 << ", " << want.a3 << ")";
    }
  });
  report("euler_bam_from_quat x sin(middle)", worst, "LSB bam");
}

TEST(FixedRotationEuler, RangesAndRoundTripsIncludingNearLock) {
  double worst = 0;
  for_each_convention([&worst](EulerConvention conv) {
    const bool proper = sora::axis_indices(conv.axes).proper();
    // Raw extremes and tiny norms (only the direction is used).
    for (const auto& q :
         {raw_q(1, 0, 0, 0), raw_q(3, 1, -2, 5), raw_q(0, 0, 0, -1),
          raw_q(kI32Min, kI32Min, kI32Min, kI32Min), raw_q(kI32Max, kI32Max, kI32Max, kI32Max),
          raw_q(kI32Min, 0, kI32Max, 0)}) {
      const EulerBam e = sora::euler_bam_from_quat(q, conv);
      const Quat<Q2_30> back = sora::quat_from_euler_bam(e, conv);
      EXPECT_LE(sora::test::reference_angle_between(to_d(q), to_d(back)), kRoundTripTolRad)
          << conv_name(conv) << ": " << show_q(q) << " -> " << show_e(e) << " -> " << show_q(back);
    }
    for (int n = 0; n < kRandomCases / 24; ++n) {
      Quat<double> qd = sora::test::random_unit_quat();
      if (n % 4 == 1) {
        // Near lock: the middle angle a few LSB .. 1e-3 rad from it.
        const double off =
            std::ldexp(sora::test::uniform(-1.0, 1.0), -int(sora::test::uniform(10, 30)));
        const double lock = proper ? (n % 8 == 1 ? 0.0 : kPi) : (n % 8 == 1 ? kPi / 2 : -kPi / 2);
        qd = sora::quat_from_euler(EulerAngles<double>{sora::test::uniform(-kPi, kPi), lock + off,
                                                       sora::test::uniform(-kPi, kPi)},
                                   conv);
      }
      const Quat<Q2_30> q = to_q(qd);
      const EulerBam e = sora::euler_bam_from_quat(q, conv);
      if (proper) {
        ASSERT_TRUE(e.a2 >= 0 || e.a2 == kI32Min) << conv_name(conv) << show_e(e);
      } else {
        ASSERT_TRUE(e.a2 >= -(1 << 30) && e.a2 <= (1 << 30)) << conv_name(conv) << show_e(e);
      }
      const EulerAngles<Q4_28> r = sora::euler_rad_q4_28(e);
      ASSERT_TRUE(r.a1.raw() > -sora::kPiQ4_28.raw() && r.a1 <= sora::kPiQ4_28) << show_e(e);
      ASSERT_TRUE(r.a3.raw() > -sora::kPiQ4_28.raw() && r.a3 <= sora::kPiQ4_28) << show_e(e);
      const Quat<Q2_30> back = sora::quat_from_euler_bam(e, conv);
      const double err = sora::test::reference_angle_between(to_d(q), to_d(back));
      worst = std::fmax(worst, err);
      ASSERT_LE(err, kRoundTripTolRad)
          << conv_name(conv) << ": " << show_q(q) << " -> " << show_e(e) << " -> " << show_q(back);
    }
  });
  report("q -> euler -> q", worst, "rad");
}

TEST(FixedRotationEuler, GimbalLockInEveryConventionSetsA3ToZero) {
  double worst = 0;
  for_each_convention([&worst](EulerConvention conv) {
    const bool proper = sora::axis_indices(conv.axes).proper();
    const double locks[2] = {proper ? 0.0 : kPi / 2, proper ? kPi : -kPi / 2};
    for (double lock : locks) {
      for (double a1 : {0.0, 0.3, -1.2, 2.5, kPi - 1e-3, -kPi + 1e-3}) {
        const Quat<double> qd = sora::quat_from_euler(EulerAngles<double>{a1, lock, 0.0}, conv);
        const Quat<Q2_30> q = to_q(qd);
        const EulerBam e = sora::euler_bam_from_quat(q, conv);
        EXPECT_EQ(e.a3, 0) << conv_name(conv) << " lock " << lock << " a1 " << a1 << ": "
                           << show_e(e);
        const double err = std::fmax(bam_err(e.a1, a1), bam_err(e.a2, lock));
        worst = std::fmax(worst, err);
        EXPECT_LE(err, double(sora::kGimbalLockToleranceBam))
            << conv_name(conv) << " lock " << lock << " a1 " << a1 << ": " << show_q(q) << " -> "
            << show_e(e);
        // The float core on the same input: the same rotation, and where it
        // too sees the lock (a3 = 0), the same angles.
        const EulerAngles<double> f = sora::euler_from_quat(to_d(q), conv);
        const Quat<Q2_30> back = sora::quat_from_euler_bam(e, conv);
        EXPECT_LE(sora::test::reference_angle_between(to_d(back), sora::quat_from_euler(f, conv)),
                  kRoundTripTolRad)
            << conv_name(conv) << ": " << show_e(e);
        if (f.a3 == 0.0) {
          EXPECT_LE(std::fmax(bam_err(e.a1, f.a1), bam_err(e.a2, f.a2)),
                    double(sora::kGimbalLockToleranceBam))
              << conv_name(conv) << ": " << show_e(e) << " vs (" << f.a1 << ", " << f.a2 << ", 0)";
        }
      }
    }
  });
  // Exactly representable locks: the identity in every proper sequence.
  for_each_convention([](EulerConvention conv) {
    const EulerBam e = sora::euler_bam_from_quat(Quat<Q2_30>::identity(), conv);
    EXPECT_TRUE(e.a1 == 0 && e.a2 == 0 && e.a3 == 0) << conv_name(conv) << show_e(e);
    const EulerBam z = sora::euler_bam_from_quat(raw_q(0, 0, 0, 0), conv);
    EXPECT_TRUE(z.a1 == 0 && z.a2 == 0 && z.a3 == 0) << conv_name(conv) << show_e(z);
  });
  report("gimbal lock a1, a2", worst, "LSB bam");
}

TEST(FixedRotationEuler, QuatFromEulerMatchesDouble) {
  double worst = 0;
  for_each_convention([&worst](EulerConvention conv) {
    for (int n = 0; n < kRandomCases / 24; ++n) {
      EulerBam e{static_cast<std::int32_t>(sora::test::rng()()),
                 static_cast<std::int32_t>(sora::test::rng()()),
                 static_cast<std::int32_t>(sora::test::rng()())};
      if (n == 0) e = {kI32Min, kI32Min, kI32Min};
      if (n == 1) e = {kI32Max, 1, -1};
      const Quat<Q2_30> got = sora::quat_from_euler_bam(e, conv);
      const Quat<double> want = sora::quat_from_euler(
          EulerAngles<double>{e.a1 / kBamPerRad, e.a2 / kBamPerRad, e.a3 / kBamPerRad}, conv);
      const double err = err_lsb(got, want);
      worst = std::fmax(worst, err);
      ASSERT_LE(err, kEulerToQuatTolLsb)
          << conv_name(conv) << ": " << show_e(e) << " -> " << show_q(got);
    }
  });
  report("quat_from_euler_bam", worst, "LSB Q2.30");
}

}  // namespace
