// SPDX-License-Identifier: MIT
// sora — signed fixed-point numbers in Q format: Q<Storage, FracBits>.
//
// A Q<Storage, F> holds the integer raw value r and means r * 2^-F. Storage is
// std::int16_t (intermediates in std::int32_t) or std::int32_t (intermediates
// in std::int64_t). The names follow the usual "Qm_n" reading with m integer
// bits counting the sign bit: Q1_31 is Q<int32_t, 31>, range [-1, 1 - 2^-31].
//
// Rules every operation here follows (each function's comment states its own
// edge behaviour on top of these):
//   * Explicit conversions only. No implicit conversion to or from any
//     arithmetic type; build from a raw value with Q::from_raw(r).
//   * Saturation: a result outside [min(), max()] is clamped to the nearer
//     rail. Nothing wraps, nothing traps, and no operation has undefined
//     behaviour for any input (UBSan-clean): sums and products are formed in
//     the wide type where they are exact, and every shift of a possibly
//     negative value goes through detail::shift_right_floor, which is defined
//     without relying on the implementation-defined >> of negative numbers.
//     Left shifts are only ever applied to non-negative values; scaling a
//     possibly negative value up is written as a multiplication.
//   * Rounding: every operation that drops bits rounds to nearest, ties AWAY
//     FROM ZERO (so x*y and (-x)*y are exact negatives of each other).
//   * Conversions from floating point: NaN -> 0, +-inf and out-of-range values
//     saturate. There is no status for these; a caller that must detect them
//     checks the input first (the core's is_finite()).
//
// Freestanding: <cstdint>, <limits>, <type_traits> only; no heap, no
// exceptions, no libm, no global state. Everything is constexpr.
#pragma once

#include "sora/detail/require_cxx17.hpp"  // first: a clear error below C++17

#include <cstdint>
#include <limits>
#include <type_traits>

#include "sora/fixed/int_bits.hpp"
#include "sora/fixed/rounding.hpp"

namespace sora {

namespace detail {

/// The intermediate type of a storage type: wide enough for the exact
/// product of two storage values plus a rounding term.
template <typename Storage>
struct QWide;
template <>
struct QWide<std::int16_t> {
  using type = std::int32_t;
};
template <>
struct QWide<std::int32_t> {
  using type = std::int64_t;
};

/// The type in which a product of storage types A and B is exact.
template <typename A, typename B>
using QProductWide =
    std::conditional_t<std::is_same_v<A, std::int16_t> && std::is_same_v<B, std::int16_t>,
                       std::int32_t, std::int64_t>;

}  // namespace detail

/// Signed fixed-point number: raw value r of type Storage meaning r * 2^-FracBits.
template <typename Storage, int FracBits>
class Q {
  static_assert(std::is_same_v<Storage, std::int16_t> || std::is_same_v<Storage, std::int32_t>,
                "Q storage is std::int16_t or std::int32_t");
  static_assert(FracBits >= 0 && FracBits <= std::numeric_limits<Storage>::digits,
                "Q needs 0 <= FracBits <= value bits of the storage (15 or 31)");

 public:
  using storage_type = Storage;
  using wide_type = typename detail::QWide<Storage>::type;
  static constexpr int frac_bits = FracBits;
  /// Value bits of the storage: 15 or 31.
  static constexpr int value_bits = std::numeric_limits<Storage>::digits;
  /// Integer bits including the sign bit (the "m" of Qm_n).
  static constexpr int int_bits = value_bits + 1 - FracBits;

  // The exact product of two raw values (|p| <= 2^(2 value_bits)) plus a
  // rounding term of at most 2^(value_bits - 1) must fit the wide type:
  // 2^62 + 2^30 < 2^63 for int32 storage, 2^30 + 2^14 < 2^31 for int16.
  static_assert(2 * value_bits + 1 <= std::numeric_limits<wide_type>::digits,
                "wide type must hold a product of two storage values with headroom");

  /// Zero.
  constexpr Q() = default;

  /// Nearest Q to x, ties away from zero. NaN -> 0; values beyond the rails
  /// (including +-inf) saturate to max() / min(). Exact for every x that is a
  /// multiple of 2^-FracBits inside the range.
  template <typename F, std::enable_if_t<std::is_floating_point_v<F>, int> = 0>
  explicit constexpr Q(F x) : raw_(from_floating(x)) {}

  /// n as a Q (exact), saturating to max() / min() when n is outside
  /// [-2^(int_bits-1), 2^(int_bits-1) - 1] (for Q1_31 only -1 and 0 fit;
  /// Q1_31(1) is max() = 1 - 2^-31). bool is rejected.
  template <typename I,
            std::enable_if_t<std::is_integral_v<I> && !std::is_same_v<I, bool>, int> = 0>
  explicit constexpr Q(I n) : raw_(from_integer(n)) {}

