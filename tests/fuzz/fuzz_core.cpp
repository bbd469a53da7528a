// SPDX-License-Identifier: MIT
// Fuzz target: the core (lib/) under arbitrary bit patterns.
//
// The first byte picks a subject: SoraIntegrator<float/double>,
// SoraIntegratorFixed, ConingIntegrator<float/double, 4>,
// ConingIntegratorFixed<4>, or the conversions of sora/rotation.hpp in float
// or double. Then, until the input ends, one operation at a time: an op
// byte, a repeat byte (the same call 1..256 times, so "a hundred identical
// large steps" is a 3-byte input plus arguments), and the arguments as raw
// bits (rates, dt, counts, scales, quaternions).
//
// Properties (each a documented promise of the headers):
//   * every status is one the call documents;
//   * a refused call leaves the state bit for bit unchanged (integrators:
//     the attitude, and the raw scale for set_raw_scale);
//   * after every accepted call the attitude is finite and unit;
//   * conversions give finite results for finite input, unit quaternions
//     and axes, orthonormal matrices; normalized(q) points along q.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <limits>
#include <type_traits>

#include "fuzz_input.hpp"
#include "sora/coning_integrator.hpp"
#include "sora/fixed/coning_integrator_fixed.hpp"
#include "sora/fixed/integrator_fixed.hpp"
#include "sora/integrator.hpp"
#include "sora/rotation.hpp"

namespace {

using sora::Status;
using sora::fuzz::FuzzInput;

// |q|^2 - 1 allowed after a float/double step: "|q| = 1 within a few ulps"
// (integrator.hpp, orientation()); 64 eps leaves room for the rounding of
// the squared norm itself (4 products and 3 sums) and is still ~1e5 times
// tighter than the known failure (|q| = 0.0044).
template <typename T>
constexpr double kUnitTolSq = 64.0 * static_cast<double>(std::numeric_limits<T>::epsilon());
// Fixed point: |q|^2 "within a few LSB of 1" (integrator_fixed.hpp); 2^-20
// is 1024 LSB of Q2.30, generous, and 5e4 times tighter than the known
// reset failure (|q| = 1.054).
constexpr double kFixedUnitTolSq = 1.0 / 1048576.0;
// Conversions normalise with one sqrt and one division in T; 64 eps as above.
// Orthonormality of a matrix built from a unit quaternion: each entry of
// R^T R - I is a sum of 3 products of entries with |entry| <= 1, each
// rounded from ~6 operations: 256 eps.
template <typename T>
constexpr double kOrthoTol = 256.0 * static_cast<double>(std::numeric_limits<T>::epsilon());

template <typename T>
bool finite_q(const sora::Quat<T>& q) {
  return std::isfinite(q.w) && std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z);
}
template <typename T>
bool finite_v(const sora::Vec3<T>& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
template <typename T>
double norm_sq_ref(const sora::Quat<T>& q) {
  const long double w = q.w, x = q.x, y = q.y, z = q.z;
  return static_cast<double>(w * w + x * x + y * y + z * z);
}
template <typename T>
bool unit_q(const sora::Quat<T>& q) {
  return finite_q(q) && std::fabs(norm_sq_ref(q) - 1.0) <= kUnitTolSq<T>;
}
template <typename T>
bool unit_v(const sora::Vec3<T>& v) {
  const long double x = v.x, y = v.y, z = v.z;
  return finite_v(v) &&
         std::fabs(static_cast<double>(x * x + y * y + z * z) - 1.0) <= kUnitTolSq<T>;
}
template <typename T>
bool same_bits(const T& a, const T& b) {
  static_assert(std::is_trivially_copyable_v<T>, "compared as bytes");
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}
template <typename T>
bool finite_m(const sora::Mat3<T>& m) {
  for (const auto& row : m.m)
    for (const T e : row)
      if (!std::isfinite(e)) return false;
  return true;
}
template <typename T>
bool orthonormal(const sora::Mat3<T>& m) {
  if (!finite_m(m)) return false;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      long double d = 0;
      for (int k = 0; k < 3; ++k) d += static_cast<long double>(m.m[k][i]) * m.m[k][j];
      if (std::fabs(static_cast<double>(d) - (i == j ? 1.0 : 0.0)) > kOrthoTol<T>) return false;
    }
  }
  return true;
}

