// Explicit instantiations: every core template is compiled for both scalar
// types with the full warning set whenever sora::core is built, host or
// target, even where no test uses a particular member.
#include "sora/sora.hpp"

namespace sora {

template class SoraIntegrator<float>;
template class SoraIntegrator<double>;

}  // namespace sora
