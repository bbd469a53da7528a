// SPDX-License-Identifier: MIT
// The integrator contract (sora/integrator_contract.hpp), run over every
// integrator: the same test body, written only against the contract, for
// float, double and fixed point, single-sample and coning of several orders.
// Reference values come from double-precision closed forms computed here
// (Rodrigues' formula, exp of a rotation vector), never from an integrator.

#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

#include <gtest/gtest.h>

#include "sora/coning_integrator.hpp"
#include "sora/fixed/coning_integrator_fixed.hpp"
#include "sora/fixed/integrator_fixed.hpp"
#include "sora/integrator.hpp"
#include "sora/integrator_contract.hpp"

namespace sora {
namespace {

// ---- the trait itself ------------------------------------------------------

static_assert(is_integrator_v<SoraIntegrator<float>>);
static_assert(is_integrator_v<SoraIntegrator<double>>);
static_assert(is_integrator_v<SoraIntegratorFixed>);
static_assert(is_integrator_v<ConingIntegrator<float, 1>> &&
              is_integrator_v<ConingIntegrator<float, 4>>);
static_assert(is_integrator_v<ConingIntegrator<double, 2>> &&
              is_integrator_v<ConingIntegrator<double, 3>>);
static_assert(is_integrator_v<ConingIntegratorFixed<1>> &&
              is_integrator_v<ConingIntegratorFixed<2>>);
static_assert(is_integrator_v<ConingIntegratorFixed<3>> &&
              is_integrator_v<ConingIntegratorFixed<4>>);

// The trait refuses what does not meet the contract: a non-class, and an
// integrator with one member missing or of the wrong type.
static_assert(!is_integrator_v<int>);
static_assert(!is_integrator_v<Quat<float>>);
struct NoUpdateRaw : SoraIntegrator<float> {
  using SoraIntegrator<float>::SoraIntegrator;
  int update_raw = 0;  // hides the member function: not callable
};
static_assert(!is_integrator_v<NoUpdateRaw>);
struct FloatLimit : SoraIntegrator<float> {
  using SoraIntegrator<float>::SoraIntegrator;
  static constexpr float max_step_angle_rad = 1.0f;  // the contract says double
};
static_assert(!is_integrator_v<FloatLimit>);

// ---- what the test needs to know of each type (test side only) -----------

template <typename I>
inline constexpr bool kFixed = std::is_same_v<typename I::Scalar, Q2_30>;

template <typename I, typename = void>
struct HasHistory : std::false_type {};
template <typename I>
struct HasHistory<I, std::void_t<decltype(std::declval<const I&>().history_size())>>
    : std::true_type {};
// A coning integrator's first sample after construction or reset only
// starts the history; its interval begins there.
template <typename I>
inline constexpr bool kConing = HasHistory<I>::value;

// The resolution of the attitude, as the unit of the tolerances below:
// machine epsilon for float and double, the Q2.30 LSB (2^-30) for fixed.
template <typename I>
constexpr double resolution() {
  if constexpr (kFixed<I>) {
    return 1.0 / 1073741824.0;
  } else {
    return static_cast<double>(std::numeric_limits<typename I::Scalar>::epsilon());
  }
}

// One step of the general (large-angle) path: the half-angle functions
// within a few units, the Hamilton product and the renormalisation a few
// more per component (integrator.hpp, integrator_fixed.hpp: table sin/cos
// within 1.007 LSB of Q1.31), and a matrix entry, quadratic in q, twice
// the quaternion's error: 16 units covers it with margin.
constexpr double kOneStepUnits = 16.0;
// Per step of the per-sample path: c = 8 units covers the product, the
// series and the renormalisation (as tests/integrator_test.cpp), for each
// of two integrators compared with each other.
constexpr double kPerStepUnits = 2 * 8.0;

template <typename I>
Vec3<typename I::Scalar> rate_of(const Vec3<double>& w) {
  using S = typename I::Scalar;
  return {S(w.x), S(w.y), S(w.z)};  // Q2_30: rounded to nearest, |w| < 2
}

template <typename I>
typename I::Dt dt_of(double dt_s) {
  if constexpr (kFixed<I>) {
    return FixedScale::from_double(dt_s);
  } else {
    return static_cast<typename I::Dt>(dt_s);
  }
}

// A Dt that update() must refuse: 0 for floating point; the invalid
// FixedScale (the fixed integrators' dt cannot hold a value <= 0).
template <typename I>
typename I::Dt bad_dt() {
  if constexpr (kFixed<I>) {
    return FixedScale{};
  } else {
    return static_cast<typename I::Dt>(0);
  }
}

// Everything an error must leave as it was, comparable bit for bit.
struct Snapshot {
  Quat<double> q;  // orientation_as<double>(): exact for every Scalar
  double scale_a = 0, scale_b = 0;
  std::uint32_t clipped = 0;
  int history = -1;
  bool operator==(const Snapshot& o) const {
    return q.w == o.q.w && q.x == o.q.x && q.y == o.q.y && q.z == o.q.z && scale_a == o.scale_a &&
           scale_b == o.scale_b && clipped == o.clipped && history == o.history;
  }
};
template <typename I>
Snapshot snapshot(const I& integ) {
  Snapshot s;
  s.q = integ.template orientation_as<double>();
  const typename I::RawScale k = integ.raw_scale();
  if constexpr (kFixed<I>) {
    s.scale_a = k.mantissa;
    s.scale_b = k.shift;
  } else {
    s.scale_a = static_cast<double>(k.hi);
    s.scale_b = static_cast<double>(k.lo);
  }
  s.clipped = integ.clipped_samples();
  if constexpr (kConing<I>) s.history = integ.history_size();
  return s;
}

// exp(phi / 2) as a unit quaternion, in double.
Quat<double> exp_of(const Vec3<double>& phi) {
  const double t = std::sqrt(phi.x * phi.x + phi.y * phi.y + phi.z * phi.z);
  if (t == 0.0) return Quat<double>::identity();
  const double s = std::sin(t / 2) / t;
  return {std::cos(t / 2), s * phi.x, s * phi.y, s * phi.z};
}

double angle_between(const Quat<double>& a, const Quat<double>& b) {
  const Quat<double> d = conjugate(a) * b;
  return 2.0 * std::atan2(std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z), std::fabs(d.w));
}

// Body -> reference rotation matrix of a unit quaternion (Hamilton, scalar
// first), the textbook formula.
void matrix_of(const Quat<double>& q, double (&r)[3][3]) {
  const double w = q.w, x = q.x, y = q.y, z = q.z;
  r[0][0] = 1 - 2 * (y * y + z * z);
  r[0][1] = 2 * (x * y - w * z);
  r[0][2] = 2 * (x * z + w * y);
  r[1][0] = 2 * (x * y + w * z);
  r[1][1] = 1 - 2 * (x * x + z * z);
  r[1][2] = 2 * (y * z - w * x);
  r[2][0] = 2 * (x * z - w * y);
  r[2][1] = 2 * (y * z + w * x);
  r[2][2] = 1 - 2 * (x * x + y * y);
}

// Rodrigues: R = I + sin(t) K + (1 - cos(t)) K^2 for the rotation by
// t = |phi| about phi / t, K the cross-product matrix of the axis.
void rodrigues(const Vec3<double>& phi, double (&r)[3][3]) {
  const double t = std::sqrt(phi.x * phi.x + phi.y * phi.y + phi.z * phi.z);
  const double n[3] = {phi.x / t, phi.y / t, phi.z / t};
  const double k[3][3] = {{0, -n[2], n[1]}, {n[2], 0, -n[0]}, {-n[1], n[0], 0}};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      double k2 = 0;
      for (int m = 0; m < 3; ++m) k2 += k[i][m] * k[m][j];
      r[i][j] = (i == j ? 1.0 : 0.0) + std::sin(t) * k[i][j] + (1 - std::cos(t)) * k2;
    }
  }
}

