// SPDX-License-Identifier: MIT
// sora — 3x3 matrix value type, row-major.
//
// A rotation matrix R maps body to reference coordinates, v_ref = R v_body, so
// its columns are the body axes expressed in the reference frame (the SORA
// paper's eq. (3)-(4)).
#pragma once

#include "sora/detail/require_cxx17.hpp"  // first: a clear error below C++17

#include "sora/vec3.hpp"

namespace sora {

template <typename T>
struct Mat3 {
  T m[3][3] = {{T(1), T(0), T(0)}, {T(0), T(1), T(0)}, {T(0), T(0), T(1)}};

  static constexpr Mat3 identity() { return Mat3{}; }
  constexpr T operator()(int row, int col) const { return m[row][col]; }
  constexpr T& operator()(int row, int col) { return m[row][col]; }
  constexpr Vec3<T> column(int c) const { return {m[0][c], m[1][c], m[2][c]}; }
  constexpr Vec3<T> row(int r) const { return {m[r][0], m[r][1], m[r][2]}; }
};

template <typename T>
constexpr Mat3<T> operator*(const Mat3<T>& a, const Mat3<T>& b) {
  Mat3<T> r;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      r.m[i][j] = a.m[i][0] * b.m[0][j] + a.m[i][1] * b.m[1][j] + a.m[i][2] * b.m[2][j];
    }
  }
  return r;
}
template <typename T>
constexpr Vec3<T> operator*(const Mat3<T>& a, const Vec3<T>& v) {
  return {dot(a.row(0), v), dot(a.row(1), v), dot(a.row(2), v)};
}
template <typename T>
constexpr Mat3<T> transpose(const Mat3<T>& a) {
  Mat3<T> r;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r.m[i][j] = a.m[j][i];
  }
  return r;
}

/// Largest |a_ij - b_ij|: the paper's comparison of two rotation matrices.
template <typename T>
constexpr T max_abs_difference(const Mat3<T>& a, const Mat3<T>& b) {
  T worst = T(0);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const T d = abs(a.m[i][j] - b.m[i][j]);
      if (d > worst || d != d) worst = d;  // a NaN element must not hide
    }
  }
  return worst;
}

template <typename T>
constexpr bool is_finite(const Mat3<T>& a) {
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      if (!is_finite(a.m[i][j])) return false;
    }
  }
  return true;
}

}  // namespace sora