template <typename T>
sora::Vec3<T> take_vec(FuzzInput& in) {
  const T x = in.take<T>(), y = in.take<T>(), z = in.take<T>();
  return {x, y, z};
}
template <typename T>
sora::Quat<T> take_quat(FuzzInput& in) {
  const T w = in.take<T>(), x = in.take<T>(), y = in.take<T>(), z = in.take<T>();
  return {w, x, y, z};
}
sora::Vec3<std::int16_t> take_counts(FuzzInput& in) {
  const auto x = in.take<std::int16_t>(), y = in.take<std::int16_t>(), z = in.take<std::int16_t>();
  return {x, y, z};
}
sora::Quat<sora::Q2_30> take_fixed_quat(FuzzInput& in) {
  const auto w = in.take<std::int32_t>(), x = in.take<std::int32_t>(), y = in.take<std::int32_t>(),
             z = in.take<std::int32_t>();
  return {sora::Q2_30::from_raw(w), sora::Q2_30::from_raw(x), sora::Q2_30::from_raw(y),
          sora::Q2_30::from_raw(z)};
}
template <int F>
sora::Vec3<sora::Q<std::int32_t, F>> take_fixed_vec(FuzzInput& in) {
  using QF = sora::Q<std::int32_t, F>;
  const auto x = in.take<std::int32_t>(), y = in.take<std::int32_t>(), z = in.take<std::int32_t>();
  return {QF::from_raw(x), QF::from_raw(y), QF::from_raw(z)};
}
sora::FixedScale take_fixed_scale(FuzzInput& in) {
  sora::FixedScale k;
  k.mantissa = in.take<std::uint32_t>();
  k.shift = in.take<std::int32_t>();
  return k;
}
sora::Frame take_frame(FuzzInput& in) {
  return in.flag() ? sora::Frame::reference : sora::Frame::body;
}

bool fixed_unit(const sora::Quat<sora::Q2_30>& q) {
  const long double s = 1.0L / 1073741824.0L;  // 2^-30
  const long double w = q.w.raw() * s, x = q.x.raw() * s, y = q.y.raw() * s, z = q.z.raw() * s;
  return std::fabs(static_cast<double>(w * w + x * x + y * y + z * z) - 1.0) <= kFixedUnitTolSq;
}
bool same_fixed_q(const sora::Quat<sora::Q2_30>& a, const sora::Quat<sora::Q2_30>& b) {
  return a.w.raw() == b.w.raw() && a.x.raw() == b.x.raw() && a.y.raw() == b.y.raw() &&
         a.z.raw() == b.z.raw();
}

bool is_one_of(Status s, std::initializer_list<Status> allowed) {
  for (const Status a : allowed)
    if (s == a) return true;
  return false;
}

// ---------------------------------------------------------------- float

// After a call on a float/double integrator (plain or coning): refused ->
// state unchanged; otherwise unit.
template <typename I>
void check_float_step(const I& integ, const sora::Quat<typename I::Scalar>& before, Status s,
                      std::initializer_list<Status> allowed) {
  SORA_FUZZ_CHECK(is_one_of(s, allowed));
  if (s == Status::ok || s == Status::data_loss) {
    SORA_FUZZ_CHECK(unit_q(integ.orientation()));
  } else {
    SORA_FUZZ_CHECK(same_bits(integ.orientation(), before));
  }
}