// 2000 dps full scale (16.4 LSB per deg/s) at 1 kHz, rad per LSB.
constexpr double kScale = 3.14159265358979323846 / 180.0 / 16.4 * 1e-3;
constexpr double kDt = 1e-3;

template <typename I>
class IntegratorConformance : public ::testing::Test {};
using AllIntegrators =
    ::testing::Types<SoraIntegrator<float>, SoraIntegrator<double>, SoraIntegratorFixed,
                     ConingIntegrator<float, 1>, ConingIntegrator<float, 4>,
                     ConingIntegrator<double, 2>, ConingIntegrator<double, 3>,
                     ConingIntegratorFixed<1>, ConingIntegratorFixed<2>, ConingIntegratorFixed<3>,
                     ConingIntegratorFixed<4>>;
TYPED_TEST_SUITE(IntegratorConformance, AllIntegrators);

TYPED_TEST(IntegratorConformance, ConstantsAreTheContractsValues) {
  using I = TypeParam;
  EXPECT_EQ(I::max_step_angle_rad, 1024.0 * M_PI);
  // Every per-sample path covers 2000 deg/s at 1 kHz with a wide margin,
  // and none claims the series beyond 1/2 rad.
  const double gyro_step = 2000.0 * M_PI / 180.0 * 1e-3;
  EXPECT_GT(I::series_limit_sq_rad2, 4 * gyro_step * gyro_step);
  EXPECT_LE(I::series_limit_sq_rad2, 0.25);
}

