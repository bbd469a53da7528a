// SPDX-License-Identifier: MIT
// sora — the conventions, stated once. Every other header follows these, and
// tests/conventions_test.cpp checks each of them numerically.
//
//  1. Quaternions are Hamilton quaternions, scalar first: q = (w, x, y, z) =
//     w + x i + y j + z k with i^2 = j^2 = k^2 = ijk = -1.
//  2. An attitude quaternion maps body coordinates to reference coordinates:
//       v_ref = q (x) v_body (x) q*.
//  3. A rotation matrix maps the same way, v_ref = R v_body, so its columns are
//     the body axes expressed in the reference frame (the SORA paper's
//     eq. (3)-(4)); R = matrix_from_quat(q).
//  4. Gyro rates are body-frame angular velocities in rad/s (rate_rad_s).
//     Times are in seconds (dt_s). Angles are in radians unless a name says
//     otherwise (_deg).
//  5. One sample's rotation is the SORA vector phi = rate * dt (rad): a
//     rotation by |phi| about phi/|phi|, and its quaternion is exp(phi/2).
//       body-frame step:       q <- q (x) exp(phi/2)    (gyro rates)
//       reference-frame step:  q <- exp(phi/2) (x) q    (rates given in the
//                                                        reference frame)
//  6. The log map returns |phi| <= pi; q and -q are the same rotation.
//  7. Euler angles: see sora/euler.hpp (24 conventions, order of application).
#pragma once

#include "sora/detail/require_cxx17.hpp"  // first: a clear error below C++17

#include <cstdint>

namespace sora {

/// The frame a rate (and so a rotation-vector step) is expressed in.
enum class Frame : std::uint8_t {
  body,       ///< gyro rates: the step multiplies on the right
  reference,  ///< rates in the reference frame: the step multiplies on the left
};

}  // namespace sora
