// SPDX-License-Identifier: MIT
// Contracts of the motion generators (sora/sim/motion.hpp) and their PRNG.
//
// Truth is checked against independent computations: closed forms evaluated
// with <cmath>, and a classical Runge-Kutta (RK4) integration of the
// quaternion kinematics q' = 1/2 q (x) (0, omega) written here, a different
// method from the generators' exp-map / Magnus code.
#include <cmath>
#include <cstdint>
#include <limits>

#include <gtest/gtest.h>

#include "sora/rotation.hpp"
#include "sora/sim/motion.hpp"
#include "sora/sim/prng.hpp"

namespace {

using sora::Quat;
using sora::Vec3;
using sora::sim::Coning;
using sora::sim::ConstantRate;
using sora::sim::MotionStep;
using sora::sim::MotionStream;
using sora::sim::Quatd;
using sora::sim::Scenario;
using sora::sim::Segment;
using sora::sim::SegmentKind;
using sora::sim::SmoothRandom;
using sora::sim::SmoothRandomLimits;
using sora::sim::Vec3d;
using sora::sim::Xoshiro256StarStar;

const double kPi = std::acos(-1.0);  // independent of sora::Constants
const double kDeg = kPi / 180.0;
constexpr double kEps = std::numeric_limits<double>::epsilon();

#ifdef SORA_SANITIZED_BUILD
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif

double angle(const Quatd& a, const Quatd& b) {
  return sora::angle_between(a, b);
}

// ---------------------------------------------------------------------------
// Independent reference: RK4 on q' = 1/2 q (x) (0, omega(t)), renormalised
// with std::sqrt after each step. Global error O(h^4): with h <= 1e-5 s and
// |omega| <= 20 rad/s, (|omega| h)^4 ~ 1e-18 per step, so over <= 10^6 steps
// the result is exact to roundoff (~1e-13).
// ---------------------------------------------------------------------------
template <typename RateFn>
Quatd rk4(const RateFn& rate, Quatd q, double t0, double t1, int steps) {
  const auto f = [&rate](double t, const Quatd& p) {
    const Vec3d w = rate(t);
    return 0.5 * (p * Quatd{0.0, w.x, w.y, w.z});
  };
  const double h = (t1 - t0) / steps;
  for (int i = 0; i < steps; ++i) {
    const double t = t0 + (t1 - t0) * (static_cast<double>(i) / steps);
    const Quatd k1 = f(t, q);
    const Quatd k2 = f(t + 0.5 * h, q + (0.5 * h) * k1);
    const Quatd k3 = f(t + 0.5 * h, q + (0.5 * h) * k2);
    const Quatd k4 = f(t + h, q + h * k3);
    q = q + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    const double n = std::sqrt(sora::squared_norm(q));
    q = (1.0 / n) * q;
  }
  return q;
}

// Steps of 1e-5 s: the RK4 reference's error is roundoff-limited (above).
constexpr double kRk4StepS = 1e-5;
int rk4_steps(double span_s) {
  return static_cast<int>(std::ceil(span_s / kRk4StepS));
}

// Closed-form truth vs RK4 over seconds of motion: both are roundoff-limited,
// ~1e-16 per step over 10^5..10^6 steps; 1e-11 leaves room for a random walk
// and still catches any O(h) or sign error (those are >= 1e-6 here).
constexpr double kTruthVsRk4TolRad = 1e-11;

// ---------------------------------------------------------------------------
// PRNG
// ---------------------------------------------------------------------------

TEST(Prng, SplitMix64MatchesPublishedSequence) {
  // Rosetta Code, "Pseudo-random numbers/Splitmix64": seed 1234567.
  sora::sim::SplitMix64 g(1234567u);
  const std::uint64_t expected[] = {6457827717110365317u, 3203168211198807973u,
                                    9817491932198370423u, 4593380528125082431u,
                                    16408922859458223821u};
  for (const std::uint64_t e : expected) EXPECT_EQ(g.next(), e);
}

TEST(Prng, Xoshiro256StarStarMatchesIndependentImplementation) {
  // From a separate Python transcription of Vigna's xoshiro256starstar.c,
  // state = first four splitmix64(42) outputs.
  Xoshiro256StarStar g(42u);
  const std::uint64_t expected[] = {0x15780b2e0c2ec716u, 0x6104d9866d113a7eu, 0xae17533239e499a1u,
                                    0xecb8ad4703b360a1u, 0xfde6dc7fe2ec5e64u};
  for (const std::uint64_t e : expected) EXPECT_EQ(g.next(), e);
}

TEST(Prng, UniformIsTheTop53BitsInUnitInterval) {
  Xoshiro256StarStar a(7u);
  Xoshiro256StarStar b(7u);
  constexpr int kDraws = 100000;
  double sum = 0.0;
  for (int i = 0; i < kDraws; ++i) {
    const double u = a.uniform01();
    ASSERT_EQ(u, static_cast<double>(b.next() >> 11) * std::ldexp(1.0, -53));
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
  }
  // Mean of n uniforms: sd = 1/sqrt(12 n) = 9.1e-4; 5 sd is a 1-in-10^6 fluke.
  const double kMeanTol = 5.0 / std::sqrt(12.0 * kDraws);
  EXPECT_NEAR(sum / kDraws, 0.5, kMeanTol);
}

TEST(Prng, SequenceIsDeterminedBySeed) {
  Xoshiro256StarStar a(99u);
  Xoshiro256StarStar b(99u);
  Xoshiro256StarStar c(100u);
  int differing = 0;
  for (int i = 0; i < 1000; ++i) {
    const std::uint64_t x = a.next();
    ASSERT_EQ(x, b.next());
    if (x != c.next()) ++differing;
  }
  EXPECT_EQ(differing, 1000);
}

// ---------------------------------------------------------------------------
// Exp map and constant rate
// ---------------------------------------------------------------------------

// exp_rotation_vector against (cos(t/2), sin(t/2) n) from libm: both sides are
// within a few ulps; the angle argument's own rounding grows with |phi|, so
// the tolerance is a few ulps of the angle.
double exp_tolerance(double theta) {
  return 8.0 * kEps * (1.0 + theta);
}

Quatd cmath_exp(const Vec3d& phi) {
  const double theta = std::sqrt(phi.x * phi.x + phi.y * phi.y + phi.z * phi.z);
  if (theta == 0.0) return Quatd::identity();
  const double k = std::sin(0.5 * theta) / theta;
  return {std::cos(0.5 * theta), k * phi.x, k * phi.y, k * phi.z};
}

TEST(ExpMap, MatchesLibmClosedForm) {
  Xoshiro256StarStar rng(1u);
  for (int i = 0; i < 2000; ++i) {
    const double theta = i < 1000 ? rng.uniform(0.0, 1e-3) : rng.uniform(0.0, 2000.0);
    const Vec3d phi = theta * sora::sim::random_unit_vector(rng);
    const Quatd got = sora::sim::exp_rotation_vector(phi);
    const Quatd want = cmath_exp(phi);
    const double tol = exp_tolerance(theta);
    EXPECT_NEAR(got.w, want.w, tol) << theta;
    EXPECT_NEAR(got.x, want.x, tol) << theta;
    EXPECT_NEAR(got.y, want.y, tol) << theta;
    EXPECT_NEAR(got.z, want.z, tol) << theta;
  }
  EXPECT_EQ(sora::sim::exp_rotation_vector({0.0, 0.0, 0.0}), Quatd::identity());
}

TEST(ConstantRate, AttitudeIsTheClosedForm) {
  const ConstantRate spin{{1.0, -2.0, 3.0}};  // |omega| = 3.74 rad/s
  for (const double tau : {0.0, 1e-3, 0.7, 12.5, 500.0}) {
    const Quatd want = cmath_exp(tau * spin.rate_rad_s);
    const double theta = tau * std::sqrt(14.0);
    EXPECT_LE(angle(spin.attitude_at(tau), want), exp_tolerance(theta)) << tau;
    EXPECT_EQ(spin.rate_at(tau), spin.rate_rad_s);
  }
}

TEST(ConstantRate, TruthMatchesFineIntegrationOfItsRate) {
  const ConstantRate spin{{0.3, 17.0, -8.0}};
  const double t1 = 2.0;
  const Quatd integrated =
      rk4([&](double t) { return spin.rate_at(t); }, Quatd::identity(), 0.0, t1, rk4_steps(t1));
  EXPECT_LE(angle(spin.attitude_at(t1), integrated), kTruthVsRk4TolRad);
}

// ---------------------------------------------------------------------------
// Coning
// ---------------------------------------------------------------------------

struct ConeCase {
  double half_angle_deg;
  double frequency_hz;
};
constexpr ConeCase kCones[] = {{0.5, 50.0}, {5.0, 5.0}, {15.0, 10.0}, {60.0, 1.0}, {30.0, -2.0}};

Coning make_cone(const ConeCase& c, const Quatd& mounting = Quatd::identity()) {
  Coning cone;
  cone.half_angle_rad = c.half_angle_deg * kDeg;
  cone.coning_rate_rad_s = 2.0 * kPi * c.frequency_hz;
  cone.mounting = mounting;
  return cone;
}

// The header's formulas evaluated with libm: a few ulps of |omega| apart.
constexpr double kConeFormulaTol = 1e-13;

TEST(Coning, RateAndAttitudeAreTheClassicalFormulas) {
  for (const ConeCase& c : kCones) {
    const Coning cone = make_cone(c);
    const double a = cone.half_angle_rad;
    const double w = cone.coning_rate_rad_s;
    for (const double t : {0.0, 0.013, 0.25, 3.7}) {
      const Vec3d rate = cone.rate_at(t);
      const double scale = std::abs(w);
      EXPECT_NEAR(rate.x, -2.0 * w * std::sin(a / 2) * std::sin(a / 2), kConeFormulaTol * scale);
      EXPECT_NEAR(rate.y, -w * std::sin(a) * std::sin(w * t), kConeFormulaTol * scale);
      EXPECT_NEAR(rate.z, w * std::sin(a) * std::cos(w * t), kConeFormulaTol * scale);
      const Quatd q = cone.cone_attitude(t);
      EXPECT_NEAR(q.w, std::cos(a / 2), kConeFormulaTol);
      EXPECT_EQ(q.x, 0.0);
      EXPECT_NEAR(q.y, std::sin(a / 2) * std::cos(w * t), kConeFormulaTol);
      EXPECT_NEAR(q.z, std::sin(a / 2) * std::sin(w * t), kConeFormulaTol);
      // The body x axis traces the cone of half-angle alpha about reference x.
      const Vec3d x_ref = sora::rotate(q, Vec3d{1.0, 0.0, 0.0});
      EXPECT_NEAR(x_ref.x, std::cos(a), kConeFormulaTol);
      EXPECT_NEAR(x_ref.y, std::sin(a) * std::sin(w * t), kConeFormulaTol);
      EXPECT_NEAR(x_ref.z, -std::sin(a) * std::cos(w * t), kConeFormulaTol);
    }
    EXPECT_LE(angle(cone.attitude_at(0.0), Quatd::identity()), 4 * kEps);
  }
}

TEST(Coning, AttitudeMatchesFineIntegrationOfItsRate) {
  Xoshiro256StarStar rng(5u);
  const double t1 = kSanitized ? 0.5 : 2.0;
  for (const ConeCase& c : kCones) {
    for (const bool mounted : {false, true}) {
      const Coning cone =
          make_cone(c, mounted ? sora::sim::random_attitude(rng) : Quatd::identity());
      const Quatd integrated =
          rk4([&](double t) { return cone.rate_at(t); }, Quatd::identity(), 0.0, t1, rk4_steps(t1));
      EXPECT_LE(angle(cone.attitude_at(t1), integrated), kTruthVsRk4TolRad)
          << "alpha " << c.half_angle_deg << " deg, f " << c.frequency_hz << " Hz, mounted "
          << mounted;
    }
  }
}

TEST(Coning, FineIntegrationRejectsAWrongPairing) {
  // The check above is sensitive: flip the sign of the constant x rate (a
  // plausible slip) and the integrated attitude leaves the closed form.
  const Coning cone = make_cone({15.0, 10.0});
  const auto wrong_rate = [&](double t) {
    Vec3d w = cone.rate_at(t);
    w.x = -w.x;
    return w;
  };
  const double t1 = 0.2;
  const Quatd integrated = rk4(wrong_rate, Quatd::identity(), 0.0, t1, rk4_steps(t1));
  // 2 * 2.07 rad/s * 0.2 s of x rotation apart, give or take the cone: > 0.1 rad.
  EXPECT_GT(angle(cone.attitude_at(t1), integrated), 0.1);
}

// ---------------------------------------------------------------------------
// Magnus integration and smooth random motion
// ---------------------------------------------------------------------------

SmoothRandom test_motion(std::uint64_t seed) {
  Xoshiro256StarStar rng(seed);
  SmoothRandomLimits limits;
  limits.max_axis_rate_rad_s = 600.0 * kDeg;
  limits.min_frequency_hz = 0.05;
  limits.max_frequency_hz = 4.0;
  return SmoothRandom::draw(rng, limits);
}

TEST(SmoothRandom, DrawRespectsItsLimitsAndRateIsTheSum) {
  Xoshiro256StarStar rng(3u);
  SmoothRandomLimits limits;
  limits.max_axis_rate_rad_s = 5.0;
  limits.min_frequency_hz = 0.5;
  limits.max_frequency_hz = 2.0;
  for (int trial = 0; trial < 50; ++trial) {
    const SmoothRandom m = SmoothRandom::draw(rng, limits);
    for (const auto& axis : m.terms) {
      double total = 0.0;
      for (const auto& term : axis) {
        total += std::abs(term.amplitude_rad_s);
        EXPECT_GE(term.angular_frequency_rad_s, 2.0 * kPi * 0.5 * (1 - 1e-15));
        EXPECT_LE(term.angular_frequency_rad_s, 2.0 * kPi * 2.0 * (1 + 1e-15));
        EXPECT_GE(term.phase_rad, 0.0);
        EXPECT_LT(term.phase_rad, 2.0 * kPi);
        EXPECT_NE(term.amplitude_rad_s, 0.0);
      }
      EXPECT_GE(total, 0.5 * 5.0 * (1 - 1e-12));
      EXPECT_LE(total, 5.0 * (1 + 1e-12));
    }
    for (const double t : {0.0, 0.37, 11.0}) {
      const Vec3d rate = m.rate_at(t);
      for (int i = 0; i < 3; ++i) {
        double sum = 0.0;
        for (const auto& term : m.terms[i]) {
          sum += term.amplitude_rad_s * std::sin(term.angular_frequency_rad_s * t + term.phase_rad);
        }
        EXPECT_NEAR(rate[i], sum, 1e-14 * 5.0);  // a few ulps of the 5 rad/s bound
      }
    }
  }
}

TEST(Magnus4, IsExactForAConstantRate) {
  const ConstantRate spin{{2.0, -1.0, 0.5}};
  const Quatd q = sora::sim::integrate_magnus4([&](double t) { return spin.rate_at(t); },
                                               Quatd::identity(), 0.0, 3.0, 300);
  // 300 exp-map steps of roundoff-level error each.
  EXPECT_LE(angle(q, spin.attitude_at(3.0)), 1e-13);
}

TEST(Magnus4, IsFourthOrder) {
  // Error against RK4 at step h and h/2 over 1 s of a fast, large motion;
  // an order-p method's error ratio is 2^p = 16 (a sign slip in the
  // commutator term drops the order to 2: ratio 4).
  Xoshiro256StarStar rng(17u);
  SmoothRandomLimits limits;
  limits.max_axis_rate_rad_s = 20.0;
  limits.min_frequency_hz = 2.0;
  limits.max_frequency_hz = 5.0;
  const SmoothRandom m = SmoothRandom::draw(rng, limits);
  const auto rate = [&](double t) { return m.rate_at(t); };
  const double t1 = 1.0;
  const Quatd truth = rk4(rate, Quatd::identity(), 0.0, t1, rk4_steps(t1));
  const double e1 =
      angle(sora::sim::integrate_magnus4(rate, Quatd::identity(), 0.0, t1, 50), truth);
  const double e2 =
      angle(sora::sim::integrate_magnus4(rate, Quatd::identity(), 0.0, t1, 100), truth);
  ASSERT_GT(e2, 1e-11) << "errors too small to measure the order";
  EXPECT_GT(e1 / e2, 12.0) << e1 << " " << e2;
  EXPECT_LT(e1 / e2, 20.0) << e1 << " " << e2;
}

TEST(Magnus4, SmoothRandomTruthMatchesRk4AtTheStreamsStep) {
  // MotionStream's default: 4 Magnus steps per 1 ms sample.
  const SmoothRandom m = test_motion(23u);
  const auto rate = [&](double t) { return m.rate_at(t); };
  const double t1 = kSanitized ? 1.0 : 5.0;
  const int steps = static_cast<int>(t1 / 1e-3) * MotionStream::default_truth_substeps;
  const Quatd magnus = sora::sim::integrate_magnus4(rate, Quatd::identity(), 0.0, t1, steps);
  const Quatd truth = rk4(rate, Quatd::identity(), 0.0, t1, rk4_steps(t1));
  EXPECT_LE(angle(magnus, truth), kTruthVsRk4TolRad);
}

// ---------------------------------------------------------------------------
// MotionStream
// ---------------------------------------------------------------------------

// A short scenario with every kind and boundaries off the sample grid.
Scenario short_scenario() {
  Xoshiro256StarStar rng(31u);
  Scenario s(sora::sim::random_attitude(rng));
  Coning cone = make_cone({15.0, 10.0}, sora::sim::random_attitude(rng));
  EXPECT_EQ(s.add(Segment::spin({10.0, -20.0, 5.0}, 0.2503)), sora::Status::ok);
  EXPECT_EQ(s.add(Segment::cone(cone, 0.3007)), sora::Status::ok);
  EXPECT_EQ(s.add(Segment::smooth(test_motion(37u), 0.4011)), sora::Status::ok);
  EXPECT_EQ(s.add(Segment::rest_for(0.0502)), sora::Status::ok);
  EXPECT_EQ(s.add(Segment::spin({0.0, 0.0, -30.0}, 0.1234)), sora::Status::ok);
  return s;
}

// The scenario's rate at absolute time t, with segments half-open [S, E).
Vec3d scenario_rate(const Scenario& s, double t) {
  double start = 0.0;
  for (int i = 0; i < s.size(); ++i) {
    const double end = start + s.segment(i).duration_s;
    if (t < end) return s.segment(i).rate_at(t - start);
    start = end;
  }
  return {};
}

// RK4 over [a, b] inside one segment (or the rest after the last one): the
// segment is chosen by the midpoint, so the endpoints use its own rate (the
// rate jumps at boundaries).
Quatd rk4_piece(const Scenario& s, const Quatd& q, double a, double b, int steps) {
  const double mid = 0.5 * (a + b);
  double start = 0.0;
  for (int i = 0; i < s.size(); ++i) {
    const Segment& seg = s.segment(i);
    const double end = start + seg.duration_s;
    if (mid < end) {
      return rk4([&seg, start](double t) { return seg.rate_at(t - start); }, q, a, b, steps);
    }
    start = end;
  }
  return q;  // at rest
}

TEST(MotionStream, TruthMatchesPiecewiseFineIntegration) {
  const Scenario s = short_scenario();
  const double dt = 1e-3;
  MotionStream stream(s, dt);
  // RK4 over each interval [t_k, t_k+1], split at segment boundaries (the rate
  // jumps there), continuing from RK4's own attitude.
  double boundaries[Scenario::max_segments] = {};
  double acc = 0.0;
  for (int i = 0; i < s.size(); ++i) boundaries[i] = acc += s.segment(i).duration_s;
  Quatd q = s.initial_attitude();
  double worst = 0.0;
  const int samples = static_cast<int>(s.duration_s() / dt) + 20;  // into the rest after
  for (int k = 0; k < samples; ++k) {
    const MotionStep step = stream.next();
    double a = k * dt;
    const double b = (k + 1) * dt;
    for (int i = 0; i < s.size(); ++i) {
      if (boundaries[i] > a && boundaries[i] < b) {
        q = rk4_piece(s, q, a, boundaries[i], 100);
        a = boundaries[i];
      }
    }
    q = rk4_piece(s, q, a, b, 100);
    worst = std::fmax(worst, angle(step.attitude_end, q));
  }
  EXPECT_LE(worst, kTruthVsRk4TolRad);
}

TEST(MotionStream, SamplesAreAtKDtAndHeldForward) {
  const Scenario s = short_scenario();
  const double dt = 1e-3;
  MotionStream stream(s, dt);
  EXPECT_EQ(stream.initial_attitude(), s.initial_attitude());
  for (std::uint64_t k = 0; k < 1200; ++k) {
    const MotionStep step = stream.next();
    ASSERT_EQ(step.index, k);
    ASSERT_EQ(step.t_s, static_cast<double>(k) * dt);
    ASSERT_EQ(step.rate_rad_s, scenario_rate(s, step.t_s)) << "k = " << k;
  }
}

TEST(MotionStream, SampleOnABoundaryBelongsToTheLaterSegment) {
  Scenario s;
  ASSERT_EQ(s.add(Segment::spin({1.0, 0.0, 0.0}, 1.0)), sora::Status::ok);
  ASSERT_EQ(s.add(Segment::spin({0.0, 2.0, 0.0}, 1.0)), sora::Status::ok);
  MotionStream stream(s, 0.25);  // exact in binary: t_4 = 1.0 is the boundary
  Quatd q_boundary{};
  for (int k = 0; k < 8; ++k) {
    const MotionStep step = stream.next();
    EXPECT_EQ(step.rate_rad_s, (k < 4 ? Vec3d{1.0, 0.0, 0.0} : Vec3d{0.0, 2.0, 0.0})) << k;
    if (k == 3) q_boundary = step.attitude_end;
  }
  // Truth at the boundary is exp of 1 rad about x.
  EXPECT_LE(angle(q_boundary, cmath_exp({1.0, 0.0, 0.0})), 4 * kEps);
}

TEST(MotionStream, IsAtRestAfterTheLastSegment) {
  Scenario s;
  ASSERT_EQ(s.add(Segment::spin({0.0, 0.0, 3.0}, 0.01)), sora::Status::ok);
  MotionStream stream(s, 1e-3);
  Quatd end{};
  for (int k = 0; k < 10; ++k) end = stream.next().attitude_end;
  for (int k = 0; k < 10; ++k) {
    const MotionStep step = stream.next();
    EXPECT_EQ(step.rate_rad_s, Vec3d{});
    EXPECT_EQ(step.attitude_end, end);
  }
  EXPECT_LE(angle(end, cmath_exp({0.0, 0.0, 0.03})), 4 * kEps);
}

TEST(Scenario, RejectsBadDurationsAndOverflow) {
  Scenario s;
  EXPECT_EQ(s.add(Segment::rest_for(0.0)), sora::Status::invalid_argument);
  EXPECT_EQ(s.add(Segment::rest_for(-1.0)), sora::Status::invalid_argument);
  EXPECT_EQ(s.add(Segment::rest_for(std::numeric_limits<double>::infinity())),
            sora::Status::invalid_argument);
  for (int i = 0; i < Scenario::max_segments; ++i) {
    ASSERT_EQ(s.add(Segment::rest_for(1.0)), sora::Status::ok);
  }
  EXPECT_EQ(s.add(Segment::rest_for(1.0)), sora::Status::out_of_range);
  EXPECT_EQ(s.size(), Scenario::max_segments);
  EXPECT_EQ(s.duration_s(), 16.0);
}

// ---------------------------------------------------------------------------
// The varied scenario
// ---------------------------------------------------------------------------

TEST(VariedScenario, HasTheDocumentedShape) {
  Scenario s;
  ASSERT_EQ(sora::sim::make_varied_scenario(1u, s), sora::Status::ok);
  EXPECT_EQ(s.size(), 13);
  EXPECT_NEAR(s.duration_s(), sora::sim::varied_scenario_duration_s, 1e-9);
  int kinds[4] = {};
  double max_spin_dps = 0.0;
  double max_axis_dps = 0.0;
  for (int i = 0; i < s.size(); ++i) {
    const Segment& seg = s.segment(i);
    ++kinds[static_cast<int>(seg.kind)];
    if (seg.kind == SegmentKind::constant_rate) {
      const Vec3d w = seg.constant.rate_rad_s;
      max_spin_dps = std::fmax(max_spin_dps, std::sqrt(sora::squared_norm(w)) / kDeg);
      for (int a = 0; a < 3; ++a) max_axis_dps = std::fmax(max_axis_dps, std::abs(w[a]) / kDeg);
    }
  }
  EXPECT_EQ(kinds[static_cast<int>(SegmentKind::constant_rate)], 5);
  EXPECT_EQ(kinds[static_cast<int>(SegmentKind::coning)], 4);
  EXPECT_EQ(kinds[static_cast<int>(SegmentKind::smooth_random)], 4);
  EXPECT_NEAR(max_spin_dps, 2000.0, 1e-9);
  EXPECT_LE(max_axis_dps, 1990.0 + 1e-9);  // below the 1998 deg/s clip level
}

TEST(VariedScenario, IsDeterminedBySeed) {
  Scenario a;
  Scenario b;
  Scenario c;
  ASSERT_EQ(sora::sim::make_varied_scenario(77u, a), sora::Status::ok);
  ASSERT_EQ(sora::sim::make_varied_scenario(77u, b), sora::Status::ok);
  ASSERT_EQ(sora::sim::make_varied_scenario(78u, c), sora::Status::ok);
  MotionStream sa(a, 1e-3);
  MotionStream sb(b, 1e-3);
  MotionStream sc(c, 1e-3);
  EXPECT_EQ(sa.initial_attitude(), sb.initial_attitude());
  EXPECT_NE(sa.initial_attitude(), sc.initial_attitude());
  // Bit-identical over the first 40 s + 60 s + 30 s (spin, cone, smooth).
  int differing = 0;
  for (int k = 0; k < 130000; k += 1) {
    const MotionStep x = sa.next();
    const MotionStep y = sb.next();
    const MotionStep z = sc.next();
    ASSERT_EQ(x.rate_rad_s, y.rate_rad_s) << k;
    ASSERT_EQ(x.attitude_end, y.attitude_end) << k;
    if (x.rate_rad_s != z.rate_rad_s) ++differing;
  }
  EXPECT_EQ(differing, 130000);
}

TEST(VariedScenario, TruthIsConvergedAtTheDefaultSubsteps) {
  // The truth's own integration error, measured: the same stream with 4x the
  // Magnus steps (error 256x smaller for a 4th-order method) is the yardstick.
  // Analytic segments are exact either way; the smooth ones carry the error.
  Scenario s;
  ASSERT_EQ(sora::sim::make_varied_scenario(0x50A420240001u, s), sora::Status::ok);
  MotionStream coarse(s, 1e-3);
  MotionStream fine(s, 1e-3, 4 * MotionStream::default_truth_substeps);
  // Full run in the plain build; the sanitized one stops after the first
  // smooth segment (t = 220 s).
  const int samples = kSanitized ? 220000 : 1000000;
  double worst = 0.0;
  for (int k = 0; k < samples; ++k) {
    worst = std::fmax(worst, angle(coarse.next().attitude_end, fine.next().attitude_end));
  }
  // Measured 1.3e-11 rad (plain, full run; 1.5e-11 against 32 steps): the
  // Magnus truncation, as the step-count ratios show (MotionStream's doc).
  // Bound with 4x headroom: still 10^8 below the quantisation floor the
  // truth is compared with.
  constexpr double kTruthConvergenceTolRad = 5e-11;
  EXPECT_LE(worst, kTruthConvergenceTolRad);
}

}  // namespace
