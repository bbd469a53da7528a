// SPDX-License-Identifier: MIT
// sora::sim_io — mocked-chip gyro paths: model + firmware bus + driver.
#include "sora/sim_io/chip_path.hpp"

#include <cmath>
#include <cstdio>

#include "sora/integrator.hpp"  // is_clipped_sample: the rails the integrators count
#include "sora/port/bus.hpp"
#include "sora/port/drivers/bmi088_gyro.hpp"
#include "sora/port/drivers/icm42688.hpp"
#include "sora/port/drivers/l3gd20h.hpp"
#include "sora/port/drivers/lsm6dso.hpp"
#include "sora/port/drivers/mpu6xxx.hpp"
#include "sora/sim/chip/bmi088_gyro_model.hpp"
#include "sora/sim/chip/icm42688_model.hpp"
#include "sora/sim/chip/l3gd20h_model.hpp"
#include "sora/sim/chip/lsm6dso_model.hpp"
#include "sora/sim/chip/mpu6xxx_model.hpp"
#include "sora/sim/chip/rate_input.hpp"
#include "sora/sim/chip/virtual_clock.hpp"

namespace sora::sim_io {
namespace {

namespace chip = sora::sim::chip;

// The drivers' own range and rate tables (sora/port/drivers/*.hpp) name
// each chip's choices; a config's range must be one exactly, its rate one
// within kOdrRelTol.
constexpr double kOdrRelTol = 0.01;

// "<what> <wanted> <unit> is not one the chip has (<the table's, in order>)".
template <typename Entry, std::size_t N, typename Nominal>
std::string not_one_of(const Entry (&table)[N], Nominal nominal, double wanted, const char* what,
                       const char* unit) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", wanted);
  std::string why = std::string(what) + " " + buf + " " + unit + " is not one the chip has (";
  for (std::size_t i = 0; i < N; ++i) {
    if (i > 0 && nominal(table[i]) == nominal(table[i - 1])) continue;  // codes sharing a rate
    std::snprintf(buf, sizeof buf, "%s%g", i == 0 ? "" : ", ", nominal(table[i]));
    why += buf;
  }
  return why + " " + unit + ")";
}

template <typename Code>
double range_dps(const port::RangeEntry<Code>& e) {
  return static_cast<double>(e.range_mdps) / 1000.0;
}
template <typename Code>
double rate_hz(const port::RateEntry<Code>& e) {
  return static_cast<double>(e.rate_mhz) / 1000.0;
}

// The chip's rate nearest 1 kHz, when the config leaves it open.
template <typename Code, std::size_t N>
double default_odr(const port::RateEntry<Code> (&rates)[N]) {
  double best = rate_hz(rates[0]);
  for (const port::RateEntry<Code>& e : rates) {
    if (std::fabs(rate_hz(e) - 1000.0) < std::fabs(best - 1000.0)) best = rate_hz(e);
  }
  return best;
}

// The full-scale code (nominal exactly) and the rate code (within
// kOdrRelTol; the rate nearest 1 kHz when the config leaves it open).
template <typename Range, std::size_t NR, typename Rate, std::size_t NO>
bool pick_range_and_odr(const ChipPathConfig& c, const port::RangeEntry<Range> (&ranges)[NR],
                        Range& range, const port::RateEntry<Rate> (&rates)[NO], Rate& rate,
                        std::string& why) {
  const port::RangeEntry<Range>* r = port::find_range(ranges, c.full_scale_dps);
  if (r == nullptr) {
    why = not_one_of(ranges, range_dps<Range>, c.full_scale_dps, "full scale", "deg/s");
    return false;
  }
  const double odr_hz = c.odr_hz > 0 ? c.odr_hz : default_odr(rates);
  const port::RateEntry<Rate>* o = port::find_odr(rates, odr_hz, kOdrRelTol);
  if (o == nullptr) {
    why = not_one_of(rates, rate_hz<Rate>, odr_hz, "ODR", "Hz");
    return false;
  }
  range = r->code;
  rate = o->code;
  return true;
}

// --- per chip: model type, driver type, config from (range, rate) ---------

struct Icm {
  using Model = chip::Icm42688Model;
  using Driver = port::Icm42688;
  using Config = port::Icm42688Config;
  static constexpr port::SpiConventions spi = port::spi_read_bit7;
  static constexpr std::uint8_t i2c_address = 0x68;  // DS-000347 §9: AP_AD0 low
  static constexpr port::I2cConventions i2c = port::i2c_plain;
  static bool config(const ChipPathConfig& c, Config& out, std::string& why) {
    out.use_fifo = c.use_fifo;
    return pick_range_and_odr(c, port::icm42688::ranges, out.full_scale, port::icm42688::rates,
                              out.odr, why);
  }
  static Driver make_driver(port::RegisterBus& bus, port::Delay& delay) { return Driver(bus, delay); }
};

struct Lsm {
  using Model = chip::Lsm6dsoModel;
  using Driver = port::Lsm6dso;
  using Config = port::Lsm6dsoConfig;
  static constexpr port::SpiConventions spi = port::spi_read_bit7;
  static constexpr std::uint8_t i2c_address = 0x6A;  // DS12140 §5.1.1: SA0 low
  static constexpr port::I2cConventions i2c = port::i2c_plain;
  static bool config(const ChipPathConfig& c, Config& out, std::string& why) {
    out.use_fifo = c.use_fifo;
    return pick_range_and_odr(c, port::lsm6dso::ranges, out.full_scale, port::lsm6dso::rates,
                              out.odr, why);
  }
  static Driver make_driver(port::RegisterBus& bus, port::Delay& delay) { return Driver(bus, delay); }
};

struct Bmi {
  using Model = chip::Bmi088GyroModel;
  using Driver = port::Bmi088Gyro;
  using Config = port::Bmi088GyroConfig;
  static constexpr port::SpiConventions spi = port::spi_read_bit7;
  static constexpr std::uint8_t i2c_address = 0x68;  // BST-BMI088-DS001 §6.2: SDO2 low
  static constexpr port::I2cConventions i2c = port::i2c_plain;
  static bool config(const ChipPathConfig& c, Config& out, std::string& why) {
    // The rates table lists the widest filter of each rate first.
    return pick_range_and_odr(c, port::bmi088_gyro::ranges, out.range, port::bmi088_gyro::rates,
                              out.bandwidth, why);
  }
  static Driver make_driver(port::RegisterBus& bus, port::Delay& delay) { return Driver(bus, delay); }
};

template <port::Mpu6xxxVariant V>
struct Mpu {
  using Model = chip::Mpu6xxxModel;
  using Driver = port::Mpu6xxx;
  using Config = port::Mpu6xxxConfig;
  static constexpr port::SpiConventions spi = port::spi_read_bit7;
  static constexpr std::uint8_t i2c_address = 0x68;  // AD0 low
  static constexpr port::I2cConventions i2c = port::i2c_plain;
  static bool config(const ChipPathConfig& c, Config& out, std::string& why) {
    port::Mpu6xxxRate r{};
    if (!pick_range_and_odr(c, port::mpu6xxx::ranges, out.full_scale, port::mpu6xxx::rates, r, why)) {
      return false;
    }
    out.dlpf_cfg = r.dlpf_cfg;
    out.smplrt_div = r.smplrt_div;
    return true;
  }
  static Driver make_driver(port::RegisterBus& bus, port::Delay& delay) { return Driver(bus, delay, V); }
};

struct L3g {
  using Model = chip::L3gd20hModel;
  using Driver = port::L3gd20h;
  using Config = port::L3gd20hConfig;
  static constexpr port::SpiConventions spi = port::spi_st_ms_bit6;
  static constexpr std::uint8_t i2c_address = 0x6B;  // DocID023469 §5.1.1: SDO/SA0 high
  static constexpr port::I2cConventions i2c = port::i2c_st_sub_msb;
  static bool config(const ChipPathConfig& c, Config& out, std::string& why) {
    return pick_range_and_odr(c, port::l3gd20h::ranges, out.full_scale, port::l3gd20h::rates,
                              out.odr, why);
  }
  static Driver make_driver(port::RegisterBus& bus, port::Delay& delay) { return Driver(bus, delay); }
};

template <typename Chip>
class ChipPathImpl final : public ChipGyroPath {
 public:
  template <typename... ModelArgs>
  ChipPathImpl(const ChipPathConfig& config, ModelArgs... model_args)
      : config_(config),
        model_(clock_, rate_, model_args...),
        spi_(model_, Chip::spi),
        i2c_(model_, Chip::i2c_address, Chip::i2c),
        delay_(clock_),
        driver_(Chip::make_driver(bus(), delay_)) {
    model_.set_imperfections(config.imperfections);
  }

