// SPDX-License-Identifier: MIT
// sora::port — helpers shared by the drivers.
#include "sora/port/gyro.hpp"

namespace sora::port::detail {

ProbeResult probe(RegisterBus& bus, std::uint8_t reg, std::uint8_t expected) {
  std::uint8_t found = 0;
  const Status s = bus.read_u8(reg, found);
  if (s != Status::ok) return {s, expected, 0, ProbeResult::Problem::bus_error};
  if (found != expected) {
    return {Status::failed_precondition, expected, found, ProbeResult::Problem::wrong_identity};
  }
  return {Status::ok, expected, found, ProbeResult::Problem::none};
}

namespace {
Status read_back(RegisterBus& bus, std::uint8_t reg, std::uint8_t value,
                 std::uint8_t readback_mask) {
  std::uint8_t back = 0;
  SORA_TRY(bus.read_u8(reg, back));
  return ((back ^ value) & readback_mask) == 0 ? Status::ok : Status::unavailable;
}
}  // namespace

Status write_checked(RegisterBus& bus, std::uint8_t reg, std::uint8_t value,
                     std::uint8_t readback_mask) {
  SORA_TRY(bus.write_u8(reg, value));
  return read_back(bus, reg, value, readback_mask);
}

Status write_all_checked(RegisterBus& bus, Delay& delay, Span<const RegisterValue> regs) {
  for (const RegisterValue& r : regs) {
    SORA_TRY(bus.write_u8(r.reg, r.value));
    if (r.settle_us > 0) delay.delay_us(r.settle_us);
    SORA_TRY(read_back(bus, r.reg, r.value, r.readback_mask));
  }
  return Status::ok;
}

Status expect_all(RegisterBus& bus, Span<const RegisterValue> regs) {
  for (const RegisterValue& r : regs) SORA_TRY(read_back(bus, r.reg, r.value, r.readback_mask));
  return Status::ok;
}

Status poll_register(RegisterBus& bus, Delay& delay, std::uint8_t reg, std::uint8_t mask,
                     std::uint8_t want, PollPlan plan) {
  // A chip that is rebooting may not answer (NACK) for a while: that counts
  // as "not done yet". Any other bus error ends the wait at once.
  if (plan.settle_us > 0) delay.delay_us(plan.settle_us);
  bool answered = false;
  for (std::uint32_t i = 0; i < plan.polls; ++i) {
    if (i > 0) delay.delay_us(plan.interval_us);
    std::uint8_t v = 0;
    const Status s = bus.read_u8(reg, v);
    if (s == Status::unavailable) continue;
    if (s != Status::ok) return s;
    answered = true;
    if ((v & mask) == want) return Status::ok;
  }
  return answered ? Status::deadline_exceeded : Status::unavailable;
}

Status test_bits(RegisterBus& bus, std::uint8_t reg, std::uint8_t mask, bool& set) {
  std::uint8_t v = 0;
  const Status s = bus.read_u8(reg, v);
  if (s == Status::ok) set = (v & mask) != 0;
  return s;
}

Status expect_configured(RegisterBus& bus, std::uint8_t reg, std::uint8_t want, std::uint8_t mask,
                         bool& configured) {
  std::uint8_t v = 0;
  SORA_TRY(bus.read_u8(reg, v));
  if (((v ^ want) & mask) == 0) return Status::ok;
  configured = false;
  return Status::failed_precondition;
}

}  // namespace sora::port::detail