TYPED_TEST(IntegratorConformance, IdentityAtZeroRate) {
  using I = TypeParam;
  I raw;
  ASSERT_EQ(raw.set_raw_scale(I::make_raw_scale(kScale)), Status::ok);
  I rate;
  for (int i = 0; i < 50; ++i) {
    ASSERT_EQ(raw.update_raw({0, 0, 0}), Status::ok);
    ASSERT_EQ(rate.update(rate_of<I>({0, 0, 0}), dt_of<I>(kDt)), Status::ok);
  }
  // Exactly: no rotation is no rounding either.
  const Quat<double> id = Quat<double>::identity();
  EXPECT_EQ(raw.template orientation_as<double>(), id);
  EXPECT_EQ(rate.template orientation_as<double>(), id);
  EXPECT_EQ(raw.clipped_samples(), 0u);
}

// The SORA paper's example: Phi = (0.75, 0.90, 0.60) rad in one step, as a
// constant rate of Phi rad/s for 1 s. Against Rodrigues' formula in double,
// and against the matrix the paper prints (eq. (24), 6 decimals;
// docs/sora_verify.md, with its [2][2] corrected to 0.407279).
TYPED_TEST(IntegratorConformance, SoraPaperExample) {
  using I = TypeParam;
  const Vec3<double> phi{0.75, 0.90, 0.60};
  I integ;
  // A coning integrator integrates from its first sample on; at a constant
  // rate its rule is the single sample's phi.
  if constexpr (kConing<I>) {
    ASSERT_EQ(integ.update(rate_of<I>(phi), dt_of<I>(1.0)), Status::ok);
  }
  ASSERT_EQ(integ.update(rate_of<I>(phi), dt_of<I>(1.0)), Status::ok);
  double got[3][3];
  double want[3][3];
  matrix_of(integ.template orientation_as<double>(), got);
  rodrigues(phi, want);
  // Q2_30 holds 0.9 and 0.6 to 2^-31, a negligible part of the budget.
  const double tol = kOneStepUnits * resolution<I>();
  // The paper's print: 6 decimals (half a unit, 5e-7) plus its own rounding
  // before printing (sora-verify finds 7.2e-7 at most against the exact
  // matrix): 1e-6, plus this integrator's own tolerance.
  const double printed_tol = 1e-6 + tol;
  const double printed[3][3] = {{0.494730, -0.149651, 0.856065},
                                {0.732655, 0.601614, -0.318240},
                                {-0.467395, 0.784643, 0.407279}};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(got[i][j], want[i][j], tol) << i << "," << j;
      EXPECT_NEAR(got[i][j], printed[i][j], printed_tol) << i << "," << j;
    }
  }
}

