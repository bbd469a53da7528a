// SPDX-License-Identifier: MIT
// sora-linux-gyro: integrates a real gyro on a Linux board (spidev or
// i2c-dev) and prints the attitude once a second.
//
//   sora-linux-gyro icm42688 spi /dev/spidev0.0
//   sora-linux-gyro lsm6dso i2c /dev/i2c-1          (0x6a, the chip's default)
//   sora-linux-gyro --help
//
// Every argument is checked before the device is opened. Exit status: 0 ok
// (and --help), 1 the device or the chip failed, 2 bad usage.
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

enum class Chip { icm42688, lsm6dso, bmi088, mpu6050, mpu6500, l3gd20h };

struct ChipInfo {
  const char* name;
  Chip chip;
  /// The address with the address pin low, from each driver's header
  /// (datasheet sections cited there), checked at compile time.
  I2cAddress default_i2c_address;
  const char* description;
};

constexpr ChipInfo kChips[] = {
    {"icm42688", Chip::icm42688, I2cAddress::seven_bit<icm42688::i2c_address_ad0_low>(),
     "TDK ICM-42688-P (FIFO)"},
    {"lsm6dso", Chip::lsm6dso, I2cAddress::seven_bit<lsm6dso::i2c_address_sa0_low>(),
     "ST LSM6DSO (FIFO)"},
    {"bmi088", Chip::bmi088, I2cAddress::seven_bit<bmi088_gyro::i2c_address_sdo2_low>(),
     "Bosch BMI088 gyro (FIFO)"},
    {"mpu6050", Chip::mpu6050, I2cAddress::seven_bit<mpu6xxx::i2c_address_ad0_low>(),
     "InvenSense MPU-6050 (I2C only)"},
    {"mpu6500", Chip::mpu6500, I2cAddress::seven_bit<mpu6xxx::i2c_address_ad0_low>(),
     "InvenSense MPU-6500"},
    {"l3gd20h", Chip::l3gd20h, I2cAddress::seven_bit<l3gd20h::i2c_address_sa0_low>(), "ST L3GD20H"},
};

constexpr int kDefaultSeconds = 10;
constexpr int kMaxSeconds = 86400;
constexpr std::uint8_t kSpiMode = 3;
constexpr std::uint32_t kSpiSpeedHz = 1000000;

void print_help(std::FILE* f) {
  std::fprintf(f,
               "usage: sora-linux-gyro CHIP spi DEVICE [SECONDS]\n"
               "       sora-linux-gyro CHIP i2c DEVICE [ADDRESS] [SECONDS]\n"
               "       sora-linux-gyro --help\n"
               "\n"
               "Integrates the gyro's samples with sora (float, caller timestamps) and\n"
               "prints the attitude quaternion and the sample counters once a second.\n"
               "\n"
               "chips (default I2C address, address pin low):\n");
  for (const ChipInfo& c : kChips) {
    std::fprintf(f, "  %-9s 0x%02X  %s\n", c.name, c.default_i2c_address.seven_bit_value(),
                 c.description);
  }
  std::fprintf(f,
               "\n"
               "DEVICE   /dev/spidevB.C or /dev/i2c-N\n"
               "ADDRESS  7-bit I2C address, 0x08..0x77 (decimal, 0x hex or 0 octal)\n"
               "SECONDS  run time, 1..%d (default %d)\n"
               "SPI: mode %u, %u Hz, 8-bit words.\n"
               "exit status: 0 ok, 1 device or chip error, 2 bad usage\n",
               kMaxSeconds, kDefaultSeconds, static_cast<unsigned>(kSpiMode),
               static_cast<unsigned>(kSpiSpeedHz));
}

struct Options {
  const ChipInfo* chip = nullptr;
  bool spi = false;
  const char* device = nullptr;
  I2cAddress address = I2cAddress::seven_bit<0x68>();  // set from the chip by parse()
  int seconds = kDefaultSeconds;
};

// A whole-string integer in [lo, hi] (strtol base 0), or false.
bool parse_int(const char* text, long lo, long hi, long& out) {
  if (text == nullptr || *text == '\0') return false;
  errno = 0;
  char* end = nullptr;
  const long v = std::strtol(text, &end, 0);
  if (errno != 0 || *end != '\0' || v < lo || v > hi) return false;
  out = v;
  return true;
}

