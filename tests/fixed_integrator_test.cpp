// SPDX-License-Identifier: MIT
// The fixed-point SORA integrator (Q2.30) against double-precision exp maps.
#include <cmath>
#include <cstdint>
#include <initializer_list>

#include <gtest/gtest.h>

#include "fixed_test_util.hpp"
#include "sora/fixed/integrator_fixed.hpp"
#include "sora/rotation.hpp"
#include "test_support.hpp"

namespace sora {
namespace {

using test::reference_angle_between;
using test::reference_exp;

// One LSB of Q2.30.
constexpr double kLsb = 0x1p-30;
// Per step: the increment's roundings (a q, the Hamilton sums, renormalisation)
// are each <= 1/2 LSB per component; 4 LSB of angle bounds their sum.
constexpr double kStepLsb = 4.0;
// The mantissas of phi and of s * phi keep 30 bits: a constant rate can bias
// every step the same way by up to 2^-30 relative (plus 2^-31 for k itself).
constexpr double kRelativeScale = 0x1p-30 + 0x1p-31;
// The table path: sin/cos within 1.01 LSB of Q1.31 (sora/fixed/trig.hpp),
// a few 1e-9 rad per step, plus theta's own rounding: 31-bit mantissas and
// a rounded isqrt leave 2^-31 relative of the angle (3000 rad: 1.4e-6).
constexpr double kGeneralStepRad = 8e-9;
constexpr double kGeneralRelative = 0x1p-31;

// 2000 deg/s full scale (16.4 LSB per deg/s, ICM-42688-P / MPU-6500 data
// sheets) sampled at 1 kHz: rad per LSB per sample.
constexpr double kK2000dps1kHz = 3.14159265358979323846 / 180.0 / 16.4 * 1e-3;

Vec3<double> phi_of(const Vec3<std::int16_t>& raw, double k) {
  return {k * raw.x, k * raw.y, k * raw.z};
}

TEST(FixedScaleTest, HoldsThirtyOneSignificantBitsAtAnyMagnitude) {
  for (double x : {1e-40, 1.0642251536550792e-06, 1e-3, 0.5, 1.0, 3.0, 1e9, 1e18}) {
    const FixedScale s = FixedScale::from_double(x);
    ASSERT_TRUE(s.valid()) << x;
    EXPECT_GE(s.mantissa, 1u << 30);
    EXPECT_LT(s.mantissa, 1u << 31);
    EXPECT_LE(std::fabs(s.to_double() - x) / x, 0x1p-31) << x;  // half an LSB of 31 bits
    EXPECT_EQ(std::ldexp(static_cast<double>(s.mantissa), -s.shift), s.to_double());
  }
  // Rounds up to the next power of two when the mantissa carries.
  const FixedScale carry = FixedScale::from_double(std::nextafter(2.0, 0.0));
  EXPECT_EQ(carry.to_double(), 2.0);
  for (double bad : {0.0, -1.0, std::nan(""), HUGE_VAL, 1e-300, 1e30}) {
    EXPECT_FALSE(FixedScale::from_double(bad).valid()) << bad;
  }
  EXPECT_EQ(FixedScale::from_q(Q16_16(0.001)).to_double(), static_cast<double>(Q16_16(0.001)));
  EXPECT_FALSE(FixedScale::from_q(Q16_16(0)).valid());
  EXPECT_FALSE(FixedScale::from_q(Q16_16(-1)).valid());
}

// The products the integrator's step is built from: the 16-bit-halves form
// used on Cortex-M0 must equal the plain 64-bit product everywhere (it is
// what makes the M0 results bit-identical to the host's).
TEST(FixedIntegratorTest, HalvesProductsAreExact) {
  constexpr std::int32_t kEdges[] = {0,
                                     1,
                                     -1,
                                     2,
                                     -2,
                                     0xFFFF,
                                     -0xFFFF,
                                     0x10000,
                                     -0x10000,
                                     0x7FFF,
                                     -0x8000,
                                     0x8000,
                                     0x40000000,
                                     -0x40000000,
                                     INT32_MAX,
                                     INT32_MIN,
                                     INT32_MAX - 1,
                                     INT32_MIN + 1,
                                     0x12345678,
                                     -0x12345678};
  for (const std::int32_t a : kEdges) {
    for (const std::int32_t b : kEdges) {
      ASSERT_EQ(detail::mul_wide_halves(a, b), std::int64_t{a} * b) << a << " * " << b;
      const auto ua = static_cast<std::uint32_t>(a), ub = static_cast<std::uint32_t>(b);
      ASSERT_EQ(detail::mul_wide_halves_u(ua, ub), std::uint64_t{ua} * ub) << ua << " * " << ub;
    }
  }
  std::uint64_t lcg = 0x9E3779B97F4A7C15u;
  for (int i = 0; i < 1'000'000; ++i) {
    lcg = lcg * 6364136223846793005u + 1442695040888963407u;
    const auto a = static_cast<std::int32_t>(static_cast<std::uint32_t>(lcg >> 32));
    const auto b = static_cast<std::int32_t>(static_cast<std::uint32_t>(lcg));
    ASSERT_EQ(detail::mul_wide_halves(a, b), std::int64_t{a} * b) << a << " * " << b;
    const auto ua = static_cast<std::uint32_t>(a), ub = static_cast<std::uint32_t>(b);
    ASSERT_EQ(detail::mul_wide_halves_u(ua, ub), std::uint64_t{ua} * ub) << ua << " * " << ub;
  }
  static_assert(detail::mul_wide_halves(INT32_MIN, INT32_MIN) == std::int64_t{1} << 62);
  static_assert(detail::mul_wide_halves(INT32_MIN, INT32_MAX) ==
                std::int64_t{INT32_MIN} * INT32_MAX);
}

// Step results are the same whichever product implementation is used (a
// constexpr run takes the plain path on every build).
TEST(FixedIntegratorTest, StepIsUsableInConstantExpressions) {
  constexpr Quat<Q2_30> q = [] {
    SoraIntegratorFixed f;
    (void)f.set_raw_scale(FixedScale::from_double(kK2000dps1kHz));
    for (int i = 0; i < 40; ++i) (void)f.update_raw(Vec3<std::int16_t>{1200, -3400, 25000});
    return f.orientation();
  }();
  SoraIntegratorFixed f;
  ASSERT_EQ(f.set_raw_scale(FixedScale::from_double(kK2000dps1kHz)), Status::ok);
  for (int i = 0; i < 40; ++i)
    ASSERT_EQ(f.update_raw(Vec3<std::int16_t>{1200, -3400, 25000}), Status::ok);
  EXPECT_EQ(f.orientation(), q);
}

TEST(FixedIntegratorTest, StateIsSmallAndStartsAtIdentity) {
  static_assert(sizeof(SoraIntegratorFixed) <= 32, "issue budget: state <= 32 bytes");
  const SoraIntegratorFixed f;
  EXPECT_EQ(f.orientation(), Quat<Q2_30>::identity());
  EXPECT_EQ(f.orientation().w.raw(), 1 << 30);
  EXPECT_EQ(f.clipped_samples(), 0u);
}

TEST(FixedIntegratorTest, ConstantRateEqualsTheClosedForm) {
  const FixedScale k = FixedScale::from_double(kK2000dps1kHz);
  const double k_exact = k.to_double();
  const Vec3<std::int16_t> raws[] = {
      {1, 0, 0}, {0, -3, 7}, {1000, -2000, 3000}, {32000, 12000, -9000}, {-17, 25000, 4}};
  for (const Vec3<std::int16_t>& raw : raws) {
    for (int steps : {1, 10, 1000, 20000}) {
      SoraIntegratorFixed body, ref;
      ASSERT_EQ(body.set_raw_scale(k), Status::ok);
      ASSERT_EQ(ref.set_raw_scale(k), Status::ok);
      for (int i = 0; i < steps; ++i) {
        ASSERT_EQ(body.update_raw(raw), Status::ok);
        ASSERT_EQ(ref.update_raw_reference(raw), Status::ok);
      }
      const Vec3<double> total = static_cast<double>(steps) * phi_of(raw, k_exact);
      const Quat<double> truth = reference_exp(total);
      const double angle = std::sqrt(dot(total, total));
      const double tol = angle * kRelativeScale + kStepLsb * kLsb * std::sqrt(steps + 1.0) * 4;
      EXPECT_LE(reference_angle_between(body.orientation_as<double>(), truth), tol)
          << raw.x << "," << raw.y << "," << raw.z << " x" << steps;
      EXPECT_LE(reference_angle_between(ref.orientation_as<double>(), truth), tol);
    }
  }
}

TEST(FixedIntegratorTest, GeneralPathCoversLargeAnglesUpToAndBeyondPi) {
  const Vec3<double> axis{0.48, -0.6, 0.64};
  for (double angle :
       {0.2499, 0.2501, 0.3, 1.0, 2.0, 3.0, 3.14159265358979, 3.2, 5.0, 6.3, 12.0, 100.0, 3000.0}) {
    for (Frame frame : {Frame::body, Frame::reference}) {
      SoraIntegratorFixed f(SoraIntegratorFixed::to_fixed(Quat<double>{0.5, 0.5, -0.5, 0.5}));
      const Vec3<Q16_16> phi{Q16_16(angle * axis.x), Q16_16(angle * axis.y),
                             Q16_16(angle * axis.z)};
      ASSERT_EQ(f.apply_rotation_vector(phi, frame), Status::ok) << angle;
      const Vec3<double> phid{static_cast<double>(phi.x), static_cast<double>(phi.y),
                              static_cast<double>(phi.z)};
      const Quat<double> q0{0.5, 0.5, -0.5, 0.5};
      const Quat<double> truth =
          frame == Frame::body ? q0 * reference_exp(phid) : reference_exp(phid) * q0;
      EXPECT_LE(reference_angle_between(f.orientation_as<double>(), truth),
                kGeneralStepRad + angle * kGeneralRelative)
          << angle;
    }
  }
}

TEST(FixedIntegratorTest, BodyAndReferenceStepsAreRelatedByTheAttitude) {
  // Reference rate = q * body rate * q*: both steps from q reach one attitude.
  for (int n = 0; n < 200; ++n) {
    const Quat<double> q0 = test::random_unit_quat();
    const Vec3<double> w_body = test::uniform(0.1, 30.0) * test::random_unit_vec();
    const Vec3<double> w_ref = rotate(q0, w_body);
    const Vec3<Q4_28> wb{Q4_28(w_body.x / 8), Q4_28(w_body.y / 8), Q4_28(w_body.z / 8)};
    const Vec3<Q4_28> wr{Q4_28(w_ref.x / 8), Q4_28(w_ref.y / 8), Q4_28(w_ref.z / 8)};
    const FixedScale dt = FixedScale::from_double(8e-3);  // the /8 folded into dt
    SoraIntegratorFixed a(SoraIntegratorFixed::to_fixed(q0)), b(SoraIntegratorFixed::to_fixed(q0));
    ASSERT_EQ(a.update(wb, dt), Status::ok);
    ASSERT_EQ(b.update_reference(wr, dt), Status::ok);
    // The two rates were each rounded to Q4.28 (2^-28 * 8 rad/s * 8 ms).
    EXPECT_LE(reference_angle_between(a.orientation_as<double>(), b.orientation_as<double>()),
              16 * kLsb);
  }
}

TEST(FixedIntegratorTest, RatePathEqualsRawPathForTheSameRotation) {
  // phi = counts * k two ways: as raw counts with k, and as an exact Q rate
  // (counts in Q16.16 "LSB/s") times dt = k. Same exact products, same result.
  const FixedScale k = FixedScale::from_double(kK2000dps1kHz);
  SoraIntegratorFixed raw_path, rate_path;
  ASSERT_EQ(raw_path.set_raw_scale(k), Status::ok);
  for (int i = 0; i < 5000; ++i) {
    const Vec3<std::int16_t> raw{static_cast<std::int16_t>(7 * i % 30011 - 15000),
                                 static_cast<std::int16_t>(13 * i % 20011 - 10000),
                                 static_cast<std::int16_t>(i % 401 - 200)};
    ASSERT_EQ(raw_path.update_raw(raw), Status::ok);
    const Vec3<Q16_16> rate{Q16_16(raw.x), Q16_16(raw.y), Q16_16(raw.z)};
    ASSERT_EQ(rate_path.update(rate, k), Status::ok);
  }
  EXPECT_EQ(raw_path.orientation(), rate_path.orientation());
}

TEST(FixedIntegratorTest, RawPathEqualsTheScaledRotationVectorOfItsProducts) {
  // At -Os the raw path is apply() on p_i = raw_i k_m with shift k_shift (the
  // dedicated normalisation costs flash); at -O2 it has its own. Both must
  // take the same step: compare update_raw with that rotation vector, in
  // both frames, on small and large counts and on scales that reach the
  // table path (theta > 1/4).
  std::uint32_t lcg = 777u;
  for (double k_rad : {kK2000dps1kHz, 3.1e-9, 2.0e-5}) {
    const FixedScale k = FixedScale::from_double(k_rad);
    SoraIntegratorFixed raw_path, vec_path;
    ASSERT_EQ(raw_path.set_raw_scale(k), Status::ok);
    for (int i = 0; i < 3000; ++i) {
      std::int16_t c[3];
      for (std::int16_t& ci : c) {
        lcg = lcg * 1664525u + 1013904223u;
        const int bits = 1 + static_cast<int>(lcg >> 28);  // 1..16 bits, sign included
        lcg = lcg * 1664525u + 1013904223u;
        ci = static_cast<std::int16_t>(static_cast<std::int32_t>(lcg) >> (32 - bits));
      }
      const Vec3<std::int16_t> raw{c[0], c[1], c[2]};
      const Frame frame = (i & 1) ? Frame::reference : Frame::body;
      const Status s =
          frame == Frame::body ? raw_path.update_raw(raw) : raw_path.update_raw_reference(raw);
      ASSERT_TRUE(s == Status::ok || s == Status::data_loss);
      const auto km = static_cast<std::int64_t>(k.mantissa);
      const std::int64_t p[3] = {raw.x * km, raw.y * km, raw.z * km};
      ASSERT_EQ(vec_path.apply_scaled_rotation_vector(p, k.shift, frame), Status::ok);
      ASSERT_EQ(raw_path.orientation(), vec_path.orientation()) << k_rad << " step " << i;
    }
    EXPECT_EQ(raw_path.orientation_as<double>(), vec_path.orientation_as<double>());
  }
}

TEST(FixedIntegratorTest, TinyRatesKeepTheirRelativePrecision) {
  // One LSB per sample (0.06 deg/s at 2000 dps): 1e6 samples turn 1.06 rad;
  // a plain Q format for phi would lose most of that to rounding.
  const FixedScale k = FixedScale::from_double(kK2000dps1kHz);
  SoraIntegratorFixed f;
  ASSERT_EQ(f.set_raw_scale(k), Status::ok);
  constexpr int kSteps = 1'000'000;
  for (int i = 0; i < kSteps; ++i)
    ASSERT_EQ(f.update_raw(Vec3<std::int16_t>{1, 0, -1}), Status::ok);
  const Vec3<double> total =
      static_cast<double>(kSteps) * phi_of(Vec3<std::int16_t>{1, 0, -1}, k.to_double());
  const double angle = std::sqrt(dot(total, total));
  EXPECT_LE(reference_angle_between(f.orientation_as<double>(), reference_exp(total)),
            angle * kRelativeScale + kStepLsb * kLsb * std::sqrt(kSteps) * 4);
}

TEST(FixedIntegratorTest, BadInputIsReportedAndLeavesTheStateUnchanged) {
  SoraIntegratorFixed f(SoraIntegratorFixed::to_fixed(Quat<double>{0.5, 0.5, -0.5, 0.5}));
  const Quat<Q2_30> before = f.orientation();
  EXPECT_EQ(f.update_raw(Vec3<std::int16_t>{100, 0, 0}), Status::failed_precondition);
  EXPECT_EQ(f.set_raw_scale(FixedScale{}), Status::invalid_argument);
  EXPECT_EQ(f.set_raw_scale(FixedScale::from_double(-1.0)), Status::invalid_argument);
  EXPECT_EQ(f.update(Vec3<Q16_16>{Q16_16(1), Q16_16(0), Q16_16(0)}, FixedScale{}),
            Status::invalid_argument);
  // A step past max_step_angle_rad (1024 pi): 30000 rad/s for 1 s.
  EXPECT_EQ(
      f.update(Vec3<Q16_16>{Q16_16(30000), Q16_16(0), Q16_16(0)}, FixedScale::from_double(1.0)),
      Status::out_of_range);
  // A huge k: 32767 counts * 1 rad per count.
  ASSERT_EQ(f.set_raw_scale(FixedScale::from_double(1.0)), Status::ok);
  EXPECT_EQ(f.update_raw(Vec3<std::int16_t>{32000, 0, 0}), Status::out_of_range);
  EXPECT_EQ(f.orientation(), before);
  EXPECT_EQ(f.clipped_samples(), 0u);
  // A zero sample is a valid, empty rotation.
  EXPECT_EQ(f.update_raw(Vec3<std::int16_t>{0, 0, 0}), Status::ok);
  EXPECT_EQ(f.orientation(), before);
}

TEST(FixedIntegratorTest, ClippedSamplesAreIntegratedCountedAndReported) {
  SoraIntegratorFixed f;
  ASSERT_EQ(f.set_raw_scale(FixedScale::from_double(kK2000dps1kHz)), Status::ok);
  EXPECT_EQ(f.update_raw(Vec3<std::int16_t>{INT16_MAX, 0, 0}), Status::data_loss);
  EXPECT_EQ(f.update_raw(Vec3<std::int16_t>{0, INT16_MIN, 5}), Status::data_loss);
  EXPECT_EQ(f.update_raw_reference(Vec3<std::int16_t>{0, 0, INT16_MIN}), Status::data_loss);
  EXPECT_EQ(f.update_raw(Vec3<std::int16_t>{32766, -32767, 0}), Status::ok);
  EXPECT_EQ(f.clipped_samples(), 3u);
  EXPECT_NE(f.orientation(), Quat<Q2_30>::identity());
}

TEST(FixedIntegratorTest, ResetNormalisesAndZeroGivesIdentity) {
  SoraIntegratorFixed f(Quat<Q2_30>{Q2_30(0.0), Q2_30(0.0), Q2_30(0.3), Q2_30(0.4)});
  EXPECT_NEAR(static_cast<double>(f.orientation().y), 0.6, kLsb);
  EXPECT_NEAR(static_cast<double>(f.orientation().z), 0.8, kLsb);
  f.reset(Quat<Q2_30>{Q2_30(0.0), Q2_30(0.0), Q2_30(0.0), Q2_30(0.0)});
  EXPECT_EQ(f.orientation(), Quat<Q2_30>::identity());
  f.reset(Quat<Q2_30>{Q2_30::max(), Q2_30::max(), Q2_30::min(), Q2_30::max()});
  EXPECT_NEAR(static_cast<double>(squared_norm(f.orientation_as<double>())), 1.0, 4 * kLsb);
}

TEST(FixedIntegratorTest, ResetOfSmallRawComponentsIsUnit) {
  // Issue 12, item 2: the integer sqrt ran on the raw components as given,
  // so raw (3, 0, 0, 1) gave r = round(sqrt(10)) = 3 and |q| = 1.054. Each
  // case is compared with its direction computed in double: the rounding of
  // r (< 2^-30 relative) and of each quotient (1/2 LSB) bound the error.
  constexpr double kResetLsb = 1.5;
  const std::int32_t cases[][4] = {{3, 0, 0, 1},
                                   {1, 0, 0, 0},
                                   {0, -1, 1, 0},
                                   {-1, 1, -1, 1},
                                   {7, -5, 3, 2},
                                   {1000, 0, -2, 1},
                                   {(1 << 28) + 1, 3, 0, -1}};
  for (const auto& c : cases) {
    SoraIntegratorFixed f(Quat<Q2_30>{Q2_30::from_raw(c[0]), Q2_30::from_raw(c[1]),
                                      Q2_30::from_raw(c[2]), Q2_30::from_raw(c[3])});
    const Quat<double> q = f.orientation_as<double>();
    const double n = std::sqrt(double(c[0]) * c[0] + double(c[1]) * c[1] + double(c[2]) * c[2] +
                               double(c[3]) * c[3]);
    EXPECT_NEAR(q.w, c[0] / n, kResetLsb * kLsb)
        << c[0] << " " << c[1] << " " << c[2] << " " << c[3];
    EXPECT_NEAR(q.x, c[1] / n, kResetLsb * kLsb);
    EXPECT_NEAR(q.y, c[2] / n, kResetLsb * kLsb);
    EXPECT_NEAR(q.z, c[3] / n, kResetLsb * kLsb);
  }
}

TEST(FixedIntegratorTest, NormStaysWithinAFewLsbForEver) {
  // The check: 10^8 updates of a fast, irregular rotation. |q|^2 is
  // compared in raw Q2.30 squared units (2^-60), so "a few LSB" of |q|^2 at
  // 2^-30 is a few * 2^30 raw.
#ifdef SORA_SANITIZED_BUILD
  constexpr std::int64_t kSteps = 1'000'000;  // sanitizers run ~20x slower
#else
  constexpr std::int64_t kSteps = 100'000'000;
#endif
  constexpr double kNormLsb = 4.0;
  SoraIntegratorFixed f;
  ASSERT_EQ(f.set_raw_scale(FixedScale::from_double(kK2000dps1kHz)), Status::ok);
  std::uint32_t lcg = 12345u;  // a cheap irregular sequence of counts
  double worst = 0;
  for (std::int64_t i = 0; i < kSteps; ++i) {
    lcg = lcg * 1664525u + 1013904223u;
    const Vec3<std::int16_t> raw{static_cast<std::int16_t>(lcg >> 16),
                                 static_cast<std::int16_t>(lcg & 0xFFFF),
                                 static_cast<std::int16_t>((lcg >> 8) & 0xFFFF)};
    const Status s = f.update_raw(raw);
    ASSERT_TRUE(s == Status::ok || s == Status::data_loss) << to_string(s);
    if ((i & 1023) == 0 || i == kSteps - 1) {
      const Quat<Q2_30>& q = f.orientation();
      const std::int64_t n2 =
          std::int64_t{q.w.raw()} * q.w.raw() + std::int64_t{q.x.raw()} * q.x.raw() +
          std::int64_t{q.y.raw()} * q.y.raw() + std::int64_t{q.z.raw()} * q.z.raw();
      worst =
          std::max(worst, std::fabs(static_cast<double>(n2 - (std::int64_t{1} << 60))) / 0x1p30);
    }
  }
  EXPECT_LE(worst, kNormLsb) << "worst |q|^2 - 1 in LSB of 2^-30";
}

}  // namespace
}  // namespace sora
