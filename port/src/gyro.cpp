// SPDX-License-Identifier: MIT
// sora::port — helpers shared by the drivers.
#include "sora/port/gyro.hpp"

namespace sora::port::detail {

ProbeResult probe(RegisterBus& bus, std::uint8_t reg, std::uint8_t expected) {
  std::uint8_t found = 0;
  const Status s = bus.read_u8(reg, found);
  if (s != Status::ok) return {s, expected, 0};
  return {found == expected ? Status::ok : Status::failed_precondition, expected, found};
}

Status write_checked(RegisterBus& bus, std::uint8_t reg, std::uint8_t value,
                     std::uint8_t readback_mask) {
  Status s = bus.write_u8(reg, value);
  if (s != Status::ok) return s;
  std::uint8_t back = 0;
  s = bus.read_u8(reg, back);
  if (s != Status::ok) return s;
  return ((back ^ value) & readback_mask) == 0 ? Status::ok : Status::unavailable;
}

Status write_all_checked(RegisterBus& bus, Span<const RegisterValue> regs) {
  for (const RegisterValue& r : regs) {
    const Status s = write_checked(bus, r.reg, r.value, r.readback_mask);
    if (s != Status::ok) return s;
  }
  return Status::ok;
}

Status expect_all(RegisterBus& bus, Span<const RegisterValue> regs) {
  for (const RegisterValue& r : regs) {
    std::uint8_t back = 0;
    const Status s = bus.read_u8(r.reg, back);
    if (s != Status::ok) return s;
    if (((back ^ r.value) & r.readback_mask) != 0) return Status::unavailable;
  }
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
  const Status s = bus.read_u8(reg, v);
  if (s != Status::ok) return s;
  if (((v ^ want) & mask) == 0) return Status::ok;
  configured = false;
  return Status::failed_precondition;
}

}  // namespace sora::port::detail