template <typename T>
void fuzz_float_integrator(FuzzInput& in) {
  sora::SoraIntegrator<T> integ;
  while (!in.exhausted()) {
    const std::uint8_t op = in.byte();
    const int repeat = 1 + in.byte();
    switch (op % 7) {
      case 0:
      case 1: {
        const auto rate = take_vec<T>(in);
        const T dt = in.take<T>();
        for (int r = 0; r < repeat; ++r) {
          const auto before = integ.orientation();
          const Status s = op % 7 == 0 ? integ.update(rate, dt) : integ.update_reference(rate, dt);
          check_float_step(integ, before, s,
                           {Status::ok, Status::invalid_argument, Status::out_of_range});
          if (!finite_v(rate) || !std::isfinite(dt) || !(dt > T(0))) {
            SORA_FUZZ_CHECK(s == Status::invalid_argument);
          }
        }
        break;
      }
      case 2: {
        const auto phi = take_vec<T>(in);
        const sora::Frame frame = take_frame(in);
        for (int r = 0; r < repeat; ++r) {
          const auto before = integ.orientation();
          const Status s = integ.apply_rotation_vector(phi, frame);
          check_float_step(integ, before, s,
                           {Status::ok, Status::invalid_argument, Status::out_of_range});
          if (!finite_v(phi)) SORA_FUZZ_CHECK(s == Status::invalid_argument);
        }
        break;
      }
      case 3:
      case 4: {
        const T k_t = in.take<T>();
        const double k_d = in.take<double>();
        const auto before = integ.raw_scale();
        const Status s = op % 7 == 3
                             ? integ.set_raw_scale(k_t)
                             : integ.set_raw_scale(sora::SoraIntegrator<T>::make_raw_scale(k_d));
        SORA_FUZZ_CHECK(is_one_of(s, {Status::ok, Status::invalid_argument}));
        if (s == Status::ok) {
          const T k = integ.raw_scale().hi + integ.raw_scale().lo;
          SORA_FUZZ_CHECK(std::isfinite(k) && k >= T(0));
        } else {
          SORA_FUZZ_CHECK(same_bits(integ.raw_scale().hi, before.hi) &&
                          same_bits(integ.raw_scale().lo, before.lo));
        }
        if (op % 7 == 3 && !(k_t > T(0) && std::isfinite(k_t)))
          SORA_FUZZ_CHECK(s == Status::invalid_argument);
        break;
      }
      case 5: {
        const auto raw = take_counts(in);
        for (int r = 0; r < repeat; ++r) {
          const auto before = integ.orientation();
          const Status s = integ.update_raw(raw);
          check_float_step(
              integ, before, s,
              {Status::ok, Status::data_loss, Status::failed_precondition, Status::out_of_range});
        }
        break;
      }
      default: {
        const auto q = take_quat<T>(in);
        integ.reset(q);
        SORA_FUZZ_CHECK(unit_q(integ.orientation()));
        break;
      }
    }
  }
}

template <typename T>
void fuzz_float_coning(FuzzInput& in) {
  sora::ConingIntegrator<T, 4> integ;
  while (!in.exhausted()) {
    const std::uint8_t op = in.byte();
    const int repeat = 1 + in.byte();
    switch (op % 6) {
      case 0: {
        const auto rate = take_vec<T>(in);
        const T dt = in.take<T>();
        for (int r = 0; r < repeat; ++r) {
          const auto before = integ.orientation();
          const Status s = integ.update(rate, dt);
          check_float_step(integ, before, s,
                           {Status::ok, Status::invalid_argument, Status::out_of_range});
          if (!finite_v(rate) || !std::isfinite(dt) || !(dt > T(0))) {
            SORA_FUZZ_CHECK(s == Status::invalid_argument);
          }
        }
        break;
      }
      case 1: {
        const auto raw = take_counts(in);
        for (int r = 0; r < repeat; ++r) {
          const auto before = integ.orientation();
          const Status s = integ.update_raw(raw);
          check_float_step(
              integ, before, s,
              {Status::ok, Status::data_loss, Status::failed_precondition, Status::out_of_range});
        }
        break;
      }
      case 2: {
        const T k = in.take<T>();
        const auto before = integ.orientation();
        const Status s = integ.set_raw_scale(k);
        SORA_FUZZ_CHECK(is_one_of(s, {Status::ok, Status::invalid_argument}));
        SORA_FUZZ_CHECK(same_bits(integ.orientation(), before));
        break;
      }
      case 3: {
        const double k = in.take<double>();
        const auto before = integ.orientation();
        const Status s = integ.set_raw_scale(sora::ConingIntegrator<T, 4>::make_raw_scale(k));
        SORA_FUZZ_CHECK(is_one_of(s, {Status::ok, Status::invalid_argument}));
        SORA_FUZZ_CHECK(same_bits(integ.orientation(), before));
        break;
      }
      case 4:
        integ.mark_gap();
        break;
      default: {
        integ.reset(take_quat<T>(in));
        SORA_FUZZ_CHECK(unit_q(integ.orientation()));
        break;
      }
    }
  }
}

