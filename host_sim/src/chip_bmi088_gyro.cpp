// SPDX-License-Identifier: MIT
// sora::sim::chip — BMI088 gyroscope model.
#include "sora/sim/chip/bmi088_gyro_model.hpp"

namespace sora::sim::chip {
namespace {

using R = Bmi088GyroRegister;

constexpr std::uint8_t kSoftResetCommand = 0xB6;   // §5.5.7
constexpr std::uint8_t kLpm1Normal = 0x00;         // §5.5.6
constexpr std::uint8_t kIntCtrlDataEn = 0x80;      // §5.5.8
constexpr std::uint8_t kDrdy = 0x80;               // §5.5.3
constexpr std::uint8_t kBandwidthFixedBit = 0x80;  // §5.5.5: bit 7 reads 1
constexpr std::uint8_t kBandwidthCodeMask = 0x0F;
// FIFO_CONFIG_1 fifo_mode [7:6]: 0x80 STREAM (the oldest frame makes
// room), 0x40 FIFO (stop when full), 0 off. FIFO_STATUS bit 7: overrun.
constexpr std::uint8_t kFifoModeMask = 0xC0;
constexpr std::uint8_t kFifoModeStream = 0x80;
constexpr std::uint8_t kFifoOverrun = 0x80;

/// §5.5.5: ODR of a GYRO_BANDWIDTH code as a period, 0 for reserved codes.
constexpr std::uint32_t odr_period_ns(std::uint8_t code) {
  switch (code) {
    case 0x00:
    case 0x01:
      return 500000;  // 2000 Hz
    case 0x02:
      return 1000000;  // 1000 Hz
    case 0x03:
      return 2500000;  // 400 Hz
    case 0x04:
    case 0x06:
      return 5000000;  // 200 Hz
    case 0x05:
    case 0x07:
      return 10000000;  // 100 Hz
    default:
      return 0;
  }
}

/// §5.5.4: 32768 LSB per range; reserved codes as +-2000 (unconfirmed).
constexpr double sensitivity_lsb_per_dps(std::uint8_t range_code) {
  switch (range_code & 0x07) {
    case 0x01:
      return 32768.0 / 1000.0;
    case 0x02:
      return 32768.0 / 500.0;
    case 0x03:
      return 32768.0 / 250.0;
    case 0x04:
      return 32768.0 / 125.0;
    default:
      return 32768.0 / 2000.0;
  }
}

std::uint8_t hi(std::int16_t v) {
  return static_cast<std::uint8_t>(static_cast<std::uint16_t>(v) >> 8);
}
std::uint8_t lo(std::int16_t v) {
  return static_cast<std::uint8_t>(static_cast<std::uint16_t>(v) & 0xFFu);
}

}  // namespace

Bmi088GyroModel::Bmi088GyroModel(VirtualClock& clock, RateInput& input, std::uint8_t i2c_address)
    : ChipModel(clock, input, WireFormat{0x80, 0x00, 0, i2c_address, 0x00}) {
  reset_registers(clock.now_ns());
}

void Bmi088GyroModel::drop_held() {
  if (held_) count_dropped(1);
  held_ = false;
}

void Bmi088GyroModel::clear_fifo() {
  count_dropped(fifo_frames_held());
  fifo_.clear();
  fifo_overrun_ = false;
}

void Bmi088GyroModel::store_frame(const RawCounts& counts) {
  std::uint8_t frame[fifo_frame_bytes] = {};
  for (std::size_t a = 0; a < 3; ++a) {
    frame[2 * a] = lo(counts[a]);
    frame[2 * a + 1] = hi(counts[a]);
  }
  if ((regs_[reg(R::FIFO_CONFIG_1)] & kFifoModeMask) == kFifoModeStream) {
    // The FIFO holds whole frames only while nothing was read in part; a
    // part-read frame at the front is dropped whole to make room.
    std::size_t dropped = 0;
    while (fifo_.room() < fifo_frame_bytes) {
      const std::size_t partial = fifo_.size() % fifo_frame_bytes;
      fifo_.discard(partial != 0 ? partial : fifo_frame_bytes);
      ++dropped;
    }
    if (fifo_.push_if_room(frame, fifo_frame_bytes) && dropped > 0) {
      count_dropped(dropped);
      fifo_overrun_ = true;
    }
    return;
  }
  if (!fifo_.push_if_room(frame, fifo_frame_bytes)) {  // FIFO mode, full: the new frame is lost
    count_dropped(1);
    fifo_overrun_ = true;
  }
}

std::uint8_t Bmi088GyroModel::pop_fifo() {
  if (fifo_.empty()) return 0x00;  // unconfirmed: what an over-read returns
  const std::uint8_t b = fifo_.pop();
  if (fifo_.size() % fifo_frame_bytes == 0) count_read_out();  // the frame's last byte
  return b;
}

std::uint8_t Bmi088GyroModel::next_address(std::uint8_t r, Increment inc) const {
  if (r == reg(R::FIFO_DATA)) return r;  // the read port: a burst stays on it
  return ChipModel::next_address(r, inc);
}

void Bmi088GyroModel::reset_registers(std::uint64_t now_ns) {
  drop_held();
  clear_fifo();
  for (auto& r : regs_) r = 0x00;
  regs_[reg(R::GYRO_CHIP_ID)] = 0x0F;
  regs_[reg(R::GYRO_BANDWIDTH)] = kBandwidthFixedBit;  // code 0: 2000 Hz
  regs_[reg(R::INT3_INT4_IO_CONF)] = 0x0F;
  rate_ = {};
  for (int a = 0; a < 3; ++a) msb_locked_[a] = false;
  reset_done_ns_ = 0;
  any_sample_ = false;
  drdy_armed_ = false;
  running_period_ns_ = 0;
  sensor_mut().stop();
  apply_power_and_rate(now_ns);  // normal mode at the reset ODR
}

void Bmi088GyroModel::apply_power_and_rate(std::uint64_t now_ns) {
  const bool on = !resetting(now_ns) && regs_[reg(R::GYRO_LPM1)] == kLpm1Normal;
  if (!on) {
    running_period_ns_ = 0;
    sensor_mut().stop();
    return;
  }
  const std::uint32_t period = odr_period_ns(regs_[reg(R::GYRO_BANDWIDTH)] & kBandwidthCodeMask);
  const double sens = sensitivity_lsb_per_dps(regs_[reg(R::GYRO_RANGE)]);
  if (period != running_period_ns_ || !sensor_mut().running()) {
    sensor_mut().start(now_ns, sens, period);
    running_period_ns_ = period;
  } else {
    sensor_mut().set_sensitivity(sens);
  }
}

void Bmi088GyroModel::update(std::uint64_t now_ns) {
  now_ns_ = now_ns;
  if (reset_done_ns_ != 0 && !resetting(now_ns)) {
    const std::uint64_t done_ns = reset_done_ns_;
    reset_done_ns_ = 0;
    apply_power_and_rate(done_ns);  // samples from the end of the start-up time
  }
  SensedSample s;
  while (next_sample(now_ns, s)) {
    drop_held();
    rate_ = s.counts;
    if ((regs_[reg(R::FIFO_CONFIG_1)] & kFifoModeMask) != 0) {
      store_frame(s.counts);  // counted in the FIFO
    } else {
      held_ = true;  // counted in the output registers
    }
    last_sample_ns_ = s.t_ns;
    any_sample_ = true;
    drdy_armed_ = (regs_[reg(R::GYRO_INT_CTRL)] & kIntCtrlDataEn) != 0;
  }
}

void Bmi088GyroModel::begin_transaction(std::uint8_t /*first_reg*/, bool /*is_read*/) {
  counted_in_txn_ = false;
}

std::uint8_t Bmi088GyroModel::read_register(std::uint8_t r) {
  if (r >= sizeof regs_ || resetting(now_ns_)) return 0x00;
  if (r >= reg(R::RATE_X_LSB) && r <= reg(R::RATE_Z_MSB)) {
    const auto axis = static_cast<std::size_t>((r - reg(R::RATE_X_LSB)) / 2);
    const bool is_lsb = (r - reg(R::RATE_X_LSB)) % 2 == 0;
    std::uint8_t v = 0;
    if (is_lsb) {
      v = lo(rate_[axis]);
      msb_locked_[axis] = true;  // §5.5.2: the MSB is kept until it is read
      locked_msb_[axis] = hi(rate_[axis]);
    } else {
      v = msb_locked_[axis] ? locked_msb_[axis] : hi(rate_[axis]);
      msb_locked_[axis] = false;
    }
    if (held_ && !counted_in_txn_) {
      count_read_out();
      held_ = false;
      counted_in_txn_ = true;
    }
    return v;
  }
  if (r == reg(R::GYRO_INT_STAT_1)) {
    const bool high = any_sample_ && drdy_armed_ && now_ns_ - last_sample_ns_ < drdy_pulse_ns;
    return high ? kDrdy : std::uint8_t{0x00};
  }
  if (r == reg(R::FIFO_STATUS)) {
    const auto frames = static_cast<std::uint8_t>(fifo_.size() / fifo_frame_bytes);
    return static_cast<std::uint8_t>((fifo_overrun_ ? kFifoOverrun : 0x00) | frames);
  }
  if (r == reg(R::FIFO_DATA)) return pop_fifo();
  return regs_[r];
}

void Bmi088GyroModel::write_register(std::uint8_t r, std::uint8_t value) {
  const std::uint64_t now = clock().now_ns();
  if (r >= sizeof regs_ || resetting(now)) return;
  switch (static_cast<R>(r)) {
    case R::GYRO_CHIP_ID:
    case R::GYRO_INT_STAT_1:
    case R::FIFO_STATUS:
      return;  // read-only
    case R::GYRO_SOFTRESET:
      if (value == kSoftResetCommand) {
        reset_registers(now);
        reset_done_ns_ = now + soft_reset_ns;
        apply_power_and_rate(now);  // stopped until the start-up time has passed
      }
      return;
    case R::GYRO_BANDWIDTH: {
      const auto code = static_cast<std::uint8_t>(value & kBandwidthCodeMask);
      if (odr_period_ns(code) == 0) return;  // reserved code: ignored (unconfirmed)
      regs_[r] = static_cast<std::uint8_t>(kBandwidthFixedBit | code);
      apply_power_and_rate(now);
      return;
    }
    case R::FIFO_CONFIG_1:
      regs_[r] = value;
      clear_fifo();  // any write empties the FIFO and clears fifo_overrun
      return;
    case R::FIFO_DATA:
      return;  // the read port
    case R::GYRO_RANGE:
    case R::GYRO_LPM1:
      regs_[r] = value;
      apply_power_and_rate(now);
      return;
    default:
      if (r >= reg(R::RATE_X_LSB) && r <= reg(R::RATE_Z_MSB)) return;  // read-only
      regs_[r] = value;
      return;
  }
}

}  // namespace sora::sim::chip
