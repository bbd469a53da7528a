// SPDX-License-Identifier: MIT
// sora — 3-vector value type (rotation vectors, rates, axes).
#pragma once

#include "sora/detail/require_cxx17.hpp"  // first: a clear error below C++17

#include "sora/scalar.hpp"

namespace sora {

/// A plain 3-vector. Aggregate, constexpr, no invariants: units and frame are
/// carried by the variable's name (rate_rad_s, phi_rad, axis_body).
template <typename T>
struct Vec3 {
  T x{};
  T y{};
  T z{};

  constexpr T operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
  constexpr T& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
};

template <typename T>
constexpr Vec3<T> operator+(const Vec3<T>& a, const Vec3<T>& b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <typename T>
constexpr Vec3<T> operator-(const Vec3<T>& a, const Vec3<T>& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <typename T>
constexpr Vec3<T> operator-(const Vec3<T>& a) {
  return {-a.x, -a.y, -a.z};
}
template <typename T>
constexpr Vec3<T> operator*(T s, const Vec3<T>& a) {
  return {s * a.x, s * a.y, s * a.z};
}
template <typename T>
constexpr Vec3<T> operator*(const Vec3<T>& a, T s) {
  return s * a;
}
template <typename T>
constexpr bool operator==(const Vec3<T>& a, const Vec3<T>& b) {
  return detail::exactly_equal(a.x, b.x) && detail::exactly_equal(a.y, b.y) &&
         detail::exactly_equal(a.z, b.z);
}
template <typename T>
constexpr bool operator!=(const Vec3<T>& a, const Vec3<T>& b) {
  return !(a == b);
}

template <typename T>
constexpr T dot(const Vec3<T>& a, const Vec3<T>& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <typename T>
constexpr Vec3<T> cross(const Vec3<T>& a, const Vec3<T>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <typename T>
constexpr T squared_norm(const Vec3<T>& a) {
  return dot(a, a);
}
template <typename T>
constexpr T norm(const Vec3<T>& a) {
  return sora::sqrt(squared_norm(a));
}
template <typename T>
constexpr bool is_finite(const Vec3<T>& a) {
  return is_finite(a.x) && is_finite(a.y) && is_finite(a.z);
}

/// Element-wise conversion between scalar types (explicit on purpose).
template <typename To, typename From>
constexpr Vec3<To> vec3_cast(const Vec3<From>& a) {
  return {static_cast<To>(a.x), static_cast<To>(a.y), static_cast<To>(a.z)};
}

}  // namespace sora