  Status start(std::string& why) {
    typename Chip::Config cfg{};
    if (!Chip::config(config_, cfg, why)) return Status::invalid_argument;
    const port::ProbeResult p = driver_.probe();
    if (p.status != Status::ok) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "probe: expected id 0x%02X, found 0x%02X (%s)", p.expected,
                    p.found, sora::to_string(p.status));
      why = buf;
      return p.status;
    }
    Status s = driver_.reset();
    if (s != Status::ok) {
      why = std::string("reset: ") + sora::to_string(s);
      return s;
    }
    s = driver_.configure(cfg);
    if (s != Status::ok) {
      why = std::string("configure: ") + sora::to_string(s);
      return s;
    }
    startup_ns_ = clock_.now_ns();
    return Status::ok;
  }

  Status read(const TraceSample& sample, GyroReading& out) override {
    const Vec3d& w = sample.rate_rad_s;
    if (!std::isfinite(w.x) || !std::isfinite(w.y) || !std::isfinite(w.z)) {
      return Status::invalid_argument;
    }
    rate_.set(w);
    clock_.advance_to_ns(model_.sensor().next_tick_ns());
    port::GyroSample g[1] = {};
    port::ReadResult r{};
    const Status s = driver_.read_available(port::Span<port::GyroSample>(g), r);
    lost_ += r.lost;
    invalid_ += r.invalid;
    if (s != Status::ok && s != Status::data_loss) return s;
    if (r.samples != 1) return Status::unavailable;  // no sample at the chip's tick
    ++read_;
    out.counts = {g[0].raw.x, g[0].raw.y, g[0].raw.z};
    if (s == Status::data_loss) return Status::unavailable;  // samples lost: cannot stay in step
    const bool clipped = is_clipped_sample(out.counts[0]) || is_clipped_sample(out.counts[1]) ||
                         is_clipped_sample(out.counts[2]);
    return clipped ? Status::data_loss : Status::ok;
  }

  double rad_s_per_lsb() const override { return driver_.scale().rad_s_per_lsb(); }
  double odr_hz() const override {
    const std::uint32_t ns = driver_.scale().odr_dt_ns;
    return ns > 0 ? 1e9 / static_cast<double>(ns) : 0.0;
  }
  ChipPathStats stats() const override {
    return {model_.transactions(), read_, lost_, invalid_, startup_ns_};
  }
  std::string description() const override {
    char buf[160];
    std::snprintf(buf, sizeof buf, "mocked %s over %s, driver sora::port, %g LSB/(deg/s) at %g Hz%s",
                  to_string(config_.chip), to_string(config_.bus),
                  driver_.scale().lsb_per_dps(), odr_hz(),
                  reads_fifo() ? ", FIFO" : "");
    return buf;
  }

 private:
  // The ICM-42688-P and LSM6DSO drivers drain the FIFO when asked to; the
  // BMI088 gyro driver always does (its data-ready cannot be polled safely).
  bool reads_fifo() const {
    return config_.chip == ChipKind::bmi088 ||
           (config_.use_fifo && (config_.chip == ChipKind::icm42688 || config_.chip == ChipKind::lsm6dso));
  }
  port::RegisterBus& bus() {
    return config_.bus == BusKind::spi ? static_cast<port::RegisterBus&>(spi_) : i2c_;
  }

  ChipPathConfig config_;
  chip::VirtualClock clock_;
  chip::HeldRate rate_;
  typename Chip::Model model_;
  port::SpiRegisterBus spi_;
  port::I2cRegisterBus i2c_;
  chip::VirtualDelay delay_;
  typename Chip::Driver driver_;
  std::uint64_t read_ = 0;
  std::uint64_t lost_ = 0;
  std::uint64_t invalid_ = 0;
  std::uint64_t startup_ns_ = 0;
};

