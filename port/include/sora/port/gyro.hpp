// SPDX-License-Identifier: MIT
// sora::port — what every gyro driver shares: the sample type, probe and
// FIFO results, the scale of a configuration, register field and endianness
// helpers, and the bounded-polling helpers the drivers build on.
#pragma once

#include <cstddef>
#include <cstdint>

#include "sora/port/bus.hpp"
#include "sora/status.hpp"
#include "sora/vec3.hpp"

namespace sora::port {

/// One gyro sample as the chip gave it: raw counts in the sensor's own axes,
/// tagged with the time it covers. dt_ns is the configured output data
/// period (ODR-based); the pipeline replaces it when the caller supplies
/// timestamps.
struct GyroSample {
  Vec3<std::int16_t> raw{};
  std::uint32_t dt_ns = 0;
};

/// Result of reading the identity register. status is ok when found ==
/// expected, failed_precondition for another chip (found holds what it
/// said), or the bus status (found = 0) when the read itself failed.
struct ProbeResult {
  Status status;
  std::uint8_t expected;
  std::uint8_t found;
};

/// Result of one read_available() call.
struct ReadResult {
  std::size_t samples = 0;   ///< Samples written to the output span.
  std::uint32_t lost = 0;    ///< Samples the chip dropped (FIFO overflow); a lower bound.
  std::uint32_t invalid = 0; ///< Words read but not usable as gyro samples (skipped).
  bool overflow = false;     ///< The FIFO overflowed since the previous read.
  /// More samples are waiting (the FIFO held more than the span took).
  /// Never set by a register read: reading the output registers again
  /// before the next data-ready would return the same sample twice.
  bool more = false;
  /// Samples the chip held when the read began (>= samples; FIFO count, or
  /// 1 for a register sample): the pipeline spreads a caller's time
  /// interval over this many.
  std::size_t available = 0;
};

/// A datasheet sensitivity as an exact ratio of integers: lsb / dps LSB per
/// (deg/s), e.g. {164, 10} for 16.4 LSB/(deg/s), {1000000, 4375} for
/// 4.375 mdps/LSB. The pipeline forms its scales from it in integer
/// arithmetic (sora/port/int_scale.hpp).
struct Sensitivity {
  std::uint32_t lsb = 0;
  std::uint32_t dps = 0;
  constexpr bool valid() const { return lsb > 0 && dps > 0; }
  /// lsb / dps in double (correctly rounded), 0 when invalid.
  constexpr double lsb_per_dps() const {
    return valid() ? static_cast<double>(lsb) / static_cast<double>(dps) : 0.0;
  }
};

/// The scale of the active configuration.
struct GyroScale {
  /// Datasheet sensitivity at the configured full scale, exact (invalid
  /// when not configured).
  Sensitivity sensitivity{};
  /// Output data period in ns (0 when not configured).
  std::uint32_t odr_dt_ns = 0;

