// SPDX-License-Identifier: MIT
// A seeded random fault campaign over every mocked chip on both buses
// (host_sim/include/sora/sim/chip): the firmware's own bus, driver and
// GyroPipeline (into SoraIntegratorFixed) against a FaultInjector that fails
// and NACKs transactions, corrupts bytes, stalls data-ready and resets the
// chip mid-stream.
//
// The campaign alternates windows: a fault window (a random mix of faults
// armed at random transactions of the next few hundred) then a clean window
// (no faults). Checked:
//   * at every poll, every sample is accounted for:
//       generated = integrated + skipped + lost + held - phantom
//     generated: samples the chip's sensor produced; integrated, skipped:
//     the pipeline's counters; lost: what the chip dropped (FIFO overflow,
//     reset); held: what it still holds. phantom >= 0 are words the pipeline
//     counted that the chip never produced: only a corrupted byte (e.g. a
//     FIFO count) or a reset between a status read and the data burst can
//     make one, so phantom is checked unchanged across every window with
//     neither, and never negative (no sample read out of the chip
//     disappears);
//   * every status returned is one the call documents, and the campaign acts
//     on each (a bus error is retried, failed_precondition brings the chip
//     up again); the counts per status are printed;
//   * the driver recovers: every clean window ends with new samples
//     integrated and the attitude unit. The campaign's firmware has a
//     watchdog (configured, polls say ok, nothing arrives for 100 ms: bring
//     the chip up again); it may fire only in windows with corrupted bytes
//     (a write the chip took wrongly and the driver does not read back), a
//     reset must be seen by the driver itself. Its count is printed.
// Counts per chip and bus are printed (docs/robustness.md quotes them).
#include <cmath>
#include <cstdint>
#include <cstdio>

#include <gtest/gtest.h>

#include "sora/fixed/integrator_fixed.hpp"
#include "sora/port/bus.hpp"
#include "sora/port/drivers/bmi088_gyro.hpp"
#include "sora/port/drivers/icm42688.hpp"
#include "sora/port/drivers/l3gd20h.hpp"
#include "sora/port/drivers/lsm6dso.hpp"
#include "sora/port/drivers/mpu6xxx.hpp"
#include "sora/port/pipeline.hpp"
#include "sora/sim/chip/bmi088_gyro_model.hpp"
#include "sora/sim/chip/fault_injector.hpp"
#include "sora/sim/chip/icm42688_model.hpp"
#include "sora/sim/chip/l3gd20h_model.hpp"
#include "sora/sim/chip/lsm6dso_model.hpp"
#include "sora/sim/chip/mpu6xxx_model.hpp"
#include "sora/sim/chip/rate_input.hpp"
#include "sora/sim/chip/virtual_clock.hpp"
#include "sora/sim/prng.hpp"
#include "sora/status.hpp"

