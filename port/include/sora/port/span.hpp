// SPDX-License-Identifier: MIT
// sora::port — a minimal non-owning view of a contiguous array (C++17 has no
// std::span). Used for every byte buffer that crosses the bus seam.
#pragma once

#include "sora/detail/require_cxx17.hpp"

#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace sora::port {

/// A pointer and a length. Never owns, never allocates. Out-of-range
/// subspan()/first() requests are clamped to the view (no fatal path).
template <typename T>
class Span {
 public:
  using element_type = T;

  constexpr Span() = default;
  constexpr Span(T* data, std::size_t size)
      : data_(size == 0 ? nullptr : data), size_(data ? size : 0) {}
  template <std::size_t N>
  constexpr Span(T (&array)[N]) : data_(array), size_(N) {}  // NOLINT(google-explicit-constructor)
  /// Span<T> converts to Span<const T>.
  template <typename U,
            typename = std::enable_if_t<std::is_same_v<const U, T> && !std::is_same_v<U, T>>>
  constexpr Span(Span<U> other) : data_(other.data()), size_(other.size()) {}  // NOLINT

  constexpr T* data() const { return data_; }
  constexpr std::size_t size() const { return size_; }
  constexpr bool empty() const { return size_ == 0; }
  constexpr T& operator[](std::size_t i) const { return data_[i]; }
  constexpr T* begin() const { return data_; }
  constexpr T* end() const { return data_ + size_; }

  /// Elements [offset, offset + count), clamped to the view.
  constexpr Span subspan(std::size_t offset, std::size_t count = SIZE_MAX) const {
    if (offset >= size_) return {};
    const std::size_t left = size_ - offset;
    return {data_ + offset, count < left ? count : left};
  }
  constexpr Span first(std::size_t count) const { return subspan(0, count); }

 private:
  T* data_ = nullptr;
  std::size_t size_ = 0;
};

using ByteSpan = Span<std::uint8_t>;
using ConstByteSpan = Span<const std::uint8_t>;

}  // namespace sora::port
