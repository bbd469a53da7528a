// sora link check — the fixed-point path alone: the table sin/cos (and the
// fixed integrator, once it exists). Budget (issue 6): <= 4 KiB of flash above
// lc_empty at -Os on Cortex-M0.
#include "lc_common.hpp"
#include "sora/fixed/trig.hpp"

using namespace sora_lc;

SORA_LC_ROOT void lc_sincos_bam32(std::uint32_t a) {
  const sora::SinCosQ31 sc = sora::sincos_bam32(a);
  g_out = sc.sin.raw() ^ sc.cos.raw();
}

int main() {
  lc_sincos_bam32(static_cast<std::uint32_t>(g_in[0]));
  return 0;
}