  /// The Q whose raw value is r (no scaling, no check: every r is valid).
  static constexpr Q from_raw(Storage r) {
    Q q;
    q.raw_ = r;
    return q;
  }

  /// The raw value r, meaning r * 2^-FracBits.
  constexpr Storage raw() const { return raw_; }

  static constexpr Q max() { return from_raw(std::numeric_limits<Storage>::max()); }
  static constexpr Q min() { return from_raw(std::numeric_limits<Storage>::min()); }
  /// The smallest positive value, 2^-FracBits (one LSB).
  static constexpr Q lsb() { return from_raw(Storage(1)); }

  /// r * 2^-FracBits. Exact for double (every raw value fits the 53-bit
  /// mantissa); for float, rounded to nearest when |r| > 2^24.
  explicit constexpr operator double() const {
    return static_cast<double>(raw_) * inv_scale<double>();
  }
  explicit constexpr operator float() const {
    return static_cast<float>(raw_) * inv_scale<float>();
  }

  /// The nearest integer, ties away from zero (Q16_16 2.5 -> 3, -2.5 -> -3).
  /// Always fits: |result| <= 2^(int_bits-1).
  constexpr std::int32_t to_int() const {
    return static_cast<std::int32_t>(detail::shift_right_half_away<wide_type>(raw_, FracBits));
  }

  /// Saturating sum and difference (exact unless a rail is hit).
  friend constexpr Q operator+(Q a, Q b) {
    return from_raw(detail::saturate<Storage>(wide_type(a.raw_) + wide_type(b.raw_)));
  }
  friend constexpr Q operator-(Q a, Q b) {
    return from_raw(detail::saturate<Storage>(wide_type(a.raw_) - wide_type(b.raw_)));
  }
  /// Saturating negation: -min() is max() (one LSB off, never a wrap).
  friend constexpr Q operator-(Q a) {
    return from_raw(detail::saturate<Storage>(-wide_type(a.raw_)));
  }

  /// Product in the same format: the exact wide product, rounded to nearest
  /// (ties away from zero) to FracBits, then saturated. The only input pair
  /// that saturates in Q1_31 / Q1_15 is min() * min() (= +1) -> max().
  friend constexpr Q operator*(Q a, Q b) {
    const wide_type p = static_cast<wide_type>(wide_type(a.raw_) * wide_type(b.raw_));
    return from_raw(
        detail::saturate<Storage>(detail::shift_right_half_away<wide_type>(p, FracBits)));
  }

  constexpr Q& operator+=(Q b) { return *this = *this + b; }
  constexpr Q& operator-=(Q b) { return *this = *this - b; }
  constexpr Q& operator*=(Q b) { return *this = *this * b; }

  friend constexpr bool operator==(Q a, Q b) { return a.raw_ == b.raw_; }
  friend constexpr bool operator!=(Q a, Q b) { return a.raw_ != b.raw_; }
  friend constexpr bool operator<(Q a, Q b) { return a.raw_ < b.raw_; }
  friend constexpr bool operator<=(Q a, Q b) { return a.raw_ <= b.raw_; }
  friend constexpr bool operator>(Q a, Q b) { return a.raw_ > b.raw_; }
  friend constexpr bool operator>=(Q a, Q b) { return a.raw_ >= b.raw_; }

 private:
  // 2^-FracBits, exact in float and double (FracBits <= 31).
  template <typename F>
  static constexpr F inv_scale() {
    return F(1) / static_cast<F>(wide_type(1) << FracBits);
  }

  template <typename F>
  static constexpr Storage from_floating(F x) {
    if (!(x == x)) return Storage(0);  // NaN
    // 2^FracBits and 2^value_bits are powers of two: exact in F, so v is
    // x scaled exactly (or +-inf on overflow, which the rails catch).
    const F v = x * static_cast<F>(wide_type(1) << FracBits);
    const F rail = static_cast<F>(wide_type(1) << value_bits);
    // v >= rail - 1/2 rounds to >= rail: saturate. (When F cannot hold
    // rail - 1/2, every F below rail is an integer and the test is still
    // right.) v <= -rail rounds to <= -rail = min(): saturate too.
    if (v >= rail - F(0.5)) return std::numeric_limits<Storage>::max();
    if (v <= -rail) return std::numeric_limits<Storage>::min();
    // |v| < 2^31 here, so truncation toward zero is defined, and v - t is
    // exact (t = trunc(v) shares v's exponent range), so ties are detected
    // exactly; no "v + 0.5" rounding error.
    wide_type t = static_cast<wide_type>(v);
    const F frac = v - static_cast<F>(t);
    if (frac >= F(0.5)) ++t;
    if (frac <= F(-0.5)) --t;
    return detail::saturate<Storage>(t);
  }

