// SPDX-License-Identifier: MIT
// sora link check — everything a firmware may call: fixed and float
// integrators (rates and raw), fixed-point conversions (log/exp map, matrix,
// Euler), table sin/cos, atan2, isqrt, conversions (exp/log map, matrix,
// Euler). The image must link with -nostdlib (libgcc only) and contain no
// allocator, exception, libm or stdio symbol.
#include "lc_common.hpp"
#include "sora/euler.hpp"
#include "sora/fixed/euler_fixed.hpp"
#include "sora/fixed/fixed_math.hpp"
#include "sora/fixed/integrator_fixed.hpp"
#include "sora/fixed/rotation_fixed.hpp"
#include "sora/fixed/trig.hpp"
#include "sora/integrator.hpp"
#include "sora/rotation.hpp"

using namespace sora_lc;

namespace {
float in_f(int i) {
  return static_cast<float>(g_in[i]) * 1e-6f;
}
}  // namespace

SORA_LC_ROOT sora::Status lc_float_update(sora::SoraIntegrator<float>& s,
                                          const sora::Vec3<float>& w, float dt) {
  return s.update(w, dt);
}
SORA_LC_ROOT sora::Status lc_float_update_raw(sora::SoraIntegrator<float>& s,
                                              const sora::Vec3<std::int16_t>& raw) {
  return s.update_raw(raw);
}
SORA_LC_ROOT sora::Status lc_fixed_update_raw(sora::SoraIntegratorFixed& s,
                                              const sora::Vec3<std::int16_t>& raw) {
  return s.update_raw(raw);
}
SORA_LC_ROOT sora::Status lc_fixed_update(sora::SoraIntegratorFixed& s,
                                          const sora::Vec3<sora::Q<std::int32_t, 24>>& rate,
                                          sora::FixedScale dt) {
  return s.update(rate, dt);
}
SORA_LC_ROOT void lc_sincos_bam32(std::uint32_t a) {
  const sora::SinCosQ31 sc = sora::sincos_bam32(a);
  g_out = sc.sin.raw() ^ sc.cos.raw();
}
SORA_LC_ROOT void lc_atan2_isqrt(std::int32_t y, std::int32_t x) {
  g_out = static_cast<std::int32_t>(
      sora::atan2_bam32(y, x) ^
      sora::isqrt64(static_cast<std::uint64_t>(static_cast<std::uint32_t>(y)) << 20));
}
SORA_LC_ROOT void lc_conversions(const sora::Vec3<float>& phi) {
  const sora::Quat<float> q = sora::quat_from_rotation_vector(phi);
  const sora::Vec3<float> back = sora::rotation_vector_from_quat(q);
  const sora::Mat3<float> m = sora::matrix_from_quat(q);
  const sora::EulerAngles<float> e =
      sora::euler_from_quat(q, {sora::EulerAxes::zyx, sora::EulerFrame::body});
  g_out = static_cast<std::int32_t>(1e6f * (back.x + m.m[0][1] + e.a2));
}
SORA_LC_ROOT void lc_fixed_conversions(const sora::Quat<sora::Q2_30>& q) {
  const sora::Vec3<sora::Q4_28> phi = sora::rotation_vector_from_quat(q);
  const sora::Quat<sora::Q2_30> a = sora::quat_from_rotation_vector(phi);
  const sora::Quat<sora::Q2_30> b = sora::quat_from_matrix(sora::matrix_from_quat(a));
  const sora::EulerConvention conv{sora::EulerAxes::zyx, sora::EulerFrame::body};
  const sora::Quat<sora::Q2_30> c =
      sora::quat_from_euler_bam(sora::euler_bam_from_quat(b, conv), conv);
  g_out = c.w.raw() ^ c.x.raw();
}

int main() {
  sora::SoraIntegrator<float> f;  // state lives in the caller's objects
  (void)f.set_raw_scale(1.0653e-6f);
  (void)lc_float_update(f, {in_f(0), in_f(1), in_f(2)}, 1e-3f);
  (void)lc_float_update_raw(f,
                            {static_cast<std::int16_t>(g_in[3]), static_cast<std::int16_t>(g_in[4]),
                             static_cast<std::int16_t>(g_in[5])});
  sora::SoraIntegratorFixed x;
  constexpr sora::FixedScale k = sora::FixedScale::from_double(1.0653e-6);
  constexpr sora::FixedScale dt = sora::FixedScale::from_double(1e-3);
  using Rate = sora::Q<std::int32_t, 24>;
  (void)x.set_raw_scale(k);
  (void)lc_fixed_update_raw(x,
                            {static_cast<std::int16_t>(g_in[3]), static_cast<std::int16_t>(g_in[4]),
                             static_cast<std::int16_t>(g_in[5])});
  (void)lc_fixed_update(
      x, {Rate::from_raw(g_in[0]), Rate::from_raw(g_in[1]), Rate::from_raw(g_in[2])}, dt);
  lc_sincos_bam32(static_cast<std::uint32_t>(g_in[6] ^ x.orientation().x.raw()));
  lc_atan2_isqrt(g_in[6], g_in[7]);
  lc_conversions({in_f(0), in_f(1), in_f(2)});
  lc_fixed_conversions(x.orientation());
  g_out = static_cast<std::int32_t>(f.orientation().w * 1e6f);
  return 0;
}