// Every refused input: the documented status, and nothing changed (the
// snapshot, and a twin that never saw the input continues bit for bit).
TYPED_TEST(IntegratorConformance, RefusalsLeaveStateUntouched) {
  using I = TypeParam;
  I integ(Quat<typename I::Scalar>{typename I::Scalar(0.8), typename I::Scalar(0.2),
                                   typename I::Scalar(-0.3), typename I::Scalar(0.4)});
  // No scale yet: the raw path is refused.
  Snapshot before = snapshot(integ);
  EXPECT_EQ(integ.update_raw({100, 200, 300}), Status::failed_precondition);
  EXPECT_EQ(integ.update_raw_reference({100, 200, 300}), Status::failed_precondition);
  EXPECT_EQ(snapshot(integ), before);

  ASSERT_EQ(integ.set_raw_scale(I::make_raw_scale(kScale)), Status::ok);
  ASSERT_EQ(integ.update_raw({100, 200, 300}), Status::ok);
  ASSERT_EQ(integ.update_raw({110, 190, 310}), Status::ok);
  I twin = integ;
  before = snapshot(integ);

  // Scales the contract refuses; the old scale is kept.
  for (const double k : {0.0, -1e-6, std::nan(""), std::numeric_limits<double>::infinity()}) {
    EXPECT_EQ(integ.set_raw_scale(I::make_raw_scale(k)), Status::invalid_argument) << k;
  }
  EXPECT_EQ(integ.set_raw_scale(I::make_raw_scale(FixedScale{})), Status::invalid_argument);
  EXPECT_EQ(snapshot(integ), before);

  // A raw step past max_step_angle_rad: k = 0.2 rad per count, 32000
  // counts per axis (not a rail): |phi| ~ 1.1e4 rad > 1024 pi (a coning
  // interval from the previous sample: ~5.5e3 rad). Coning Order 1 holds
  // the older sample over the interval, so the large sample is integrated
  // (and refused) one sample later.
  {
    I big = integ;
    ASSERT_EQ(big.set_raw_scale(I::make_raw_scale(0.2)), Status::ok);
    if constexpr (kConing<I>) {
      if (I::order == 1) {
        ASSERT_EQ(big.update_raw({32000, 32000, 32000}), Status::ok);
      }
    }
    const Snapshot big_before = snapshot(big);
    EXPECT_EQ(big.update_raw({32000, 32000, 32000}), Status::out_of_range);
    // (A coning integrator's first reference-frame sample only starts a
    // new history: nothing is integrated that could be refused.)
    if constexpr (!kConing<I>) {
      EXPECT_EQ(big.update_raw_reference({32000, -32000, 32000}), Status::out_of_range);
    }
    EXPECT_EQ(snapshot(big), big_before);
  }

  // The rate path: a rate stream first (a coning integrator keeps one
  // history per stream), then every refusal.
  // Three samples, so that a coning history is long enough for a refused
  // sample at another dt (which would keep only the newest) to have
  // something to restore.
  for (I* p : {&integ, &twin}) {
    ASSERT_EQ(p->update(rate_of<I>({0.08, 0.21, 0.29}), dt_of<I>(kDt)), Status::ok);
    ASSERT_EQ(p->update(rate_of<I>({0.09, 0.2, 0.3}), dt_of<I>(kDt)), Status::ok);
    ASSERT_EQ(p->update(rate_of<I>({0.1, 0.2, 0.3}), dt_of<I>(kDt)), Status::ok);
  }
  before = snapshot(integ);
  EXPECT_EQ(integ.update(rate_of<I>({0.1, 0.2, 0.3}), bad_dt<I>()), Status::invalid_argument);
  EXPECT_EQ(integ.update_reference(rate_of<I>({0.1, 0.2, 0.3}), bad_dt<I>()),
            Status::invalid_argument);
  if constexpr (!kFixed<I>) {
    using T = typename I::Scalar;
    constexpr T nan = std::numeric_limits<T>::quiet_NaN();
    constexpr T inf = std::numeric_limits<T>::infinity();
    EXPECT_EQ(integ.update({nan, T(0), T(0)}, T(kDt)), Status::invalid_argument);
    EXPECT_EQ(integ.update({T(0), inf, T(0)}, T(kDt)), Status::invalid_argument);
    EXPECT_EQ(integ.update({T(0.1), T(0.2), T(0.3)}, -T(kDt)), Status::invalid_argument);
    EXPECT_EQ(integ.update({T(0.1), T(0.2), T(0.3)}, nan), Status::invalid_argument);
    EXPECT_EQ(integ.update({T(0.1), T(0.2), T(0.3)}, inf), Status::invalid_argument);
  }
  EXPECT_EQ(snapshot(integ), before);
  // Past max_step_angle_rad: 1.9 rad/s per axis for 2000 s (|phi| ~ 6600
  // rad, or ~3600 rad for a coning interval from the previous sample; Order
  // 1 again one sample later).
  {
    I big = integ;
    if constexpr (kConing<I>) {
      if (I::order == 1) {
        ASSERT_EQ(big.update(rate_of<I>({1.9, 1.9, 1.9}), dt_of<I>(2000.0)), Status::ok);
      }
    }
    const Snapshot big_before = snapshot(big);
    EXPECT_EQ(big.update(rate_of<I>({1.9, 1.9, 1.9}), dt_of<I>(2000.0)), Status::out_of_range);
    if constexpr (!kConing<I>) {
      EXPECT_EQ(big.update_reference(rate_of<I>({1.9, 1.9, 1.9}), dt_of<I>(2000.0)),
                Status::out_of_range);
    }
    EXPECT_EQ(snapshot(big), big_before);
  }

  // The twin never saw any of it: the next samples agree bit for bit.
  for (I* p : {&integ, &twin}) {
    ASSERT_EQ(p->update(rate_of<I>({0.12, 0.19, 0.31}), dt_of<I>(kDt)), Status::ok);
    ASSERT_EQ(p->update(rate_of<I>({0.14, 0.18, 0.32}), dt_of<I>(kDt)), Status::ok);
  }
  EXPECT_EQ(snapshot(integ), snapshot(twin));
}

