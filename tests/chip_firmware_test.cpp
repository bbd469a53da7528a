// SPDX-License-Identifier: MIT
// The whole firmware path on the host (sora/sim/chip/firmware_run.hpp): the
// same function the target image runs (target/tests/firmware_path.cpp),
// checked here for what it must do, independently of the stored bits: every
// chip sample integrated or counted as lost, and an attitude that follows
// the scenario's exact truth.
#include <cstdint>

#include <gtest/gtest.h>

#include "firmware_cases.hpp"
#include "sora/fixed/integrator_fixed.hpp"
#include "sora/fixed/q.hpp"
#include "sora/rotation.hpp"
#include "sora/sim/chip/firmware_run.hpp"
#include "sora/sim/motion.hpp"
#include "sora/sim/quantize.hpp"

namespace sora::sim::chip {
namespace {

// Truth at the end of the n-th sample interval of the scenario (1 kHz).
Quatd truth_after(const Scenario& scenario, std::uint32_t n) {
  MotionStream stream(scenario, 1e-3);
  MotionStep step{};
  for (std::uint32_t k = 0; k < n; ++k) step = stream.next();
  return step.attitude_end;
}

TEST(FirmwarePath, DrainingTheFifoOftenIntegratesEverySampleAndFollowsTheTruth) {
  const sora_target::FirmwareCase& c = sora_target::firmware_cases[0];
  const FirmwareRunResult r = sora_target::run_firmware_case(c);
  ASSERT_EQ(r.status, Status::ok) << r.step;
  EXPECT_EQ(r.counters.integrated, c.samples);
  EXPECT_EQ(r.counters.lost, 0u);
  EXPECT_EQ(r.counters.skipped, 0u);
  EXPECT_EQ(r.chip_samples, c.samples);
  EXPECT_EQ(r.chip_dropped, 0u);
  EXPECT_EQ(r.polls, c.samples * 1000u / c.poll_period_us) << "4 packets per 4 ms poll";
  Scenario scenario;
  ASSERT_EQ(make_varied_scenario(c.seed, scenario), Status::ok);
  // The final words as an attitude (the 8-bit residual is not in q_raw: it
  // is below 2^-30, far under the tolerance).
  const Quatd q{static_cast<double>(Q2_30::from_raw(r.q_raw[0])),
                static_cast<double>(Q2_30::from_raw(r.q_raw[1])),
                static_cast<double>(Q2_30::from_raw(r.q_raw[2])),
                static_cast<double>(Q2_30::from_raw(r.q_raw[3]))};
  // 3 s of the varied scenario at 1 kHz, 16.4 LSB/dps: holding each rate
  // sample over its interval plus quantisation costs 1.34e-3 rad here (the
  // direct path of the next test, bit-identical, ends there too). 5e-3 rad
  // leaves room for that; the next test is the exact check that no sample
  // was lost, repeated or re-timed.
  constexpr double kTolRad = 5e-3;
  EXPECT_LT(angle_between(q, truth_after(scenario, c.samples)), kTolRad);
}

TEST(FirmwarePath, EqualsTheSameSamplesQuantisedAndIntegratedDirectly) {
  // Without chip, bus, driver or pipeline: the scenario's samples rounded to
  // counts at 16.4 LSB/(deg/s) (sora::sim::GyroQuantizer, the same rounding
  // the chip's datasheet-level model must apply) into update_raw with
  // k = rad/s per LSB * 1 ms. Bit-identical words mean the firmware path
  // neither dropped, repeated, reordered nor re-timed a single sample.
  const sora_target::FirmwareCase& c = sora_target::firmware_cases[0];
  const FirmwareRunResult r = sora_target::run_firmware_case(c);
  ASSERT_EQ(r.status, Status::ok) << r.step;
  Scenario scenario;
  ASSERT_EQ(make_varied_scenario(c.seed, scenario), Status::ok);
  MotionStream stream(scenario, 1e-3);
  const GyroQuantizer gyro(16.4);
  SoraIntegratorFixed direct;
  direct.reset_to(scenario.initial_attitude());
  const double k = (0.017453292519943295769 / 16.4) * 1e6 * 1e-9;
  ASSERT_EQ(direct.set_raw_scale(SoraIntegratorFixed::make_raw_scale(k)), Status::ok);
  for (std::uint32_t n = 0; n < c.samples; ++n) {
    RawCounts counts{};
    ASSERT_EQ(gyro.quantize(stream.next().rate_rad_s, counts), Status::ok);
    ASSERT_EQ(direct.update_raw({counts[0], counts[1], counts[2]}), Status::ok);
  }
  const Quat<Q2_30>& q = direct.orientation();
  EXPECT_EQ(r.q_raw[0], q.w.raw());
  EXPECT_EQ(r.q_raw[1], q.x.raw());
  EXPECT_EQ(r.q_raw[2], q.y.raw());
  EXPECT_EQ(r.q_raw[3], q.z.raw());
}

TEST(FirmwarePath, AnOverflowingFifoLosesSamplesButCountsEveryOne) {
  const sora_target::FirmwareCase& c = sora_target::firmware_cases[1];
  const FirmwareRunResult r = sora_target::run_firmware_case(c);
  ASSERT_EQ(r.status, Status::ok) << r.step;
  EXPECT_GT(r.counters.lost, 0u) << "a 300 ms poll overflows the 256-packet FIFO at 1 kHz";
  EXPECT_EQ(r.counters.lost, r.chip_dropped) << "the driver reports exactly what the chip dropped";
  EXPECT_EQ(r.counters.integrated + r.counters.lost + r.counters.skipped, c.samples);
  EXPECT_EQ(r.chip_samples, c.samples);
}

TEST(FirmwarePath, IsDeterministic) {
  for (const sora_target::FirmwareCase& c : sora_target::firmware_cases) {
    const FirmwareRunResult a = sora_target::run_firmware_case(c);
    const FirmwareRunResult b = sora_target::run_firmware_case(c);
    for (int k = 0; k < 4; ++k) EXPECT_EQ(a.q_raw[k], b.q_raw[k]) << c.name;
    EXPECT_EQ(a.bus_transactions, b.bus_transactions) << c.name;
  }
}

}  // namespace
}  // namespace sora::sim::chip
