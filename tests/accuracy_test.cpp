// SPDX-License-Identifier: MIT
// Contracts of the accuracy harness (sora/sim/accuracy.hpp) and the
// project's accuracy claim measured with it.
#include <cmath>
#include <cstdint>
#include <limits>

#include <gtest/gtest.h>

#include "sora/integrator.hpp"
#include "sora/rotation.hpp"
#include "sora/sim/accuracy.hpp"
#include "sora/sim/motion.hpp"
#include "sora/sim/reference.hpp"

namespace {

using sora::Quat;
using sora::Status;
using sora::Vec3;
using sora::sim::AccuracyReport;
using sora::sim::CandidateResult;
using sora::sim::ConstantRateCheck;
using sora::sim::MotionStream;
using sora::sim::Quatd;
using sora::sim::RawCounts;
using sora::sim::ReferenceIntegrator;
using sora::sim::SampleFormat;
using sora::sim::Scenario;
using sora::sim::Segment;
using sora::sim::Vec3d;

const double kPi = std::acos(-1.0);  // independent of sora::Constants

#ifdef SORA_SANITIZED_BUILD
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif

// A candidate around the reference algorithm itself, with an optional scale
// error on every rate: the harness's own yardstick.
auto reference_candidate(const char* name, double scale = 1.0) {
  return sora::sim::make_candidate(
      name, 0.0,
      [scale](const Quatd& q0, const SampleFormat& format) {
        struct State {
          ReferenceIntegrator integrator;
          SampleFormat format;
          double scale;
        };
        return State{ReferenceIntegrator(q0), format, scale};
      },
      [](auto& s, const RawCounts& c) {
        return s.integrator.update(s.scale * s.format.gyro.template rate_rad_s<double>(c),
                                   s.format.dt_s);
      },
      [](const auto& s) { return s.integrator.orientation(); });
}

// ---------------------------------------------------------------------------
// Statistics and the reference
// ---------------------------------------------------------------------------

TEST(ErrorStats, TracksFinalMaxAndRms) {
  sora::sim::ErrorStats s;
  EXPECT_EQ(s.rms_rad(), 0.0);
  for (const double e : {3.0, 4.0, 1.0, 0.0}) s.add(e);
  EXPECT_EQ(s.count, 4u);
  EXPECT_EQ(s.final_rad, 0.0);
  EXPECT_EQ(s.max_rad, 4.0);
  EXPECT_DOUBLE_EQ(s.rms_rad(), std::sqrt((9.0 + 16.0 + 1.0) / 4.0));
  s.add(std::numeric_limits<double>::quiet_NaN());
  EXPECT_TRUE(std::isnan(s.max_rad)) << "a NaN error must not hide behind an earlier max";
}

TEST(ReferenceIntegrator, RejectsNonFiniteInputAndKeepsItsAttitude) {
  ReferenceIntegrator r(Quatd{0.0, 0.0, 2.0, 0.0});
  EXPECT_EQ(r.orientation(), (Quatd{0.0, 0.0, 1.0, 0.0}));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(r.update({nan, 0.0, 0.0}, 1e-3), Status::invalid_argument);
  EXPECT_EQ(r.update({1.0, 0.0, 0.0}, 0.0), Status::invalid_argument);
  EXPECT_EQ(r.update({1.0, 0.0, 0.0}, -1e-3), Status::invalid_argument);
  EXPECT_EQ(r.apply_rotation_vector({0.0, nan, 0.0}), Status::invalid_argument);
  EXPECT_EQ(r.orientation(), (Quatd{0.0, 0.0, 1.0, 0.0}));
}

// ---------------------------------------------------------------------------
// The harness
// ---------------------------------------------------------------------------

TEST(Harness, APerfectCandidateHasNoError) {
  Scenario s;
  ASSERT_EQ(sora::sim::make_varied_scenario(3u, s), Status::ok);
  MotionStream stream(s, 1e-3);
  auto same = reference_candidate("same");
  const auto report = sora::sim::run_accuracy(stream, 50000, SampleFormat{}, same);
  const CandidateResult& r = report.candidates[0];
  EXPECT_STREQ(r.name, "same");
  EXPECT_EQ(r.vs_reference.count, 50000u);
  // Bitwise-equal attitudes; angle_between normalises both first, which
  // leaves a few ulps even for identical inputs.
  constexpr double kIdenticalAngleFloorRad = 8 * std::numeric_limits<double>::epsilon();
  EXPECT_LE(r.vs_reference.max_rad, kIdenticalAngleFloorRad);
  EXPECT_EQ(r.vs_truth.max_rad, report.reference_vs_truth.max_rad);
  EXPECT_EQ(r.vs_truth.final_rad, report.reference_vs_truth.final_rad);
  EXPECT_EQ(r.failed_updates, 0u);
  EXPECT_TRUE(report.all_targets_met());
}

TEST(Harness, AScaleErrorShowsAsItsClosedFormAngle) {
  // About a fixed axis a rate scale error eps turns the integrator by eps
  // times the true angle: after n samples of the constant-rate check the
  // error is eps * n * |phi| exactly (to O(eps^2)), growing linearly, so
  // max = final and rms = final / sqrt(3) (the RMS of a ramp from 0).
  constexpr double kEpsilon = 1e-6;
  constexpr std::uint64_t kSamples = 100000;  // 100 turns
  const SampleFormat format{};
  const ConstantRateCheck check{};
  Scenario s;
  ASSERT_EQ(check.scenario(format, s), Status::ok);
  MotionStream stream(s, format.dt_s);
  auto scaled = reference_candidate("scaled", 1.0 + kEpsilon);
  const auto report = sora::sim::run_accuracy(stream, kSamples, format, scaled);
  const double turned = 100.0 * 2.0 * kPi;
  const double expected = kEpsilon * turned;  // 6.28e-4 rad
  // O(eps^2) and the RMS sum's discreteness (1/n) are both ~1e-6 relative.
  constexpr double kRelTol = 1e-5;
  const CandidateResult& r = report.candidates[0];
  EXPECT_NEAR(r.vs_reference.final_rad, expected, kRelTol * expected);
  EXPECT_NEAR(r.vs_truth.final_rad, expected, kRelTol * expected);
  EXPECT_NEAR(r.vs_reference.max_rad, expected, kRelTol * expected);
  EXPECT_NEAR(r.vs_reference.rms_rad(), expected / std::sqrt(3.0), 10 * kRelTol * expected);
  EXPECT_NEAR(report.rotation_angle_rad, turned, 1e-9 * turned);
}

TEST(Harness, CountsClippingAndPeaks) {
  Scenario s;
  const double dps = kPi / 180.0;
  ASSERT_EQ(s.add(Segment::spin({2100.0 * dps, 0.0, -100.0 * dps}, 1.0)), Status::ok);
  MotionStream stream(s, 1e-3);
  auto same = reference_candidate("same");
  const auto report = sora::sim::run_accuracy(stream, 200, SampleFormat{}, same);
  EXPECT_EQ(report.clipped_samples, 200u);
  EXPECT_EQ(report.invalid_samples, 0u);
  EXPECT_EQ(report.peak_abs_counts, 32767);
  EXPECT_NEAR(report.peak_rate_rad_s, std::hypot(2100.0, 100.0) * dps, 1e-12);
}

TEST(Harness, CountsFailedUpdatesAndMissesTheTarget) {
  Scenario s;
  ASSERT_EQ(s.add(Segment::spin({1.0, 0.0, 0.0}, 1.0)), Status::ok);
  MotionStream stream(s, 1e-3);
  auto broken = sora::sim::make_candidate(
      "broken", 1.0, [](const Quatd& q0, const SampleFormat&) { return q0; },
      [](Quatd&, const RawCounts&) { return Status::out_of_range; },
      [](const Quatd& q) { return q; });
  const auto report = sora::sim::run_accuracy(stream, 10, SampleFormat{}, broken);
  const CandidateResult& r = report.candidates[0];
  EXPECT_EQ(r.failed_updates, 10u);
  EXPECT_EQ(r.first_failure, Status::out_of_range);
  EXPECT_LT(r.vs_reference.final_rad, 1.0);  // 10 ms at 1 rad/s: 0.01 rad behind
  EXPECT_FALSE(r.meets_target()) << "failed updates must fail the target";
  EXPECT_FALSE(r.meets_target_vs_exact_truth());
  EXPECT_FALSE(report.all_targets_met());
}

TEST(Harness, TargetsApplyToFinalAndMax) {
  CandidateResult r;
  r.target_rad = 1e-4;
  r.vs_reference.add(2e-4);  // max over target...
  r.vs_reference.add(0.0);   // ...final within it
  EXPECT_FALSE(r.meets_target());
  r.target_rad = 0.0;  // no target
  EXPECT_TRUE(r.meets_target());
}

TEST(Harness, SoraCandidateFeedsTheIntegratorInItsOwnType) {
  const SampleFormat format{};
  sora::sim::SoraCandidate<float> candidate("float32", 1e-4);
  const Quatd q0{0.5, 0.5, -0.5, 0.5};
  candidate.start(q0, format);
  // By hand, as firmware would: the scale from make_raw_scale(k in double),
  // then update_raw with the same counts.
  sora::SoraIntegrator<float> by_hand(sora::quat_cast<float>(q0));
  ASSERT_EQ(by_hand.set_raw_scale(sora::SoraIntegrator<float>::make_raw_scale(
                format.gyro.rad_s_per_lsb() * format.dt_s)),
            Status::ok);
  for (std::int16_t c = -3000; c < 3000; c += 7) {
    const RawCounts counts{c, static_cast<std::int16_t>(c / 3), static_cast<std::int16_t>(-c)};
    ASSERT_EQ(candidate.update(counts), Status::ok);
    ASSERT_EQ(by_hand.update_raw(sora::Vec3<std::int16_t>{counts[0], counts[1], counts[2]}),
              Status::ok);
  }
  EXPECT_EQ(candidate.attitude(), sora::quat_cast<double>(by_hand.orientation()));
}

// ---------------------------------------------------------------------------
// The accuracy claim (10^6 samples at 1 kHz; shorter under sanitizers)
// ---------------------------------------------------------------------------

// Sanitized builds stop after 260 s of the varied scenario: past the first
// spin, the 50 Hz cone, the first smooth stretch and the 1990 deg/s spin.
constexpr std::uint64_t kVariedSamples = kSanitized ? 260000 : sora::sim::claim_samples;

// SoraIntegrator<double> against the independent reference: both are exact
// exp maps per sample, so only roundoff separates them; measured 1.5e-12 rad
// max over the full run. 1e-10 bounds ~1e-16 per step over 10^6 steps even
// if it all added up coherently.
constexpr double kFloat64VsReferenceTolRad = 1e-10;

// The reference against the exact closed form of the constant-rate check:
// measured 2.8e-12 rad after 10^6 samples; same reasoning, same bound.
constexpr double kReferenceVsExactTolRad = 1e-10;

class AccuracyClaim : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const SampleFormat format{};
    sora::sim::SoraCandidate<float> float32("float32", sora::sim::float32_target_rad);
    sora::sim::SoraCandidate<double> float64("float64", kFloat64VsReferenceTolRad);
    sora::sim::FixedCandidate q30("q2.30", sora::sim::fixed_q30_target_rad);