  /// LSB per (deg/s) as a double, 0 when unconfigured (host code; the
  /// pipeline uses the exact ratio).
  constexpr double lsb_per_dps() const { return sensitivity.lsb_per_dps(); }
  /// rad/s per LSB: (pi / 180) / lsb_per_dps, 0 when unconfigured.
  constexpr double rad_s_per_lsb() const {
    return sensitivity.valid() ? 0.017453292519943295769 / lsb_per_dps() : 0.0;
  }
  /// Rotation per LSB over one sample period, k = rad_s_per_lsb * dt: the
  /// integrators' raw fast-path scale (set_raw_scale).
  constexpr double rad_per_lsb_per_sample() const {
    return rad_s_per_lsb() * static_cast<double>(odr_dt_ns) * 1e-9;
  }
};

/// A contiguous field inside an 8-bit register: `width` bits from `shift`.
struct Field {
  std::uint8_t shift;
  std::uint8_t width;
  constexpr std::uint8_t mask() const {
    return static_cast<std::uint8_t>(((1u << width) - 1u) << shift);
  }
  /// value placed in the field (bits that do not fit are dropped).
  constexpr std::uint8_t encode(std::uint8_t value) const {
    return static_cast<std::uint8_t>((static_cast<unsigned>(value) << shift) & mask());
  }
  constexpr std::uint8_t decode(std::uint8_t reg) const {
    return static_cast<std::uint8_t>((reg & mask()) >> shift);
  }
  constexpr bool fits(std::uint8_t value) const { return (value >> width) == 0; }
};
constexpr std::uint8_t bit(std::uint8_t n) { return static_cast<std::uint8_t>(1u << n); }

/// Two's complement 16-bit from two bytes (portable: no implementation-
/// defined unsigned-to-signed conversion).
constexpr std::int16_t to_int16(std::uint8_t hi, std::uint8_t lo) {
  const unsigned u = (static_cast<unsigned>(hi) << 8) | lo;
  return static_cast<std::int16_t>(u >= 0x8000u ? static_cast<int>(u) - 0x10000 : static_cast<int>(u));
}
constexpr std::int16_t be16(const std::uint8_t* p) { return to_int16(p[0], p[1]); }
constexpr std::int16_t le16(const std::uint8_t* p) { return to_int16(p[1], p[0]); }

/// Nanoseconds of one period of a rate given in milli-hertz, rounded.
constexpr std::uint32_t period_ns_from_mhz(std::uint32_t rate_mhz) {
  return rate_mhz == 0 ? 0u
                       : static_cast<std::uint32_t>((1000000000000ull + rate_mhz / 2) / rate_mhz);
}

/// Bounds of a reset wait: `polls` reads of the done condition, `interval_us`
/// apart, after an initial `settle_us`.
struct PollPlan {
  std::uint32_t settle_us;
  std::uint32_t interval_us;
  std::uint32_t polls;
};

namespace detail {

/// Reads the identity register (see ProbeResult).
ProbeResult probe(RegisterBus& bus, std::uint8_t reg, std::uint8_t expected);

/// Writes value, reads it back and compares under readback_mask. Returns
/// the bus status, or unavailable when the chip did not take the value.
Status write_checked(RegisterBus& bus, std::uint8_t reg, std::uint8_t value,
                     std::uint8_t readback_mask = 0xFF);

/// A configuration register, the value configure() writes to it and the
/// bits of it that must read back so.
struct RegisterValue {
  std::uint8_t reg;
  std::uint8_t value;
  std::uint8_t readback_mask = 0xFF;
};
/// write_checked() of each, in order; the first failure is returned.
Status write_all_checked(RegisterBus& bus, Span<const RegisterValue> regs);
/// Reads each register back, in order: ok when all still hold their value
/// under their mask; unavailable at the first that does not (the chip lost
/// its configuration, e.g. it reset while being configured); or the first
/// bus status.
Status expect_all(RegisterBus& bus, Span<const RegisterValue> regs);

/// Waits settle_us, then polls reg until (reg & mask) == want, at most
/// plan.polls reads, delaying interval_us between them. A NACK while
/// polling counts as "not done yet". Returns ok; deadline_exceeded (the chip
/// answered but never got there); unavailable (it never answered); or the
/// first other bus error.
Status poll_register(RegisterBus& bus, Delay& delay, std::uint8_t reg, std::uint8_t mask,
                     std::uint8_t want, PollPlan plan);

/// Reads reg and returns whether (reg & mask) != 0 in `set`.
Status test_bits(RegisterBus& bus, std::uint8_t reg, std::uint8_t mask, bool& set);

/// A chip that resets itself (brown-out, ESD, a watchdog in the chip) comes
/// back with its power-on register values and, for every driver here, stops
/// reporting new samples. So when a poll finds nothing new, the drivers read
/// back one configuration register whose reset value differs from every
/// value configure() writes; a mismatch means "the chip has reset since
/// configure()". Returns ok when reg & mask still equals want & mask;
/// failed_precondition (and clears `configured`) when it does not; or the
/// bus status (`configured` unchanged: a bus error is not a reset).
Status expect_configured(RegisterBus& bus, std::uint8_t reg, std::uint8_t want, std::uint8_t mask,
                         bool& configured);

/// read_available() of a driver without a FIFO: at most one sample, read
/// only when the chip says a new one is ready (so none is read twice).
/// Returns failed_precondition before configure(), else the bus status.
template <typename Driver>
Status read_one_when_ready(Driver& driver, bool configured, Span<GyroSample> out,
                           ReadResult& result) {
  result = {};
  if (!configured) return Status::failed_precondition;
  if (out.empty()) return Status::ok;
  bool ready = false;
  Status s = driver.data_ready(ready);
  if (s != Status::ok || !ready) return s;
  s = driver.read_sample(out[0]);
  if (s == Status::ok) result.samples = result.available = 1;
  return s;
}

}  // namespace detail
}  // namespace sora::port