// ---------------------------------------------------------------- fixed

template <typename I>
void check_fixed_step(const I& integ, const sora::Quat<sora::Q2_30>& before,
                      const sora::Quat<double>& before_exact, Status s,
                      std::initializer_list<Status> allowed) {
  SORA_FUZZ_CHECK(is_one_of(s, allowed));
  if (s == Status::ok || s == Status::data_loss) {
    SORA_FUZZ_CHECK(fixed_unit(integ.orientation()));
  } else {
    SORA_FUZZ_CHECK(same_fixed_q(integ.orientation(), before));
    SORA_FUZZ_CHECK(same_bits(integ.template orientation_as<double>(), before_exact));
  }
}

void fuzz_fixed_integrator(FuzzInput& in) {
  sora::SoraIntegratorFixed integ;
  const std::initializer_list<Status> step_statuses = {Status::ok, Status::invalid_argument,
                                                       Status::out_of_range};
  while (!in.exhausted()) {
    const std::uint8_t op = in.byte();
    const int repeat = 1 + in.byte();
    switch (op % 8) {
      case 0: {
        integ.reset(take_fixed_quat(in));
        SORA_FUZZ_CHECK(fixed_unit(integ.orientation()));
        break;
      }
      case 1:
      case 2: {
        const sora::FixedScale k =
            op % 8 == 1 ? take_fixed_scale(in)
                        : sora::SoraIntegratorFixed::make_raw_scale(in.take<double>());
        const sora::FixedScale before = integ.raw_scale();
        const Status s = integ.set_raw_scale(k);
        SORA_FUZZ_CHECK(is_one_of(s, {Status::ok, Status::invalid_argument}));
        SORA_FUZZ_CHECK(s == Status::ok ? k.valid() : !k.valid());
        if (s != Status::ok) {
          SORA_FUZZ_CHECK(integ.raw_scale().mantissa == before.mantissa &&
                          integ.raw_scale().shift == before.shift);
        }
        break;
      }
      case 3: {
        const auto raw = take_counts(in);
        for (int r = 0; r < repeat; ++r) {
          const auto before = integ.orientation();
          const auto exact = integ.orientation_as<double>();
          const Status s = integ.update_raw(raw);
          check_fixed_step(
              integ, before, exact, s,
              {Status::ok, Status::data_loss, Status::failed_precondition, Status::out_of_range});
        }
        break;
      }
      case 4:
      case 5: {
        const auto rate = take_fixed_vec<24>(in);
        const sora::FixedScale dt = take_fixed_scale(in);
        for (int r = 0; r < repeat; ++r) {
          const auto before = integ.orientation();
          const auto exact = integ.orientation_as<double>();
          const Status s = op % 8 == 4 ? integ.update(rate, dt) : integ.update_reference(rate, dt);
          check_fixed_step(integ, before, exact, s, step_statuses);
          if (!dt.valid()) SORA_FUZZ_CHECK(s == Status::invalid_argument);
        }
        break;
      }
      case 6: {
        const auto phi = take_fixed_vec<30>(in);
        const sora::Frame frame = take_frame(in);
        for (int r = 0; r < repeat; ++r) {
          const auto before = integ.orientation();
          const auto exact = integ.orientation_as<double>();
          check_fixed_step(integ, before, exact, integ.apply_rotation_vector(phi, frame),
                           step_statuses);
        }
        break;
      }
      default: {
        const std::int64_t p[3] = {in.take<std::int64_t>(), in.take<std::int64_t>(),
                                   in.take<std::int64_t>()};
        const int shift = static_cast<int>(in.take<std::int16_t>());
        const sora::Frame frame = take_frame(in);
        for (int r = 0; r < repeat; ++r) {
          const auto before = integ.orientation();
          const auto exact = integ.orientation_as<double>();
          check_fixed_step(integ, before, exact,
                           integ.apply_scaled_rotation_vector(p, shift, frame), step_statuses);
        }
        break;
      }
    }
  }
}

