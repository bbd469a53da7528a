// SPDX-License-Identifier: MIT
// Explicit instantiations of the fixed-point core: every Q alias is compiled
// with the core's flags (-fno-exceptions -fno-rtti) and the full warning set
// whenever sora::core is built, host or target.
#include "sora/fixed/coning_integrator_fixed.hpp"
#include "sora/fixed/euler_fixed.hpp"  // the conversions, under the core flags too
#include "sora/fixed/fixed_math.hpp"   // builds the constexpr CORDIC table under the core flags
#include "sora/fixed/integrator_fixed.hpp"
#include "sora/fixed/q.hpp"
#include "sora/fixed/rotation_fixed.hpp"
#include "sora/fixed/trig.hpp"  // builds the constexpr sine table under the core flags

namespace sora {

template class Q<std::int16_t, 15>;
template class Q<std::int16_t, 14>;
template class Q<std::int32_t, 31>;
template class Q<std::int32_t, 30>;
template class Q<std::int32_t, 28>;
template class Q<std::int32_t, 16>;

template class ConingIntegratorFixed<1>;
template class ConingIntegratorFixed<2>;
template class ConingIntegratorFixed<3>;
template class ConingIntegratorFixed<4>;

}  // namespace sora
