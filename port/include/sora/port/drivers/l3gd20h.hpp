// SPDX-License-Identifier: MIT
// sora::port — ST L3GD20H gyroscope. Facts from the datasheet DocID023469
// rev 2, cited by section.
//
// Bus: SPI with bit 7 = read and bit 6 (MS) = auto-increment
// (spi_st_ms_bit6, §5.2), or I2C at 0x6A (SDO/SA0 low) / 0x6B (high) with
// the MSb of the sub-address asking for auto-increment (i2c_st_sub_msb,
// §5.1.1). Output data are little-endian (CTRL4.BLE = 0).
#pragma once

#include <cstdint>

#include "sora/port/bus.hpp"
#include "sora/port/gyro.hpp"

namespace sora::port {

/// Registers used (§6 register mapping, §7 descriptions).
enum class L3gd20hReg : std::uint8_t {
  who_am_i = 0x0F,
  ctrl1 = 0x20,    ///< [7:6] DR, [5:4] BW, bit 3 PD, bits 2..0 Zen Yen Xen
  ctrl4 = 0x23,    ///< bit 7 BDU, bit 6 BLE, [5:4] FS
  status = 0x27,   ///< bit 3 ZYXDA
  out_x_l = 0x28,  ///< OUT_X_L..OUT_Z_H, 0x28..0x2D
  low_odr = 0x39,  ///< bit 2 SW_RES, bit 0 Low_ODR
};

namespace l3gd20h {
inline constexpr std::uint8_t who_am_i_value = 0xD7;  ///< §7.1
inline constexpr std::uint8_t i2c_address_sa0_low = 0x6A;
inline constexpr std::uint8_t i2c_address_sa0_high = 0x6B;
inline constexpr Field dr{6, 2};                       // CTRL1 (§7.2)
inline constexpr Field bw{4, 2};
inline constexpr std::uint8_t pd_normal = bit(3);
inline constexpr std::uint8_t xyz_enable = bit(2) | bit(1) | bit(0);
inline constexpr std::uint8_t bdu = bit(7);            // CTRL4 (§7.5)
inline constexpr Field fs{4, 2};
inline constexpr std::uint8_t zyxda = bit(3);          // STATUS (§7.8)
/// LOW_ODR.SW_RES: cleared by the chip when the reset is done (§7.22).
inline constexpr std::uint8_t sw_res = bit(2);
}  // namespace l3gd20h

/// FS codes (§7.5).
enum class L3gd20hFullScale : std::uint8_t { dps245 = 0, dps500 = 1, dps2000 = 2 };
/// DR codes with LOW_ODR.Low_ODR = 0 (§7.2, Table 21).
enum class L3gd20hOdr : std::uint8_t { hz100 = 0, hz200 = 1, hz400 = 2, hz800 = 3 };

struct L3gd20hConfig {
  L3gd20hFullScale full_scale = L3gd20hFullScale::dps2000;
  L3gd20hOdr odr = L3gd20hOdr::hz800;
  std::uint8_t bandwidth = 0;  ///< BW 0..3, cut-off per Table 21
};

/// Sensitivity, mdps/digit (§2.1 Table 3, So), as LSB/(deg/s).
constexpr Sensitivity sensitivity(L3gd20hFullScale fs) {
  switch (fs) {
    case L3gd20hFullScale::dps245: return {100000, 875};
    case L3gd20hFullScale::dps500: return {10000, 175};
    case L3gd20hFullScale::dps2000: return {1000, 70};
  }
  return {};
}
/// The same in LSB/(deg/s), as a double.
constexpr double sensitivity_lsb_per_dps(L3gd20hFullScale fs) { return sensitivity(fs).lsb_per_dps(); }
constexpr std::uint32_t odr_period_ns(L3gd20hOdr odr) {
  switch (odr) {
    case L3gd20hOdr::hz100: return period_ns_from_mhz(100000);
    case L3gd20hOdr::hz200: return period_ns_from_mhz(200000);
    case L3gd20hOdr::hz400: return period_ns_from_mhz(400000);
    case L3gd20hOdr::hz800: return period_ns_from_mhz(800000);
  }
  return 0;
}
constexpr bool is_valid(const L3gd20hConfig& c) {
  return sensitivity(c.full_scale).valid() && odr_period_ns(c.odr) > 0 &&
         l3gd20h::bw.fits(c.bandwidth);
}

class L3gd20h {
 public:
  L3gd20h(RegisterBus& bus, Delay& delay) : bus_(bus), delay_(delay) {}

  /// Reads WHO_AM_I (0x0F), expects 0xD7.
  [[nodiscard]] ProbeResult probe();
  /// LOW_ODR.SW_RES, then polls until it clears, 1 ms apart, at most 20
  /// reads. Unconfigures the driver.
  [[nodiscard]] Status reset();
  /// CTRL4 = BDU | FS, LOW_ODR = 0, CTRL1 = DR | BW | PD | XYZ, each read back.
  [[nodiscard]] Status configure(const L3gd20hConfig& config);
  /// STATUS.ZYXDA. When it is clear, also reads CTRL1 back (the chip-reset
  /// check below).
  [[nodiscard]] Status data_ready(bool& ready);
  [[nodiscard]] Status read_sample(GyroSample& out);
  /// data_ready() + read_sample(): 0 or 1 sample (the 32-level FIFO is not used).
  ///
  /// Chip reset: failed_precondition from data_ready() or read_available()
  /// on a configured driver means the chip has reset itself since
  /// configure() (brown-out, SW_RES, BOOT): the driver is unconfigured, and
  /// the caller must probe(), reset() and configure() again. A reset leaves
  /// the chip powered down (CTRL1 = 0x07, PD = 0, §7.2), so ZYXDA never
  /// rises after it; a poll that finds ZYXDA clear therefore reads CTRL1
  /// back and compares it with what configure() wrote. Cost: nothing when a
  /// sample is ready; one 1-byte register read on a poll that finds none.
  [[nodiscard]] Status read_available(Span<GyroSample> out, ReadResult& result);

  bool configured() const { return configured_; }
  GyroScale scale() const { return configured_ ? scale_ : GyroScale{}; }

 private:
  RegisterBus& bus_;
  Delay& delay_;
  bool configured_ = false;
  std::uint8_t ctrl1_ = 0;  ///< CTRL1 as configure() wrote it
  GyroScale scale_{};
};

}  // namespace sora::port
