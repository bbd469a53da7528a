// SPDX-License-Identifier: MIT
// The higher-order SORA step in fixed point (sora/fixed/coning_integrator_fixed.hpp).
#include <cinttypes>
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

// Raw words in hex and decimal, for failure messages.
std::string words(const Quat<Q2_30>& q) {
  char buf[160];
  std::snprintf(buf, sizeof buf,
                "[%08" PRIx32 " %08" PRIx32 " %08" PRIx32 " %08" PRIx32 "] = [%" PRId32 " %" PRId32
                " %" PRId32 " %" PRId32 "]",
                static_cast<std::uint32_t>(q.w.raw()), static_cast<std::uint32_t>(q.x.raw()),
                static_cast<std::uint32_t>(q.y.raw()), static_cast<std::uint32_t>(q.z.raw()),
                q.w.raw(), q.x.raw(), q.y.raw(), q.z.raw());
  return buf;
}

// 16.4 LSB/dps (2000 dps range) at 1 kHz: k = rad per count per sample.
constexpr double kLsbRadS = 3.14159265358979323846 / 180.0 / 16.4;
constexpr double kK = kLsbRadS * 1e-3;

template <int Order>
void expect_constant_rate_equals_single_sample(const Vec3<std::int16_t>& raw) {
  ConingIntegratorFixed<Order> c;
  SoraIntegratorFixed s;
  ASSERT_EQ(c.set_raw_scale(FixedScale::from_double(kK)), Status::ok);
  ASSERT_EQ(s.set_raw_scale(FixedScale::from_double(kK)), Status::ok);
  const bool rail =
      is_clipped_sample(raw.x) || is_clipped_sample(raw.y) || is_clipped_sample(raw.z);
  const Status expected = rail ? Status::data_loss : Status::ok;
  ASSERT_EQ(c.update_raw(raw), expected);  // history only
  for (int k = 0; k < 2000; ++k) {
    ASSERT_EQ(c.update_raw(raw), expected);
    ASSERT_EQ(s.update_raw(raw), expected);
    ASSERT_EQ(c.orientation(), s.orientation())
        << "order " << Order << " step " << k << ": " << words(c.orientation()) << " vs "
        << words(s.orientation());
    ASSERT_EQ(c.template orientation_as<double>(), s.orientation_as<double>())
        << "residuals differ";
  }
}

TEST(ConingFixed, ConstantRateEqualsTheSingleSampleStepBitForBit) {
  for (const Vec3<std::int16_t> raw :
       {Vec3<std::int16_t>{656, 2624, 5248}, Vec3<std::int16_t>{1, 0, 0},
        Vec3<std::int16_t>{-32768, 32767, -1}, Vec3<std::int16_t>{0, -3, 2}}) {
    expect_constant_rate_equals_single_sample<1>(raw);
    expect_constant_rate_equals_single_sample<2>(raw);
    expect_constant_rate_equals_single_sample<3>(raw);
    expect_constant_rate_equals_single_sample<4>(raw);
  }
}

TEST(ConingFixed, OrderOneIsFixedSoraOneSampleLater) {
  ConingIntegratorFixed<1> c;
  SoraIntegratorFixed s;
  ASSERT_EQ(c.set_raw_scale(FixedScale::from_double(kK)), Status::ok);
  ASSERT_EQ(s.set_raw_scale(FixedScale::from_double(kK)), Status::ok);
  const sim::Coning cone{0.3, 2.0 * 3.14159265358979 * 7.0, Quat<double>::identity()};
  for (int k = 0; k < 300; ++k) {
    const Vec3<std::int16_t> raw = sim::counts_of(cone.rate_at(k * 1e-3), kLsbRadS);
    ASSERT_EQ(c.update_raw(raw), Status::ok);
    ASSERT_EQ(c.orientation(), s.orientation()) << k;
    ASSERT_EQ(s.update_raw(raw), Status::ok);
  }
}

// Fixed against the double integrator fed the same counts: the difference is
// the fixed arithmetic only.
template <int Order>
double fixed_vs_double_rad(const sim::Coning& cone, int samples) {
  ConingIntegratorFixed<Order> f;
  ConingIntegrator<double, Order> d;
  EXPECT_EQ(f.set_raw_scale(FixedScale::from_double(kK)), Status::ok);
  EXPECT_EQ(d.set_raw_scale(kK), Status::ok);
  double worst = 0.0;
  for (int k = 0; k < samples; ++k) {
    const Vec3<std::int16_t> raw = sim::counts_of(cone.rate_at(k * 1e-3), kLsbRadS);
    EXPECT_EQ(f.update_raw(raw), Status::ok);
    EXPECT_EQ(d.update_raw(raw), Status::ok);
    const double e = angle_between(f.template orientation_as<double>(), d.orientation());
    if (e > worst) worst = e;
  }
  return worst;
}

