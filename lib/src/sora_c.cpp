// SPDX-License-Identifier: MIT
// sora — the C API of the integrators (sora/sora.h): each entry point checks
// its pointers and the handle, then calls the C++ integrator. No heap: the
// integrators are built with placement new in the caller's storage.
// GCC 12 with -fsanitize=address reports a write past residual_[4] in
// SoraIntegratorFixed::normalise_exactly() once reset() is inlined here
// (-Wstringop-overflow, "writing 1 byte into a region of size 0"): a false
// positive of the range-for over the 4-element array (the plain build, and
// the same code in tests/fixed_integrator_test.cpp under ASan, are clean).
// Silenced for the sanitized build of this file only.
#if defined(__GNUC__) && !defined(__clang__) && defined(__SANITIZE_ADDRESS__)
#pragma GCC diagnostic ignored "-Wstringop-overflow"
#endif

#include <cstddef>
#include <cstdint>
#include <new>
#include <type_traits>

#include "sora/c_api/handles.hpp"
#include "sora/sora.h"

using sora::c_api::get;
using sora::c_api::handle_status;
using sora::c_api::to_c;

// The C codes are sora::Status's values.
static_assert(SORA_OK == static_cast<int>(sora::Status::ok));
static_assert(SORA_INVALID_ARGUMENT == static_cast<int>(sora::Status::invalid_argument));
static_assert(SORA_OUT_OF_RANGE == static_cast<int>(sora::Status::out_of_range));
static_assert(SORA_UNAVAILABLE == static_cast<int>(sora::Status::unavailable));
static_assert(SORA_DEADLINE_EXCEEDED == static_cast<int>(sora::Status::deadline_exceeded));
static_assert(SORA_DATA_LOSS == static_cast<int>(sora::Status::data_loss));
static_assert(SORA_FAILED_PRECONDITION == static_cast<int>(sora::Status::failed_precondition));

// The header's sizes and alignment hold the objects.
static_assert(sizeof(sora_fixed_integrator) <= SORA_FIXED_INTEGRATOR_STORAGE_BYTES);
static_assert(sizeof(sora_float_integrator) <= SORA_FLOAT_INTEGRATOR_STORAGE_BYTES);
static_assert(sizeof(sora_fixed_integrator_storage) == SORA_FIXED_INTEGRATOR_STORAGE_BYTES);
static_assert(sizeof(sora_float_integrator_storage) == SORA_FLOAT_INTEGRATOR_STORAGE_BYTES);
static_assert(alignof(sora_fixed_integrator) <= SORA_STORAGE_ALIGN);
static_assert(alignof(sora_float_integrator) <= SORA_STORAGE_ALIGN);
static_assert(alignof(sora_fixed_integrator_storage) >= alignof(sora_fixed_integrator));
static_assert(alignof(sora_float_integrator_storage) >= alignof(sora_float_integrator));
// The handles are never destroyed: reusing their storage must not skip a destructor.
static_assert(std::is_trivially_destructible_v<sora_fixed_integrator>);
static_assert(std::is_trivially_destructible_v<sora_float_integrator>);

namespace {

bool storage_ok(const void* storage, std::size_t bytes, std::size_t needed) {
  return storage != nullptr && bytes >= needed &&
         reinterpret_cast<std::uintptr_t>(storage) % SORA_STORAGE_ALIGN == 0;
}

// A quaternion reset() may take: finite and not zero (the C++ reset would
// turn those into the identity without a word; here they are an error).
bool quat_ok(const float* q) {
  for (int i = 0; i < 4; ++i) {
    if (!sora::is_finite(q[i])) return false;
  }
  return q[0] != 0.0f || q[1] != 0.0f || q[2] != 0.0f || q[3] != 0.0f;
}

sora::Quat<float> quat_from(const float* q) {
  return {q[0], q[1], q[2], q[3]};
}

void quat_to(const sora::Quat<float>& q, float* out) {
  out[0] = q.w;
  out[1] = q.x;
  out[2] = q.y;
  out[3] = q.z;
}

sora::FixedScale scale_from_c(sora_fixed_scale s) {
  return {s.mantissa, s.shift};
}

}  // namespace

