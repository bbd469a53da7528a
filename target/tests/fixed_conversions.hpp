// SPDX-License-Identifier: MIT
// sora target tests — the fixed-point conversions of kConversionPhis, shared by
// the target image (target_tests.cpp) and the host generator of its reference
// values (gen_reference.cpp): both compute the very same outputs, and the
// target must reproduce the host's hash of them bit for bit.
#pragma once

#include <cstdint>

#include "scenario.hpp"
#include "sora/fixed/euler_fixed.hpp"
#include "sora/fixed/q.hpp"
#include "sora/fixed/rotation_fixed.hpp"

namespace sora_target {

struct FixedConversion {
  sora::Quat<sora::Q2_30> q;           ///< exp map of the phi, Q4.28 in
  sora::Vec3<sora::Q4_28> log;         ///< log map of q
  sora::Mat3<sora::Q2_30> matrix;      ///< rotation matrix of q
  sora::EulerBam euler;                ///< body zyx binary angles of q
  sora::Quat<sora::Q2_30> from_euler;  ///< back from the angles
};

inline constexpr sora::EulerConvention kFixedEulerConvention{sora::EulerAxes::zyx,
                                                             sora::EulerFrame::body};

inline FixedConversion fixed_conversion(int i) {
  const Phi& p = kConversionPhis[i];
  FixedConversion c;
  const sora::Vec3<sora::Q4_28> phi{sora::Q4_28(p.x), sora::Q4_28(p.y), sora::Q4_28(p.z)};
  c.q = sora::quat_from_rotation_vector(phi);
  c.log = sora::rotation_vector_from_quat(c.q);
  c.matrix = sora::matrix_from_quat(c.q);
  c.euler = sora::euler_bam_from_quat(c.q, kFixedEulerConvention);
  c.from_euler = sora::quat_from_euler_bam(c.euler, kFixedEulerConvention);
  return c;
}

/// FNV-1a over every raw word of every case's outputs.
inline std::uint32_t fixed_conversions_hash() {
  Fnv1a h;
  auto add_q = [&](const sora::Quat<sora::Q2_30>& q) {
    h.add(static_cast<std::uint32_t>(q.w.raw()));
    h.add(static_cast<std::uint32_t>(q.x.raw()));
    h.add(static_cast<std::uint32_t>(q.y.raw()));
    h.add(static_cast<std::uint32_t>(q.z.raw()));
  };
  for (int i = 0; i < kConversionCount; ++i) {
    const FixedConversion c = fixed_conversion(i);
    add_q(c.q);
    h.add(static_cast<std::uint32_t>(c.log.x.raw()));
    h.add(static_cast<std::uint32_t>(c.log.y.raw()));
    h.add(static_cast<std::uint32_t>(c.log.z.raw()));
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) h.add(static_cast<std::uint32_t>(c.matrix.m[r][k].raw()));
    }
    h.add(static_cast<std::uint32_t>(c.euler.a1));
    h.add(static_cast<std::uint32_t>(c.euler.a2));
    h.add(static_cast<std::uint32_t>(c.euler.a3));
    add_q(c.from_euler);
  }
  return h.h;
}

}  // namespace sora_target
