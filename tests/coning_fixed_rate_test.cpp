// SPDX-License-Identifier: MIT
// The higher-order SORA step in fixed point from Q rates
// (ConingIntegratorFixed::update(Q rate, FixedScale dt)).
#include <cmath>
#include <cstdint>
#include <cstdio>

#include <gtest/gtest.h>

#include "sora/coning_integrator.hpp"
#include "sora/fixed/coning_integrator_fixed.hpp"
#include "sora/fixed/integrator_fixed.hpp"
#include "sora/rotation.hpp"
#include "sora/sim/coning_drift.hpp"

namespace sora {
namespace {

using RateQ = Q<std::int32_t, 24>;  // Q8.24 rad/s
constexpr double kPi = 3.14159265358979323846;
constexpr FixedScale kDt = FixedScale::from_double(1e-3);

Vec3<RateQ> q_rate(const Vec3<double>& w) {
  return vec3_cast<RateQ>(w);
}
Vec3<double> as_double(const Vec3<RateQ>& w) {
  return vec3_cast<double>(w);
}

template <int Order, int F>
void expect_constant_rate_equals_single_sample(const Vec3<Q<std::int32_t, F>>& w, FixedScale dt,
                                               Frame frame) {
  ConingIntegratorFixed<Order> c;
  SoraIntegratorFixed s;
  auto step_c = [&] { return frame == Frame::body ? c.update(w, dt) : c.update_reference(w, dt); };
  auto step_s = [&] { return frame == Frame::body ? s.update(w, dt) : s.update_reference(w, dt); };
  ASSERT_EQ(step_c(), Status::ok);  // history only
  for (int k = 0; k < 500; ++k) {
    ASSERT_EQ(step_c(), Status::ok);
    ASSERT_EQ(step_s(), Status::ok);
    ASSERT_EQ(c.orientation(), s.orientation()) << "order " << Order << " step " << k;
    ASSERT_EQ(c.template orientation_as<double>(), s.orientation_as<double>())
        << "residuals differ";
  }
}

TEST(ConingFixedRate, ConstantRateEqualsTheSingleSampleStepBitForBit) {
  // Every magnitude class of the window's common exponent: below 2^19 (e =
  // 0), typical gyro rates, and the extremes of int32 (e = 13).
  const Vec3<RateQ> rates[] = {
      {RateQ(0.5), RateQ(2.0), RateQ(-4.0)},
      {RateQ::from_raw(1), RateQ::from_raw(0), RateQ::from_raw(-7)},
      {RateQ(34.9), RateQ(-0.001), RateQ(12.5)},
      {RateQ::from_raw(INT32_MIN), RateQ::from_raw(INT32_MAX), RateQ::from_raw(-1)},
      {RateQ::from_raw(INT32_MIN), RateQ::from_raw(0), RateQ::from_raw(0)}};
  for (const auto& w : rates) {
    for (Frame frame : {Frame::body, Frame::reference}) {
      SCOPED_TRACE(testing::Message()
                   << "rate words " << w.x.raw() << " " << w.y.raw() << " " << w.z.raw()
                   << (frame == Frame::body ? " body" : " reference"));
      expect_constant_rate_equals_single_sample<1>(w, kDt, frame);
      expect_constant_rate_equals_single_sample<2>(w, kDt, frame);
      expect_constant_rate_equals_single_sample<3>(w, kDt, frame);
      expect_constant_rate_equals_single_sample<4>(w, kDt, frame);
    }
  }
  // Another Q format and spacing.
  const Vec3<Q16_16> w16{Q16_16(3.25), Q16_16(-100.0), Q16_16(0.0)};
  expect_constant_rate_equals_single_sample<4>(w16, FixedScale::from_double(1.0 / 8000.0),
                                               Frame::body);
}

TEST(ConingFixedRate, OrderOneIsFixedSoraOneSampleLater) {
  ConingIntegratorFixed<1> c;
  SoraIntegratorFixed s;
  const sim::Coning cone{0.3, 2.0 * kPi * 7.0, Quat<double>::identity()};
  for (int k = 0; k < 300; ++k) {
    const Vec3<RateQ> w = q_rate(cone.rate_at(k * 1e-3));
    ASSERT_EQ(c.update(w, kDt), Status::ok);
    ASSERT_EQ(c.orientation(), s.orientation()) << k;
    ASSERT_EQ(s.update(w, kDt), Status::ok);
  }
}

// The fixed rate path against the double rule fed exactly the same rates
// and spacing; returns the worst error angle over the run.
template <int Order>
double fixed_vs_double_rad(const sim::Coning& cone, int samples, Frame frame) {
  ConingIntegratorFixed<Order> f;
  ConingIntegrator<double, Order> d;
  double worst = 0.0;
  for (int k = 0; k < samples; ++k) {
    const double t = k * kDt.to_double();
    Vec3<double> w = cone.rate_at(t);
    if (frame == Frame::reference) w = rotate(cone.attitude_at(t), w);
    const Vec3<RateQ> wq = q_rate(w);
    if (frame == Frame::body) {
      EXPECT_EQ(f.update(wq, kDt), Status::ok);
      EXPECT_EQ(d.update(as_double(wq), kDt.to_double()), Status::ok);
    } else {
      EXPECT_EQ(f.update_reference(wq, kDt), Status::ok);
      EXPECT_EQ(d.update_reference(as_double(wq), kDt.to_double()), Status::ok);
    }
    const double e = angle_between(f.template orientation_as<double>(), d.orientation());
    if (e > worst) worst = e;
  }
  return worst;
}

// The floor of the fixed rate path: phi keeps 31 significant bits, so each
// step's rotation carries a rounding of up to 2^-32 of its angle, and with
// the window's rounded cross operands a bias at that level adds up
// linearly (measured: the single-sample fixed step on the same Q8.24 rates
// drifts from double by 2^-33 of the angle turned, the order 2..4 steps by
// 2^-31..2^-33; 30000 samples of the 20 deg cone: 6.4e-8 single, 3.8e-8 to
// 2.4e-7 coning). Bound: 2^-30 of the total angle turned.
double rate_path_floor_rad(const sim::Coning& cone, int samples) {
  const double rate_rad_s = std::sqrt(dot(cone.rate_at(0.0), cone.rate_at(0.0)));
  return rate_rad_s * samples * kDt.to_double() * std::ldexp(1.0, -30);
}

TEST(ConingFixedRate, TracksTheDoubleRuleOnTheSameRates) {
  // The raw path's cone (20 deg at 10 Hz: 21.5 rad/s, cross terms far from
  // zero), in both frames, every order; then a fast wobbling spin near a
  // gyro's full scale (40 deg at 8 Hz: 32 rad/s).
  const sim::Coning cone{20.0 * kPi / 180.0, 2.0 * kPi * 10.0, Quat<double>::identity()};
  const double tol = rate_path_floor_rad(cone, 3000);  // 6.0e-8 rad
  for (Frame frame : {Frame::body, Frame::reference}) {
    const double e2 = fixed_vs_double_rad<2>(cone, 3000, frame);
    const double e3 = fixed_vs_double_rad<3>(cone, 3000, frame);
    const double e4 = fixed_vs_double_rad<4>(cone, 3000, frame);
    EXPECT_LT(e2, tol);
    EXPECT_LT(e3, tol);
    EXPECT_LT(e4, tol);
    std::printf(
        "  20 deg cone, 10 Hz, %s: fixed vs double %.2e / %.2e / %.2e rad (orders 2/3/4;"
        " bound %.1e)\n",
        frame == Frame::body ? "body" : "reference", e2, e3, e4, tol);
  }
  const sim::Coning fast{40.0 * kPi / 180.0, 2.0 * kPi * 8.0, Quat<double>::identity()};
  EXPECT_LT(fixed_vs_double_rad<4>(fast, 3000, Frame::body), rate_path_floor_rad(fast, 3000));
}

TEST(ConingFixedRate, ConingDriftMeetsTheTargetsOnQ824Rates) {
  // Issue 7's targets for the rate path, on Q8.24 rates: 3e-8 rad/s at
  // 10 Hz and 4e-5 at 50 Hz (1 deg cone, 1 kHz). Q8.24 rounds the rates by
  // 3e-8 rad/s at most: a random-walk angle of ~1e-9 rad over 1000 samples,
  // so the rates are not the floor here (unlike 16-bit counts). And the
  // issue's relative rule: fixed within 2x of float's departure from double
  // on the same rates, or at its own floor (2e-9 rad/s: Q2.30 words are
  // 9e-10 rad apart, ~1e3 steps of error feedback).
  constexpr double kFloorRadS = 2e-9;
  for (const auto& [hz, target] : {std::pair{10.0, 3e-8}, std::pair{50.0, 4e-5}}) {
    sim::ConingCase c;
    c.coning_hz = hz;
    ConingIntegratorFixed<4> fx;
    ConingIntegrator<double, 4> db;
    ConingIntegrator<float, 4> fl;
    const double d_fixed = sim::coning_drift_q_rate_rad_s<24>(fx, c);
    const double d_double = sim::coning_drift_q_rate_rad_s<24>(db, c);
    const double d_float = sim::coning_drift_q_rate_rad_s<24>(fl, c);
    ASSERT_GE(d_fixed, 0.0);
    ASSERT_GE(d_double, 0.0);
    ASSERT_GE(d_float, 0.0);
    EXPECT_LE(d_fixed, target) << hz << " Hz";
    EXPECT_LE(std::fabs(d_fixed - d_double), 2.0 * std::fabs(d_float - d_double) + kFloorRadS)
        << hz << " Hz";
    std::printf(
        "  %g Hz coning, Q8.24 rates: double %.3e  float %.3e  fixed %.3e rad/s"
        " (target %.0e)\n",
        hz, d_double, d_float, d_fixed, target);
  }
}

TEST(ConingFixedRate, StartUpSpacingFormatAndModeChanges) {
  ConingIntegratorFixed<4> f;
  ConingIntegrator<double, 4> d;
  const Vec3<RateQ> seq[] = {{RateQ(1.0), RateQ(-2.0), RateQ(0.5)},
                             {RateQ(3.0), RateQ(0.25), RateQ(-1.0)},
                             {RateQ(-4.0), RateQ(2.0), RateQ(7.0)},
                             {RateQ(0.0), RateQ(0.0), RateQ(0.0)},
                             {RateQ(9.0), RateQ(-9.0), RateQ(9.0)}};
  // Start-up: the first sample only starts the history, then the order
  // ramps 2, 3, 4 as in the double rule (compared step by step).
  ASSERT_EQ(f.update(seq[0], kDt), Status::ok);
  ASSERT_EQ(d.update(as_double(seq[0]), kDt.to_double()), Status::ok);
  EXPECT_EQ(f.orientation(), Quat<Q2_30>::identity()) << "one sample: history only";
  for (int i = 1; i < 5; ++i) {
    ASSERT_EQ(f.update(seq[i], kDt), Status::ok);
    ASSERT_EQ(d.update(as_double(seq[i]), kDt.to_double()), Status::ok);
    EXPECT_LT(angle_between(f.orientation_as<double>(), d.orientation()), 1e-9) << i;
  }
  EXPECT_EQ(f.history_size(), 3);
  // A new spacing keeps only the previous sample: the 2-point rule at the
  // true length, as in the double rule.
  const FixedScale dt2 = FixedScale::from_double(2e-3);
  ASSERT_EQ(f.update(seq[1], dt2), Status::ok);
  ASSERT_EQ(d.update(as_double(seq[1]), dt2.to_double()), Status::ok);
  EXPECT_EQ(f.history_size(), 2);
  EXPECT_LT(angle_between(f.orientation_as<double>(), d.orientation()), 1e-9);
  // Errors change nothing, not even the history.
  const Quat<Q2_30> before = f.orientation();
  EXPECT_EQ(f.update(seq[2], FixedScale{}), Status::invalid_argument);
  EXPECT_EQ(f.history_size(), 2);
  EXPECT_EQ(f.orientation(), before);
  // A different Q format is a new stream: history restarts, nothing integrated.
  ASSERT_EQ(f.update(Vec3<Q16_16>{Q16_16(1.0), Q16_16(1.0), Q16_16(1.0)}, dt2), Status::ok);
  EXPECT_EQ(f.history_size(), 1);
  EXPECT_EQ(f.orientation(), before);
  // Raw counts after rates: a new stream too.
  ASSERT_EQ(f.set_raw_scale(FixedScale::from_double(1e-6)), Status::ok);
  EXPECT_EQ(f.history_size(), 1) << "a raw scale does not touch a rate history";
  ASSERT_EQ(f.update_raw({100, 0, 0}), Status::ok);
  EXPECT_EQ(f.history_size(), 1);
  EXPECT_EQ(f.orientation(), before);
  // And back: rates restart again.
  ASSERT_EQ(f.update(seq[0], kDt), Status::ok);
  EXPECT_EQ(f.history_size(), 1);
  EXPECT_EQ(f.orientation(), before);
  // Body then reference rates: a new stream.
  ASSERT_EQ(f.update_reference(seq[1], kDt), Status::ok);
  EXPECT_EQ(f.history_size(), 1);
  EXPECT_EQ(f.orientation(), before);
  // A gap: the next sample is not integrated.
  f.mark_gap();
  ASSERT_EQ(f.update(seq[4], kDt), Status::ok);
  EXPECT_EQ(f.orientation(), before);
  EXPECT_EQ(f.history_size(), 1);
}

TEST(ConingFixedRate, ExtremeRatesAndSpacingsStayDefined) {
  // Full-scale int32 swings: the largest differences (2^32), linear sums
  // (2^36.7) and window exponent (13); UBSan (sanitized twin) checks every
  // operation. At 1 ms these are 128 rad/s steps of 0.13 rad: fine.
  ConingIntegratorFixed<4> f;
  for (int k = 0; k < 64; ++k) {
    const std::int32_t a = (k & 1) ? INT32_MAX : INT32_MIN;
    const std::int32_t b = (k & 2) ? INT32_MAX : INT32_MIN;
    EXPECT_EQ(
        f.update(Vec3<RateQ>{RateQ::from_raw(a), RateQ::from_raw(b), RateQ::from_raw(-a - 1)}, kDt),
        Status::ok)
        << k;
  }
  const Quat<double> q = f.orientation_as<double>();
  EXPECT_NEAR(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z, 1.0, 1e-8);
  // The same swings held for 10 s per sample: a commutation term of many
  // thousand radians, which cannot be represented: out_of_range, nothing
  // changed; a plain constant rate at that spacing is the single step's
  // business (1280 rad < max_step_angle_rad) and still works.
  ConingIntegratorFixed<4> big;
  const FixedScale dt10 = FixedScale::from_double(10.0);
  const Vec3<RateQ> hi{RateQ::from_raw(INT32_MAX), RateQ::from_raw(INT32_MIN), RateQ::from_raw(0)};
  const Vec3<RateQ> lo{RateQ::from_raw(INT32_MIN), RateQ::from_raw(INT32_MAX),
                       RateQ::from_raw(INT32_MAX)};
  ASSERT_EQ(big.update(hi, dt10), Status::ok);
  ASSERT_EQ(big.update(hi, dt10), Status::ok);
  const Quat<Q2_30> before = big.orientation();
  const int history = big.history_size();
  Status s = big.update(lo, dt10);
  EXPECT_TRUE(s == Status::out_of_range) << to_string(s);
  EXPECT_EQ(big.orientation(), before);
  EXPECT_EQ(big.history_size(), history);
  // Tiny spacings: the cross term shifts far right (to zero), no overflow.
  ConingIntegratorFixed<4> tiny;
  const FixedScale dt_tiny = FixedScale::from_double(1e-30);
  for (int k = 0; k < 16; ++k) {
    const std::int32_t a = (k & 1) ? INT32_MAX : INT32_MIN;
    EXPECT_EQ(
        tiny.update(Vec3<RateQ>{RateQ::from_raw(a), RateQ::from_raw(-a - 1), RateQ::from_raw(a)},
                    dt_tiny),
        Status::ok);
  }
}

}  // namespace
}  // namespace sora
