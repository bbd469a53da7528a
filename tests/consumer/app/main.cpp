// SPDX-License-Identifier: MIT
// A program outside sora that uses it the way a consumer would (installed
// package, pkg-config, add_subdirectory or FetchContent; see
// tests/consumer/CMakeLists.txt): integrates a constant body rate with the
// double and the fixed-point integrator, compares both with the closed-form
// rotation, and reads a register over sora::port's SPI bus. Exit 0 only when
// every check holds.
#include <cmath>
#include <cstdint>
#include <cstdio>

#include "sora/fixed/integrator_fixed.hpp"
#include "sora/integrator.hpp"
#include "sora/port/bus.hpp"
#include "sora/version.hpp"

namespace {

// Constant body rate and sampling: 1000 samples at 1 kHz.
constexpr double kRateRadS[3] = {0.3, -0.2, 0.5};
constexpr double kDtS = 1e-3;
constexpr int kSamples = 1000;
// Fixed-point lane: raw counts held for kSamples samples at k rad per LSB.
constexpr std::int16_t kRaw[3] = {300, -200, 500};
constexpr double kRadPerLsb = 1e-6;

// Double: each step is exact for a constant axis, so only rounding adds up:
// ~1000 steps x a few 2^-52 ulps ~ 1e-12 rad; 1e-10 leaves a wide margin.
constexpr double kDoubleTolRad = 1e-10;
// Fixed Q2.30: docs/accuracy.md measures <= 1.1e-6 rad after 1e6 samples;
// 1000 samples stay far inside the same bound.
constexpr double kFixedTolRad = 1.1e-6;

struct Q4 {
  double w, x, y, z;
};

// exp(phi/2) for a rotation vector phi: the closed form of integrating a
// constant-axis rate (independent of sora's own code).
Q4 closed_form(const double phi[3]) {
  const double angle = std::sqrt(phi[0] * phi[0] + phi[1] * phi[1] + phi[2] * phi[2]);
  const double s = std::sin(angle / 2) / angle;
  return {std::cos(angle / 2), s * phi[0], s * phi[1], s * phi[2]};
}

// Angle (rad) of the rotation between unit quaternions a and b: the angle of
// e = conj(a) * b as 2 atan2(|vec(e)|, |w(e)|), accurate near zero (acos of
// the dot product would not resolve errors below ~1e-8 rad).
double angle_between(const Q4& a, const Q4& b) {
  const Q4 e{
      a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z, a.w * b.x - a.x * b.w - a.y * b.z + a.z * b.y,
      a.w * b.y + a.x * b.z - a.y * b.w - a.z * b.x, a.w * b.z - a.x * b.y + a.y * b.x - a.z * b.w};
  return 2.0 * std::atan2(std::sqrt(e.x * e.x + e.y * e.y + e.z * e.z), std::fabs(e.w));
}

// An SPI device that answers every read with 0x47 (the ICM-42688-P WHO_AM_I).
class FakeSpi final : public sora::port::SpiDevice {
  sora::Status do_transact(sora::port::ConstByteSpan, sora::port::ConstByteSpan,
                           sora::port::ByteSpan rx) override {
    for (std::size_t i = 0; i < rx.size(); ++i) rx[i] = 0x47;
    return sora::Status::ok;
  }
};

int failures = 0;
void check(bool ok, const char* what) {
  std::printf("%s: %s\n", ok ? "ok" : "FAIL", what);
  if (!ok) ++failures;
}

}  // namespace

int main() {
  check(sora::kVersionMajor == SORA_VERSION_MAJOR && SORA_VERSION_MAJOR == 0 &&
            SORA_VERSION_MINOR >= 1,
        "sora/version.hpp says 0.x with x >= 1");

  sora::SoraIntegrator<double> attitude;
  bool all_ok = true;
  for (int i = 0; i < kSamples; ++i) {
    all_ok &= attitude.update({kRateRadS[0], kRateRadS[1], kRateRadS[2]}, kDtS) == sora::Status::ok;
  }
  const double phi[3] = {kRateRadS[0] * kDtS * kSamples, kRateRadS[1] * kDtS * kSamples,
                         kRateRadS[2] * kDtS * kSamples};
  const auto q = attitude.orientation();
  const double err = angle_between({q.w, q.x, q.y, q.z}, closed_form(phi));
  std::printf("double: error %.3g rad\n", err);
  check(all_ok && err < kDoubleTolRad, "SoraIntegrator<double> matches the closed form");

  sora::SoraIntegratorFixed fixed;
  bool fixed_ok =
      fixed.set_raw_scale(sora::FixedScale::from_double(kRadPerLsb)) == sora::Status::ok;
  for (int i = 0; i < kSamples; ++i) {
    fixed_ok &= fixed.update_raw({kRaw[0], kRaw[1], kRaw[2]}) == sora::Status::ok;
  }
  const double phi_fixed[3] = {kRaw[0] * kRadPerLsb * kSamples, kRaw[1] * kRadPerLsb * kSamples,
                               kRaw[2] * kRadPerLsb * kSamples};
  const auto qf = fixed.orientation_as<double>();
  const double err_fixed = angle_between({qf.w, qf.x, qf.y, qf.z}, closed_form(phi_fixed));
  std::printf("fixed: error %.3g rad\n", err_fixed);
  check(fixed_ok && err_fixed < kFixedTolRad, "SoraIntegratorFixed matches the closed form");

  FakeSpi spi;
  sora::port::SpiRegisterBus bus(spi);
  std::uint8_t who = 0;
  check(bus.read_u8(0x75, who) == sora::Status::ok && who == 0x47,
        "sora::port SpiRegisterBus reads a register");

  return failures == 0 ? 0 : 1;
}
