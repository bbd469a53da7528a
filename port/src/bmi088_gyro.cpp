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
  s = detail::write_checked(bus_, r(Bmi088GyroReg::gyro_int_ctrl), bmi088_gyro::int_ctrl_data_en);
  if (s != Status::ok) return s;
  scale_ = {sensitivity_lsb_per_dps(config.range), odr_period_ns(config.bandwidth)};
  configured_ = true;
  return Status::ok;
}

Status Bmi088Gyro::data_ready(bool& ready) {
  if (!configured_) return Status::failed_precondition;
  return detail::test_bits(bus_, r(Bmi088GyroReg::gyro_int_stat_1), bmi088_gyro::int_stat_drdy,
                           ready);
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
  return detail::read_one_when_ready(*this, configured_, out, result);
}

}  // namespace sora::port
