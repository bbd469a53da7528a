// SPDX-License-Identifier: MIT
// sora link check — the fixed-point path alone: SoraIntegratorFixed (raw and
// rate paths, which use the table sin/cos and isqrt above 1/4 rad per sample).
// Budget (issue 6): <= 4 KiB of flash above lc_empty at -Os on Cortex-M0.
#include "lc_common.hpp"
#include "sora/fixed/integrator_fixed.hpp"

using namespace sora_lc;
using Rate = sora::Q<std::int32_t, 24>;

SORA_LC_ROOT sora::Status lc_fixed_update_raw(sora::SoraIntegratorFixed& s,
                                              const sora::Vec3<std::int16_t>& raw) {
  return s.update_raw(raw);
}
SORA_LC_ROOT sora::Status lc_fixed_update(sora::SoraIntegratorFixed& s,
                                          const sora::Vec3<Rate>& rate, sora::FixedScale dt) {
  return s.update(rate, dt);
}

int main() {
  sora::SoraIntegratorFixed f;  // state lives in the caller's objects
  constexpr sora::FixedScale k = sora::FixedScale::from_double(1.0653e-6);
  constexpr sora::FixedScale dt = sora::FixedScale::from_double(1e-3);
  (void)f.set_raw_scale(k);
  (void)lc_fixed_update_raw(f,
                            {static_cast<std::int16_t>(g_in[0]), static_cast<std::int16_t>(g_in[1]),
                             static_cast<std::int16_t>(g_in[2])});
  (void)lc_fixed_update(
      f, {Rate::from_raw(g_in[3]), Rate::from_raw(g_in[4]), Rate::from_raw(g_in[5])}, dt);
  g_out = f.orientation().w.raw();
  return 0;
}