// Fills `o` from the arguments, or says what is wrong on stderr and
// returns false. Nothing is opened here.
bool parse(int argc, char** argv, Options& o) {
  if (argc < 4) {
    std::fprintf(stderr, "sora-linux-gyro: expected CHIP BUS DEVICE (see --help)\n");
    return false;
  }
  for (const ChipInfo& c : kChips) {
    if (std::strcmp(argv[1], c.name) == 0) o.chip = &c;
  }
  if (o.chip == nullptr) {
    std::fprintf(stderr, "sora-linux-gyro: unknown chip '%s' (see --help for the list)\n", argv[1]);
    return false;
  }
  if (std::strcmp(argv[2], "spi") == 0) {
    o.spi = true;
  } else if (std::strcmp(argv[2], "i2c") != 0) {
    std::fprintf(stderr, "sora-linux-gyro: bus must be spi or i2c, not '%s'\n", argv[2]);
    return false;
  }
  if (o.spi && o.chip->chip == Chip::mpu6050) {
    std::fprintf(stderr, "sora-linux-gyro: the MPU-6050 has no SPI interface (use i2c)\n");
    return false;
  }
  o.device = argv[3];
  if (*o.device == '\0') {
    std::fprintf(stderr, "sora-linux-gyro: empty DEVICE\n");
    return false;
  }
  int next = 4;
  o.address = o.chip->default_i2c_address;
  if (!o.spi && argc > next) {
    long a = 0;
    if (!parse_int(argv[next], 0, 0xFF, a) ||
        I2cAddress::from_seven_bit(static_cast<std::uint8_t>(a), o.address) != Status::ok) {
      std::fprintf(stderr, "sora-linux-gyro: I2C address '%s' is not 0x08..0x77\n", argv[next]);
      return false;
    }
    ++next;
  }
  if (argc > next) {
    long s = 0;
    if (!parse_int(argv[next], 1, kMaxSeconds, s)) {
      std::fprintf(stderr, "sora-linux-gyro: SECONDS '%s' is not 1..%d\n", argv[next], kMaxSeconds);
      return false;
    }
    o.seconds = static_cast<int>(s);
    ++next;
  }
  if (argc > next) {
    std::fprintf(stderr, "sora-linux-gyro: unexpected argument '%s'\n", argv[next]);
    return false;
  }
  return true;
}

std::uint64_t now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1000000000u +
         static_cast<std::uint64_t>(ts.tv_nsec);
}

// What went wrong on the wire: the platform's errno where a transfer failed.
struct Transport {
  linux_host::Spidev spidev;
  linux_host::I2cDev i2cdev;
  bool spi = false;
  int last_errno() const { return spi ? spidev.last_errno() : i2cdev.last_errno(); }
};

void report(const Transport& t, const char* what, Status s) {
  const bool wire = s == Status::unavailable || s == Status::deadline_exceeded;
  if (wire && t.last_errno() != 0) {
    std::fprintf(stderr, "%s: transfer failed: %s (%s)\n", what, std::strerror(t.last_errno()),
                 to_string(s));
  } else {
    std::fprintf(stderr, "%s: %s\n", what, to_string(s));
  }
}

template <typename Driver, typename Config>
int run(const Transport& t, Driver& gyro, const Config& config, const Options& o) {
  const ProbeResult p = gyro.probe();
  if (p.status == Status::failed_precondition) {
    std::fprintf(stderr, "probe: WHO_AM_I is 0x%02X, expected 0x%02X: not a %s?\n", p.found,
                 p.expected, o.chip->description);
    return 1;
  }
  if (p.status != Status::ok) {
    report(t, "probe", p.status);
    return 1;
  }
  Status s = gyro.reset();
  if (s != Status::ok) {
    report(t, "reset", s);
    return 1;
  }
  s = gyro.configure(config);
  if (s != Status::ok) {
    report(t, "configure", s);
    return 1;
  }
  SoraIntegrator<float> attitude;
  GyroPipeline<Driver, SoraIntegrator<float>> pipeline(gyro, attitude);
  s = pipeline.start();
  if (s != Status::ok) {
    report(t, "start", s);
    return 1;
  }
  const std::uint64_t t0 = now_ns();
  std::uint64_t next_print = t0;
  while (now_ns() - t0 < static_cast<std::uint64_t>(o.seconds) * 1000000000u) {
    s = pipeline.poll(now_ns());
    if (s != Status::ok) report(t, "poll", s);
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

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0) {
      print_help(stdout);
      return 0;
    }
  }
  Options o;
  if (!parse(argc, argv, o)) return 2;

  Transport t;
  t.spi = o.spi;
  const Status opened =
      o.spi ? t.spidev.open(o.device, kSpiMode, kSpiSpeedHz) : t.i2cdev.open(o.device);
  if (opened != Status::ok) {
    std::fprintf(stderr, "%s: cannot open: %s\n", o.device, std::strerror(t.last_errno()));
    return 1;
  }
  const bool l3g = o.chip->chip == Chip::l3gd20h;
  SpiRegisterBus spi_bus(t.spidev, l3g ? spi_st_ms_bit6 : spi_read_bit7);
  I2cRegisterBus i2c_bus(t.i2cdev, o.address, l3g ? i2c_st_sub_msb : i2c_plain);
  RegisterBus& bus = o.spi ? static_cast<RegisterBus&>(spi_bus) : i2c_bus;
  linux_host::SleepDelay delay;

  switch (o.chip->chip) {
    case Chip::icm42688: {
      Icm42688 d(bus, delay);
      return run(t, d, Icm42688Config{}, o);
    }
    case Chip::lsm6dso: {
      Lsm6dso d(bus, delay);
      return run(t, d, Lsm6dsoConfig{}, o);
    }
    case Chip::bmi088: {
      Bmi088Gyro d(bus, delay);
      return run(t, d, Bmi088GyroConfig{}, o);
    }
    case Chip::mpu6050:
    case Chip::mpu6500: {
      Mpu6xxx d(bus, delay,
                o.chip->chip == Chip::mpu6050 ? Mpu6xxxVariant::mpu6050 : Mpu6xxxVariant::mpu6500);
      return run(t, d, Mpu6xxxConfig{}, o);
    }
    case Chip::l3gd20h: {
      L3gd20h d(bus, delay);
      return run(t, d, L3gd20hConfig{}, o);
    }
  }
  return 2;
}