void fuzz_fixed_coning(FuzzInput& in) {
  sora::ConingIntegratorFixed<4> integ;
  while (!in.exhausted()) {
    const std::uint8_t op = in.byte();
    const int repeat = 1 + in.byte();
    switch (op % 5) {
      case 0: {
        const auto rate = take_fixed_vec<24>(in);
        const sora::FixedScale dt = take_fixed_scale(in);
        for (int r = 0; r < repeat; ++r) {
          const auto before = integ.orientation();
          const auto exact = integ.orientation_as<double>();
          const Status s = integ.update(rate, dt);
          check_fixed_step(integ, before, exact, s,
                           {Status::ok, Status::invalid_argument, Status::out_of_range});
          if (!dt.valid()) SORA_FUZZ_CHECK(s == Status::invalid_argument);
        }
        break;
      }
      case 1: {
        const auto raw = take_counts(in);
        for (int r = 0; r < repeat; ++r) {
          const auto before = integ.orientation();
          const auto exact = integ.orientation_as<double>();
          check_fixed_step(
              integ, before, exact, integ.update_raw(raw),
              {Status::ok, Status::data_loss, Status::failed_precondition, Status::out_of_range});
        }
        break;
      }
      case 2: {
        const sora::FixedScale k =
            in.flag() ? take_fixed_scale(in)
                      : sora::ConingIntegratorFixed<4>::make_raw_scale(in.take<double>());
        const sora::FixedScale before = integ.raw_scale();
        const Status s = integ.set_raw_scale(k);
        SORA_FUZZ_CHECK(is_one_of(s, {Status::ok, Status::invalid_argument}));
        if (s != Status::ok) {
          SORA_FUZZ_CHECK(integ.raw_scale().mantissa == before.mantissa &&
                          integ.raw_scale().shift == before.shift);
        } else {
          SORA_FUZZ_CHECK(k.valid());
        }
        break;
      }
      case 3:
        integ.mark_gap();
        break;
      default:
        integ.reset(take_fixed_quat(in));
        SORA_FUZZ_CHECK(fixed_unit(integ.orientation()));
        break;
    }
  }
}

// ---------------------------------------------------------------- conversions

template <typename T>
bool finite_aa(const sora::AxisAngle<T>& aa) {
  return finite_v(aa.axis) && std::isfinite(aa.angle_rad);
}

