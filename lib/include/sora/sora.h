// SPDX-License-Identifier: MIT
/* sora — the C API of the integrators (C99 and C++).
 *
 * The C++ integrators (sora/integrator.hpp, sora/fixed/integrator_fixed.hpp)
 * behind opaque handles, so firmware written in C needs no C++ shim. The
 * caller provides the storage (static, stack or a pool: nothing here
 * allocates), a sora_*_storage union of the size and alignment stated below;
 * *_create() builds the integrator in it and hands back the handle, which is
 * the storage's address. The integrators hold no pointers and have nothing to
 * release: to reuse the storage, stop using the handle.
 *
 * Conventions (sora/conventions.hpp): quaternions are Hamilton, scalar first,
 * (w, x, y, z), body -> reference; rates are body-frame rad/s; times are
 * seconds; one sample is the rotation vector phi = rate * dt.
 *
 * Every function returns a sora_status, documented at the declaration. On
 * any status but SORA_OK (and SORA_DATA_LOSS where a function says it still
 * integrated) the integrator's state is unchanged and output arguments are
 * not written. Handles are not thread- or interrupt-safe: one context at a
 * time (see examples/ for an interrupt-driven use).
 *
 * The pipeline (chip driver -> integrator) from C:
 * sora/port/sora_pipeline.h.
 */
#ifndef SORA_SORA_H_
#define SORA_SORA_H_

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Status codes: the canonical numbers of gRPC / absl / Pigweed pw_status for
 * the codes sora uses. The values equal those of sora::Status (sora/status.hpp)
 * and, for the codes a platform function may return, of sora_port_status
 * (sora/port/sora_port.h), so a platform status passes through unchanged;
 * lib/src/sora_c.cpp and port/src/sora_pipeline_c.cpp check both at compile
 * time. */
typedef enum sora_status {
  SORA_OK = 0,
  SORA_INVALID_ARGUMENT = 3,    /* NULL pointer, NaN/Inf, dt <= 0, storage too small */
  SORA_DEADLINE_EXCEEDED = 4,   /* timed out */
  SORA_FAILED_PRECONDITION = 9, /* handle not created, no raw scale set, wrong chip, ... */
  SORA_OUT_OF_RANGE = 11,       /* finite input whose step exceeds the largest step angle */
  SORA_UNAVAILABLE = 14,        /* bus error or NACK */
  SORA_DATA_LOSS = 15           /* samples lost, or a clipped sample (still integrated) */
} sora_status;

/* Short, stable, lower-case name of a status ("ok", "invalid_argument", ...);
 * "unknown" for a value that is not a sora_status. Never NULL. */
const char* sora_status_name(sora_status status);

/* Storage. Sizes hold the C++ objects on every supported target (32- and
 * 64-bit); the .cpp checks them at compile time. Alignment: 8 bytes, which
 * the unions below give by their members. */
#define SORA_STORAGE_ALIGN 8u
#define SORA_FIXED_INTEGRATOR_STORAGE_BYTES 48u
#define SORA_FLOAT_INTEGRATOR_STORAGE_BYTES 40u

typedef union sora_fixed_integrator_storage {
  unsigned char bytes[SORA_FIXED_INTEGRATOR_STORAGE_BYTES];
  uint64_t align_u64_;
  double align_double_;
  void* align_pointer_;
} sora_fixed_integrator_storage;

typedef union sora_float_integrator_storage {
  unsigned char bytes[SORA_FLOAT_INTEGRATOR_STORAGE_BYTES];
  uint64_t align_u64_;
  double align_double_;
  void* align_pointer_;
} sora_float_integrator_storage;

/* Opaque handles (the storage, once created). */
typedef struct sora_fixed_integrator sora_fixed_integrator;
typedef struct sora_float_integrator sora_float_integrator;

/* A positive scale with 31 significant bits, value = mantissa * 2^-shift
 * (sora::FixedScale, sora/fixed/fixed_scale.hpp): valid when mantissa is in
 * [2^30, 2^31) and shift in [-31, 192]. Build one with
 * sora_fixed_scale_from_double(). */
typedef struct sora_fixed_scale {
  uint32_t mantissa;
  int32_t shift;
} sora_fixed_scale;

/* The sora_fixed_scale nearest to value (mantissa rounded to nearest).
 * Configuration time: on a core without an FPU this is soft-float.
 * Returns SORA_OK; SORA_INVALID_ARGUMENT for out == NULL, or value NaN,
 * Inf, <= 0 or outside [2^-162, 2^62) (*out not written). */
sora_status sora_fixed_scale_from_double(double value, sora_fixed_scale* out);

/* ---- Fixed point (Q2.30 quaternion; no FPU needed per sample) ---------- */

/* Builds a fixed-point integrator at the identity attitude, with no raw
 * scale, in storage (storage_bytes bytes, aligned to SORA_STORAGE_ALIGN),
 * and sets *out to its handle. Returns SORA_OK; SORA_INVALID_ARGUMENT for
 * storage or out NULL, storage misaligned, or storage_bytes <
 * SORA_FIXED_INTEGRATOR_STORAGE_BYTES (nothing written). */
sora_status sora_fixed_integrator_create(void* storage, size_t storage_bytes,
                                         sora_fixed_integrator** out);

/* Sets the attitude to q_wxyz / |q| (rounded to Q2.30); NULL: the identity.
 * Keeps the raw scale. Soft-float on a core without an FPU (start-up only).
 * Returns SORA_OK; SORA_INVALID_ARGUMENT for a NULL handle, or a q with a
 * NaN/Inf component or of zero norm (attitude unchanged);
 * SORA_FAILED_PRECONDITION for a handle that was never created. */
