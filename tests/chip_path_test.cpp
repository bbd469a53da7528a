// SPDX-License-Identifier: MIT
// sora::sim_io's mocked-chip gyro path (sora/sim_io/chip_path.hpp): chip
// selection and bring-up errors, one sample per read at the chip's ODR, a
// replay of generated motion with exact truth through every chip, and the
// firmware path: the replay's lanes are GyroPipelines, bit for bit what a
// hand-built firmware stack computes.
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sim_io_test_util.hpp"
#include "sora/fixed/integrator_fixed.hpp"
#include "sora/integrator.hpp"
#include "sora/port/bus.hpp"
#include "sora/port/calibration.hpp"
#include "sora/port/drivers/icm42688.hpp"
#include "sora/port/pipeline.hpp"
#include "sora/sim/accuracy.hpp"
#include "sora/sim/chip/icm42688_model.hpp"
#include "sora/sim/chip/rate_input.hpp"
#include "sora/sim/chip/virtual_clock.hpp"
#include "sora/sim/motion.hpp"
#include "sora/sim/quantize.hpp"
#include "sora/sim_io/chip_path.hpp"
#include "sora/sim_io/motion_source.hpp"
#include "sora/sim_io/replay.hpp"

namespace sora::sim_io {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(ChipPath, ParsesChipNamesLeniently) {
  ChipKind k = ChipKind::icm42688;
  EXPECT_TRUE(parse_chip_kind("LSM6DSO", k));
  EXPECT_EQ(k, ChipKind::lsm6dso);
  EXPECT_TRUE(parse_chip_kind("icm-42688-p", k));
  EXPECT_EQ(k, ChipKind::icm42688);
  EXPECT_TRUE(parse_chip_kind("MPU-6050", k));
  EXPECT_EQ(k, ChipKind::mpu6050);
  EXPECT_FALSE(parse_chip_kind("bmi270", k));
  EXPECT_FALSE(parse_chip_kind("", k));
}

TEST(ChipPath, RejectsARangeOrRateTheChipDoesNotHaveAndSaysWhatItHas) {
  ChipPathConfig c;
  c.chip = ChipKind::l3gd20h;
  c.full_scale_dps = 1000.0;
  std::unique_ptr<ChipGyroPath> p;
  std::string why;
  EXPECT_EQ(make_chip_path(c, p, why), Status::invalid_argument);
  EXPECT_FALSE(p);
  EXPECT_NE(why.find("245"), std::string::npos) << why;
  c.full_scale_dps = 2000.0;
  c.odr_hz = 1000.0;
  EXPECT_EQ(make_chip_path(c, p, why), Status::invalid_argument);
  EXPECT_NE(why.find("800"), std::string::npos) << why;
  c.odr_hz = 801.0;  // within 1% of a rate it has
  EXPECT_EQ(make_chip_path(c, p, why), Status::ok) << why;
  EXPECT_EQ(p->odr_hz(), 800.0);
}

TEST(ChipPath, Mpu6050HasNoSpi) {
  ChipPathConfig c;
  c.chip = ChipKind::mpu6050;
  c.bus = BusKind::spi;
  std::unique_ptr<ChipGyroPath> p;
  std::string why;
  EXPECT_EQ(make_chip_path(c, p, why), Status::invalid_argument);
  c.bus = BusKind::i2c;
  EXPECT_EQ(make_chip_path(c, p, why), Status::ok) << why;
}

TEST(ChipPath, EachReadIsOneChipSampleOfTheHeldRate) {
  for (BusKind bus : {BusKind::spi, BusKind::i2c}) {
    for (bool fifo : {true, false}) {
      ChipPathConfig c;
      c.bus = bus;
      c.use_fifo = fifo;
      std::unique_ptr<ChipGyroPath> p;
      std::string why;
      ASSERT_EQ(make_chip_path(c, p, why), Status::ok) << why;
      for (int k = 0; k < 50; ++k) {
        TraceSample s;
        s.t_s = k * 1e-3;
        // 100 * k / 16.4 deg/s: k * 100 counts exactly at 16.4 LSB/(deg/s).
        s.rate_rad_s = {k * 100 / 16.4 * kPi / 180.0, -k * 7 / 16.4 * kPi / 180.0, 0.0};
        GyroReading r;
        ASSERT_EQ(p->read(s, r), Status::ok) << k;
        EXPECT_EQ(r.counts[0], k * 100);
        EXPECT_EQ(r.counts[1], -k * 7);
        EXPECT_EQ(r.counts[2], 0);
      }
      EXPECT_EQ(p->stats().samples_read, 50u);
      EXPECT_EQ(p->stats().samples_lost, 0u);
    }
  }
}

TEST(ChipPath, ClippedAndNonFiniteRatesAreReported) {
  ChipPathConfig c;
  std::unique_ptr<ChipGyroPath> p;
  std::string why;
  ASSERT_EQ(make_chip_path(c, p, why), Status::ok) << why;
  TraceSample s;
  s.rate_rad_s = {3000.0 * kPi / 180.0, 0.0, 0.0};
  GyroReading r;
  EXPECT_EQ(p->read(s, r), Status::data_loss) << "beyond +-2000 deg/s";
  EXPECT_GE(r.counts[0], 32767 - 1);
  s.rate_rad_s = {std::nan(""), 0.0, 0.0};
  EXPECT_EQ(p->read(s, r), Status::invalid_argument);
}

// Generated motion with exact truth through every chip at its rate nearest
// 1 kHz: the lanes' numerical error stays within the accuracy claims.
TEST(ChipPath, GeneratedMotionThroughEveryChipMeetsTheNumericalTargets) {
  sim::Scenario scenario;
  ASSERT_EQ(make_varied_scenario(7, scenario), Status::ok);
  for (ChipKind chip : {ChipKind::icm42688, ChipKind::lsm6dso, ChipKind::bmi088, ChipKind::mpu6500,
                        ChipKind::mpu6050, ChipKind::l3gd20h}) {
    SCOPED_TRACE(to_string(chip));
    ChipPathConfig c;
    c.chip = chip;
    c.bus = chip == ChipKind::mpu6050 ? BusKind::i2c : BusKind::spi;
    std::unique_ptr<ChipGyroPath> p;
    std::string why;
    ASSERT_EQ(make_chip_path(c, p, why), Status::ok) << why;
    const double dt_s = 1.0 / p->odr_hz();
    MotionSource source(scenario, dt_s, static_cast<std::uint64_t>(20.0 / dt_s), "varied 20 s");
    ReplayConfig config;
    config.start_from_truth = true;
    ReplayReport r;
    ASSERT_EQ(run_replay(source, *p, config, r), Status::ok) << r.error.to_string();
    EXPECT_TRUE(r.firmware_path);
    for (IntegratorKind k : {IntegratorKind::fixed, IntegratorKind::float32}) {
      // Every sample but the last (it has no interval) went through the
      // lane's pipeline, none skipped or lost.
      const PipelineCounts& counts = r.lane(k).pipeline;
      EXPECT_TRUE(r.lane(k).through_pipeline);
      EXPECT_EQ(counts.integrated, r.samples - 1);
      EXPECT_EQ(counts.integrated, r.steps);
      EXPECT_EQ(counts.skipped + counts.lost + counts.odr_dt_fallback, 0u);
    }
    EXPECT_LT(r.lane(IntegratorKind::fixed).vs_exact.max_rad(), sim::fixed_q30_target_rad);
    EXPECT_LT(r.lane(IntegratorKind::float32).vs_exact.max_rad(), sim::float32_target_rad);
  }
}

// --- the firmware path ------------------------------------------------------

// 3 s of the project's varied motion at 1 kHz, exact truth.
std::vector<TraceSample> varied_samples(double seconds) {
  sim::Scenario scenario;
  EXPECT_EQ(make_varied_scenario(11, scenario), Status::ok);
  MotionSource source(scenario, 1e-3, static_cast<std::uint64_t>(seconds * 1e3) + 1, "varied");
  std::vector<TraceSample> out;
  TraceSample s;
  while (source.next(s) == TraceRead::sample) out.push_back(s);
  return out;
}

// A bias that is no whole number of counts (the pipeline's BiasRemover
// carries the fraction; a bypass through double rates would not), with the
// chip's own bias, scale error and noise, so the counts are not a clean
// quantisation and the calibration has something to remove.
const Vec3d kBiasRadS{0.00338157, 0.00208505, -0.00400329};
sim::chip::Imperfections imperfect_chip() {
  sim::chip::Imperfections imp;
  imp.bias_rad_s = {0.00338157, 0.00208505, -0.00400329};
  imp.scale_error = {1e-3, -2e-3, 5e-4};
  imp.noise_rad_s = 0.002;
  imp.noise_seed = 42;
  return imp;
}

struct HandBuiltRun {
  Quatd attitude{};
  port::PipelineCounters counters{};
};

// The firmware stack of the README's "Use it in your firmware", built here
// by hand over the same chip model: ICM-42688-P model on a virtual clock,
// SpiRegisterBus, sora::port::Icm42688 (FIFO, +-2000 deg/s, 1 kHz),
// GyroPipeline with the bias as calibration. Sample k is the chip's input
// until its next tick; the pipeline is polled once per tick (at the virtual
// clock's time when timed); the last sample is not read (it has no interval).
template <typename Integrator>
HandBuiltRun hand_built(const std::vector<TraceSample>& samples, bool timed) {
  sim::chip::VirtualClock clock;
  sim::chip::HeldRate rate;
  sim::chip::Icm42688Model model(clock, rate);
  model.set_imperfections(imperfect_chip());
  port::SpiRegisterBus bus(model, port::spi_read_bit7);
  sim::chip::VirtualDelay delay(clock);
  port::Icm42688 driver(bus, delay);
  EXPECT_EQ(driver.probe().status, Status::ok);
  EXPECT_EQ(driver.reset(), Status::ok);
  EXPECT_EQ(driver.configure({}), Status::ok);
  Integrator integrator;
  integrator.reset_to(samples.front().truth);
  port::GyroPipeline<port::Icm42688, Integrator> pipeline(driver, integrator);
  port::GyroCalibration calibration;
  calibration.bias_rad_s = {static_cast<float>(kBiasRadS.x), static_cast<float>(kBiasRadS.y),
                            static_cast<float>(kBiasRadS.z)};
  EXPECT_EQ(pipeline.start(calibration), Status::ok);
  for (std::size_t k = 0; k + 1 < samples.size(); ++k) {
    rate.set(samples[k].rate_rad_s);
    clock.advance_to_ns(model.sensor().next_tick_ns());
    EXPECT_EQ(timed ? pipeline.poll(clock.now_ns()) : pipeline.poll(), Status::ok) << k;
  }
  return {integrator.template orientation_as<double>(), pipeline.counters()};
}

ReplayReport replay_firmware(const std::vector<TraceSample>& samples, PollMode poll,
                             bool as_bare_quantiser = false) {
  ChipPathConfig c;
  c.imperfections = imperfect_chip();
  std::unique_ptr<ChipGyroPath> p;
  std::string why;
  EXPECT_EQ(make_chip_path(c, p, why), Status::ok) << why;
  test::ListSource source(samples);
  ReplayConfig config;
  config.run = {{true, true, true}};
  config.start_from_truth = true;
  config.bias_rad_s = kBiasRadS;
  config.poll_mode = poll;
  ReplayReport r;
  const Status st = as_bare_quantiser ? run_replay(source, static_cast<GyroPath&>(*p), config, r)
                                      : run_replay(source, *p, config, r);
  EXPECT_EQ(st, Status::ok) << r.error.to_string();
  return r;
}

void expect_same_run(const LaneReport& lane, const HandBuiltRun& ref) {
  EXPECT_TRUE(lane.through_pipeline);
  EXPECT_EQ(lane.final_attitude, ref.attitude) << "bit for bit";
  EXPECT_EQ(lane.pipeline.integrated, ref.counters.integrated);
  EXPECT_EQ(lane.pipeline.skipped, ref.counters.skipped);
  EXPECT_EQ(lane.pipeline.lost, ref.counters.lost);
  EXPECT_EQ(lane.pipeline.clipped, ref.counters.clipped);
  EXPECT_EQ(lane.pipeline.odr_dt_fallback, ref.counters.odr_dt_fallback);
}

// With --bias, every lane of the chip path is the firmware's own run: the
// same attitude, bit for bit, and the same counters as GyroPipeline over the
// same chip model and trace, built by hand. (Before the firmware path, a
// bias switched the lanes to update(rate, dt) on double-derived rates: a
// different attitude, which the last check shows.)
TEST(FirmwarePath, WithBiasEachLaneIsAHandBuiltGyroPipelineBitForBit) {
  const std::vector<TraceSample> samples = varied_samples(3.0);
  for (PollMode poll : {PollMode::timed, PollMode::odr}) {
    SCOPED_TRACE(to_string(poll));
    const bool timed = poll == PollMode::timed;
    const ReplayReport r = replay_firmware(samples, poll);
    ASSERT_TRUE(r.firmware_path);
    EXPECT_EQ(r.poll_mode, poll);
    EXPECT_EQ(r.steps, samples.size() - 1);
    expect_same_run(r.lane(IntegratorKind::fixed), hand_built<SoraIntegratorFixed>(samples, timed));
    expect_same_run(r.lane(IntegratorKind::float32),
                    hand_built<SoraIntegrator<float>>(samples, timed));
    expect_same_run(r.lane(IntegratorKind::float64),
                    hand_built<SoraIntegrator<double>>(samples, timed));
    EXPECT_EQ(r.lane(IntegratorKind::float32).pipeline.integrated, samples.size() - 1);
  }
  // The bypass (the same chip's counts, bias removed from double rates)
  // would show: its float lane ends elsewhere.
  const ReplayReport bypass = replay_firmware(samples, PollMode::timed, true);
  EXPECT_FALSE(bypass.firmware_path);
  EXPECT_NE(bypass.lane(IntegratorKind::float32).final_attitude,
            hand_built<SoraIntegrator<float>>(samples, true).attitude);
}

// The pipelines' counters are the lanes' accounting: beyond the full scale
// every sample is integrated and counted clipped, and the replay's clipped
// count is the pipeline's.
TEST(FirmwarePath, ThePipelineCountsClippedSamples) {
  std::vector<TraceSample> samples;
  for (int k = 0; k < 100; ++k) {
    TraceSample s;
    s.t_s = k * 1e-3;
    // 2500 deg/s about x: beyond +-2000 deg/s from sample 40 on.
    s.rate_rad_s = {(k < 40 ? 1000.0 : 2500.0) * kPi / 180.0, 0.0, 0.0};
    samples.push_back(s);
  }
  ChipPathConfig c;
  std::unique_ptr<ChipGyroPath> p;
  std::string why;
  ASSERT_EQ(make_chip_path(c, p, why), Status::ok) << why;
  test::ListSource source(samples, false);
  ReplayConfig config;
  ReplayReport r;
  ASSERT_EQ(run_replay(source, *p, config, r), Status::ok) << r.error.to_string();
  for (IntegratorKind k : {IntegratorKind::fixed, IntegratorKind::float32}) {
    const PipelineCounts& counts = r.lane(k).pipeline;
    EXPECT_EQ(counts.integrated, 99u) << "samples 0..98; the last has no interval";
    EXPECT_EQ(counts.clipped, 59u) << "samples 40..98";
    EXPECT_EQ(counts.skipped + counts.lost + counts.odr_dt_fallback, 0u);
  }
  EXPECT_EQ(r.clipped_samples, 59u);
  EXPECT_TRUE(replay_failures(r).empty());
}

// The bare-quantiser path keeps its numbers: counts from GyroQuantizer,
// then (with a bias) update(rate, dt) with rate = counts * lsb - bias in
// double, converted to each lane's type; without a bias, update_raw with
// k = lsb * dt. The reference calls the integrators' API directly.
TEST(BareQuantiserPath, EqualsTheIntegratorApiFedDirectly) {
  using RateQ = Q<std::int32_t, 24>;
  const std::vector<TraceSample> samples = varied_samples(2.0);
  for (bool with_bias : {true, false}) {
    SCOPED_TRACE(with_bias ? "bias" : "no bias");
    const Vec3d bias = with_bias ? kBiasRadS : Vec3d{};
    const sim::GyroQuantizer q(sim::fs2000_sensitivity_lsb_per_dps);
    const double lsb = q.rad_s_per_lsb();
    SoraIntegratorFixed fixed;
    SoraIntegrator<float> f32;
    SoraIntegrator<double> f64;
    const Quatd q0 = samples.front().truth;
    fixed.reset_to(q0);
    f32.reset_to(q0);
    f64.reset_to(q0);
    const double dt0 = samples[1].t_s - samples[0].t_s;
    ASSERT_EQ(fixed.set_raw_scale(SoraIntegratorFixed::make_raw_scale(lsb * dt0)), Status::ok);
    ASSERT_EQ(f32.set_raw_scale(SoraIntegrator<float>::make_raw_scale(lsb * dt0)), Status::ok);
    ASSERT_EQ(f64.set_raw_scale(SoraIntegrator<double>::make_raw_scale(lsb * dt0)), Status::ok);
    for (std::size_t k = 0; k + 1 < samples.size(); ++k) {
      sim::RawCounts c{};
      ASSERT_EQ(q.quantize(samples[k].rate_rad_s, c), Status::ok);
      const double dt = samples[k + 1].t_s - samples[k].t_s;
      if (with_bias) {
        const Vec3d w = Vec3d{lsb * c[0], lsb * c[1], lsb * c[2]} - bias;
        ASSERT_EQ(fixed.update(Vec3<RateQ>{RateQ(w.x), RateQ(w.y), RateQ(w.z)},
                               FixedScale::from_double(dt)),
                  Status::ok);
        ASSERT_EQ(
            f32.update({static_cast<float>(w.x), static_cast<float>(w.y), static_cast<float>(w.z)},
                       static_cast<float>(dt)),
            Status::ok);
        ASSERT_EQ(f64.update(w, dt), Status::ok);
      } else {
        // The replay's raw path: dt within ReplayConfig::dt_tolerance of the first.
        ASSERT_LE(std::fabs(dt - dt0), 1e-6 * dt0);
        const Vec3<std::int16_t> raw{c[0], c[1], c[2]};
        ASSERT_EQ(fixed.update_raw(raw), Status::ok);
        ASSERT_EQ(f32.update_raw(raw), Status::ok);
        ASSERT_EQ(f64.update_raw(raw), Status::ok);
      }
    }
    QuantizerPath gyro;
    test::ListSource source(samples);
    ReplayConfig config;
    config.run = {{true, true, true}};
    config.start_from_truth = true;
    config.bias_rad_s = bias;
    ReplayReport r;
    ASSERT_EQ(run_replay(source, gyro, config, r), Status::ok) << r.error.to_string();
    EXPECT_FALSE(r.firmware_path);
    EXPECT_FALSE(r.lane(IntegratorKind::fixed).through_pipeline);
    EXPECT_EQ(r.lane(IntegratorKind::fixed).final_attitude, fixed.orientation_as<double>());
    EXPECT_EQ(r.lane(IntegratorKind::float32).final_attitude, f32.orientation_as<double>());
    EXPECT_EQ(r.lane(IntegratorKind::float64).final_attitude, f64.orientation_as<double>());
  }
}

}  // namespace
}  // namespace sora::sim_io
