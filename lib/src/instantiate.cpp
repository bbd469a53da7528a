// SPDX-License-Identifier: MIT
// Explicit instantiations: every core template is compiled for both scalar
// types with the full warning set whenever sora::core is built, host or
// target, even where no test uses a particular member.
#include "sora/coning_integrator.hpp"
#include "sora/sora.hpp"

namespace sora {

template class SoraIntegrator<float>;
template class SoraIntegrator<double>;
template class ConingIntegrator<float, 1>;
template class ConingIntegrator<float, 2>;
template class ConingIntegrator<float, 3>;
template class ConingIntegrator<float, 4>;
template class ConingIntegrator<double, 4>;

}  // namespace sora