namespace sora::sim::chip {
namespace {

// Transactions per chip (split over its buses): 10^6 as the issue asks; the
// sanitized twin runs a tenth (ASan + UBSan are ~10x slower), same seed.
#ifdef SORA_SANITIZED_BUILD
constexpr std::uint64_t kTransactionsPerChip = 100000;
#else
constexpr std::uint64_t kTransactionsPerChip = 1000000;
#endif
// |q|^2 of the Q2.30 attitude within 2^-20 of 1 (SoraIntegratorFixed keeps it
// "within a few LSB"; 1024 LSB is generous and far from any real failure).
constexpr double kFixedUnitTolSq = 1.0 / 1048576.0;
constexpr std::uint64_t kMs = 1000000;

/// A smooth, always-changing rate, well inside every full scale.
class WavyRate final : public RateInput {
 public:
  Vec3d rate_rad_s(std::uint64_t t_ns) override {
    const double t = static_cast<double>(t_ns) * 1e-9;
    return {1.5 * std::sin(2.0 * t), 0.7 * std::cos(3.1 * t), 0.3 + 0.2 * std::sin(0.7 * t)};
  }
};

/// Each status seen, for the printed summary.
struct StatusCounts {
  std::uint64_t n[max_status_value + 1] = {};
  void add(Status s) { ++n[static_cast<int>(s)]; }
};

bool documented_bus_status(Status s) {
  return s == Status::ok || s == Status::unavailable || s == Status::deadline_exceeded ||
         s == Status::data_loss || s == Status::failed_precondition ||
         s == Status::invalid_argument;
}

bool unit(const Quat<Q2_30>& q) {
  const double k = 1.0 / 1073741824.0;  // 2^-30
  const double w = q.w.raw() * k, x = q.x.raw() * k, y = q.y.raw() * k, z = q.z.raw() * k;
  return std::fabs(w * w + x * x + y * y + z * z - 1.0) <= kFixedUnitTolSq;
}

struct CampaignResult {
  std::uint64_t transactions = 0, faults_fired = 0, polls = 0, bring_ups = 0, windows = 0;
  std::uint64_t generated = 0, integrated = 0, skipped = 0, lost = 0, held = 0;
  std::int64_t phantom = 0;         // negative: a sample vanished (a failure)
  std::uint64_t driver_lost = 0;    // the pipeline's own estimate of chip losses
  std::uint64_t silent_stalls = 0;  // watchdog re-bring-ups: polls said ok, nothing arrived
  StatusCounts poll_status, bring_up_status;
};

template <typename Model, typename Driver, typename Config>
CampaignResult run_campaign(Model& chip, VirtualClock& clock, FaultInjector& faults, Driver& driver,
                            const Config& config, std::uint64_t transactions, std::uint64_t seed) {
  Xoshiro256StarStar rng(seed);
  auto below = [&](std::uint64_t n) { return rng.next() % n; };
  SoraIntegratorFixed attitude;
  port::GyroPipeline<Driver, SoraIntegratorFixed> pipeline(driver, attitude);
  CampaignResult r;
  std::int64_t phantom = 0;
  // Failures of this campaign only (a test runs one per bus).
  const ::testing::TestResult& result =
      *::testing::UnitTest::GetInstance()->current_test_info()->result();
  const int failures_before = result.total_part_count();
  auto failed = [&]() { return result.total_part_count() > failures_before; };

  auto bring_up = [&]() {
    ++r.bring_ups;
    const port::ProbeResult p = driver.probe();
    r.bring_up_status.add(p.status);
    EXPECT_TRUE(documented_bus_status(p.status)) << to_string(p.status);
    if (p.status != Status::ok) return;  // not there (yet): try again next poll
    Status s = driver.reset();
    r.bring_up_status.add(s);
    EXPECT_TRUE(documented_bus_status(s)) << to_string(s);
    if (s != Status::ok) return;
    s = driver.configure(config);
    r.bring_up_status.add(s);
    EXPECT_TRUE(documented_bus_status(s)) << to_string(s);
    EXPECT_EQ(driver.configured(), s == Status::ok);
    if (s != Status::ok) return;
    s = pipeline.start();
    EXPECT_EQ(s, Status::ok) << "a configured driver is always startable";
  };

  // The accounting at this instant (see the file comment).
  auto account = [&]() {
    const port::PipelineCounters& c = pipeline.counters();
    const std::uint64_t generated = chip.sensor().samples();
    const std::uint64_t counted = std::uint64_t{c.integrated} + c.skipped;
    const std::uint64_t chip_side = chip.samples_dropped() + chip.samples_held();
    // generated = counted + lost + held - phantom
    phantom = static_cast<std::int64_t>(counted + chip_side) - static_cast<std::int64_t>(generated);
    r.generated = generated;
    r.integrated = c.integrated;
    r.skipped = c.skipped;
    r.lost = chip.samples_dropped();
    r.held = chip.samples_held();
    r.driver_lost = c.lost;
    // The model's own identity: generated = read + held + dropped.
    EXPECT_EQ(generated, chip.samples_read() + chip.samples_held() + chip.samples_dropped());
    EXPECT_GE(phantom, 0) << "a sample read out of the chip was not counted by the pipeline";
    return phantom;
  };

  // The firmware's watchdog: a configured driver whose polls all say ok but
  // bring nothing (no sample integrated, skipped or lost) for 100 ms, 80+
  // periods at every chip's ODR and longer than any armed stall, is brought
  // up again. (A failing bus is not silence: its polls say so.)
  std::uint64_t progress = 0;
  std::uint64_t last_progress_ns = 0;  // or of the last poll that did not say ok
  bool window_corrupts = false;
  auto poll_once = [&]() {
    clock.advance_ns(below(2 * kMs + 1));
    const port::PipelineCounters& c = pipeline.counters();
    const std::uint64_t now_progress = std::uint64_t{c.integrated} + c.skipped + c.lost;
    if (now_progress != progress) {
      progress = now_progress;
      last_progress_ns = clock.now_ns();
    }
    const bool silent = driver.configured() && clock.now_ns() - last_progress_ns > 100 * kMs;
    if (silent) {
      ++r.silent_stalls;
      // Only a corrupted byte (a write the chip took wrongly and the driver
      // does not read back) may leave a configured driver silent; a reset
      // must be detected by the driver itself.
      EXPECT_TRUE(window_corrupts)
          << "the driver stayed configured and silent without a corrupted byte";
    }
    if (!driver.configured() || !pipeline.started() || silent) {
      bring_up();
      last_progress_ns = clock.now_ns();
    } else {
      ++r.polls;
      const Status s = pipeline.poll();
      r.poll_status.add(s);
      if (s != Status::ok) last_progress_ns = clock.now_ns();
      // poll(): ok, data_loss, failed_precondition, or a bus status.
      EXPECT_TRUE(documented_bus_status(s) && s != Status::invalid_argument) << to_string(s);
      if (s == Status::failed_precondition) {
        EXPECT_FALSE(driver.configured()) << "failed_precondition from poll means the chip reset";
      }
    }
    return account();
  };

  while (faults.transactions() < transactions) {
    ++r.windows;
    // Fault window: up to max_faults faults in the next 64..575 transactions.
    faults.clear();
    const std::uint64_t t0 = faults.transactions();
    const std::uint64_t span = 64 + below(512);
    // Corrupted bytes and resets can make words the chip never produced (a
    // corrupted FIFO count; an empty FIFO or zeroed registers read after a
    // reset between a status read and the data burst): windows with
    // neither must keep `phantom` unchanged.
    const bool corrupting = below(2) == 0;
    const bool resetting = below(2) == 0;
    window_corrupts = corrupting;
    const std::size_t n_faults = 1 + below(FaultInjector::max_faults);
    for (std::size_t i = 0; i < n_faults; ++i) {
      const std::uint64_t at = t0 + below(span);
      switch (below(5)) {
        case 0:
          faults.fail_transaction(at, Status::unavailable);
          break;  // NACK / bus error
        case 1:
          faults.fail_transaction(at, Status::deadline_exceeded);
          break;
        case 2:
          if (resetting) faults.reset_chip_before(at);
          break;
        case 3:
          if (below(8) == 0)
            faults.fail_from(at, Status::unavailable);  // a dead bus for the window
          break;
        default:
          if (corrupting)
            faults.corrupt_byte(at, below(16), static_cast<std::uint8_t>(1u << below(8)));
          break;
      }
    }
    std::uint64_t stall_until_ns = 0;
    if (below(4) == 0) {
      const std::uint64_t from = clock.now_ns() + below(20 * kMs);
      stall_until_ns = from + below(40 * kMs);
      faults.stall_data_ready(from, stall_until_ns);
    }
    const std::int64_t phantom_before = account();
    while (faults.transactions() < t0 + span && !failed()) poll_once();
    // Clean window: no faults, 300 ms past any stall (the watchdog's 100 ms,
    // then longer than every chip's reset and start-up time); the driver
    // must come back and integrate.
    faults.clear();
    const std::uint32_t integrated_before = pipeline.counters().integrated;
    // A stall caused by this window's corruption may still be found by the
    // watchdog in the clean window.
    window_corrupts = corrupting;
    const std::uint64_t clean_until_ns =
        (stall_until_ns > clock.now_ns() ? stall_until_ns : clock.now_ns()) + 300 * kMs;
    while (clock.now_ns() < clean_until_ns && !failed()) poll_once();
    const std::int64_t phantom_after = account();
    if (!corrupting && !resetting) {
      EXPECT_EQ(phantom_after, phantom_before)
          << "without corrupted bytes or resets every counted word is a sample the chip produced";
    }
    EXPECT_GT(pipeline.counters().integrated, integrated_before)
        << "no recovery within a clean window (window " << r.windows << ")";
    EXPECT_TRUE(unit(attitude.orientation()));
    if (failed()) {  // one report, not thousands
      std::printf("campaign stopped in window %llu (seed %llu)\n",
                  static_cast<unsigned long long>(r.windows),
                  static_cast<unsigned long long>(seed));
      break;
    }
  }
  r.transactions = faults.transactions();
  r.faults_fired = faults.faults_fired();
  r.phantom = phantom;
  return r;
}

void print(const char* name, const CampaignResult& r) {
  std::printf(
      "campaign %-14s transactions %8llu faults %6llu windows %5llu polls %7llu bring-ups %5llu\n"
      "  generated %8llu = integrated %8llu + skipped %5llu + lost %6llu + held %2llu - phantom "
      "%3lld"
      " (driver-reported lost %llu)\n"
      "  watchdog re-bring-ups after a silent stall %llu\n"
      "  poll statuses: ok %llu, data_loss %llu, unavailable %llu, deadline_exceeded %llu,"
      " failed_precondition %llu\n",
      name, static_cast<unsigned long long>(r.transactions),
      static_cast<unsigned long long>(r.faults_fired), static_cast<unsigned long long>(r.windows),
      static_cast<unsigned long long>(r.polls), static_cast<unsigned long long>(r.bring_ups),
      static_cast<unsigned long long>(r.generated), static_cast<unsigned long long>(r.integrated),
      static_cast<unsigned long long>(r.skipped), static_cast<unsigned long long>(r.lost),
      static_cast<unsigned long long>(r.held), static_cast<long long>(r.phantom),
      static_cast<unsigned long long>(r.driver_lost),
      static_cast<unsigned long long>(r.silent_stalls),
      static_cast<unsigned long long>(r.poll_status.n[static_cast<int>(Status::ok)]),
      static_cast<unsigned long long>(r.poll_status.n[static_cast<int>(Status::data_loss)]),
      static_cast<unsigned long long>(r.poll_status.n[static_cast<int>(Status::unavailable)]),
      static_cast<unsigned long long>(r.poll_status.n[static_cast<int>(Status::deadline_exceeded)]),
      static_cast<unsigned long long>(
          r.poll_status.n[static_cast<int>(Status::failed_precondition)]));
  std::fflush(stdout);
}

enum class Bus { spi, i2c };

/// One chip on one bus, the firmware's bus over the fault injector.
/// make(bus, delay) builds the driver; make_model(clock, rate) the chip.
template <typename MakeModel, typename MakeDriver, typename Config>
void campaign(const char* name, Bus which, port::I2cAddress i2c_address,
              port::SpiConventions spi_conv, port::I2cConventions i2c_conv, const Config& config,
              std::uint64_t transactions, std::uint64_t seed, MakeModel make_model,
              MakeDriver make) {
  VirtualClock clock;
  WavyRate rate;
  auto chip = make_model(clock, rate);
  FaultInjector faults(chip);
  port::SpiRegisterBus spi(faults, spi_conv);
  port::I2cRegisterBus i2c(faults, i2c_address, i2c_conv);
  VirtualDelay delay(clock);
  port::RegisterBus& bus = which == Bus::spi ? static_cast<port::RegisterBus&>(spi) : i2c;
  auto driver = make(bus, delay);
  const CampaignResult r = run_campaign(chip, clock, faults, driver, config, transactions, seed);
  print(name, r);
  EXPECT_GE(r.transactions, transactions);
  EXPECT_GT(r.faults_fired, 0u);
}

// Half the transactions on each bus (the MPU-6050 has I2C only: all of them).
constexpr std::uint64_t kHalf = kTransactionsPerChip / 2;

TEST(FaultCampaign, Icm42688) {
  for (const Bus b : {Bus::spi, Bus::i2c}) {
    campaign(
        b == Bus::spi ? "icm42688/spi" : "icm42688/i2c", b, port::I2cAddress::seven_bit<0x68>(),
        port::spi_read_bit7, port::i2c_plain, port::Icm42688Config{}, kHalf,
        0x1C4268u + static_cast<int>(b),
        [](VirtualClock& c, RateInput& in) { return Icm42688Model(c, in); },
        [](port::RegisterBus& bus, port::Delay& d) { return port::Icm42688(bus, d); });
  }
}

TEST(FaultCampaign, Lsm6dso) {
  for (const Bus b : {Bus::spi, Bus::i2c}) {
    campaign(
        b == Bus::spi ? "lsm6dso/spi" : "lsm6dso/i2c", b, port::I2cAddress::seven_bit<0x6A>(),
        port::spi_read_bit7, port::i2c_plain, port::Lsm6dsoConfig{}, kHalf,
        0x6D50u + static_cast<int>(b),
        [](VirtualClock& c, RateInput& in) { return Lsm6dsoModel(c, in); },
        [](port::RegisterBus& bus, port::Delay& d) { return port::Lsm6dso(bus, d); });
  }
}

TEST(FaultCampaign, Bmi088Gyro) {
  for (const Bus b : {Bus::spi, Bus::i2c}) {
    campaign(
        b == Bus::spi ? "bmi088/spi" : "bmi088/i2c", b, port::I2cAddress::seven_bit<0x68>(),
        port::spi_read_bit7, port::i2c_plain, port::Bmi088GyroConfig{}, kHalf,
        0xB088u + static_cast<int>(b),
        [](VirtualClock& c, RateInput& in) { return Bmi088GyroModel(c, in); },
        [](port::RegisterBus& bus, port::Delay& d) { return port::Bmi088Gyro(bus, d); });
  }
}

TEST(FaultCampaign, Mpu6500) {
  for (const Bus b : {Bus::spi, Bus::i2c}) {
    campaign(
        b == Bus::spi ? "mpu6500/spi" : "mpu6500/i2c", b, port::I2cAddress::seven_bit<0x68>(),
        port::spi_read_bit7, port::i2c_plain, port::Mpu6xxxConfig{}, kHalf,
        0x6500u + static_cast<int>(b),
        [](VirtualClock& c, RateInput& in) { return Mpu6xxxModel(c, in, Mpu6xxxPart::mpu6500); },
        [](port::RegisterBus& bus, port::Delay& d) {
          return port::Mpu6xxx(bus, d, port::Mpu6xxxVariant::mpu6500);
        });
  }
}

TEST(FaultCampaign, Mpu6050) {
  campaign(
      "mpu6050/i2c", Bus::i2c, port::I2cAddress::seven_bit<0x68>(), port::spi_read_bit7,
      port::i2c_plain, port::Mpu6xxxConfig{}, kTransactionsPerChip, 0x6050u,
      [](VirtualClock& c, RateInput& in) { return Mpu6xxxModel(c, in, Mpu6xxxPart::mpu6050); },
      [](port::RegisterBus& bus, port::Delay& d) {
        return port::Mpu6xxx(bus, d, port::Mpu6xxxVariant::mpu6050);
      });
}

TEST(FaultCampaign, L3gd20h) {
  for (const Bus b : {Bus::spi, Bus::i2c}) {
    campaign(
        b == Bus::spi ? "l3gd20h/spi" : "l3gd20h/i2c", b, port::I2cAddress::seven_bit<0x6B>(),
        port::spi_st_ms_bit6, port::i2c_st_sub_msb, port::L3gd20hConfig{}, kHalf,
        0x3D20u + static_cast<int>(b),
        [](VirtualClock& c, RateInput& in) { return L3gd20hModel(c, in); },
        [](port::RegisterBus& bus, port::Delay& d) { return port::L3gd20h(bus, d); });
  }
}

}  // namespace
}  // namespace sora::sim::chip
