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

// One chip's choices: its driver's codes with the nominal range / rate
// they stand for (the driver's own sensitivity and period tables give the
// exact figures).
template <typename Code>
struct Choice {
  double nominal;
  Code code;
};

template <typename Code, std::size_t N>
bool pick(const Choice<Code> (&table)[N], double wanted, double rel_tol, Code& out,
          const char* what, const char* unit, std::string& why) {
  for (const Choice<Code>& c : table) {
    if (std::fabs(c.nominal - wanted) <= rel_tol * c.nominal) {
      out = c.code;
      return true;
    }
  }
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", wanted);
  why = std::string(what) + " " + buf + " " + unit + " is not one the chip has (";
  for (std::size_t i = 0; i < N; ++i) {
    std::snprintf(buf, sizeof buf, "%s%g", i == 0 ? "" : ", ", table[i].nominal);
    why += buf;
  }
  why += std::string(" ") + unit + ")";
  return false;
}

constexpr double kOdrRelTol = 0.01;

// The chip's rate nearest 1 kHz, when the config leaves it open.
template <typename Code, std::size_t N>
double default_odr(const Choice<Code> (&table)[N]) {
  double best = table[0].nominal;
  for (const Choice<Code>& c : table) {
    if (std::fabs(c.nominal - 1000.0) < std::fabs(best - 1000.0)) best = c.nominal;
  }
  return best;
}

// The full-scale code (nominal exactly) and the ODR code (within
// kOdrRelTol; the rate nearest 1 kHz when the config leaves it open).
template <typename Range, std::size_t NR, typename Odr, std::size_t NO>
bool pick_range_and_odr(const ChipPathConfig& c, const Choice<Range> (&ranges)[NR], Range& range,
                        const Choice<Odr> (&rates)[NO], Odr& odr, std::string& why) {
  return pick(ranges, c.full_scale_dps, 0.0, range, "full scale", "deg/s", why) &&
         pick(rates, c.odr_hz > 0 ? c.odr_hz : default_odr(rates), kOdrRelTol, odr, "ODR", "Hz", why);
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
    using F = port::Icm42688FullScale;
    using O = port::Icm42688Odr;
    static const Choice<F> ranges[] = {{2000, F::dps2000}, {1000, F::dps1000}, {500, F::dps500},
                                       {250, F::dps250},   {125, F::dps125},   {62.5, F::dps62_5},
                                       {31.25, F::dps31_25}, {15.625, F::dps15_625}};
    static const Choice<O> rates[] = {{32000, O::hz32000}, {16000, O::hz16000}, {8000, O::hz8000},
                                      {4000, O::hz4000},   {2000, O::hz2000},   {1000, O::hz1000},
                                      {500, O::hz500},     {200, O::hz200},     {100, O::hz100},
                                      {50, O::hz50},       {25, O::hz25},       {12.5, O::hz12_5}};
    out.use_fifo = c.use_fifo;
    return pick_range_and_odr(c, ranges, out.full_scale, rates, out.odr, why);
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
    using F = port::Lsm6dsoFullScale;
    using O = port::Lsm6dsoOdr;
    static const Choice<F> ranges[] = {{2000, F::dps2000}, {1000, F::dps1000}, {500, F::dps500},
                                       {250, F::dps250},   {125, F::dps125}};
    static const Choice<O> rates[] = {{12.5, O::hz12_5}, {26, O::hz26},     {52, O::hz52},
                                      {104, O::hz104},   {208, O::hz208},   {416, O::hz416},
                                      {833, O::hz833},   {1660, O::hz1660}, {3330, O::hz3330},
                                      {6660, O::hz6660}};
    out.use_fifo = c.use_fifo;
    return pick_range_and_odr(c, ranges, out.full_scale, rates, out.odr, why);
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
    using R = port::Bmi088GyroRange;
    using B = port::Bmi088GyroBandwidth;
    static const Choice<R> ranges[] = {{2000, R::dps2000}, {1000, R::dps1000}, {500, R::dps500},
                                       {250, R::dps250},   {125, R::dps125}};
    // One bandwidth per rate: the widest filter the rate offers.
    static const Choice<B> rates[] = {{2000, B::odr2000_bw532}, {1000, B::odr1000_bw116},
                                      {400, B::odr400_bw47},    {200, B::odr200_bw64},
                                      {100, B::odr100_bw32}};
    return pick_range_and_odr(c, ranges, out.range, rates, out.bandwidth, why);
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
    using F = port::Mpu6xxxFullScale;
    static const Choice<F> ranges[] = {{2000, F::dps2000}, {1000, F::dps1000}, {500, F::dps500},
                                       {250, F::dps250}};
    // DLPF_CFG 1 (gyro output 1 kHz) and SMPLRT_DIV = 1000 / rate - 1; the
    // 8 kHz rate needs DLPF_CFG 0.
    struct Rate {
      std::uint8_t dlpf, div;
    };
    static const Choice<Rate> rates[] = {{8000, {0, 0}}, {1000, {1, 0}}, {500, {1, 1}},
                                         {250, {1, 3}},  {200, {1, 4}},  {100, {1, 9}}};
    Rate r{};
    if (!pick_range_and_odr(c, ranges, out.full_scale, rates, r, why)) return false;
    out.dlpf_cfg = r.dlpf;
    out.smplrt_div = r.div;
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
    using F = port::L3gd20hFullScale;
    using O = port::L3gd20hOdr;
    static const Choice<F> ranges[] = {{2000, F::dps2000}, {500, F::dps500}, {245, F::dps245}};
    static const Choice<O> rates[] = {{800, O::hz800}, {400, O::hz400}, {200, O::hz200}, {100, O::hz100}};
    return pick_range_and_odr(c, ranges, out.full_scale, rates, out.odr, why);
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
        i2c_(model_, port::I2cAddress::seven_bit<Chip::i2c_address>(), Chip::i2c),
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