    Scenario varied;
    ASSERT_EQ(sora::sim::make_varied_scenario(0x50A420240001u, varied), Status::ok);
    MotionStream varied_stream(varied, format.dt_s);
    varied_ = sora::sim::run_accuracy(varied_stream, kVariedSamples, format, float32, float64, q30);

    const ConstantRateCheck check{};
    Scenario spin;
    ASSERT_EQ(check.scenario(format, spin), Status::ok);
    MotionStream spin_stream(spin, format.dt_s);
    constant_ = sora::sim::run_accuracy(spin_stream, check.samples, format, float32, float64, q30);
  }

  static const CandidateResult& float32(const AccuracyReport<3>& r) { return r.candidates[0]; }
  static const CandidateResult& float64(const AccuracyReport<3>& r) { return r.candidates[1]; }
  static const CandidateResult& q30(const AccuracyReport<3>& r) { return r.candidates[2]; }

  static AccuracyReport<3> varied_;
  static AccuracyReport<3> constant_;
};

AccuracyReport<3> AccuracyClaim::varied_;
AccuracyReport<3> AccuracyClaim::constant_;

TEST_F(AccuracyClaim, VariedRunDoesNotClip) {
  EXPECT_EQ(varied_.samples, kVariedSamples);
  EXPECT_EQ(varied_.clipped_samples, 0u);
  EXPECT_EQ(varied_.invalid_samples, 0u);
  EXPECT_EQ(varied_.peak_abs_counts, 32636);  // the 1990 deg/s spin: 1990 * 16.4
}