template <typename T>
void fuzz_conversions(FuzzInput& in) {
  constexpr double pi = 3.14159265358979323846;
  // The log map's |phi| <= pi, up to the rounding of its atan2 and scaling.
  constexpr double angle_tol = kUnitTolSq<T>;
  while (!in.exhausted()) {
    const std::uint8_t op = in.byte();
    (void)in.byte();  // the repeat byte: conversions are pure, repeating adds nothing
    switch (op % 12) {
      case 0: {
        const auto phi = take_vec<T>(in);
        // Any phi: non-finite gives the identity, documented.
        SORA_FUZZ_CHECK(unit_q(sora::quat_from_rotation_vector(phi)));
        break;
      }
      case 1: {
        const auto q = take_quat<T>(in);
        const auto phi = sora::rotation_vector_from_quat(q);
        SORA_FUZZ_CHECK(finite_v(phi));
        const long double x = phi.x, y = phi.y, z = phi.z;
        SORA_FUZZ_CHECK(std::sqrt(static_cast<double>(x * x + y * y + z * z)) <=
                        pi * (1.0 + angle_tol));
        break;
      }
      case 2: {
        const auto phi = take_vec<T>(in);
        if (!finite_v(phi)) break;
        const auto aa = sora::axis_angle_from_rotation_vector(phi);
        SORA_FUZZ_CHECK(finite_aa(aa) && unit_v(aa.axis) && aa.angle_rad >= T(0));
        break;
      }
      case 3: {
        sora::AxisAngle<T> aa;
        aa.axis = take_vec<T>(in);
        aa.angle_rad = in.take<T>();
        if (!finite_aa(aa)) break;
        SORA_FUZZ_CHECK(finite_v(sora::rotation_vector_from_axis_angle(aa)));
        break;
      }
      case 4: {
        sora::AxisAngle<T> aa;
        aa.axis = take_vec<T>(in);
        aa.angle_rad = in.take<T>();
        if (!finite_aa(aa)) break;
        SORA_FUZZ_CHECK(unit_q(sora::quat_from_axis_angle(aa)));
        break;
      }
      case 5: {
        const auto aa = sora::axis_angle_from_quat(take_quat<T>(in));
        SORA_FUZZ_CHECK(finite_aa(aa) && unit_v(aa.axis));
        SORA_FUZZ_CHECK(aa.angle_rad >= T(0) && aa.angle_rad <= pi * (1.0 + angle_tol));
        break;
      }
      case 6: {
        const auto q = take_quat<T>(in);
        const auto m = sora::matrix_from_quat(q);
        SORA_FUZZ_CHECK(orthonormal(m));  // any q: zero/non-finite gives the identity
        break;
      }
      case 7: {
        sora::Mat3<T> m;
        for (auto& row : m.m)
          for (T& e : row) e = in.take<T>();
        SORA_FUZZ_CHECK(unit_q(sora::quat_from_matrix(m)));
        break;
      }
      case 8: {
        const auto phi = take_vec<T>(in);
        if (!finite_v(phi)) break;
        SORA_FUZZ_CHECK(finite_m(sora::matrix_from_rotation_vector(phi)));
        break;
      }
      case 9: {
        sora::Mat3<T> m;
        for (auto& row : m.m)
          for (T& e : row) e = in.take<T>();
        SORA_FUZZ_CHECK(finite_v(sora::rotation_vector_from_matrix(m)));
        break;
      }
      case 10: {
        const auto a = take_quat<T>(in);
        const auto b = take_quat<T>(in);
        if (!finite_q(a) || !finite_q(b)) break;
        const T angle = sora::angle_between(a, b);
        SORA_FUZZ_CHECK(std::isfinite(angle) && angle >= T(0) && angle <= pi * (1.0 + angle_tol));
        break;
      }
      default: {
        const auto q = take_quat<T>(in);
        const auto n = sora::normalized(q);
        SORA_FUZZ_CHECK(unit_q(n));
        // A finite non-zero q has a direction: n must be q / |q|, computed
        // here in long double after scaling by the largest component (so no
        // square underflows or overflows).
        if (finite_q(q) && (q.w != T(0) || q.x != T(0) || q.y != T(0) || q.z != T(0))) {
          const long double c[4] = {q.w, q.x, q.y, q.z};
          long double big = 0;
          for (const long double v : c) big = std::fmax(big, std::fabs(v));
          long double s = 0;
          for (const long double v : c) s += (v / big) * (v / big);
          const long double r = std::sqrt(s);
          const T got[4] = {n.w, n.x, n.y, n.z};
          for (int i = 0; i < 4; ++i) {
            const double want = static_cast<double>(c[i] / big / r);
            SORA_FUZZ_CHECK(std::fabs(static_cast<double>(got[i]) - want) <= 4.0 * kUnitTolSq<T>);
          }
        }
        break;
      }
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzInput in(data, size);
  switch (in.byte() % 8) {
    case 0:
      fuzz_float_integrator<float>(in);
      break;
    case 1:
      fuzz_float_integrator<double>(in);
      break;
    case 2:
      fuzz_fixed_integrator(in);
      break;
    case 3:
      fuzz_float_coning<float>(in);
      break;
    case 4:
      fuzz_float_coning<double>(in);
      break;
    case 5:
      fuzz_fixed_coning(in);
      break;
    case 6:
      fuzz_conversions<float>(in);
      break;
    default:
      fuzz_conversions<double>(in);
      break;
  }
  return 0;
}
