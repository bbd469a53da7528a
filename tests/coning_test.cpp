// SPDX-License-Identifier: MIT
// The higher-order SORA step (sora/coning_rule.hpp, sora/coning_integrator.hpp).
#include <cmath>
#include <cstdint>

#include <gtest/gtest.h>

#include "sora/coning_integrator.hpp"
#include "sora/coning_rule.hpp"
#include "sora/integrator.hpp"
#include "sora/rotation.hpp"
#include "sora/sim/coning_drift.hpp"
#include "sora/sim/motion.hpp"

namespace sora {
namespace {

// ---------------------------------------------------------------------------
// Coefficients: re-derived by fine quadrature of the Lagrange basis
// ---------------------------------------------------------------------------

// Lagrange basis l_i(tau) for the nodes -(n-2) .. 1 (units of h).
double lagrange(int n, int i, double tau) {
  double v = 1.0;
  for (int j = 0; j < n; ++j) {
    if (j == i) continue;
    const double a = static_cast<double>(i - (n - 2)), b = static_cast<double>(j - (n - 2));
    v *= (tau - b) / (a - b);
  }
  return v;
}

// Gauss-Legendre, 3 nodes per panel, exact for degree 5 on each panel.
template <typename F>
double quad01(const F& f, int panels) {
  const double x[3] = {-0.7745966692414834, 0.0, 0.7745966692414834};
  const double w[3] = {5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};
  double sum = 0.0;
  for (int p = 0; p < panels; ++p) {
    const double a = static_cast<double>(p) / panels, half = 0.5 / panels;
    for (int k = 0; k < 3; ++k) sum += w[k] * half * f(a + half + half * x[k]);
  }
  return sum;
}

// L_i(tau) = int_0^tau l_i, by quadrature too (so nothing here uses the
// closed forms of docs/coning.md).
double lagrange_integral(int n, int i, double tau) {
  return tau * quad01([&](double s) { return lagrange(n, i, tau * s); }, 4);
}

TEST(ConingRule, CoefficientsMatchFineQuadratureOfTheLagrangeBasis) {
  // b_i = int_0^1 l_i;  c_ij = 1/2 int_0^1 (L_i l_j - L_j l_i).
  constexpr double kTol = 1e-13;  // quadrature is exact for these degrees; roundoff only
  for (int n = 2; n <= 4; ++n) {
    const ConingRule& rule = coning_rules[n - 1];
    ASSERT_EQ(rule.points, n);
    double b_sum = 0.0;
    for (int i = 0; i < n; ++i) {
      const double b = quad01([&](double t) { return lagrange(n, i, t); }, 8);
      EXPECT_NEAR(rule.b[i].as<double>(), b, kTol) << "n=" << n << " i=" << i;
      b_sum += rule.b[i].as<double>();
      for (int j = i + 1; j < n; ++j) {
        const double c = 0.5 * quad01(
                                   [&](double t) {
                                     return lagrange_integral(n, i, t) * lagrange(n, j, t) -
                                            lagrange_integral(n, j, t) * lagrange(n, i, t);
                                   },
                                   64);
        EXPECT_NEAR(rule.c[i][j].as<double>(), c, kTol) << "n=" << n << " i=" << i << " j=" << j;
      }
    }
    EXPECT_NEAR(b_sum, 1.0, 1e-15) << "weights of rule n=" << n << " must sum to 1";
  }
  // The closed form for n = 4: h (w_-2 - 5 w_-1 + 19 w_0 + 9 w_1)/24.
  EXPECT_EQ(coning_rules[3].b[0].as<double>() * 24, 1.0);
  EXPECT_EQ(coning_rules[3].b[1].as<double>() * 24, -5.0);
  EXPECT_EQ(coning_rules[3].b[2].as<double>() * 24, 19.0);
  EXPECT_EQ(coning_rules[3].b[3].as<double>() * 24, 9.0);
}

// A smooth body rate: a cubic in t with random-looking vector coefficients.
struct CubicRate {
  Vec3<double> a[4];
  Vec3<double> operator()(double t) const { return a[0] + t * (a[1] + t * (a[2] + t * a[3])); }
};

TEST(ConingRule, RotationVectorOfACubicRateMatchesFineIntegration) {
  const CubicRate rate{
      {{0.3, -1.2, 0.7}, {40.0, 25.0, -30.0}, {-900.0, 1500.0, 400.0}, {2e4, -3e4, 5e4}}};
  const double h = 2e-3;
  for (int n = 2; n <= 4; ++n) {
    Vec3<double> v[4];
    for (int i = 0; i < n; ++i) v[i] = rate(static_cast<double>(i - (n - 2)) * h);
    const Vec3<double> phi = coning_rotation_vector(v, n, h);
    // Fine integral of theta(h) + 1/2 int theta x w over [0, h] (exact for
    // the interpolant; for n = 4 the interpolant is the rate itself).
    const int fine = 4000;
    Vec3<double> theta{}, crs{};
    auto interp = [&](double t) {
      Vec3<double> w{};
      for (int i = 0; i < n; ++i) w = w + lagrange(n, i, t / h) * v[i];
      return w;
    };
    for (int k = 0; k < fine; ++k) {  // midpoint theta, trapezoid-in-product: O(1/fine^2)
      const double t0 = h * k / fine, t1 = h * (k + 1) / fine;
      const Vec3<double> w0 = interp(t0), w1 = interp(t1), wm = interp(0.5 * (t0 + t1));
      const Vec3<double> th_mid = theta + (0.25 * (t1 - t0)) * (w0 + wm);
      crs = crs + (0.5 * (t1 - t0)) * cross(th_mid, wm);
      theta = theta + ((t1 - t0) / 6.0) * (w0 + 4.0 * wm + w1);
    }
    const Vec3<double> expect = theta + crs;
    EXPECT_LT(norm(phi - expect), 1e-12 * norm(expect)) << "n=" << n;
    if (n == 4) {
      // Against the true rotation (Magnus-4, fine): equal up to the
      // third-order Bortz terms, |phi|^2 |cross part| ~ 1e-12 here.
      const Quat<double> q = sim::integrate_magnus4(rate, Quat<double>::identity(), 0.0, h, 200);
      const Vec3<double> truth = rotation_vector_from_quat(q);
      EXPECT_LT(norm(phi - truth), 1e-11) << "vs Magnus: " << norm(phi - truth);
      EXPECT_GT(norm(crs), 1e-8) << "the cross term must matter in this case";
    }
  }
}

// ---------------------------------------------------------------------------
// Exactness where SORA is exact: a constant rate, any axis
// ---------------------------------------------------------------------------

template <typename T>
class ConingTyped : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(ConingTyped, Scalars);

template <typename T, int Order>
void expect_constant_rate_equals_single_sample() {
  const Vec3<T> rates[] = {
      {T(0.3), T(-1.7), T(2.9)}, {T(34.9), T(0), T(0)}, {T(1e-6), T(2e-6), T(-3e-6)}};
  for (const Vec3<T>& w : rates) {
    ConingIntegrator<T, Order> c(Quat<T>{T(0.8), T(0.2), T(-0.3), T(0.4)});
    SoraIntegrator<T> s(Quat<T>{T(0.8), T(0.2), T(-0.3), T(0.4)});
    ASSERT_EQ(c.update(w, T(1e-3)), Status::ok);  // first sample: history only
    for (int k = 0; k < 500; ++k) {
      ASSERT_EQ(c.update(w, T(1e-3)), Status::ok);
      ASSERT_EQ(s.update(w, T(1e-3)), Status::ok);
      ASSERT_EQ(c.orientation(), s.orientation()) << "order " << Order << " step " << k;
    }
    // The raw path too.
    ConingIntegrator<T, Order> cr;
    SoraIntegrator<T> sr;
    ASSERT_EQ(cr.set_raw_scale(T(1.0642e-6)), Status::ok);
    ASSERT_EQ(sr.set_raw_scale(T(1.0642e-6)), Status::ok);
    const Vec3<std::int16_t> raw{656, -2624, 5248};
    ASSERT_EQ(cr.update_raw(raw), Status::ok);
    for (int k = 0; k < 500; ++k) {
      ASSERT_EQ(cr.update_raw(raw), Status::ok);
      ASSERT_EQ(sr.update_raw(raw), Status::ok);
      ASSERT_EQ(cr.orientation(), sr.orientation()) << "raw, order " << Order << " step " << k;
    }
  }
}

TYPED_TEST(ConingTyped, ConstantRateEqualsTheSingleSampleStepBitForBit) {
  expect_constant_rate_equals_single_sample<TypeParam, 1>();
  expect_constant_rate_equals_single_sample<TypeParam, 2>();
  expect_constant_rate_equals_single_sample<TypeParam, 3>();
  expect_constant_rate_equals_single_sample<TypeParam, 4>();
}

TYPED_TEST(ConingTyped, OrderOneIsSoraOneSampleLater) {
  using T = TypeParam;
  const sim::Coning cone{0.3, 2.0 * M_PI * 7.0, Quat<double>::identity()};
  ConingIntegrator<T, 1> c;
  SoraIntegrator<T> s;
  for (int k = 0; k < 300; ++k) {
    const Vec3<T> w = vec3_cast<T>(cone.rate_at(k * 1e-3));
    ASSERT_EQ(c.update(w, T(1e-3)), Status::ok);
    ASSERT_EQ(c.orientation(), s.orientation()) << k;  // s has seen samples 0 .. k-1
    ASSERT_EQ(s.update(w, T(1e-3)), Status::ok);
  }
}

// ---------------------------------------------------------------------------
// Drift targets (issue 7): classical coning, alpha = 1 deg, 1 kHz, 1 s
// ---------------------------------------------------------------------------

double drift_of_order4(double coning_hz, bool use_float) {
  sim::ConingCase c;
  c.coning_hz = coning_hz;
  if (use_float) {
    ConingIntegrator<float, 4> i;
    return sim::coning_drift_rad_s(i, c);
  }
  ConingIntegrator<double, 4> i;
  return sim::coning_drift_rad_s(i, c);
}

double drift_of_order1(double coning_hz) {
  sim::ConingCase c;
  c.coning_hz = coning_hz;
  ConingIntegrator<double, 1> i;
  return sim::coning_drift_rad_s(i, c);
}

TEST(ConingDrift, OrderFourMeetsTheTargetsInDouble) {
  // Targets from issue 7; measured 7.9e-9 and 2.35e-5 (docs/coning_table.md).
  const double d10 = drift_of_order4(10.0, false), d50 = drift_of_order4(50.0, false);
  EXPECT_LE(d10, 3e-8);
  EXPECT_LE(d50, 4e-5);
  EXPECT_LE(d10 * 100.0, drift_of_order1(10.0)) << "10 Hz: >= 100x below single-sample SORA";
  EXPECT_LE(d50 * 10.0, drift_of_order1(50.0)) << "50 Hz: >= 10x below single-sample SORA";
}

TEST(ConingDrift, OrderFourInFloatMeetsTheTargetOrItsRoundingFloor) {
  // 50 Hz: the method error (2.35e-5) dominates and the target holds. 10 Hz:
  // the method error is 7.9e-9, below float's own floor, the rounding of
  // the attitude state over 1000 samples (a random walk of roughly
  // sqrt(1000) * ulp(0.0087) = 3e-8). One run is one draw of that walk:
  // over 41 coning rates from 9 to 11 Hz (step 0.05) the order-4 float
  // drift has a median of 2.3e-8 and a max of 8.1e-8 (8.2e-8 with the
  // earlier renormalise-after-the-step code, which exceeded 7e-8 at two of
  // the 41); at 10 Hz it draws 8.1e-8 (3.8e-8 before). Bound: the target
  // plus 2.3x that floor, 3e-8 + 7e-8; still >= 30x below single-sample SORA.
  const double d10 = drift_of_order4(10.0, true), d50 = drift_of_order4(50.0, true);
  EXPECT_LE(d50, 4e-5);
  EXPECT_LE(d10, 1e-7);
  EXPECT_LE(d10 * 30.0, drift_of_order1(10.0));
}

TEST(ConingDrift, ExponentsOfEachOrder) {
  // Drift ~ (Omega h)^p at 10 Hz coning: 1 kHz vs 2 kHz, double.
  auto drift = [](auto integrator, double rate_hz) {
    sim::ConingCase c;
    c.sample_rate_hz = rate_hz;
    return sim::coning_drift_rad_s(integrator, c);
  };
  auto p = [&](auto integrator) {
    return std::log2(drift(integrator, 1000.0) / drift(integrator, 2000.0));
  };
  EXPECT_NEAR(p(ConingIntegrator<double, 1>{}), 2.0, 0.05);
  EXPECT_NEAR(p(ConingIntegrator<double, 2>{}), 2.0, 0.05);
  // The quadratic's leading interpolation error (~ w''' h^4) averages out
  // over a cone, so its drift exponent is 4 too, one better than its local
  // order suggests (measured; docs/coning.md sec. 6).
  EXPECT_NEAR(p(ConingIntegrator<double, 3>{}), 4.0, 0.05);
  EXPECT_NEAR(p(ConingIntegrator<double, 4>{}), 4.0, 0.05);
  EXPECT_NEAR(p(sim::TrapezoidConingBaseline<double>{}), 2.0, 0.05);
}

// ---------------------------------------------------------------------------
// Start-up, gaps and a changed spacing
// ---------------------------------------------------------------------------

// The expected attitude after applying phi to q with SORA's own step.
template <typename T>
Quat<T> stepped(const Quat<T>& q, const Vec3<T>& phi) {
  SoraIntegrator<T> s(q);
  EXPECT_EQ(s.apply_rotation_vector(phi, Frame::body), Status::ok);
  return s.orientation();
}

TYPED_TEST(ConingTyped, StartUpRampsTheOrderWithTheSamplesAtHand) {
  using T = TypeParam;
  const Vec3<T> w[5] = {{T(1), T(2), T(3)},
                        {T(1.5), T(1), T(2)},
                        {T(2), T(-1), T(0.5)},
                        {T(0), T(0.5), T(-1)},
                        {T(-1), T(1), T(1)}};
  const T h = T(0.01);
  ConingIntegrator<T, 4> c;
  ASSERT_EQ(c.update(w[0], h), Status::ok);
  EXPECT_EQ(c.orientation(), Quat<T>::identity()) << "one sample: nothing to integrate";
  EXPECT_EQ(c.history_size(), 1);
  Quat<T> q = Quat<T>::identity();
  for (int k = 1; k < 5; ++k) {
    ASSERT_EQ(c.update(w[k], h), Status::ok);
    const int n = k + 1 < 4 ? k + 1 : 4;  // 2, 3, 4, 4 points
    q = stepped(q, coning_rotation_vector(&w[k + 1 - n], n, h));
    EXPECT_EQ(c.orientation(), q) << "sample " << k << ", " << n << "-point rule";
  }
}

TYPED_TEST(ConingTyped, AGapIsNotIntegratedAndRestartsTheHistory) {
  using T = TypeParam;
  const Vec3<T> w{T(1), T(-2), T(0.5)};
  const T h = T(0.01);
  ConingIntegrator<T, 4> c;
  for (int k = 0; k < 6; ++k) ASSERT_EQ(c.update(w, h), Status::ok);
  const Quat<T> before = c.orientation();
  c.mark_gap();
  EXPECT_EQ(c.history_size(), 0);
  ASSERT_EQ(c.update(T(3) * w, h), Status::ok);
  EXPECT_EQ(c.orientation(), before) << "the first sample after a gap only starts the history";
  ASSERT_EQ(c.update(w, h), Status::ok);
  const Vec3<T> pair[2] = {T(3) * w, w};
  EXPECT_EQ(c.orientation(), stepped(before, coning_rotation_vector(pair, 2, h)));
}

TYPED_TEST(ConingTyped, AChangedSpacingFallsBackToTwoPointsAtTheTrueLength) {
  using T = TypeParam;
  // clang-format off
  const Vec3<T> w[7] = {{T(1), T(2), T(3)},   {T(1.5), T(1), T(2)}, {T(2), T(-1), T(0.5)},
                        {T(0), T(0.5), T(-1)}, {T(-1), T(1), T(1)},  {T(0.5), T(0), T(2)},
                        {T(1), T(1), T(1)}};
  // clang-format on
  const T h = T(0.01), h2 = T(0.02);  // e.g. one dropped sample: the true spacing
  ConingIntegrator<T, 4> c;
  for (int k = 0; k < 4; ++k) ASSERT_EQ(c.update(w[k], h), Status::ok);
  Quat<T> q = c.orientation();
  ASSERT_EQ(c.update(w[4], h2), Status::ok);
  q = stepped(q, coning_rotation_vector(&w[3], 2, h2));
  EXPECT_EQ(c.orientation(), q) << "new spacing: 2-point rule over 2h";
  ASSERT_EQ(c.update(w[5], h2), Status::ok);
  q = stepped(q, coning_rotation_vector(&w[3], 3, h2));
  EXPECT_EQ(c.orientation(), q) << "then 3 points, all at spacing 2h";
  ASSERT_EQ(c.update(w[6], h), Status::ok);
  q = stepped(q, coning_rotation_vector(&w[5], 2, h));
  EXPECT_EQ(c.orientation(), q) << "back to h: 2 points again";
}

TYPED_TEST(ConingTyped, ErrorsChangeNothing) {
  using T = TypeParam;
  const T h = T(0.01);
  ConingIntegrator<T, 4> c;
  for (int k = 0; k < 3; ++k) ASSERT_EQ(c.update({T(k), T(1), T(2)}, h), Status::ok);
  const Quat<T> q = c.orientation();
  const T nan = std::numeric_limits<T>::quiet_NaN();
  EXPECT_EQ(c.update({nan, T(0), T(0)}, h), Status::invalid_argument);
  EXPECT_EQ(c.update({T(1), T(0), T(0)}, T(0)), Status::invalid_argument);
  EXPECT_EQ(c.update({T(1), T(0), T(0)}, T(-1)), Status::invalid_argument);
  EXPECT_EQ(c.update({T(1e30), T(0), T(0)}, T(2) * h), Status::out_of_range);
  EXPECT_EQ(c.history_size(), 3);
  EXPECT_EQ(c.orientation(), q);
  EXPECT_EQ(c.update_raw({1, 2, 3}), Status::failed_precondition);
  EXPECT_EQ(c.history_size(), 3);
  // The history survived: the next sample uses all four points.
  ASSERT_EQ(c.update({T(3), T(1), T(2)}, h), Status::ok);
  const Vec3<T> v[4] = {
      {T(0), T(1), T(2)}, {T(1), T(1), T(2)}, {T(2), T(1), T(2)}, {T(3), T(1), T(2)}};
  EXPECT_EQ(c.orientation(), stepped(q, coning_rotation_vector(v, 4, h)));
}

TYPED_TEST(ConingTyped, ClippedRawSamplesAreUsedAndCounted) {
  using T = TypeParam;
  ConingIntegrator<T, 4> c;
  ASSERT_EQ(c.set_raw_scale(T(1e-6)), Status::ok);
  EXPECT_EQ(c.update_raw({1, 2, 3}), Status::ok);
  EXPECT_EQ(c.update_raw({INT16_MAX, 2, 3}), Status::data_loss);
  EXPECT_EQ(c.clipped_samples(), 1u);
  EXPECT_EQ(c.history_size(), 2);
}

}  // namespace
}  // namespace sora