TEST_F(AccuracyClaim, Float64MatchesTheIndependentReference) {
  const CandidateResult& r = float64(varied_);
  EXPECT_EQ(r.failed_updates, 0u);
  EXPECT_LE(r.vs_reference.max_rad, kFloat64VsReferenceTolRad);
  EXPECT_TRUE(r.meets_target());
}

TEST_F(AccuracyClaim, ReferenceIsExactOnTheConstantRateCheck) {
  EXPECT_EQ(constant_.samples, 1000000u);
  EXPECT_EQ(constant_.clipped_samples, 0u);
  EXPECT_LE(constant_.reference_vs_truth.final_rad, kReferenceVsExactTolRad);
  // The stream's closed form is the start attitude after 1000 whole turns.
  Scenario spin;
  ASSERT_EQ(ConstantRateCheck{}.scenario(SampleFormat{}, spin), Status::ok);
  const Quatd after =
      spin.initial_attitude() * spin.segment(0).relative_attitude_at(spin.segment(0).duration_s);
  EXPECT_LE(sora::angle_between(after, spin.initial_attitude()), kReferenceVsExactTolRad);
  EXPECT_LE(float64(constant_).vs_truth.final_rad, kReferenceVsExactTolRad);
}

// float32 on the varied run: the target, 1e-4 rad final and max
// (measured: 3.8e-5 final, 4.4e-5 max with k split into hi + lo and the
// renormalisation inside the step; 6.2e-5 with it after the step; 2.0e-4
// with k rounded to one float; 2.8e-3 with the product-form step).
TEST_F(AccuracyClaim, Float32MeetsTheTargetOnTheVariedRun) {
  const CandidateResult& r = float32(varied_);
  EXPECT_EQ(r.failed_updates, 0u);
  EXPECT_LE(r.vs_reference.final_rad, sora::sim::float32_target_rad);
  EXPECT_LE(r.vs_reference.max_rad, sora::sim::float32_target_rad);
}

