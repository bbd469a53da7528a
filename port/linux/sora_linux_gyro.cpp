// SPDX-License-Identifier: MIT
// sora-linux-gyro: integrates a real gyro on a Linux board (spidev or
// i2c-dev) and prints the attitude once a second.
//
//   sora-linux-gyro icm42688 spi /dev/spidev0.0
//   sora-linux-gyro lsm6dso i2c /dev/i2c-1 0x6a
//
// Chips: icm42688, lsm6dso, bmi088, mpu6050, mpu6500, l3gd20h.
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>

#include "linux_bus.hpp"
#include "sora/integrator.hpp"
#include "sora/port/drivers/bmi088_gyro.hpp"
#include "sora/port/drivers/icm42688.hpp"
#include "sora/port/drivers/l3gd20h.hpp"
#include "sora/port/drivers/lsm6dso.hpp"
#include "sora/port/drivers/mpu6xxx.hpp"
#include "sora/port/pipeline.hpp"

namespace {

using namespace sora;
using namespace sora::port;

std::uint64_t now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1000000000u + static_cast<std::uint64_t>(ts.tv_nsec);
}

template <typename Driver, typename Config>
int run(Driver& gyro, const Config& config, int seconds) {
  const ProbeResult p = gyro.probe();
  if (p.status != Status::ok) {
    std::fprintf(stderr, "probe: %s (expected 0x%02X, found 0x%02X)\n", to_string(p.status),
                 p.expected, p.found);
    return 1;
  }
  Status s = gyro.reset();
  if (s == Status::ok) s = gyro.configure(config);
  if (s != Status::ok) {
    std::fprintf(stderr, "reset/configure: %s\n", to_string(s));
    return 1;
  }
  SoraIntegrator<float> attitude;
  GyroPipeline<Driver, SoraIntegrator<float>> pipeline(gyro, attitude);
  s = pipeline.start();
  if (s != Status::ok) {
    std::fprintf(stderr, "start: %s\n", to_string(s));
    return 1;
  }
  const std::uint64_t t0 = now_ns();
  std::uint64_t next_print = t0;
  while (now_ns() - t0 < static_cast<std::uint64_t>(seconds) * 1000000000u) {
    s = pipeline.poll(now_ns());
    if (s != Status::ok) std::fprintf(stderr, "poll: %s\n", to_string(s));
    if (now_ns() >= next_print) {
      const Quat<float>& q = attitude.orientation();
      const PipelineCounters& c = pipeline.counters();
      std::printf("q = (%+.6f %+.6f %+.6f %+.6f)  integrated %u skipped %u lost %u\n",
                  static_cast<double>(q.w), static_cast<double>(q.x), static_cast<double>(q.y),
                  static_cast<double>(q.z), c.integrated, c.skipped, c.lost);
      next_print += 1000000000u;
    }
    timespec ts{0, 500000};  // 0.5 ms: above the BMI088's 400 us data-ready clear time
    nanosleep(&ts, nullptr);
  }
  return 0;
}

// A whole argument as a number in [lo, hi] (strtol's bases: 0x.., 0.., decimal).
bool parse_long(const char* text, long lo, long hi, long& out) {
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(text, &end, 0);
  if (end == text || *end != '\0' || errno == ERANGE || v < lo || v > hi) return false;
  out = v;
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: %s CHIP spi|i2c DEVICE [I2C_ADDRESS] [SECONDS]\n", argv[0]);
    return 2;
  }
  const char* chip = argv[1];
  const bool spi = std::strcmp(argv[2], "spi") == 0;
  const bool l3g = std::strcmp(chip, "l3gd20h") == 0;
  linux_host::Spidev spidev;
  linux_host::I2cDev i2cdev;
  linux_host::SleepDelay delay;
  long address = 0x68;
  long seconds_arg = 10;
  if ((argc > 4 && !parse_long(argv[4], 0x08, 0x77, address)) ||
      (argc > 5 && !parse_long(argv[5], 1, 86400, seconds_arg))) {
    std::fprintf(stderr, "%s: I2C_ADDRESS must be 0x08..0x77, SECONDS 1..86400\n", argv[0]);
    return 2;
  }
  const int seconds = static_cast<int>(seconds_arg);  // 1..86400
  Status s = spi ? spidev.open(argv[3], 3, 1000000) : i2cdev.open(argv[3]);
  if (s != Status::ok) {
    std::perror(argv[3]);
    return 1;
  }
  SpiRegisterBus spi_bus(spidev, l3g ? spi_st_ms_bit6 : spi_read_bit7);
  I2cRegisterBus i2c_bus(i2cdev, static_cast<std::uint8_t>(address),
                         l3g ? i2c_st_sub_msb : i2c_plain);
  RegisterBus& bus = spi ? static_cast<RegisterBus&>(spi_bus) : i2c_bus;

  if (std::strcmp(chip, "icm42688") == 0) {
    Icm42688 d(bus, delay);
    return run(d, Icm42688Config{}, seconds);
  }
  if (std::strcmp(chip, "lsm6dso") == 0) {
    Lsm6dso d(bus, delay);
    return run(d, Lsm6dsoConfig{}, seconds);
  }
  if (std::strcmp(chip, "bmi088") == 0) {
    Bmi088Gyro d(bus, delay);
    return run(d, Bmi088GyroConfig{}, seconds);
  }
  if (std::strcmp(chip, "mpu6050") == 0 || std::strcmp(chip, "mpu6500") == 0) {
    Mpu6xxx d(bus, delay, chip[4] == '0' ? Mpu6xxxVariant::mpu6050 : Mpu6xxxVariant::mpu6500);
    return run(d, Mpu6xxxConfig{}, seconds);
  }
  if (l3g) {
    L3gd20h d(bus, delay);
    return run(d, L3gd20hConfig{}, seconds);
  }
  std::fprintf(stderr, "unknown chip %s\n", chip);
  return 2;
}