// ---------------------------------------------------------------------------
// Reference-frame rates: update_reference / update_raw_reference
// ---------------------------------------------------------------------------

namespace sora {
namespace {

template <typename T, int Order>
void expect_constant_reference_rate_equals_single_sample() {
  const Vec3<T> w{T(0.3), T(-1.7), T(2.9)};
  const Quat<T> q0{T(0.8), T(0.2), T(-0.3), T(0.4)};
  ConingIntegrator<T, Order> c(q0);
  SoraIntegrator<T> s(q0);
  ASSERT_EQ(c.update_reference(w, T(1e-3)), Status::ok);  // history only
  for (int k = 0; k < 300; ++k) {
    ASSERT_EQ(c.update_reference(w, T(1e-3)), Status::ok);
    ASSERT_EQ(s.update_reference(w, T(1e-3)), Status::ok);
    ASSERT_EQ(c.orientation(), s.orientation()) << "order " << Order << " step " << k;
  }
  ConingIntegrator<T, Order> cr(q0);
  SoraIntegrator<T> sr(q0);
  ASSERT_EQ(cr.set_raw_scale(T(1.0642e-6)), Status::ok);
  ASSERT_EQ(sr.set_raw_scale(T(1.0642e-6)), Status::ok);
  const Vec3<std::int16_t> raw{656, -2624, 5248};
  ASSERT_EQ(cr.update_raw_reference(raw), Status::ok);
  for (int k = 0; k < 300; ++k) {
    ASSERT_EQ(cr.update_raw_reference(raw), Status::ok);
    ASSERT_EQ(sr.update_raw_reference(raw), Status::ok);
    ASSERT_EQ(cr.orientation(), sr.orientation()) << "raw, order " << Order << " step " << k;
  }
}

TYPED_TEST(ConingTyped, ConstantReferenceRateEqualsTheSingleSampleStepBitForBit) {
  expect_constant_reference_rate_equals_single_sample<TypeParam, 1>();
  expect_constant_reference_rate_equals_single_sample<TypeParam, 2>();
  expect_constant_reference_rate_equals_single_sample<TypeParam, 4>();
}

// Classical coning seen in the reference frame: w_ref(t) = q(t) w_body(t)
// q(t)*, from the closed-form truth; primed at -3h .. 0 as the body-frame
// drift measurement (sora/sim/coning_drift.hpp) is.
double reference_drift_rad_s(int order, double coning_hz) {
  const sim::Coning cone{1.0 * M_PI / 180.0, 2.0 * M_PI * coning_hz, Quat<double>::identity()};
  const double h = 1e-3;
  ConingIntegrator<double, 1> c1;
  ConingIntegrator<double, 4> c4;
  for (int k = -3; k <= 1000; ++k) {
    const double t = k * h;
    const Vec3<double> w_ref = rotate(cone.attitude_at(t), cone.rate_at(t));
    EXPECT_EQ(order == 1 ? c1.update_reference(w_ref, h) : c4.update_reference(w_ref, h),
              Status::ok);
    if (k == 0) {
      c1.set_orientation(Quat<double>::identity());
      c4.set_orientation(Quat<double>::identity());
    }
  }
  const Quat<double> q = order == 1 ? c1.orientation() : c4.orientation();
  return angle_between(q, cone.attitude_at(1.0)) / 1.0;
}

TEST(ConingDrift, ReferenceFrameRatesMeetTheBodyFrameTargetsInDouble) {
  // The same targets as the body frame (issue 7): the reference-frame rule
  // flips the commutation term's sign; with the wrong sign the drift would
  // be the single-sample one or worse.
  const double d10 = reference_drift_rad_s(4, 10.0), d50 = reference_drift_rad_s(4, 50.0);
  EXPECT_LE(d10, 3e-8);
  EXPECT_LE(d50, 4e-5);
  EXPECT_LE(d10 * 100.0, reference_drift_rad_s(1, 10.0));
  EXPECT_LE(d50 * 10.0, reference_drift_rad_s(1, 50.0));
}

TYPED_TEST(ConingTyped, SwitchingFramesRestartsTheHistory) {
  using T = TypeParam;
  ConingIntegrator<T, 4> c;
  for (int k = 0; k < 5; ++k) ASSERT_EQ(c.update(Vec3<T>{T(0.1), T(0), T(0)}, T(1e-3)), Status::ok);
  EXPECT_EQ(c.history_size(), 3);
  const Quat<T> before = c.orientation();
  ASSERT_EQ(c.update_reference(Vec3<T>{T(0), T(0.1), T(0)}, T(1e-3)), Status::ok);
  EXPECT_EQ(c.history_size(), 1) << "a reference sample starts a new history";
  EXPECT_EQ(c.orientation(), before) << "and is not integrated against body samples";
}

}  // namespace
}  // namespace sora
