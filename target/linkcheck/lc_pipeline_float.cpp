// SPDX-License-Identifier: MIT
// sora link check — the same firmware on the float integrator (issue 13):
// ICM-42688-P over SPI -> GyroPipeline -> SoraIntegrator<float>. Its size above
// lc_empty is what a float firmware pays; like the fixed one it must not
// contain the soft-double library (linkcheck.py checks for __aeabi_d*).
#include "lc_pipeline.hpp"
#include "sora/integrator.hpp"
#include "sora/port/drivers/icm42688.hpp"

using namespace sora_lc;
using Driver = sora::port::Icm42688;
using Integrator = sora::SoraIntegrator<float>;

SORA_LC_PIPELINE_ROOTS(icm42688_float, Driver, Integrator)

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
  if (s == sora::Status::ok) s = lc_pipeline_start_icm42688_float(pipe, cal);
  if (s == sora::Status::ok) s = lc_pipeline_poll_icm42688_float(pipe);
  if (s == sora::Status::ok) {
    s = lc_pipeline_poll_timed_icm42688_float(pipe, static_cast<std::uint32_t>(g_in[2]));
  }
  g_out = static_cast<std::int32_t>(att.orientation().w * 1e6f) ^ static_cast<std::int32_t>(s);
  return 0;
}
