// SPDX-License-Identifier: MIT
// sora — Hamilton quaternion value type, scalar first.
//
// Convention (see sora/conventions.hpp): q = w + x i + y j + z k with
// i^2 = j^2 = k^2 = ijk = -1 (Hamilton). An attitude quaternion maps body to
// reference: v_ref = q (x) v_body (x) q*.
#pragma once

#include "sora/detail/require_cxx17.hpp"  // first: a clear error below C++17

#include "sora/vec3.hpp"

namespace sora {

template <typename T>
struct Quat {
  T w{1};
  T x{};
  T y{};
  T z{};

  static constexpr Quat identity() { return {T(1), T(0), T(0), T(0)}; }
  constexpr Vec3<T> vec() const { return {x, y, z}; }
};

/// Hamilton product a (x) b.
template <typename T>
constexpr Quat<T> operator*(const Quat<T>& a, const Quat<T>& b) {
  return {
      a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
      a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x, a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}
template <typename T>
constexpr Quat<T> operator*(T s, const Quat<T>& q) {
  return {s * q.w, s * q.x, s * q.y, s * q.z};
}
template <typename T>
constexpr Quat<T> operator+(const Quat<T>& a, const Quat<T>& b) {
  return {a.w + b.w, a.x + b.x, a.y + b.y, a.z + b.z};
}
template <typename T>
constexpr Quat<T> operator-(const Quat<T>& q) {
  return {-q.w, -q.x, -q.y, -q.z};
}
template <typename T>
constexpr bool operator==(const Quat<T>& a, const Quat<T>& b) {
  return detail::exactly_equal(a.w, b.w) && detail::exactly_equal(a.x, b.x) &&
         detail::exactly_equal(a.y, b.y) && detail::exactly_equal(a.z, b.z);
}
template <typename T>
constexpr bool operator!=(const Quat<T>& a, const Quat<T>& b) {
  return !(a == b);
}

template <typename T>
constexpr Quat<T> conjugate(const Quat<T>& q) {
  return {q.w, -q.x, -q.y, -q.z};
}
template <typename T>
constexpr T dot(const Quat<T>& a, const Quat<T>& b) {
  return a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z;
}
template <typename T>
constexpr T squared_norm(const Quat<T>& q) {
  return dot(q, q);
}
template <typename T>
constexpr T norm(const Quat<T>& q) {
  return sora::sqrt(squared_norm(q));
}
template <typename T>
constexpr bool is_finite(const Quat<T>& q) {
  return is_finite(q.w) && is_finite(q.x) && is_finite(q.y) && is_finite(q.z);
}

/// q / |q| for every finite non-zero q, also when |q|^2 under- or overflows
/// (q is scaled by a power of two first, detail::rescale_for_norm). A zero
/// or non-finite q has no direction: the identity is returned (documented
/// choice; never NaN).
template <typename T>
constexpr Quat<T> normalized(const Quat<T>& q) {
  const detail::NormRescaled<Quat<T>, T> r = detail::rescale_for_norm<T>(q);
  if (!(r.n2 > T(0)) || !is_finite(r.n2)) return Quat<T>::identity();
  return (T(1) / sora::sqrt(r.n2)) * r.v;
}

/// Rotates a vector: q (x) (0, v) (x) q*, for a unit q. Written as
/// v + 2w (u x v) + 2 u x (u x v) with u = vec(q), which needs no q* product.
template <typename T>
constexpr Vec3<T> rotate(const Quat<T>& q, const Vec3<T>& v) {
  const Vec3<T> u = q.vec();
  const Vec3<T> t = T(2) * cross(u, v);
  return v + q.w * t + cross(u, t);
}

/// Element-wise conversion between scalar types (explicit on purpose).
template <typename To, typename From>
constexpr Quat<To> quat_cast(const Quat<From>& q) {
  return {static_cast<To>(q.w), static_cast<To>(q.x), static_cast<To>(q.y), static_cast<To>(q.z)};
}

}  // namespace sora
