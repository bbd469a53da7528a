// SPDX-License-Identifier: MIT
// sora::port — LSM6DSO driver (DS12140 rev 2).
#include "sora/port/drivers/lsm6dso.hpp"

namespace sora::port {
namespace {
constexpr std::uint8_t r(Lsm6dsoReg reg) { return static_cast<std::uint8_t>(reg); }
}  // namespace

ProbeResult Lsm6dso::probe() {
  return detail::probe(bus_, r(Lsm6dsoReg::who_am_i), lsm6dso::who_am_i_value);
}

Status Lsm6dso::reset() {
  configured_ = false;
  const Status s = bus_.write_u8(r(Lsm6dsoReg::ctrl3_c), lsm6dso::ctrl3_sw_reset);
  if (s != Status::ok) return s;
  return detail::poll_register(bus_, delay_, r(Lsm6dsoReg::ctrl3_c), lsm6dso::ctrl3_sw_reset, 0,
                               PollPlan{100, 100, 100});
}

Status Lsm6dso::configure(const Lsm6dsoConfig& config) {
  if (!is_valid(config)) return Status::invalid_argument;
  configured_ = false;
  Status s = detail::write_checked(bus_, r(Lsm6dsoReg::ctrl3_c),
                                   lsm6dso::ctrl3_bdu | lsm6dso::ctrl3_if_inc);
  if (s != Status::ok) return s;
  // FIFO to bypass first: it empties the FIFO (§6.5.1), so a drain never
  // returns words from before this configuration.
  s = detail::write_checked(bus_, r(Lsm6dsoReg::fifo_ctrl4),
                            lsm6dso::fifo_mode.encode(lsm6dso::fifo_mode_bypass));
  if (s != Status::ok) return s;
  s = detail::write_checked(bus_, r(Lsm6dsoReg::ctrl2_g), ctrl2_g_value(config));
  if (s != Status::ok) return s;
  if (config.use_fifo) {
    s = detail::write_checked(bus_, r(Lsm6dsoReg::fifo_ctrl3),
                              lsm6dso::bdr_gy.encode(static_cast<std::uint8_t>(config.odr)));
    if (s != Status::ok) return s;
    s = detail::write_checked(bus_, r(Lsm6dsoReg::fifo_ctrl4),
                              lsm6dso::fifo_mode.encode(lsm6dso::fifo_mode_continuous));
    if (s != Status::ok) return s;
  }
  fifo_ = config.use_fifo;
  ctrl2_g_ = ctrl2_g_value(config);
  scale_ = {sensitivity(config.full_scale), odr_period_ns(config.odr)};
  configured_ = true;
  return Status::ok;
}

Status Lsm6dso::data_ready(bool& ready) {
  if (!configured_) return Status::failed_precondition;
  const Status s = detail::test_bits(bus_, r(Lsm6dsoReg::status_reg), lsm6dso::status_gda, ready);
  if (s != Status::ok || ready) return s;
  return still_configured();
}

Status Lsm6dso::still_configured() {
  // SW_RESET / power-on put CTRL2_G to 0x00 (§9.13: ODR_G = 0, gyroscope
  // powered down); configure() never writes 0 there (ODR codes 1..10).
  return detail::expect_configured(bus_, r(Lsm6dsoReg::ctrl2_g), ctrl2_g_, 0xFF, configured_);
}

Status Lsm6dso::read_sample(GyroSample& out) {
  if (!configured_) return Status::failed_precondition;
  std::uint8_t b[6] = {};
  const Status s = bus_.read(r(Lsm6dsoReg::outx_l_g), b);
  if (s != Status::ok) return s;
  out = {{le16(b), le16(b + 2), le16(b + 4)}, scale_.odr_dt_ns};
  return Status::ok;
}

Status Lsm6dso::read_fifo(Span<GyroSample> out, ReadResult& result) {
  result = {};
  if (!configured_ || !fifo_) return Status::failed_precondition;
  std::uint8_t st[2] = {};
  Status s = bus_.read(r(Lsm6dsoReg::fifo_status1), st);
  if (s != Status::ok) return s;
  if ((st[1] & lsm6dso::fifo_ovr_latched) != 0) {
    result.overflow = true;
    result.lost = 1;
  }
  const std::size_t words =
      (static_cast<std::size_t>(lsm6dso::diff_fifo_high.decode(st[1])) << 8) | st[0];
  result.available = words;
  if (words == 0 && !result.overflow) return still_configured();
  std::size_t written = 0;
  std::size_t i = 0;
  for (; i < words && written < out.size(); ++i) {
    std::uint8_t w[lsm6dso::fifo_word_bytes] = {};
    s = bus_.read(r(Lsm6dsoReg::fifo_data_out_tag), w);
    if (s != Status::ok) {
      result.lost += 1;  // the word may have left the FIFO
      result.samples = written;
      return s;
    }
    if (lsm6dso::tag_sensor.decode(w[0]) != lsm6dso::tag_gyroscope_nc) {
      ++result.invalid;
      continue;
    }
    out[written++] = {{le16(w + 1), le16(w + 3), le16(w + 5)}, scale_.odr_dt_ns};
  }
  result.samples = written;
  result.more = i < words;
  return result.overflow ? Status::data_loss : Status::ok;
}

Status Lsm6dso::read_available(Span<GyroSample> out, ReadResult& result) {
  result = {};
  if (configured_ && fifo_) return read_fifo(out, result);
  return detail::read_one_when_ready(*this, configured_, out, result);
}

}  // namespace sora::port
