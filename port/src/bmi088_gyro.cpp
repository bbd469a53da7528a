// SPDX-License-Identifier: MIT
// sora::port — BMI088 gyroscope driver (BST-BMI088-DS001 rev 1.3).
#include "sora/port/drivers/bmi088_gyro.hpp"

namespace sora::port {
namespace {
constexpr std::uint8_t r(Bmi088GyroReg reg) { return static_cast<std::uint8_t>(reg); }
}  // namespace

ProbeResult Bmi088Gyro::probe() {
  return detail::probe(bus_, r(Bmi088GyroReg::gyro_chip_id), bmi088_gyro::chip_id_value);
}

Status Bmi088Gyro::reset() {
  configured_ = false;
  const Status s = bus_.write_u8(r(Bmi088GyroReg::gyro_softreset), bmi088_gyro::softreset_command);
  if (s != Status::ok) return s;
  return detail::poll_register(bus_, delay_, r(Bmi088GyroReg::gyro_chip_id), 0xFF,
                               bmi088_gyro::chip_id_value,
                               PollPlan{bmi088_gyro::reset_settle_us, 1000, 10});
}

Status Bmi088Gyro::configure(const Bmi088GyroConfig& config) {
  if (!is_valid(config)) return Status::invalid_argument;
  configured_ = false;
  Status s = detail::write_checked(bus_, r(Bmi088GyroReg::gyro_range),
                                   static_cast<std::uint8_t>(config.range));
  if (s != Status::ok) return s;
  s = detail::write_checked(bus_, r(Bmi088GyroReg::gyro_bandwidth),
                            static_cast<std::uint8_t>(config.bandwidth),
                            bmi088_gyro::bandwidth_readback_mask);
  if (s != Status::ok) return s;
  s = detail::write_checked(bus_, r(Bmi088GyroReg::gyro_lpm1), bmi088_gyro::lpm1_normal);
  if (s != Status::ok) return s;
  s = detail::write_checked(bus_, r(Bmi088GyroReg::fifo_config_1),
                            bmi088_gyro::fifo_config_1_stream_xyz);
  if (s != Status::ok) return s;
  scale_ = {sensitivity(config.range), odr_period_ns(config.bandwidth)};
  configured_ = true;
  return Status::ok;
}

Status Bmi088Gyro::read_sample(GyroSample& out) {
  if (!configured_) return Status::failed_precondition;
  std::uint8_t b[6] = {};
  const Status s = bus_.read(r(Bmi088GyroReg::rate_x_lsb), b);
  if (s != Status::ok) return s;
  out = {{le16(b), le16(b + 2), le16(b + 4)}, scale_.odr_dt_ns};
  return Status::ok;
}

Status Bmi088Gyro::read_available(Span<GyroSample> out, ReadResult& result) {
  result = {};
  if (!configured_) return Status::failed_precondition;
  std::uint8_t status = 0;
  Status s = bus_.read_u8(r(Bmi088GyroReg::fifo_status), status);
  if (s != Status::ok) return s;
  const bool overrun = (status & bmi088_gyro::fifo_overrun) != 0;
  const std::size_t frames = bmi088_gyro::fifo_frame_counter.decode(status);
  result.available = frames;
  if (frames == 0 && !overrun) {
    // Empty: still configured, or did the chip reset (FIFO off)?
    return detail::expect_configured(bus_, r(Bmi088GyroReg::fifo_config_1),
                                     bmi088_gyro::fifo_config_1_stream_xyz,
                                     bmi088_gyro::fifo_mode.mask(), configured_);
  }
  constexpr std::size_t chunk_frames =
      SpiRegisterBus::max_burst_bytes / bmi088_gyro::fifo_frame_bytes;  // 10
  std::size_t want = frames < out.size() ? frames : out.size();
  std::size_t written = 0;
  while (written < want) {
    std::size_t n = want - written;
    if (n > chunk_frames) n = chunk_frames;
    std::uint8_t buf[chunk_frames * bmi088_gyro::fifo_frame_bytes];  // filled by the read
    s = bus_.read(r(Bmi088GyroReg::fifo_data), ByteSpan(buf, n * bmi088_gyro::fifo_frame_bytes));
    if (s != Status::ok) {
      result.lost = static_cast<std::uint32_t>(n);
      result.samples = written;
      return s;
    }
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint8_t* f = buf + i * bmi088_gyro::fifo_frame_bytes;
      out[written++] = {{le16(f), le16(f + 2), le16(f + 4)}, scale_.odr_dt_ns};
    }
  }
  result.samples = written;
  if (!overrun) {
    result.more = frames > written;
    return Status::ok;
  }
  // fifo_overrun stays set until FIFO_CONFIG_1 is written; the write also
  // empties the FIFO, so the frames not taken are lost with it.
  result.overflow = true;
  result.lost = static_cast<std::uint32_t>(1 + (frames - written));
  s = bus_.write_u8(r(Bmi088GyroReg::fifo_config_1), bmi088_gyro::fifo_config_1_stream_xyz);
  if (s != Status::ok) return s;
  return Status::data_loss;
}

}  // namespace sora::port
