// SPDX-License-Identifier: MIT
// sora::sim::chip — the firmware path end to end (see firmware_run.hpp).
#include "sora/sim/chip/firmware_run.hpp"

#include "sora/fixed/integrator_fixed.hpp"
#include "sora/port/bus.hpp"
#include "sora/port/drivers/icm42688.hpp"
#include "sora/sim/chip/icm42688_model.hpp"
#include "sora/sim/chip/rate_input.hpp"
#include "sora/sim/chip/virtual_clock.hpp"

namespace sora::sim::chip {
namespace {

// The scenario's samples, one per chip tick (the chip asks once per tick).
class StreamRate final : public RateInput {
 public:
  StreamRate(const Scenario& scenario, double dt_s) : stream_(scenario, dt_s) {}
  Vec3d rate_rad_s(std::uint64_t /*t_ns*/) override { return stream_.next().rate_rad_s; }

 private:
  MotionStream stream_;
};

// A rate of zero until the firmware has configured the chip: the samples
// the chip makes while it starts up are flushed by the driver, and the
// scenario begins at the first sample after start-up.
class StartsLater final : public RateInput {
 public:
  explicit StartsLater(RateInput& motion) : motion_(motion) {}
  void begin() { started_ = true; }
  Vec3d rate_rad_s(std::uint64_t t_ns) override {
    return started_ ? motion_.rate_rad_s(t_ns) : Vec3d{};
  }

 private:
  RateInput& motion_;
  bool started_ = false;
};

}  // namespace

FirmwareRunResult run_icm42688_fifo_firmware(const Scenario& scenario,
                                             const FirmwareRunConfig& config) {
  FirmwareRunResult out;
  const port::Icm42688Config chip_config{port::Icm42688FullScale::dps2000,
                                         port::Icm42688Odr::hz1000, true};
  const double dt_s = static_cast<double>(port::odr_period_ns(chip_config.odr)) * 1e-9;

  StreamRate motion(scenario, dt_s);
  StartsLater input(motion);
  VirtualClock clock;
  Icm42688Model chip(clock, input);
  chip.set_imperfections(config.imperfections);
  port::SpiRegisterBus bus(chip, port::spi_read_bit7);
  VirtualDelay delay(clock);
  port::Icm42688 driver(bus, delay);
  SoraIntegratorFixed integrator;
  integrator.reset_to(scenario.initial_attitude());
  port::GyroPipeline<port::Icm42688, SoraIntegratorFixed> pipeline(driver, integrator);

  auto fail = [&](Status s, const char* step) {
    out.status = s;
    out.step = step;
    return out;
  };
  const port::ProbeResult probe = driver.probe();
  if (probe.status != Status::ok) return fail(probe.status, "probe");
  Status s = driver.reset();
  if (s != Status::ok) return fail(s, "reset");
  s = driver.configure(chip_config);
  if (s != Status::ok) return fail(s, "configure");
  s = pipeline.start();
  if (s != Status::ok) return fail(s, "start");
  input.begin();
  const std::uint64_t generated_at_start = chip.sensor().samples();

  const std::uint64_t poll_ns = static_cast<std::uint64_t>(config.poll_period_us) * 1000u;
  while (true) {
    const port::PipelineCounters& c = pipeline.counters();
    const std::uint64_t done = static_cast<std::uint64_t>(c.integrated) + c.lost + c.skipped;
    if (done >= config.samples) break;
    // Never let the chip run past the samples asked for: the last poll
    // advances only as far as the remaining ticks.
    const std::uint64_t made = chip.sensor().samples() - generated_at_start;
    const std::uint64_t period = chip.sensor().period_ns();
    std::uint64_t step_ns = poll_ns;
    if (made + step_ns / period > config.samples) step_ns = (config.samples - made) * period;
    if (step_ns > 0) {
      const std::uint64_t next_tick = chip.sensor().next_tick_ns();
      clock.advance_to_ns(next_tick + step_ns - period);
    }
    ++out.polls;
    s = pipeline.poll();
    if (s != Status::ok && s != Status::data_loss) return fail(s, "poll");
    if (step_ns == 0 && pipeline.counters().integrated == c.integrated) break;  // nothing left
  }
  const Quat<Q2_30> q = integrator.orientation();
  out.q_raw[0] = q.w.raw();
  out.q_raw[1] = q.x.raw();
  out.q_raw[2] = q.y.raw();
  out.q_raw[3] = q.z.raw();
  out.counters = pipeline.counters();
  out.chip_samples = chip.sensor().samples() - generated_at_start;
  out.chip_dropped = chip.samples_dropped();
  out.bus_transactions = chip.transactions();
  return out;
}

}  // namespace sora::sim::chip