  template <typename I>
  static constexpr Storage from_integer(I n) {
    constexpr wide_type hi = (wide_type(1) << (value_bits - FracBits)) - 1;
    constexpr wide_type lo = -(wide_type(1) << (value_bits - FracBits));
    if constexpr (std::is_signed_v<I>) {
      if (static_cast<std::intmax_t>(n) > static_cast<std::intmax_t>(hi)) {
        return std::numeric_limits<Storage>::max();
      }
      if (static_cast<std::intmax_t>(n) < static_cast<std::intmax_t>(lo)) {
        return std::numeric_limits<Storage>::min();
      }
    } else {
      if (static_cast<std::uintmax_t>(n) > static_cast<std::uintmax_t>(hi)) {
        return std::numeric_limits<Storage>::max();
      }
    }
    // In range: n * 2^FracBits is exact and fits (a multiplication, not a
    // shift, because n may be negative).
    return static_cast<Storage>(static_cast<wide_type>(n) * (wide_type(1) << FracBits));
  }

  Storage raw_ = 0;
};

using Q1_15 = Q<std::int16_t, 15>;   ///< [-1, 1 - 2^-15]
using Q2_14 = Q<std::int16_t, 14>;   ///< [-2, 2 - 2^-14]
using Q1_31 = Q<std::int32_t, 31>;   ///< [-1, 1 - 2^-31]: sin, cos, unit quaternions
using Q2_30 = Q<std::int32_t, 30>;   ///< [-2, 2 - 2^-30]: values that can reach +-1 exactly
using Q4_28 = Q<std::int32_t, 28>;   ///< [-8, 8 - 2^-28]: small angles in rad, sums of products
using Q16_16 = Q<std::int32_t, 16>;  ///< [-32768, 32768 - 2^-16]

template <typename T>
inline constexpr bool is_q_v = false;
template <typename S, int F>
inline constexpr bool is_q_v<Q<S, F>> = true;

/// a * b in the format R: the exact product (FA + FB fraction bits), rounded
/// to nearest (ties away from zero) to R's fraction bits and saturated to R.
/// R must not have more fraction bits than the product (that would need a
/// left shift; convert afterwards with q_cast if ever needed).
/// Example: mul<Q1_31>(Q1_31 a, Q2_30 b) is a*b with 61 -> 31 fraction bits.
template <typename R, typename SA, int FA, typename SB, int FB>
constexpr R mul(Q<SA, FA> a, Q<SB, FB> b) {
  static_assert(is_q_v<R>, "mul<R>: R is a Q format");
  static_assert(FA + FB >= R::frac_bits, "mul<R>: R has more fraction bits than the product");
  using W = detail::QProductWide<SA, SB>;
  const W p = static_cast<W>(W(a.raw()) * W(b.raw()));
  return R::from_raw(detail::saturate<typename R::storage_type>(
      detail::shift_right_half_away<W>(p, FA + FB - R::frac_bits)));
}

/// x converted to the format R: rounded to nearest (ties away from zero) when
/// R has fewer fraction bits, exact when it has more; saturated to R's range
/// in both cases (e.g. q_cast<Q1_31>(Q2_30 1.5) is Q1_31::max()).
template <typename R, typename S, int F>
constexpr R q_cast(Q<S, F> x) {
  static_assert(is_q_v<R>, "q_cast<R>: R is a Q format");
  using W = detail::QProductWide<S, typename R::storage_type>;
  constexpr int shift = F - R::frac_bits;
  if constexpr (shift >= 0) {
    return R::from_raw(detail::saturate<typename R::storage_type>(
        detail::shift_right_half_away<W>(W(x.raw()), shift)));
  } else {
    // |raw| <= 2^31 and -shift <= 31: the product fits int64 (and int32 for
    // 16-bit to 16-bit, where |raw| <= 2^15 and -shift <= 15).
    return R::from_raw(
        detail::saturate<typename R::storage_type>(static_cast<W>(W(x.raw()) * (W(1) << -shift))));
  }
}

/// |x|, saturating: abs(min()) is max().
template <typename S, int F>
constexpr Q<S, F> abs(Q<S, F> x) {
  return x.raw() < 0 ? -x : x;
}

}  // namespace sora
