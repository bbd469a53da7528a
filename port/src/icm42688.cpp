// SPDX-License-Identifier: MIT
// sora::port — ICM-42688-P driver (DS-000347 rev 1.7).
#include "sora/port/drivers/icm42688.hpp"

namespace sora::port {
namespace {
constexpr std::uint8_t r(Icm42688Reg reg) { return static_cast<std::uint8_t>(reg); }
}  // namespace

ProbeResult Icm42688::probe() {
  const Status s = bank0();
  if (s != Status::ok) return {s, icm42688::who_am_i_value, 0};
  return detail::probe(banks_.bus(), r(Icm42688Reg::who_am_i), icm42688::who_am_i_value);
}

Status Icm42688::reset() {
  configured_ = false;
  Status s = bank0();
  if (s != Status::ok) return s;
  s = banks_.bus().write_u8(r(Icm42688Reg::device_config), icm42688::soft_reset_config);
  if (s != Status::ok) return s;
  banks_.assume_bank(0);  // the reset returns every register, REG_BANK_SEL too, to default
  return detail::poll_register(banks_.bus(), delay_, r(Icm42688Reg::int_status),
                               icm42688::int_status_reset_done, icm42688::int_status_reset_done,
                               PollPlan{1000, 1000, 10});
}

Status Icm42688::configure(const Icm42688Config& config) {
  if (!is_valid(config)) return Status::invalid_argument;
  configured_ = false;
  Status s = bank0();
  if (s != Status::ok) return s;
  RegisterBus& bus = banks_.bus();
  const auto gyro_config0 = static_cast<std::uint8_t>(
      icm42688::gyro_fs_sel.encode(static_cast<std::uint8_t>(config.full_scale)) |
      icm42688::gyro_odr.encode(static_cast<std::uint8_t>(config.odr)));
  const std::uint8_t fifo_mode = icm42688::fifo_mode.encode(
      config.use_fifo ? icm42688::fifo_mode_stream : icm42688::fifo_mode_bypass);
  const std::uint8_t pwr = icm42688::gyro_mode.encode(icm42688::gyro_mode_low_noise);
  // Written and read back in this order; PWR_MGMT0, last, is written alone
  // below: 200 us must pass before its read-back (§14 PWR_MGMT0 note).
  detail::RegisterValue regs[5] = {};
  std::size_t n_regs = 0;
  regs[n_regs++] = {r(Icm42688Reg::intf_config0), icm42688::intf_config0_big_endian_bytes};
  regs[n_regs++] = {r(Icm42688Reg::gyro_config0), gyro_config0};
  if (config.use_fifo) regs[n_regs++] = {r(Icm42688Reg::fifo_config1), icm42688::fifo_config1_gyro};
  regs[n_regs++] = {r(Icm42688Reg::fifo_config), fifo_mode};
  s = detail::write_all_checked(bus, Span<const detail::RegisterValue>(regs, n_regs));
  if (s != Status::ok) return s;
  regs[n_regs++] = {r(Icm42688Reg::pwr_mgmt0), pwr};
  s = bus.write_u8(r(Icm42688Reg::pwr_mgmt0), pwr);
  if (s != Status::ok) return s;
  delay_.delay_us(200);
  std::uint8_t back = 0;
  s = bus.read_u8(r(Icm42688Reg::pwr_mgmt0), back);
  if (s != Status::ok) return s;
  if (back != pwr) return Status::unavailable;
  delay_.delay_us(30000);
  if (config.use_fifo) {
    // FIFO_FLUSH self-clears; it drops what was queued while configuring.
    s = bus.write_u8(r(Icm42688Reg::signal_path_reset), icm42688::fifo_flush);
    if (s != Status::ok) return s;
    // FIFO_LOST_PKT is a plain read-only counter (§13 type R, not R/C like
    // INT_STATUS): losses are reported as its change from this baseline.
    std::uint8_t lost[2] = {};
    s = bus.read(r(Icm42688Reg::fifo_lost_pkt0), lost);
    if (s != Status::ok) return s;
    lost_pkt_seen_ = static_cast<std::uint16_t>(lost[0] | (lost[1] << 8));
  }
  // INT_STATUS is clear-on-read: this read drops a RESET_DONE_INT, so that
  // read_fifo()/data_ready() seeing it set means the chip has reset since.
  std::uint8_t status = 0;
  s = bus.read_u8(r(Icm42688Reg::int_status), status);
  if (s != Status::ok) return s;
  if ((status & icm42688::int_status_reset_done) != 0) {
    // Left from power-on (or a reset() never polled), harmless; or the chip
    // reset while being configured, which this read just hid, and the
    // registers written before it are back at their defaults. Every register
    // still holding its value tells the two apart: a reset after the
    // PWR_MGMT0 write turned the gyro off (reset value 0x00), one before a
    // write left that register right. The read-backs cost nothing on the
    // usual path, where reset() has already cleared the flag.
    s = detail::expect_all(bus, Span<const detail::RegisterValue>(regs, n_regs));
    if (s != Status::ok) return s;
  }
  fifo_ = config.use_fifo;
  scale_ = {sensitivity(config.full_scale), odr_period_ns(config.odr)};
  configured_ = true;
  return Status::ok;
}

Status Icm42688::data_ready(bool& ready) {
  if (!configured_) return Status::failed_precondition;
  Status s = bank0();
  if (s != Status::ok) return s;
  std::uint8_t status = 0;
  s = banks_.bus().read_u8(r(Icm42688Reg::int_status), status);
  if (s != Status::ok) return s;
  if ((status & icm42688::int_status_reset_done) != 0) {  // the chip reset: config gone
    configured_ = false;
    return Status::failed_precondition;
  }
  ready = (status & icm42688::int_status_data_rdy) != 0;
  return Status::ok;
}

Status Icm42688::read_sample(GyroSample& out) {
  if (!configured_) return Status::failed_precondition;
  Status s = bank0();
  if (s != Status::ok) return s;
  std::uint8_t b[6] = {};
  s = banks_.bus().read(r(Icm42688Reg::gyro_data_x1), b);
  if (s != Status::ok) return s;
  out = {{be16(b), be16(b + 2), be16(b + 4)}, scale_.odr_dt_ns};
  return Status::ok;
}

Status Icm42688::read_fifo(Span<GyroSample> out, ReadResult& result) {
  result = {};
  if (!configured_ || !fifo_) return Status::failed_precondition;
  Status s = bank0();
  if (s != Status::ok) return s;
  RegisterBus& bus = banks_.bus();
  std::uint8_t head[3] = {};  // INT_STATUS, FIFO_COUNTH, FIFO_COUNTL: adjacent
  s = bus.read(r(Icm42688Reg::int_status), head);
  if (s != Status::ok) return s;
  if ((head[0] & icm42688::int_status_reset_done) != 0) {  // the chip reset: config gone
    configured_ = false;
    return Status::failed_precondition;
  }
  if ((head[0] & icm42688::int_status_fifo_full) != 0) {
    std::uint8_t lost[2] = {};
    s = bus.read(r(Icm42688Reg::fifo_lost_pkt0), lost);
    if (s != Status::ok) return s;
    // The counter does not clear on read: the packets lost since the last
    // look are its change (mod 2^16).
    const auto now = static_cast<std::uint16_t>(lost[0] | (lost[1] << 8));
    result.lost = static_cast<std::uint16_t>(now - lost_pkt_seen_);
    lost_pkt_seen_ = now;
    result.overflow = result.lost > 0;
  }
  const std::size_t count_bytes = (static_cast<std::size_t>(head[1]) << 8) | head[2];
  std::size_t packets = count_bytes / icm42688::fifo_packet_bytes;
  result.available = packets;
  constexpr std::size_t chunk_packets = SpiRegisterBus::max_burst_bytes / icm42688::fifo_packet_bytes;
  std::size_t written = 0;
  bool empty = false;
  while (packets > 0 && written < out.size() && !empty) {
    std::size_t n = packets < chunk_packets ? packets : chunk_packets;
    if (n > out.size() - written) n = out.size() - written;
    std::uint8_t buf[chunk_packets * icm42688::fifo_packet_bytes];  // filled by the read
    s = bus.read(r(Icm42688Reg::fifo_data), ByteSpan(buf, n * icm42688::fifo_packet_bytes));
    if (s != Status::ok) {
      result.lost += static_cast<std::uint32_t>(n);
      result.samples = written;
      return s;
    }
    packets -= n;
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint8_t* p = buf + i * icm42688::fifo_packet_bytes;
      if ((p[0] & icm42688::header_msg) != 0) {
        // "FIFO empty" (§6.1) inside the count: either the chip ran dry (a
        // wrong count, a reset since it was read) or a corrupted header.
        // The burst's packets are popped either way, so this one and the
        // rest of the burst are counted invalid, not dropped from every
        // count; what follows an empty header is not trusted to be aligned
        // packets. No further burst is read: the count is not trusted either.
        result.invalid += static_cast<std::uint32_t>(n - i);
        empty = true;
        break;
      }
      const bool gyro_only = (p[0] & (icm42688::header_accel | icm42688::header_gyro |
                                      icm42688::header_20)) == icm42688::header_gyro;
      const Vec3<std::int16_t> raw{be16(p + 1), be16(p + 3), be16(p + 5)};
      if (!gyro_only || raw.x == icm42688::fifo_invalid_sample ||
          raw.y == icm42688::fifo_invalid_sample || raw.z == icm42688::fifo_invalid_sample) {
        ++result.invalid;
        continue;
      }
      out[written++] = {raw, scale_.odr_dt_ns};
    }
  }
  result.samples = written;
  result.more = packets > 0 && !empty;
  return result.overflow ? Status::data_loss : Status::ok;
}

Status Icm42688::read_available(Span<GyroSample> out, ReadResult& result) {
  result = {};
  if (configured_ && fifo_) return read_fifo(out, result);
  return detail::read_one_when_ready(*this, configured_, out, result);
}

}  // namespace sora::port