TEST(ConingFixed, TracksTheDoubleRuleOnTheSameCounts) {
  // A large, fast cone (20 deg at 10 Hz: 21.5 rad/s, 1.2e4 counts, cross
  // terms far from zero, no axis clipped). Fixed point's own floor: the
  // Q2.30 state rounds at 2^-38 with error feedback, phi keeps 31 bits, and
  // the words themselves are 2^-30 (9e-10 rad) apart; measured 6e-9 after
  // 3000 samples of a 30 deg cone. Bound: 2e-8.
  const sim::Coning cone{20.0 * sim::deg_to_rad, 2.0 * 3.14159265358979 * 10.0,
                         Quat<double>::identity()};
  EXPECT_LT(fixed_vs_double_rad<2>(cone, 3000), 2e-8);
  EXPECT_LT(fixed_vs_double_rad<3>(cone, 3000), 2e-8);
  EXPECT_LT(fixed_vs_double_rad<4>(cone, 3000), 2e-8);
}

TEST(ConingFixed, ConingDriftWithinTwiceFloatOnTheSameCounts) {
  // Issue 7: the fixed path within 2x of float's result or at its own
  // rounding floor. Only the raw path exists in fixed point, so every
  // integrator here gets the same 16-bit counts (the 1 deg cone at ~30000
  // counts). 16-bit quantisation of a turning rate vector drifts by itself
  // (3.4e-6 rad/s at 10 Hz, 1.8e-5 extra at 50 Hz), identically for all
  // three, so what is compared is each one's departure from the double
  // integrator of the same counts: the arithmetic's own drift.
  for (double hz : {10.0, 50.0}) {
    sim::ConingCase c;
    c.coning_hz = hz;
    const double lsb = 2.0 * 3.14159265358979 * hz * 0.0175 / 30000.0;
    ConingIntegrator<float, 4> fl;
    ConingIntegrator<double, 4> db;
    ConingIntegratorFixed<4> fx;
    const double d_float = sim::coning_drift_raw_rad_s(fl, c, lsb);
    const double d_double = sim::coning_drift_raw_rad_s(db, c, lsb);
    const double d_fixed = sim::coning_drift_raw_rad_s(fx, c, lsb);
    ASSERT_GE(d_fixed, 0.0);
    ASSERT_GE(d_float, 0.0);
    const double floor = 2e-9;  // Q2.30 words are 9e-10 rad apart; ~1e3 steps of error feedback
    const double fixed_excess = std::fabs(d_fixed - d_double);
    const double float_excess = std::fabs(d_float - d_double);
    EXPECT_LE(fixed_excess, 2.0 * float_excess + floor) << hz << " Hz";
    std::printf(
        "  %g Hz coning, same counts: double %.5e  float %.5e  fixed %.5e rad/s"
        " (float - double %.1e, fixed - double %.1e)\n",
        hz, d_double, d_float, d_fixed, d_float - d_double, d_fixed - d_double);
  }
}

TEST(ConingFixed, StartUpGapAndScaleChange) {
  ConingIntegratorFixed<4> c;
  EXPECT_EQ(c.update_raw({1, 2, 3}), Status::failed_precondition);
  EXPECT_EQ(c.history_size(), 0);
  ASSERT_EQ(c.set_raw_scale(FixedScale::from_double(kK)), Status::ok);
  ASSERT_EQ(c.update_raw({100, 200, 300}), Status::ok);
  EXPECT_EQ(c.orientation(), Quat<Q2_30>::identity()) << "one sample: history only";
  // Against the double rule with the same counts, sample by sample (the
  // double one ramps 2, 3, 4 points the same way).
  ConingIntegrator<double, 4> d;
  ASSERT_EQ(d.set_raw_scale(kK), Status::ok);
  ASSERT_EQ(d.update_raw({100, 200, 300}), Status::ok);
  const Vec3<std::int16_t> seq[] = {
      {900, -300, 50}, {-2000, 400, 700}, {3000, 3000, -3000}, {0, 0, 0}, {5, -5, 5}};
  for (const auto& r : seq) {
    ASSERT_EQ(c.update_raw(r), Status::ok);
    ASSERT_EQ(d.update_raw(r), Status::ok);
    EXPECT_LT(angle_between(c.orientation_as<double>(), d.orientation()), 1e-9);
  }
  EXPECT_EQ(c.history_size(), 3);
  c.mark_gap();
  const Quat<Q2_30> before = c.orientation();
  ASSERT_EQ(c.update_raw({7000, 0, 0}), Status::ok);
  EXPECT_EQ(c.orientation(), before) << "the first sample after a gap is not integrated";
  ASSERT_EQ(c.set_raw_scale(FixedScale::from_double(2 * kK)), Status::ok);
  EXPECT_EQ(c.history_size(), 1) << "a new scale keeps only the newest sample";
  EXPECT_EQ(c.set_raw_scale(FixedScale::from_double(1.0)), Status::invalid_argument);
  EXPECT_EQ(c.set_raw_scale(FixedScale{}), Status::invalid_argument);
  EXPECT_EQ(c.update_raw({INT16_MIN, 0, 0}), Status::data_loss);
  EXPECT_EQ(c.clipped_samples(), 1u);
}

