// SPDX-License-Identifier: MIT
// sora link check — the smallest useful fixed-point firmware (issue 13):
// ICM-42688-P over SPI -> GyroPipeline -> SoraIntegratorFixed. Its size above
// lc_empty is what a user of the integer path pays; it must not contain the
// soft-double library (linkcheck.py checks for __aeabi_d* symbols).
#include "lc_pipeline.hpp"
#include "sora/fixed/integrator_fixed.hpp"
#include "sora/port/drivers/icm42688.hpp"

using namespace sora_lc;
using Driver = sora::port::Icm42688;
using Integrator = sora::SoraIntegratorFixed;

SORA_LC_PIPELINE_ROOTS(icm42688_fixed, Driver, Integrator)

int main() {
  VolatileSpi spi;
  NoDelay delay;
  sora::port::SpiRegisterBus bus(spi);
  Driver driver(bus, delay);
  Integrator att;
  sora::port::GyroPipeline<Driver, Integrator> pipe(driver, att);
  sora::Status s = driver.configure({});
  sora::port::GyroCalibration cal;
  cal.bias_rad_s.x = static_cast<float>(g_in[1]) * 1e-6f;
  if (s == sora::Status::ok) s = lc_pipeline_start_icm42688_fixed(pipe, cal);
  if (s == sora::Status::ok) s = lc_pipeline_poll_icm42688_fixed(pipe);
  if (s == sora::Status::ok) {
    s = lc_pipeline_poll_timed_icm42688_fixed(pipe, static_cast<std::uint32_t>(g_in[2]));
  }
  g_out = att.orientation().w.raw() ^ static_cast<std::int32_t>(s);
  return 0;
}