template <typename Chip, typename... ModelArgs>
Status build(const ChipPathConfig& config, std::unique_ptr<ChipGyroPath>& out, std::string& why,
             ModelArgs... model_args) {
  auto path = std::make_unique<ChipPathImpl<Chip>>(config, model_args...);
  const Status s = path->start(why);
  if (s != Status::ok) return s;
  out = std::move(path);
  return Status::ok;
}

std::string normalised(const std::string& name) {
  std::string s;
  for (char c : name) {
    if (c == '-' || c == '_') continue;
    s += (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
  }
  return s;
}

}  // namespace

const char* to_string(ChipKind chip) {
  switch (chip) {
    case ChipKind::icm42688: return "icm42688";
    case ChipKind::lsm6dso: return "lsm6dso";
    case ChipKind::bmi088: return "bmi088";
    case ChipKind::mpu6500: return "mpu6500";
    case ChipKind::mpu6050: return "mpu6050";
    case ChipKind::l3gd20h: return "l3gd20h";
  }
  return "?";
}

const char* to_string(BusKind bus) { return bus == BusKind::spi ? "SPI" : "I2C"; }

bool parse_chip_kind(const std::string& name, ChipKind& out) {
  const std::string n = normalised(name);
  const struct {
    const char* name;
    ChipKind kind;
  } names[] = {{"icm42688", ChipKind::icm42688}, {"icm42688p", ChipKind::icm42688},
               {"lsm6dso", ChipKind::lsm6dso},   {"bmi088", ChipKind::bmi088},
               {"mpu6500", ChipKind::mpu6500},   {"mpu6050", ChipKind::mpu6050},
               {"l3gd20h", ChipKind::l3gd20h}};
  for (const auto& e : names) {
    if (n == e.name) {
      out = e.kind;
      return true;
    }
  }
  return false;
}

Status make_chip_path(const ChipPathConfig& config, std::unique_ptr<ChipGyroPath>& out,
                      std::string& why) {
  out.reset();
  switch (config.chip) {
    case ChipKind::icm42688: return build<Icm>(config, out, why);
    case ChipKind::lsm6dso: return build<Lsm>(config, out, why);
    case ChipKind::bmi088: return build<Bmi>(config, out, why);
    case ChipKind::mpu6500:
      return build<Mpu<port::Mpu6xxxVariant::mpu6500>>(config, out, why,
                                                       chip::Mpu6xxxPart::mpu6500);
    case ChipKind::mpu6050:
      if (config.bus == BusKind::spi) {
        why = "the MPU-6050 has no SPI interface (PS-MPU-6000A-00 §1.2: the MPU-6000 does); use I2C";
        return Status::invalid_argument;
      }
      return build<Mpu<port::Mpu6xxxVariant::mpu6050>>(config, out, why,
                                                       chip::Mpu6xxxPart::mpu6050);
    case ChipKind::l3gd20h: return build<L3g>(config, out, why);
  }
  why = "unknown chip";
  return Status::invalid_argument;
}

}  // namespace sora::sim_io
