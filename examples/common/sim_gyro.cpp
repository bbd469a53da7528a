// SPDX-License-Identifier: MIT
// examples/common — the simulated gyro of sim_gyro.h: a host_sim chip model
// in static storage, its SpiDevice / I2cDevice faces wrapped as the C
// platform structs.
#include "sim_gyro.h"

#include <cstddef>
#include <cstdint>
#include <new>

#include "sora/port/bus.hpp"
#include "sora/sim/chip/icm42688_model.hpp"
#include "sora/sim/chip/l3gd20h_model.hpp"
#include "sora/sim/chip/rate_input.hpp"
#include "sora/sim/chip/virtual_clock.hpp"

namespace {

namespace chip = sora::sim::chip;

constexpr double kRadPerDeg = 3.14159265358979323846 / 180.0;

// `ticks` samples at the rate set, then zero. The chip asks once per tick.
class CountedRate final : public chip::RateInput {
 public:
  void set(const sora::sim::Vec3d& rate_rad_s, std::uint32_t ticks) {
    rate_ = rate_rad_s;
    left_ = ticks;
  }
  std::uint32_t left() const { return left_; }
  sora::sim::Vec3d rate_rad_s(std::uint64_t /*t_ns*/) override {
    if (left_ == 0) return {};
    --left_;
    return rate_;
  }

 private:
  sora::sim::Vec3d rate_{};
  std::uint32_t left_ = 0;
};

// Everything the simulated board holds; one at a time, rebuilt by init.
struct Board {
  chip::VirtualClock clock;
  CountedRate rate;
  chip::VirtualDelay delay{clock};
  chip::ChipModel* model = nullptr;
  alignas(chip::Icm42688Model) alignas(chip::L3gd20hModel) unsigned char model_storage
      [sizeof(chip::Icm42688Model) > sizeof(chip::L3gd20hModel) ? sizeof(chip::Icm42688Model)
                                                                : sizeof(chip::L3gd20hModel)];
};

alignas(Board) unsigned char g_board_storage[sizeof(Board)];
Board* g_board = nullptr;

sora_port_status to_c(sora::Status s) {
  switch (s) {
    case sora::Status::ok:
      return SORA_PORT_OK;
    case sora::Status::invalid_argument:
      return SORA_PORT_INVALID_ARGUMENT;
    case sora::Status::deadline_exceeded:
      return SORA_PORT_DEADLINE_EXCEEDED;
    case sora::Status::data_loss:
      return SORA_PORT_DATA_LOSS;
    default:
      return SORA_PORT_UNAVAILABLE;
  }
}

// A NULL payload pointer makes an empty span (Span drops the length), so
// the one payload sora_port.h passes is the one the model sees.
sora_port_status spi_transact(void* /*context*/, const uint8_t* header, size_t header_len,
                              const uint8_t* tx, uint8_t* rx, size_t len) {
  if (g_board == nullptr) return SORA_PORT_UNAVAILABLE;
  sora::port::SpiDevice& dev = *g_board->model;
  return to_c(dev.transact(sora::port::ConstByteSpan(header, header_len),
                           sora::port::ConstByteSpan(tx, len), sora::port::ByteSpan(rx, len)));
}

sora_port_status i2c_write_read(void* /*context*/, uint8_t address, const uint8_t* tx,
                                size_t tx_len, uint8_t* rx, size_t rx_len) {
  if (g_board == nullptr) return SORA_PORT_UNAVAILABLE;
  sora::port::I2cDevice& dev = *g_board->model;
  return to_c(dev.write_read(address, sora::port::ConstByteSpan(tx, tx_len),
                             sora::port::ByteSpan(rx, rx_len)));
}

void delay_us(void* /*context*/, uint32_t us) {
  if (g_board != nullptr) g_board->clock.advance_ns(static_cast<std::uint64_t>(us) * 1000u);
}

}  // namespace

extern "C" {

int sim_gyro_init(sim_gyro_chip which) {
  if (which != SIM_GYRO_ICM42688 && which != SIM_GYRO_L3GD20H) return -1;
  // Board and models are trivially destructible in effect (no resources):
  // a new board is built over the old one.
  g_board = new (g_board_storage) Board;
  if (which == SIM_GYRO_ICM42688) {
    g_board->model =
        new (g_board->model_storage) chip::Icm42688Model(g_board->clock, g_board->rate);
  } else {
    g_board->model = new (g_board->model_storage) chip::L3gd20hModel(g_board->clock, g_board->rate);
  }
  return 0;
}

void sim_gyro_set_rate_dps(const double rate_dps[3], uint32_t ticks) {
  if (g_board == nullptr || rate_dps == nullptr) return;
  g_board->rate.set({rate_dps[0] * kRadPerDeg, rate_dps[1] * kRadPerDeg, rate_dps[2] * kRadPerDeg},
                    ticks);
}

uint32_t sim_gyro_rate_ticks_left(void) {
  return g_board != nullptr ? g_board->rate.left() : 0;
}

sora_port_spi sim_gyro_spi(void) {
  return {nullptr, spi_transact};
}
sora_port_i2c sim_gyro_i2c(void) {
  return {nullptr, i2c_write_read};
}
sora_port_delay sim_gyro_delay(void) {
  return {nullptr, delay_us};
}

uint64_t sim_gyro_now_ns(void) {
  return g_board != nullptr ? g_board->clock.now_ns() : 0;
}
void sim_gyro_advance_ns(uint64_t dt_ns) {
  if (g_board != nullptr) g_board->clock.advance_ns(dt_ns);
}
void sim_gyro_advance_to_ns(uint64_t t_ns) {
  if (g_board != nullptr) g_board->clock.advance_to_ns(t_ns);
}
uint32_t sim_gyro_period_ns(void) {
  return g_board != nullptr ? g_board->model->sensor().period_ns() : 0;
}

}  // extern "C"