TEST(ConingFixed, FullScaleSwingsStayDefined) {
  // Rails alternating: the largest differences (65535), cross products and
  // corrections; UBSan (sanitized twin) checks every operation.
  ConingIntegratorFixed<4> c;
  ASSERT_EQ(c.set_raw_scale(FixedScale::from_double(0.2)), Status::ok);  // near the k limit
  for (int k = 0; k < 64; ++k) {
    const std::int16_t a = (k & 1) ? INT16_MAX : INT16_MIN;
    const std::int16_t b = (k & 2) ? INT16_MAX : INT16_MIN;
    const Status s = c.update_raw({a, b, static_cast<std::int16_t>(-a)});
    EXPECT_TRUE(s == Status::data_loss || s == Status::out_of_range) << to_string(s);
  }
  ConingIntegratorFixed<4> small;
  ASSERT_EQ(small.set_raw_scale(FixedScale::from_double(1e-9)), Status::ok);
  for (int k = 0; k < 64; ++k) {
    const std::int16_t a = (k & 1) ? INT16_MAX : INT16_MIN;
    EXPECT_EQ(small.update_raw({a, static_cast<std::int16_t>(-a), a}), Status::data_loss);
  }
  const Quat<double> q = small.orientation_as<double>();
  EXPECT_NEAR(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z, 1.0, 1e-8);
}

}  // namespace
}  // namespace sora

namespace sora {
namespace {

TEST(ConingFixed, ConstantReferenceRateEqualsTheSingleSampleStepBitForBit) {
  const Vec3<std::int16_t> raw{656, 2624, -5248};
  ConingIntegratorFixed<4> c;
  SoraIntegratorFixed s;
  ASSERT_EQ(c.set_raw_scale(FixedScale::from_double(kK)), Status::ok);
  ASSERT_EQ(s.set_raw_scale(FixedScale::from_double(kK)), Status::ok);
  ASSERT_EQ(c.update_raw_reference(raw), Status::ok);  // history only
  for (int k = 0; k < 1000; ++k) {
    ASSERT_EQ(c.update_raw_reference(raw), Status::ok);
    ASSERT_EQ(s.update_raw_reference(raw), Status::ok);
    ASSERT_EQ(c.orientation(), s.orientation()) << k << ": " << words(c.orientation());
  }
}

TEST(ConingFixed, ReferenceFrameTracksTheDoubleRuleOnTheSameCounts) {
  // Coning counts in the reference frame; the double ConingIntegrator on the
  // same counts is the reference. Tolerance: 2e-8 rad, the body-frame
  // bound of TracksTheDoubleRuleOnTheSameCounts (fixed point's own floor).
  constexpr double kTolRad = 2e-8;
  const sim::Coning cone{5.0 * M_PI / 180.0, 2.0 * M_PI * 20.0, Quat<double>::identity()};
  ConingIntegratorFixed<4> f;
  ConingIntegrator<double, 4> d;
  ASSERT_EQ(f.set_raw_scale(FixedScale::from_double(kK)), Status::ok);
  ASSERT_EQ(d.set_raw_scale(ConingIntegrator<double, 4>::make_raw_scale(kK)), Status::ok);
  for (int k = 0; k < 2000; ++k) {
    const double t = k * 1e-3;
    const Vec3<std::int16_t> raw =
        sim::counts_of(rotate(cone.attitude_at(t), cone.rate_at(t)), kLsbRadS);
    ASSERT_EQ(f.update_raw_reference(raw), Status::ok);
    ASSERT_EQ(d.update_raw_reference(raw), Status::ok);
  }
  EXPECT_LT(angle_between(f.orientation_as<double>(), d.orientation()), kTolRad);
  // And it is the reference-frame rule, not the body one, that they agree on.
  ConingIntegrator<double, 4> body;
  ASSERT_EQ(body.set_raw_scale(ConingIntegrator<double, 4>::make_raw_scale(kK)), Status::ok);
  for (int k = 0; k < 2000; ++k) {
    const double t = k * 1e-3;
    ASSERT_EQ(
        body.update_raw(sim::counts_of(rotate(cone.attitude_at(t), cone.rate_at(t)), kLsbRadS)),
        Status::ok);
  }
  EXPECT_GT(angle_between(body.orientation(), d.orientation()), 100 * kTolRad);
}

}  // namespace
}  // namespace sora