// After 1000 turns float32 is reported, not targeted. Its floor there: each
// phi = k * counts is rounded once (2^-24 relative), the same every sample of
// a constant rate, and the state's own rounding repeats with the motion (a
// spin revisits its attitudes every two turns). Both add up coherently:
// (2 * 2^-24) per radian turned bounds them (measured 1.0e-5 rad over 6283;
// 1.1e-4 before the renormalisation moved inside the step).
constexpr double kFloat32CoherentFloorPerRad = 2.0 * 0x1p-24;

TEST_F(AccuracyClaim, Float32StaysWithinItsCoherentRoundingFloorAfterAThousandTurns) {
  const CandidateResult& r = float32(constant_);
  EXPECT_EQ(r.failed_updates, 0u);
  EXPECT_LE(r.vs_truth.final_rad, kFloat32CoherentFloorPerRad * constant_.rotation_angle_rad);
}

// The fixed-point claims of the issue: Q2.30 within 1e-5 rad of the double
// reference at the end and throughout the varied run, and after 1000 turns
// of the constant-rate check (measured: 1.0e-6 max and 8.5e-7), and better
// than float32 on both.
TEST_F(AccuracyClaim, FixedMeetsItsTargetOnTheVariedRun) {
  const CandidateResult& r = q30(varied_);
  EXPECT_EQ(r.failed_updates, 0u);
  EXPECT_LE(r.vs_reference.final_rad, sora::sim::fixed_q30_target_rad);
  EXPECT_LE(r.vs_reference.max_rad, sora::sim::fixed_q30_target_rad);
  EXPECT_TRUE(r.meets_target());
  EXPECT_LT(r.vs_reference.max_rad, float32(varied_).vs_reference.max_rad);
}

TEST_F(AccuracyClaim, FixedMeetsItsTargetAfterAThousandTurns) {
  const CandidateResult& r = q30(constant_);
  EXPECT_EQ(r.failed_updates, 0u);
  EXPECT_LE(r.vs_truth.final_rad, sora::sim::fixed_q30_target_rad);
  EXPECT_LT(r.vs_truth.final_rad, float32(constant_).vs_truth.final_rad);
}

}  // namespace
