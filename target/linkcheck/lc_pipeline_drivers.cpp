// SPDX-License-Identifier: MIT
// sora link check — the stack a poll() costs with each driver (issue 13):
// GyroPipeline<Driver, SoraIntegratorFixed> for all five chips, one
// lc_pipeline_poll_* root each (linkcheck.py reports the deepest path; the
// platform's own transfer function is reached through a virtual call and is
// not included).
#include "lc_pipeline.hpp"
#include "sora/fixed/integrator_fixed.hpp"
#include "sora/port/drivers/bmi088_gyro.hpp"
#include "sora/port/drivers/icm42688.hpp"
#include "sora/port/drivers/l3gd20h.hpp"
#include "sora/port/drivers/lsm6dso.hpp"
#include "sora/port/drivers/mpu6xxx.hpp"

using namespace sora_lc;
using Fixed = sora::SoraIntegratorFixed;

SORA_LC_PIPELINE_ROOTS(icm42688, sora::port::Icm42688, Fixed)
SORA_LC_PIPELINE_ROOTS(lsm6dso, sora::port::Lsm6dso, Fixed)
SORA_LC_PIPELINE_ROOTS(bmi088_gyro, sora::port::Bmi088Gyro, Fixed)
SORA_LC_PIPELINE_ROOTS(mpu6xxx, sora::port::Mpu6xxx, Fixed)
SORA_LC_PIPELINE_ROOTS(l3gd20h, sora::port::L3gd20h, Fixed)

namespace {
template <typename Driver, typename Config, typename Start, typename Poll>
void run(Driver& driver, const Config& config, Start start, Poll poll) {
  Fixed att;
  sora::port::GyroPipeline<Driver, Fixed> pipe(driver, att);
  sora::Status s = driver.configure(config);
  if (s == sora::Status::ok) s = start(pipe, sora::port::GyroCalibration{});
  if (s == sora::Status::ok) s = poll(pipe);
  g_out = att.orientation().w.raw() ^ static_cast<std::int32_t>(s);
}
}  // namespace

int main() {
  VolatileSpi spi;
  NoDelay delay;
  sora::port::SpiRegisterBus bus(spi);
  sora::port::SpiRegisterBus st_bus(spi, sora::port::spi_st_ms_bit6);
  sora::port::Icm42688 icm(bus, delay);
  run(icm, sora::port::Icm42688Config{}, lc_pipeline_start_icm42688, lc_pipeline_poll_icm42688);
  sora::port::Lsm6dso lsm(bus, delay);
  run(lsm, sora::port::Lsm6dsoConfig{}, lc_pipeline_start_lsm6dso, lc_pipeline_poll_lsm6dso);
  sora::port::Bmi088Gyro bmi(bus, delay);
  run(bmi, sora::port::Bmi088GyroConfig{}, lc_pipeline_start_bmi088_gyro,
      lc_pipeline_poll_bmi088_gyro);
  sora::port::Mpu6xxx mpu(bus, delay, sora::port::Mpu6xxxVariant::mpu6500);
  run(mpu, sora::port::Mpu6xxxConfig{}, lc_pipeline_start_mpu6xxx, lc_pipeline_poll_mpu6xxx);
  sora::port::L3gd20h l3g(st_bus, delay);
  run(l3g, sora::port::L3gd20hConfig{}, lc_pipeline_start_l3gd20h, lc_pipeline_poll_l3gd20h);
  return 0;
}