extern "C" {

const char* sora_status_name(sora_status status) {
  // Any int may arrive from C: compare the integer, not the enum.
  const auto v = static_cast<long long>(sora::c_api::enum_bits(status));
  // Status has a fixed underlying type, so any value up to the largest code
  // converts without UB; to_string names the gaps "unknown".
  if (v < 0 || v > static_cast<long long>(sora::max_status_value)) return "unknown";
  return sora::to_string(static_cast<sora::Status>(v));
}

sora_status sora_fixed_scale_from_double(double value, sora_fixed_scale* out) {
  if (out == nullptr) return SORA_INVALID_ARGUMENT;
  const sora::FixedScale s = sora::FixedScale::from_double(value);
  if (!s.valid()) return SORA_INVALID_ARGUMENT;
  *out = {s.mantissa, s.shift};
  return SORA_OK;
}

// ---- fixed point ----------------------------------------------------------

sora_status sora_fixed_integrator_create(void* storage, size_t storage_bytes,
                                         sora_fixed_integrator** out) {
  if (out == nullptr || !storage_ok(storage, storage_bytes, sizeof(sora_fixed_integrator))) {
    return SORA_INVALID_ARGUMENT;
  }
  *out = new (storage) sora_fixed_integrator{sora::c_api::kFixedMagic, {}};
  return SORA_OK;
}

sora_status sora_fixed_integrator_reset(sora_fixed_integrator* integrator, const float* q_wxyz) {
  if (const sora_status s = handle_status(integrator); s != SORA_OK) return s;
  if (q_wxyz == nullptr) {
    get(integrator)->reset();
    return SORA_OK;
  }
  if (!quat_ok(q_wxyz)) return SORA_INVALID_ARGUMENT;
  get(integrator)->reset_to(quat_from(q_wxyz));
  return SORA_OK;
}

sora_status sora_fixed_integrator_set_raw_scale(sora_fixed_integrator* integrator,
                                                sora_fixed_scale rad_per_lsb) {
  if (const sora_status s = handle_status(integrator); s != SORA_OK) return s;
  return to_c(get(integrator)->set_raw_scale(scale_from_c(rad_per_lsb)));
}

sora_status sora_fixed_integrator_update_raw(sora_fixed_integrator* integrator,
                                             const int16_t raw_xyz[3]) {
  if (const sora_status s = handle_status(integrator); s != SORA_OK) return s;
  if (raw_xyz == nullptr) return SORA_INVALID_ARGUMENT;
  return to_c(get(integrator)->update_raw({raw_xyz[0], raw_xyz[1], raw_xyz[2]}));
}

sora_status sora_fixed_integrator_update_q24(sora_fixed_integrator* integrator,
                                             const int32_t rate_rad_s_q24[3],
                                             sora_fixed_scale dt_s) {
  if (const sora_status s = handle_status(integrator); s != SORA_OK) return s;
  if (rate_rad_s_q24 == nullptr) return SORA_INVALID_ARGUMENT;
  using Q8_24 = sora::Q<std::int32_t, 24>;
  const sora::Vec3<Q8_24> rate{Q8_24::from_raw(rate_rad_s_q24[0]),
                               Q8_24::from_raw(rate_rad_s_q24[1]),
                               Q8_24::from_raw(rate_rad_s_q24[2])};
  return to_c(get(integrator)->update(rate, scale_from_c(dt_s)));
}

sora_status sora_fixed_integrator_orientation_q30(const sora_fixed_integrator* integrator,
                                                  int32_t q_wxyz_q30[4]) {
  if (const sora_status s = handle_status(integrator); s != SORA_OK) return s;
  if (q_wxyz_q30 == nullptr) return SORA_INVALID_ARGUMENT;
  const sora::Quat<sora::Q2_30>& q = get(integrator)->orientation();
  q_wxyz_q30[0] = q.w.raw();
  q_wxyz_q30[1] = q.x.raw();
  q_wxyz_q30[2] = q.y.raw();
  q_wxyz_q30[3] = q.z.raw();
  return SORA_OK;
}

sora_status sora_fixed_integrator_orientation(const sora_fixed_integrator* integrator,
                                              float q_wxyz[4]) {
  if (const sora_status s = handle_status(integrator); s != SORA_OK) return s;
  if (q_wxyz == nullptr) return SORA_INVALID_ARGUMENT;
  quat_to(get(integrator)->orientation_as<float>(), q_wxyz);
  return SORA_OK;
}

sora_status sora_fixed_integrator_clipped_samples(const sora_fixed_integrator* integrator,
                                                  uint32_t* count) {
  if (const sora_status s = handle_status(integrator); s != SORA_OK) return s;
  if (count == nullptr) return SORA_INVALID_ARGUMENT;
  *count = get(integrator)->clipped_samples();
  return SORA_OK;
}

// ---- float ----------------------------------------------------------------

sora_status sora_float_integrator_create(void* storage, size_t storage_bytes,
                                         sora_float_integrator** out) {
  if (out == nullptr || !storage_ok(storage, storage_bytes, sizeof(sora_float_integrator))) {
    return SORA_INVALID_ARGUMENT;
  }
  *out = new (storage) sora_float_integrator{sora::c_api::kFloatMagic, {}};
  return SORA_OK;
}

sora_status sora_float_integrator_reset(sora_float_integrator* integrator, const float* q_wxyz) {
  if (const sora_status s = handle_status(integrator); s != SORA_OK) return s;
  if (q_wxyz == nullptr) {
    get(integrator)->reset();
    return SORA_OK;
  }
  if (!quat_ok(q_wxyz)) return SORA_INVALID_ARGUMENT;
  get(integrator)->reset(quat_from(q_wxyz));
  return SORA_OK;
}

sora_status sora_float_integrator_update(sora_float_integrator* integrator,
                                         const float rate_rad_s[3], float dt_s) {
  if (const sora_status s = handle_status(integrator); s != SORA_OK) return s;
  if (rate_rad_s == nullptr) return SORA_INVALID_ARGUMENT;
  return to_c(get(integrator)->update({rate_rad_s[0], rate_rad_s[1], rate_rad_s[2]}, dt_s));
}

sora_status sora_float_integrator_set_raw_scale(sora_float_integrator* integrator,
                                                double rad_per_lsb) {
  if (const sora_status s = handle_status(integrator); s != SORA_OK) return s;
  // make_raw_scale would split NaN or a negative k without complaint; the
  // RawScale overload then refuses it (hi > 0 and finite), keeping the old k.
  if (!(rad_per_lsb > 0.0) || !sora::is_finite(rad_per_lsb)) return SORA_INVALID_ARGUMENT;
  return to_c(
      get(integrator)->set_raw_scale(sora::SoraIntegrator<float>::make_raw_scale(rad_per_lsb)));
}

sora_status sora_float_integrator_update_raw(sora_float_integrator* integrator,
                                             const int16_t raw_xyz[3]) {
  if (const sora_status s = handle_status(integrator); s != SORA_OK) return s;
  if (raw_xyz == nullptr) return SORA_INVALID_ARGUMENT;
  return to_c(get(integrator)->update_raw({raw_xyz[0], raw_xyz[1], raw_xyz[2]}));
}

sora_status sora_float_integrator_orientation(const sora_float_integrator* integrator,
                                              float q_wxyz[4]) {
  if (const sora_status s = handle_status(integrator); s != SORA_OK) return s;
  if (q_wxyz == nullptr) return SORA_INVALID_ARGUMENT;
  quat_to(get(integrator)->orientation(), q_wxyz);
  return SORA_OK;
}

sora_status sora_float_integrator_clipped_samples(const sora_float_integrator* integrator,
                                                  uint32_t* count) {
  if (const sora_status s = handle_status(integrator); s != SORA_OK) return s;
  if (count == nullptr) return SORA_INVALID_ARGUMENT;
  *count = get(integrator)->clipped_samples();
  return SORA_OK;
}

}  // extern "C"