TYPED_TEST(IntegratorConformance, ConstructionAndReset) {
  using I = TypeParam;
  using S = typename I::Scalar;
  const Quat<double> q0{0.8, 0.2, -0.3, 0.4};  // |q0| = sqrt(0.93): normalised on entry
  const Quat<S> q0s{S(q0.w), S(q0.x), S(q0.y), S(q0.z)};
  const I constructed(q0s);
  I reset_one;
  reset_one.reset(q0s);
  EXPECT_EQ(snapshot(constructed), snapshot(reset_one));
  // q0 / |q0| to the attitude's resolution (one rounding per component and
  // the normalisation's own: a few units).
  const double n = std::sqrt(0.93);
  const Quat<double> want{q0.w / n, q0.x / n, q0.y / n, q0.z / n};
  const Quat<double> got = constructed.template orientation_as<double>();
  EXPECT_LE(angle_between(got, want), 8 * resolution<I>());
  I from_double;
  from_double.reset_to(want);
  EXPECT_LE(angle_between(from_double.template orientation_as<double>(), want),
            8 * resolution<I>());

  // reset() after use: identity, the history emptied, scale and counters kept.
  I integ(q0s);
  ASSERT_EQ(integ.set_raw_scale(I::make_raw_scale(kScale)), Status::ok);
  for (int i = 0; i < 5; ++i) ASSERT_EQ(integ.update_raw({500, -400, 300}), Status::ok);
  EXPECT_EQ(integ.update_raw({32767, 0, 0}), Status::data_loss);
  const Snapshot used = snapshot(integ);
  integ.reset();
  const Snapshot after = snapshot(integ);
  EXPECT_EQ(after.q, Quat<double>::identity());
  EXPECT_EQ(after.scale_a, used.scale_a);
  EXPECT_EQ(after.scale_b, used.scale_b);
  EXPECT_EQ(after.clipped, used.clipped);
  if constexpr (kConing<I>) {
    EXPECT_EQ(after.history, 0);
  }
  // A reset integrator continues as a fresh one with the same scale (to the
  // per-step rounding: the fixed integrators keep their renormalisation
  // phase across reset(), so they may renormalise on another step).
  I fresh;
  ASSERT_EQ(fresh.set_raw_scale(I::make_raw_scale(kScale)), Status::ok);
  for (I* p : {&integ, &fresh}) {
    for (int i = 0; i < 3; ++i) ASSERT_EQ(p->update_raw({-700, 20, 900}), Status::ok);
  }
  EXPECT_LE(angle_between(snapshot(integ).q, snapshot(fresh).q),
            3 * kPerStepUnits * resolution<I>());
  EXPECT_GT(angle_between(snapshot(integ).q, Quat<double>::identity()), 1e-3);
}

