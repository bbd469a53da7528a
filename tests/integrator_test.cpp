// SPDX-License-Identifier: MIT
// The floating-point SORA integrator.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "sora/coning_integrator.hpp"
#include "sora/integrator.hpp"
#include "sora/rotation.hpp"
#include "test_support.hpp"

namespace sora {
namespace {

using test::eps_of;
using test::reference_angle_between;
using test::reference_exp;

// Each step adds a few roundings to the attitude: N steps drift at most
// ~N * c * eps (random-walk in practice). c = 8 covers the product, the
// series and the renormalisation.
constexpr double kPerStepEps = 8.0;
// |q|^2 - 1 after renormalisation: the Newton step leaves O(eps^2), plus the
// final rounding of the four products (<= 4 ulps).
constexpr double kNormUlps = 4.0;

// The raw scale k a RawScale {hi, lo} holds, rounded to one T.
template <typename R>
auto scale_sum(const R& k) {
  return k.hi + k.lo;
}

template <typename T>
class IntegratorTest : public ::testing::Test {};
using IntegratorTypes = ::testing::Types<float, double>;
TYPED_TEST_SUITE(IntegratorTest, IntegratorTypes);

TYPED_TEST(IntegratorTest, ConstantRateEqualsTheClosedFormForAnyStepCount) {
  using T = TypeParam;
  const Vec3<double> axes[] = {{1, 0, 0}, {0, 0.6, -0.8}, {0.48, -0.6, 0.64}};
  const double rates_rad_s[] = {1e-6, 0.5, 8.0, 34.9};  // 34.9 rad/s = 2000 deg/s
  const double dt_s = 1e-3;
  for (const Vec3<double>& axis : axes) {
    for (double rate : rates_rad_s) {
      for (int steps : {1, 7, 1000, 10000}) {
        SoraIntegrator<T> body;
        SoraIntegrator<T> ref;
        const Vec3<T> w = vec3_cast<T>(rate * axis);
        for (int k = 0; k < steps; ++k) {
          ASSERT_EQ(body.update(w, static_cast<T>(dt_s)), Status::ok);
          ASSERT_EQ(ref.update_reference(w, static_cast<T>(dt_s)), Status::ok);
        }
        // Closed form from the inputs as actually seen (rounded to T).
        const Vec3<double> w_seen = vec3_cast<double>(w);
        const double dt_seen = static_cast<double>(static_cast<T>(dt_s));
        const Quat<double> truth = reference_exp((steps * dt_seen) * w_seen);
        const double tol = kPerStepEps * eps_of<T>() * (steps + 1);
        EXPECT_LE(reference_angle_between(quat_cast<double>(body.orientation()), truth), tol)
            << rate << " rad/s, " << steps << " steps";
        // About a fixed axis, body and reference steps commute: same result.
        EXPECT_LE(reference_angle_between(quat_cast<double>(ref.orientation()), truth), tol);
      }
    }
  }
}

TYPED_TEST(IntegratorTest, LargePerSampleAnglesUseTheGeneralPathExactly) {
  using T = TypeParam;
  const Vec3<double> axis{0.0, 0.6, 0.8};
  for (double angle : {0.9, 2.0, 3.0, M_PI, 4.0, 10.0, 100.0}) {
    SoraIntegrator<T> integ;
    ASSERT_EQ(integ.update(vec3_cast<T>(angle * axis), T(1)), Status::ok);
    const Quat<double> truth = reference_exp(angle * vec3_cast<double>(vec3_cast<T>(axis)));
    EXPECT_LE(reference_angle_between(quat_cast<double>(integ.orientation()), truth),
              kPerStepEps * eps_of<T>() * (1 + angle))
        << angle;
  }
}

TYPED_TEST(IntegratorTest, BodyAndReferenceStepsAreRelatedByTheAttitude) {
  // A body rate w_b is the reference rate w_r = q w_b q*: both updates from
  // the same q must reach the same attitude.
  using T = TypeParam;
  for (int n = 0; n < 200; ++n) {
    const Quat<T> q0 = quat_cast<T>(test::random_unit_quat());
    const Vec3<T> w_body = vec3_cast<T>(test::uniform(0.1, 20.0) * test::random_unit_vec());
    const Vec3<T> w_ref = rotate(q0, w_body);
    SoraIntegrator<T> a(q0);
    SoraIntegrator<T> b(q0);
    ASSERT_EQ(a.update(w_body, T(0.01)), Status::ok);
    ASSERT_EQ(b.update_reference(w_ref, T(0.01)), Status::ok);
    EXPECT_LE(reference_angle_between(quat_cast<double>(a.orientation()),
                                      quat_cast<double>(b.orientation())),
              4 * kPerStepEps * eps_of<T>());
  }
}

TYPED_TEST(IntegratorTest, BadInputIsReportedAndLeavesTheStateUnchanged) {
  using T = TypeParam;
  using L = std::numeric_limits<T>;
  SoraIntegrator<T> integ(Quat<T>{T(0.5), T(0.5), T(-0.5), T(0.5)});
  const Quat<T> before = integ.orientation();
  const Vec3<T> ok_rate{T(1), T(2), T(3)};
  EXPECT_EQ(integ.update(Vec3<T>{L::quiet_NaN(), 0, 0}, T(0.001)), Status::invalid_argument);
  EXPECT_EQ(integ.update(Vec3<T>{0, L::infinity(), 0}, T(0.001)), Status::invalid_argument);
  EXPECT_EQ(integ.update(Vec3<T>{0, 0, -L::infinity()}, T(0.001)), Status::invalid_argument);
  EXPECT_EQ(integ.update(ok_rate, T(0)), Status::invalid_argument);
  EXPECT_EQ(integ.update(ok_rate, -T(0)), Status::invalid_argument);
  EXPECT_EQ(integ.update(ok_rate, T(-0.001)), Status::invalid_argument);
  EXPECT_EQ(integ.update(ok_rate, L::quiet_NaN()), Status::invalid_argument);
  EXPECT_EQ(integ.update(ok_rate, L::infinity()), Status::invalid_argument);
  EXPECT_EQ(integ.update_reference(ok_rate, T(-1)), Status::invalid_argument);
  // Finite inputs whose product overflows, or a step past the limit.
  EXPECT_EQ(integ.update(Vec3<T>{L::max(), 0, 0}, L::max()), Status::out_of_range);
  EXPECT_EQ(integ.update(Vec3<T>{T(1e6), 0, 0}, T(1)), Status::out_of_range);
  EXPECT_EQ(integ.apply_rotation_vector(Vec3<T>{L::quiet_NaN(), 0, 0}, Frame::body),
            Status::invalid_argument);
  EXPECT_EQ(integ.orientation(), before);
  // A valid sample after all that still works.
  EXPECT_EQ(integ.update(ok_rate, T(0.001)), Status::ok);
  EXPECT_NE(integ.orientation(), before);
}

TYPED_TEST(IntegratorTest, NormStaysWithinAFewUlpsOverALongIrregularRun) {
  using T = TypeParam;
#ifdef SORA_SANITIZED_BUILD
  constexpr int kSteps = 200'000;  // sanitizers are ~20x slower
#else
  constexpr int kSteps = 5'000'000;
#endif
  SoraIntegrator<T> integ;
  double worst = 0;
  for (int k = 0; k < kSteps; ++k) {
    const double t = k * 1e-3;
    const Vec3<T> w = vec3_cast<T>(
        Vec3<double>{20 * std::sin(3.1 * t), 35 * std::cos(0.7 * t), 9 * std::sin(11.0 * t + 1.0)});
    ASSERT_EQ(integ.update(w, T(1e-3)), Status::ok);
    const double n2 = static_cast<double>(squared_norm(integ.orientation()));
    worst = std::max(worst, std::fabs(n2 - 1.0));
  }
  EXPECT_LE(worst, kNormUlps * eps_of<T>());
}

TYPED_TEST(IntegratorTest, TinyRatesAreNotLost) {
  // 1e-9 rad per sample: a series branch without any division keeps it.
  using T = TypeParam;
  SoraIntegrator<T> integ;
  ASSERT_EQ(integ.update(Vec3<T>{T(1e-6), 0, 0}, T(1e-3)), Status::ok);
  EXPECT_NEAR(static_cast<double>(integ.orientation().x), 0.5e-9, 1e-9 * eps_of<T>() * 2);
}

TYPED_TEST(IntegratorTest, RawFastPathIsScaleTimesCountsAndReportsClipping) {
  using T = TypeParam;
  SoraIntegrator<T> integ;
  const Vec3<std::int16_t> raw{1000, -2000, 300};
  // No scale yet: refused, nothing changes.
  EXPECT_EQ(integ.update_raw(raw), Status::failed_precondition);
  EXPECT_EQ(integ.orientation(), Quat<T>::identity());
  EXPECT_EQ(integ.set_raw_scale(T(0)), Status::invalid_argument);
  EXPECT_EQ(integ.set_raw_scale(-T(1e-6)), Status::invalid_argument);
  EXPECT_EQ(integ.set_raw_scale(std::numeric_limits<T>::quiet_NaN()), Status::invalid_argument);
  const T k = T(1.0642251536550792e-06);  // 2000 dps full scale at 1 kHz, rad per LSB
  ASSERT_EQ(integ.set_raw_scale(k), Status::ok);
  EXPECT_EQ(scale_sum(integ.raw_scale()), k);
  ASSERT_EQ(integ.update_raw(raw), Status::ok);
  const double kd = static_cast<double>(k);
  const Quat<double> truth = reference_exp(Vec3<double>{1000 * kd, -2000 * kd, 300 * kd});
  EXPECT_LE(reference_angle_between(quat_cast<double>(integ.orientation()), truth),
            kPerStepEps * eps_of<T>());
  // A sample at a rail is integrated (best value there is) but reported.
  const Quat<T> before = integ.orientation();
  EXPECT_EQ(integ.update_raw(Vec3<std::int16_t>{INT16_MAX, 0, 0}), Status::data_loss);
  EXPECT_EQ(integ.update_raw(Vec3<std::int16_t>{0, 0, INT16_MIN}), Status::data_loss);
  EXPECT_EQ(integ.clipped_samples(), 2u);
  EXPECT_NE(integ.orientation(), before);
  EXPECT_EQ(integ.update_raw_reference(Vec3<std::int16_t>{-32767, 32766, 0}), Status::ok);
  EXPECT_EQ(integ.clipped_samples(), 2u);
}

TYPED_TEST(IntegratorTest, RawScaleIsSplitSoThatTheFirstProductIsExact) {
  using T = TypeParam;
  constexpr double k = 1.0642251536550792e-06;  // 2000 dps at 1 kHz, rad per LSB
  const typename SoraIntegrator<T>::RawScale split = SoraIntegrator<T>::make_raw_scale(k);
  // hi * counts exact for every int16 count: compare with the double product.
  for (int c : {-32768, -32767, -12345, -1, 1, 3, 32767}) {
    EXPECT_EQ(static_cast<double>(split.hi * static_cast<T>(c)), static_cast<double>(split.hi) * c)
        << c;
  }
  // hi + lo holds k far better than one T: the error of lo's own rounding,
  // |lo| * eps/2 with |lo| < 2^-(digits-15) * k.
  const double held = static_cast<double>(split.hi) + static_cast<double>(split.lo);
  EXPECT_LE(std::fabs(held - k) / k,
            std::ldexp(0.5 * eps_of<T>(), -(std::numeric_limits<T>::digits - 16)));
  SoraIntegrator<T> integ;
  EXPECT_EQ(integ.set_raw_scale(split), Status::ok);
  EXPECT_EQ(integ.set_raw_scale(typename SoraIntegrator<T>::RawScale{T(0), T(1)}),
            Status::invalid_argument);
  EXPECT_EQ(integ.set_raw_scale(
                typename SoraIntegrator<T>::RawScale{T(1), std::numeric_limits<T>::quiet_NaN()}),
            Status::invalid_argument);
  EXPECT_EQ(static_cast<double>(scale_sum(integ.raw_scale())),
            static_cast<double>(split.hi + split.lo));
}

// Issue 12, item 2: scales too small to split. detail_round_to_bits scaled
// x = 1e-300 (or 4.9e-324) up to 2^(bits-1) by doubling, reached Inf and
// converted Inf to uint64 (undefined behaviour). Evaluated at compile time,
// where undefined behaviour is a compile error: this did not build before.
template <typename T>
constexpr Status set_scale_at_compile_time(T k) {
  SoraIntegrator<T> integ;
  return integ.set_raw_scale(k);
}
template <typename T>
constexpr Status set_split_scale_at_compile_time(double k) {
  SoraIntegrator<T> integ;
  return integ.set_raw_scale(SoraIntegrator<T>::make_raw_scale(k));
}
static_assert(set_split_scale_at_compile_time<double>(1e-300) == Status::invalid_argument);
static_assert(set_split_scale_at_compile_time<float>(1e-300) == Status::invalid_argument);
static_assert(set_scale_at_compile_time<double>(4.9e-324) == Status::invalid_argument);
static_assert(set_scale_at_compile_time<float>(1e-45f) == Status::invalid_argument);

TYPED_TEST(IntegratorTest, RawScalesBelowTheSplitRangeAreRefused) {
  using T = TypeParam;
  using L = std::numeric_limits<T>;
  // The documented edge, 2^digits times the smallest normal T.
  const T edge = std::ldexp(L::min(), L::digits);
  EXPECT_EQ(SoraIntegrator<T>::min_raw_scale, edge);
  SoraIntegrator<T> integ;
  EXPECT_EQ(integ.set_raw_scale(L::denorm_min()), Status::invalid_argument);
  EXPECT_EQ(integ.set_raw_scale(std::nextafter(edge, T(0))), Status::invalid_argument);
  EXPECT_EQ(integ.set_raw_scale(SoraIntegrator<T>::make_raw_scale(1e-300)),
            Status::invalid_argument);
  EXPECT_EQ(integ.set_raw_scale(SoraIntegrator<T>::make_raw_scale(4.9e-324)),
            Status::invalid_argument);
  EXPECT_EQ(scale_sum(integ.raw_scale()), T(0));  // nothing was set
  EXPECT_EQ(integ.set_raw_scale(edge), Status::ok);
  EXPECT_EQ(scale_sum(integ.raw_scale()), edge);
  EXPECT_EQ(integ.set_raw_scale(SoraIntegrator<T>::make_raw_scale(static_cast<double>(edge))),
            Status::ok);
  EXPECT_EQ(scale_sum(integ.raw_scale()), edge);
}

// A raw scale near T's largest value makes k * counts overflow: that is the
// step being too large (out_of_range, as update() says for a finite rate
// times a finite dt that overflowed), not bad input. update_raw returned
// invalid_argument here before (found by fuzz_core).
TYPED_TEST(IntegratorTest, RawStepThatOverflowsIsOutOfRange) {
  using T = TypeParam;
  SoraIntegrator<T> integ;
  ASSERT_EQ(integ.set_raw_scale(std::numeric_limits<T>::max() / T(4)), Status::ok);
  const Quat<T> before = integ.orientation();
  EXPECT_EQ(integ.update_raw({std::int16_t{1000}, std::int16_t{0}, std::int16_t{0}}),
            Status::out_of_range);
  EXPECT_EQ(integ.update_raw_reference({std::int16_t{0}, std::int16_t{-7}, std::int16_t{0}}),
            Status::out_of_range);
  EXPECT_EQ(integ.orientation().w, before.w);
  EXPECT_EQ(integ.orientation().x, before.x);
  EXPECT_EQ(integ.orientation().y, before.y);
  EXPECT_EQ(integ.orientation().z, before.z);
}

// The raw path skips per-sample checks only for scales that set_raw_scale()
// proves safe (every int16 triple within the step's series); any scale
// gives the same bits as apply_rotation_vector of the same phi, and a scale
// past the series (low ODR) still takes the checked path, errors included.
TYPED_TEST(IntegratorTest, RawPathEqualsApplyRotationVectorForEveryScale) {
  using T = TypeParam;
  const double limit = std::sqrt(SoraIntegrator<T>::series_limit_sq_rad2);
  const double k_edge = limit / (std::sqrt(3.0) * 32768.0);  // three -32768 counts: the limit
  const Vec3<std::int16_t> samples[] = {
      {1000, -2000, 300}, {-32768, -32768, -32768}, {32767, -32768, 5}, {0, 0, 0}, {-1, 1, 32000}};
  // At the edge (and just inside it) and past it, up to a scale whose
  // extreme counts exceed max_step_angle_rad.
  for (double k : {1.0642251536550792e-06, k_edge * (1 - 1e-5), k_edge * (1 + 1e-5), 1e-3, 0.2}) {
    SoraIntegrator<T> raw(Quat<T>{T(0.8), T(0.2), T(-0.3), T(0.4)});
    SoraIntegrator<T> by_phi(Quat<T>{T(0.8), T(0.2), T(-0.3), T(0.4)});
    const auto split = SoraIntegrator<T>::make_raw_scale(k);
    ASSERT_EQ(raw.set_raw_scale(split), Status::ok);
    for (const Vec3<std::int16_t>& c : samples) {
      auto phi = [&](std::int16_t n) {
        return split.hi * static_cast<T>(n) + split.lo * static_cast<T>(n);
      };
      const Vec3<T> p{phi(c.x), phi(c.y), phi(c.z)};
      const Status expected = by_phi.apply_rotation_vector(p, Frame::body);
      const Status got = raw.update_raw(c);
      const bool rail = is_clipped_sample(c.x) || is_clipped_sample(c.y) || is_clipped_sample(c.z);
      EXPECT_EQ(got, expected == Status::ok && rail ? Status::data_loss : expected) << k;
      ASSERT_EQ(raw.orientation(), by_phi.orientation()) << k;
      if (k < k_edge) {
        EXPECT_LE(static_cast<double>(squared_norm(p)), SoraIntegrator<T>::series_limit_sq_rad2)
            << "the proof's claim";
      }
    }
  }
}

TYPED_TEST(IntegratorTest, ConstructorAndResetNormalise) {
  using T = TypeParam;
  SoraIntegrator<T> a(Quat<T>{T(2), T(0), T(0), T(0)});
  EXPECT_EQ(a.orientation(), Quat<T>::identity());
  SoraIntegrator<T> b(Quat<T>{T(0), T(0), T(0), T(0)});
  EXPECT_EQ(b.orientation(), Quat<T>::identity());
  b.reset(Quat<T>{T(0), T(0), T(3), T(4)});
  EXPECT_NEAR(static_cast<double>(b.orientation().y), 0.6, eps_of<T>());
  EXPECT_NEAR(static_cast<double>(b.orientation().z), 0.8, eps_of<T>());
}

TYPED_TEST(IntegratorTest, AnAttitudeReadBackContinuesBitForBit) {
  // orientation() is unit within 4 eps; the constructor and reset keep such
  // a quaternion as it is, so a copy made from it follows the same steps.
  using T = TypeParam;
  SoraIntegrator<T> a;
  for (int k = 0; k < 2000; ++k) {
    const double t = k * 1e-3;
    const Vec3<T> w =
        vec3_cast<T>(Vec3<double>{20 * std::sin(3.1 * t), 35 * std::cos(0.7 * t), 9.0});
    SoraIntegrator<T> b(a.orientation());
    ASSERT_EQ(b.orientation(), a.orientation()) << k;
    ASSERT_EQ(a.update(w, T(1e-3)), Status::ok);
    ASSERT_EQ(b.update(w, T(1e-3)), Status::ok);
    ASSERT_EQ(b.orientation(), a.orientation()) << k;
  }
}

// Issue 12, item 1: large per-sample angles. The general path used to fold
// the norm correction into q (x) (n - a, s phi), which scales it by
// cos(|phi|/2): for |phi| in (pi, 3 pi) mod 4 pi the norm error grew every
// step (100 x update({4, 0.3, 0}, 1) gave |q| = 0.0044 in float; double
// reached NaN within 400 steps), while update() returned ok.

// Per-sample angles of the sweep: a geometric grid from the series edge up to
// max_step_angle_rad, plus the angles on both sides of pi, 2 pi and 3 pi
// (cos(|phi|/2) changes sign at pi and 3 pi and is -1 at 2 pi).
template <typename T>
std::vector<T> large_step_angles() {
  std::vector<T> out;
  const T max_angle = static_cast<T>(SoraIntegrator<T>::max_step_angle_rad) *
                      (T(1) - T(8) * std::numeric_limits<T>::epsilon());
  for (T a = T(0.3); a < max_angle; a *= T(1.3)) out.push_back(a);
  out.push_back(max_angle);
  for (int k = 1; k <= 3; ++k) {
    const T at = static_cast<T>(k * M_PI);
    for (T a :
         {at, std::nextafter(at, T(0)), std::nextafter(at, T(10)), at * T(1.001), at * T(0.999)}) {
      out.push_back(a);
    }
  }
  return out;
}

// The attitude after `steps` constant rotations phi (body or reference
// frame), composed in long double with libm's exp map: independent of the
// core's half-angle series, sincos and renormalisation.
template <typename T>
Quat<double> long_double_composition(const Vec3<T>& phi, int steps, Frame frame) {
  using L = long double;
  const Vec3<L> p = vec3_cast<L>(phi);
  const L theta = std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z);
  const L s = std::sin(theta / 2) / theta;
  const Quat<L> e{std::cos(theta / 2), s * p.x, s * p.y, s * p.z};
  Quat<L> q = Quat<L>::identity();
  for (int k = 0; k < steps; ++k) q = frame == Frame::body ? q * e : e * q;
  return quat_cast<double>(q);
}

// Steps of the sweep per angle (the issue's figure: 10^4).
#ifdef SORA_SANITIZED_BUILD
constexpr int kLargeStepCount = 2'000;  // sanitizers are ~20x slower
#else
constexpr int kLargeStepCount = 10'000;
#endif
// The attitude is compared once the accumulated bound (kPerStepEps eps
// (1 + theta) per step, as for one large step above: theta's own rounding
// moves the angle by ~theta eps) reaches this, so that the comparison is not
// vacuous for float at thousands of radians per step.
constexpr double kLargeStepCompareRad = 1e-2;

// Runs `step` (one sample of angle theta about a fixed axis) kLargeStepCount
// times for every angle of the sweep; checks |q|^2 after every step and the
// attitude against long_double_composition. `samples_before_first_step`: 1
// for the coning integrator, whose first sample only starts its history.
template <typename T, typename Make, typename Step>
void sweep_large_steps(Make make, Step step, Frame frame, int samples_before_first_step) {
  const Vec3<T> axis = vec3_cast<T>((1.0 / std::hypot(4.0, 0.3)) * Vec3<double>{4.0, 0.3, 0.0});
  for (T theta : large_step_angles<T>()) {
    const Vec3<T> phi = theta * axis;
    auto integ = make();
    const double per_step_rad = kPerStepEps * eps_of<T>() * (1.0 + static_cast<double>(theta));
    const int compare_at = std::max(
        1, std::min(kLargeStepCount, static_cast<int>(kLargeStepCompareRad / per_step_rad)));
    double worst_norm = 0;
    for (int k = 1; k <= kLargeStepCount; ++k) {
      ASSERT_EQ(step(integ, phi), Status::ok) << theta;
      const double n2 = static_cast<double>(squared_norm(quat_cast<double>(integ.orientation())));
      worst_norm = std::max(worst_norm, std::fabs(n2 - 1.0));
      if (k == compare_at) {
        const int integrated = k - samples_before_first_step;
        const Quat<double> truth = long_double_composition(phi, integrated, frame);
        EXPECT_LE(reference_angle_between(quat_cast<double>(integ.orientation()), truth),
                  per_step_rad * integrated)
            << "theta " << theta << " after " << integrated << " steps";
      }
    }
    EXPECT_LE(worst_norm, kNormUlps * eps_of<T>()) << "theta " << theta;
  }
}

TYPED_TEST(IntegratorTest, LargeStepsKeepTheNormForEveryAngle) {
  using T = TypeParam;
  for (Frame frame : {Frame::body, Frame::reference}) {
    sweep_large_steps<T>([] { return SoraIntegrator<T>(); },
                         [frame](SoraIntegrator<T>& integ, const Vec3<T>& phi) {
                           // phi as a rate held for 1 s, through update()'s checks, as in the
                           // issue.
                           return frame == Frame::body ? integ.update(phi, T(1))
                                                       : integ.update_reference(phi, T(1));
                         },
                         frame, 0);
  }
}

TYPED_TEST(IntegratorTest, LargeStepsKeepTheNormInTheConingIntegrator) {
  using T = TypeParam;
  // A constant rate: the order-4 rule's rotation vector is the sample's own.
  sweep_large_steps<T>(
      [] { return ConingIntegrator<T, 4>(); },
      [](ConingIntegrator<T, 4>& integ, const Vec3<T>& phi) { return integ.update(phi, T(1)); },
      Frame::body, 1);
}

TEST(IntegratorTest, TheIssueReproKeepsAUnitAttitude) {
  // Issue 12's repro verbatim: 100 x update({4, 0.3, 0}, 1) gave |q| = 0.0044.
  SoraIntegrator<float> f;
  SoraIntegrator<double> d;
  for (int k = 0; k < 400; ++k) {
    ASSERT_EQ(f.update({4.0f, 0.3f, 0.0f}, 1.0f), Status::ok);
    ASSERT_EQ(d.update({4.0, 0.3, 0.0}, 1.0), Status::ok);
  }
  EXPECT_LE(std::fabs(static_cast<double>(squared_norm(f.orientation())) - 1.0),
            kNormUlps * eps_of<float>());
  EXPECT_LE(std::fabs(squared_norm(d.orientation()) - 1.0), kNormUlps * eps_of<double>());
}

TEST(IntegratorTest, FloatTracksDoubleOnVariedMotion) {
  // The same samples through float and double; float's attitude error after
  // 10^5 samples is the accumulated rounding (~sqrt(N) * eps for a random walk).
  constexpr int kSteps = 100'000;
  constexpr double kFloatDrift = 1e-4;  // the fixed-point issue's float32 target
  SoraIntegrator<float> f;
  SoraIntegrator<double> d;
  for (int k = 0; k < kSteps; ++k) {
    const double t = k * 1e-3;
    const Vec3<float> w{static_cast<float>(5 * std::sin(t)),
                        static_cast<float>(3 * std::cos(2.3 * t)), static_cast<float>(1.5)};
    ASSERT_EQ(f.update(w, 1e-3f), Status::ok);
    ASSERT_EQ(d.update(vec3_cast<double>(w), static_cast<double>(1e-3f)), Status::ok);
  }
  EXPECT_LE(reference_angle_between(quat_cast<double>(f.orientation()), d.orientation()),
            kFloatDrift);
}

}  // namespace
}  // namespace sora
