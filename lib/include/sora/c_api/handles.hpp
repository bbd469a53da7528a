// SPDX-License-Identifier: MIT
// sora — what the C API's opaque handles (sora/sora.h) are, for the C++
// files that implement C entry points: lib/src/sora_c.cpp and the pipeline
// handle of sora::port (port/src/sora_pipeline_c.cpp), which integrates into
// an integrator the C caller created. Not for application code.
#pragma once

#include <cstdint>
#include <type_traits>

#include "sora/fixed/integrator_fixed.hpp"
#include "sora/integrator.hpp"
#include "sora/sora.h"
#include "sora/status.hpp"

namespace sora::c_api {

// A word a created handle starts with, so a handle whose storage was never
// passed to *_create() (zeroed static storage, a stray pointer into other
// data) is refused with failed_precondition instead of being integrated into.
inline constexpr std::uint32_t kFixedMagic = 0x534F5246u;  // "SORF"
inline constexpr std::uint32_t kFloatMagic = 0x534F5232u;  // "SOR2"

}  // namespace sora::c_api

struct sora_fixed_integrator {
  std::uint32_t magic;
  sora::SoraIntegratorFixed impl;
};

struct sora_float_integrator {
  std::uint32_t magic;
  sora::SoraIntegrator<float> impl;
};

namespace sora::c_api {

/// The C code of a sora::Status (the values are equal; sora_c.cpp checks it).
constexpr sora_status to_c(Status s) {
  return static_cast<sora_status>(s);
}

/// True when the storage starts with the bytes of `magic` as the object
/// representation of a uint32_t. Read as bytes, so it is well defined
/// whether or not an object was ever created there.
inline bool has_magic(const void* storage, std::uint32_t magic) {
  const auto* got = static_cast<const unsigned char*>(storage);
  const auto* want = reinterpret_cast<const unsigned char*>(&magic);
  for (unsigned i = 0; i < sizeof magic; ++i) {
    if (got[i] != want[i]) return false;
  }
  return true;
}

/// The integer a C caller stored in an enum object, read as bytes. C lets
/// any int reach a C enum parameter or field; in C++ loading a value outside
/// the enumerators' range as the enum type is undefined, so C entry points
/// read enums this way and compare the integer before trusting it.
template <typename E>
std::underlying_type_t<E> enum_bits(const E& e) {
  std::underlying_type_t<E> v{};
  const auto* from = reinterpret_cast<const unsigned char*>(&e);
  auto* to = reinterpret_cast<unsigned char*>(&v);
  for (unsigned i = 0; i < sizeof v; ++i) to[i] = from[i];
  return v;
}

/// The integrator behind a handle, or nullptr for NULL or a never-created one.
inline SoraIntegratorFixed* get(sora_fixed_integrator* h) {
  return h != nullptr && has_magic(h, kFixedMagic) ? &h->impl : nullptr;
}
inline const SoraIntegratorFixed* get(const sora_fixed_integrator* h) {
  return h != nullptr && has_magic(h, kFixedMagic) ? &h->impl : nullptr;
}
inline SoraIntegrator<float>* get(sora_float_integrator* h) {
  return h != nullptr && has_magic(h, kFloatMagic) ? &h->impl : nullptr;
}
inline const SoraIntegrator<float>* get(const sora_float_integrator* h) {
  return h != nullptr && has_magic(h, kFloatMagic) ? &h->impl : nullptr;
}

/// invalid_argument for a NULL handle, failed_precondition for one that
/// was never created (get() returned nullptr), else ok.
template <typename Handle>
constexpr sora_status handle_status(const Handle* h) {
  if (h == nullptr) return SORA_INVALID_ARGUMENT;
  return get(h) == nullptr ? SORA_FAILED_PRECONDITION : SORA_OK;
}

}  // namespace sora::c_api