// The raw path with scale k and the rate path with rate k * counts / dt
// integrate the same rotation, within the per-step rounding of each.
TYPED_TEST(IntegratorConformance, RawPathEqualsRatePath) {
  using I = TypeParam;
  I raw;
  I rate;
  ASSERT_EQ(raw.set_raw_scale(I::make_raw_scale(kScale)), Status::ok);
  // A turning rate, so the coning rules see differences, |rate| < 2 rad/s
  // (the Q2_30 rates of the fixed integrators).
  constexpr int kSteps = 40;
  Quat<double> exact = Quat<double>::identity();
  for (int i = 0; i < kSteps; ++i) {
    const double a = 0.1 * i;
    const Vec3<std::int16_t> c{static_cast<std::int16_t>(std::lround(1000 * std::cos(a))),
                               static_cast<std::int16_t>(std::lround(-1500 + 20 * i)),
                               static_cast<std::int16_t>(std::lround(800 * std::sin(a)))};
    const Vec3<double> w{c.x * kScale / kDt, c.y * kScale / kDt, c.z * kScale / kDt};
    ASSERT_EQ(raw.update_raw(c), Status::ok) << i;
    ASSERT_EQ(rate.update(rate_of<I>(w), dt_of<I>(kDt)), Status::ok) << i;
    exact = exact * exp_of(Vec3<double>{w.x * kDt, w.y * kDt, w.z * kDt});
  }
  const double tol = kSteps * kPerStepUnits * resolution<I>();
  EXPECT_LE(
      angle_between(raw.template orientation_as<double>(), rate.template orientation_as<double>()),
      tol);
  // And both turned: the comparison is not of two identities. (The exact
  // product of single-sample steps differs from a coning rule by the
  // commutation terms, ~1e-7 rad here: a loose check of magnitude only.)
  const double turned =
      angle_between(raw.template orientation_as<double>(), Quat<double>::identity());
  EXPECT_GT(turned, 0.03);
  EXPECT_LE(angle_between(raw.template orientation_as<double>(), exact), 0.1 * turned);
}

// make_raw_scale(FixedScale) (the pipeline's exact integer form) and
// make_raw_scale(double) of the same k integrate the same rotation.
TYPED_TEST(IntegratorConformance, ScaleFromFixedScaleMatchesScaleFromDouble) {
  using I = TypeParam;
  const FixedScale k = FixedScale::from_double(kScale);
  ASSERT_TRUE(k.valid());
  I from_fixed;
  I from_double;
  ASSERT_EQ(from_fixed.set_raw_scale(I::make_raw_scale(k)), Status::ok);
  ASSERT_EQ(from_double.set_raw_scale(I::make_raw_scale(k.to_double())), Status::ok);
  for (int i = 0; i < 20; ++i) {
    const Vec3<std::int16_t> c{static_cast<std::int16_t>(1200 - 50 * i), 300,
                               static_cast<std::int16_t>(-900 + 7 * i)};
    ASSERT_EQ(from_fixed.update_raw(c), Status::ok);
    ASSERT_EQ(from_double.update_raw(c), Status::ok);
  }
  EXPECT_LE(angle_between(from_fixed.template orientation_as<double>(),
                          from_double.template orientation_as<double>()),
            20 * kPerStepUnits * resolution<I>());
  EXPECT_GT(angle_between(from_fixed.template orientation_as<double>(), Quat<double>::identity()),
            0.01);
}

// clipped_samples() counts every integrated sample with a count at a rail
// (returned as data_loss), and nothing else: not refused samples, not
// samples near the rail.
TYPED_TEST(IntegratorConformance, ClippedSamplesAreCountedAndIntegrated) {
  using I = TypeParam;
  I integ;
  ASSERT_EQ(integ.set_raw_scale(I::make_raw_scale(kScale)), Status::ok);
  EXPECT_EQ(integ.update_raw({32767, 0, 0}), Status::data_loss);  // a coning start: stored, counted
  EXPECT_EQ(integ.update_raw({0, -32768, 0}), Status::data_loss);
  EXPECT_EQ(integ.update_raw_reference({0, 0, 32767}), Status::data_loss);
  EXPECT_EQ(integ.clipped_samples(), 3u);
  EXPECT_GT(angle_between(integ.template orientation_as<double>(), Quat<double>::identity()), 0.01)
      << "clipped samples are integrated";
  EXPECT_EQ(integ.update_raw({32766, -32767, 100}), Status::ok);
  EXPECT_EQ(integ.clipped_samples(), 3u);
  // Refused (out of range) with a rail count: not integrated, not counted.
  ASSERT_EQ(integ.set_raw_scale(I::make_raw_scale(0.2)), Status::ok);
  EXPECT_EQ(integ.update_raw({32767, 32767, 32767}), Status::out_of_range);
  EXPECT_EQ(integ.clipped_samples(), 3u);
}

}  // namespace
}  // namespace sora
