// SPDX-License-Identifier: MIT
// sora::port — L3GD20H driver (DocID023469 rev 2).
#include "sora/port/drivers/l3gd20h.hpp"

namespace sora::port {
namespace {
constexpr std::uint8_t r(L3gd20hReg reg) { return static_cast<std::uint8_t>(reg); }
}  // namespace

ProbeResult L3gd20h::probe() {
  return detail::probe(bus_, r(L3gd20hReg::who_am_i), l3gd20h::who_am_i_value);
}

Status L3gd20h::reset() {
  configured_ = false;
  const Status s = bus_.write_u8(r(L3gd20hReg::low_odr), l3gd20h::sw_res);
  if (s != Status::ok) return s;
  return detail::poll_register(bus_, delay_, r(L3gd20hReg::low_odr), l3gd20h::sw_res, 0,
                               PollPlan{1000, 1000, 20});
}

Status L3gd20h::configure(const L3gd20hConfig& config) {
  if (!is_valid(config)) return Status::invalid_argument;
  configured_ = false;
  Status s = detail::write_checked(
      bus_, r(L3gd20hReg::ctrl4),
      static_cast<std::uint8_t>(l3gd20h::bdu |
                                l3gd20h::fs.encode(static_cast<std::uint8_t>(config.full_scale))));
  if (s != Status::ok) return s;
  s = detail::write_checked(bus_, r(L3gd20hReg::low_odr), 0x00);
  if (s != Status::ok) return s;
  const auto ctrl1 = static_cast<std::uint8_t>(
      l3gd20h::dr.encode(static_cast<std::uint8_t>(config.odr)) | l3gd20h::bw.encode(config.bandwidth) |
      l3gd20h::pd_normal | l3gd20h::xyz_enable);
  s = detail::write_checked(bus_, r(L3gd20hReg::ctrl1), ctrl1);
  if (s != Status::ok) return s;
  ctrl1_ = ctrl1;
  scale_ = {sensitivity(config.full_scale), odr_period_ns(config.odr)};
  configured_ = true;
  return Status::ok;
}

Status L3gd20h::data_ready(bool& ready) {
  if (!configured_) return Status::failed_precondition;
  const Status s = detail::test_bits(bus_, r(L3gd20hReg::status), l3gd20h::zyxda, ready);
  if (s != Status::ok || ready) return s;
  // A reset (SW_RES, BOOT, power-on) puts CTRL1 to 0x07 (§7.2: PD = 0,
  // power-down); configure() always writes PD = 1.
  return detail::expect_configured(bus_, r(L3gd20hReg::ctrl1), ctrl1_, 0xFF, configured_);
}

Status L3gd20h::read_sample(GyroSample& out) {
  if (!configured_) return Status::failed_precondition;
  std::uint8_t b[6] = {};
  const Status s = bus_.read(r(L3gd20hReg::out_x_l), b);
  if (s != Status::ok) return s;
  out = {{le16(b), le16(b + 2), le16(b + 4)}, scale_.odr_dt_ns};
  return Status::ok;
}

Status L3gd20h::read_available(Span<GyroSample> out, ReadResult& result) {
  return detail::read_one_when_ready(*this, configured_, out, result);
}

}  // namespace sora::port