sora_status sora_fixed_integrator_reset(sora_fixed_integrator* integrator, const float* q_wxyz);

/* Sets the raw path's scale: k = (rad/s per LSB) * dt (s) in rad per LSB
 * (e.g. pi/180 / 16.4 * 0.001 for 16.4 LSB/(deg/s) at 1 kHz). Returns
 * SORA_OK; SORA_INVALID_ARGUMENT for a NULL handle or an invalid scale (the
 * old one kept); SORA_FAILED_PRECONDITION (handle never created). */
sora_status sora_fixed_integrator_set_raw_scale(sora_fixed_integrator* integrator,
                                                sora_fixed_scale rad_per_lsb);

/* One raw 16-bit body-frame gyro sample (counts, x y z), phi = k * raw.
 * Returns SORA_OK; SORA_DATA_LOSS when an axis sits at a rail (+32767 or
 * -32768: the sensor clipped; the sample is still integrated and counted in
 * clipped_samples); SORA_FAILED_PRECONDITION when no raw scale was set or
 * the handle was never created; SORA_INVALID_ARGUMENT for a NULL pointer. */
sora_status sora_fixed_integrator_update_raw(sora_fixed_integrator* integrator,
                                             const int16_t raw_xyz[3]);

/* One body-frame rate in Q8.24 rad/s (raw value = rate * 2^24, range
 * +-128 rad/s) held for dt_s (a sora_fixed_scale in seconds, > 0 by
 * construction). Returns SORA_OK; SORA_INVALID_ARGUMENT for a NULL pointer
 * or an invalid dt_s; SORA_OUT_OF_RANGE when |rate * dt| exceeds 1024 pi
 * rad; SORA_FAILED_PRECONDITION (handle never created). */
sora_status sora_fixed_integrator_update_q24(sora_fixed_integrator* integrator,
                                             const int32_t rate_rad_s_q24[3],
                                             sora_fixed_scale dt_s);

/* The attitude as Q2.30 words (value = word * 2^-30), w x y z. Returns
 * SORA_OK; SORA_INVALID_ARGUMENT (NULL pointer); SORA_FAILED_PRECONDITION. */
sora_status sora_fixed_integrator_orientation_q30(const sora_fixed_integrator* integrator,
                                                  int32_t q_wxyz_q30[4]);

/* The attitude as float, w x y z, |q| = 1 within a few 1e-7 (soft-float on a
 * core without an FPU). Statuses as sora_fixed_integrator_orientation_q30. */
sora_status sora_fixed_integrator_orientation(const sora_fixed_integrator* integrator,
                                              float q_wxyz[4]);

/* Raw samples integrated while clipped at a rail (wraps at 2^32). Statuses
 * as sora_fixed_integrator_orientation_q30. */
sora_status sora_fixed_integrator_clipped_samples(const sora_fixed_integrator* integrator,
                                                  uint32_t* count);

/* ---- Float (single precision; for cores with an FPU) ------------------- */

/* As sora_fixed_integrator_create, with SORA_FLOAT_INTEGRATOR_STORAGE_BYTES. */
sora_status sora_float_integrator_create(void* storage, size_t storage_bytes,
                                         sora_float_integrator** out);

/* Sets the attitude to q_wxyz / |q|; NULL: the identity. A q that is unit
 * within 4 float epsilons is kept bit for bit. Keeps the raw scale. Returns
 * SORA_OK; SORA_INVALID_ARGUMENT for a NULL handle, a NaN/Inf component or a
 * zero norm (attitude unchanged); SORA_FAILED_PRECONDITION (never created). */
sora_status sora_float_integrator_reset(sora_float_integrator* integrator, const float* q_wxyz);

/* One body-frame rate (rad/s, x y z) held for dt_s seconds. Returns
 * SORA_OK; SORA_INVALID_ARGUMENT for a NULL pointer, a NaN/Inf rate, or a
 * dt_s that is NaN, Inf or <= 0; SORA_OUT_OF_RANGE when |rate * dt| exceeds
 * 1024 pi rad; SORA_FAILED_PRECONDITION (never created). */
sora_status sora_float_integrator_update(sora_float_integrator* integrator,
                                         const float rate_rad_s[3], float dt_s);

/* Sets the raw path's scale k in rad per LSB (see the fixed version), kept
 * to ~2^-33 relative (a double is split into two floats). Returns SORA_OK;
 * SORA_INVALID_ARGUMENT for a NULL handle or k NaN, Inf, <= 0 or beyond
 * float's range (old scale kept); SORA_FAILED_PRECONDITION (never created). */
sora_status sora_float_integrator_set_raw_scale(sora_float_integrator* integrator,
                                                double rad_per_lsb);

/* One raw 16-bit body-frame sample. Statuses as
 * sora_fixed_integrator_update_raw. */
sora_status sora_float_integrator_update_raw(sora_float_integrator* integrator,
                                             const int16_t raw_xyz[3]);

/* The attitude, w x y z, |q| = 1 within a few ulps. Returns SORA_OK;
 * SORA_INVALID_ARGUMENT (NULL pointer); SORA_FAILED_PRECONDITION. */
sora_status sora_float_integrator_orientation(const sora_float_integrator* integrator,
                                              float q_wxyz[4]);

/* As sora_fixed_integrator_clipped_samples. */
sora_status sora_float_integrator_clipped_samples(const sora_float_integrator* integrator,
                                                  uint32_t* count);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* SORA_SORA_H_ */
