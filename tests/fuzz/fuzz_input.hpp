// SPDX-License-Identifier: MIT
// What the fuzz targets share: the fuzzer's bytes read as typed values, and a
// check that stops the run (libFuzzer reports the input as a crash) with a
// message saying which property failed.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace sora::fuzz {

/// The fuzzer's input as a stream of values. Past the end every read gives
/// zero bytes and exhausted() turns true, so a target's loop ends there.
class FuzzInput {
 public:
  FuzzInput(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}

  bool exhausted() const { return pos_ >= size_; }
  std::size_t remaining() const { return pos_ < size_ ? size_ - pos_ : 0; }

  /// The next sizeof(T) bytes as the bit pattern of a T (any bits: NaN, Inf,
  /// subnormals and every integer are all reachable).
  template <typename T>
  T take() {
    unsigned char bytes[sizeof(T)] = {};
    for (unsigned char& b : bytes) b = pos_ < size_ ? data_[pos_++] : 0u;
    T value;
    std::memcpy(&value, bytes, sizeof(T));
    return value;
  }
  std::uint8_t byte() { return take<std::uint8_t>(); }
  bool flag() { return (byte() & 1u) != 0; }

  /// Up to n bytes into out; returns how many were copied.
  std::size_t bytes(std::uint8_t* out, std::size_t n) {
    std::size_t k = 0;
    for (; k < n && pos_ < size_; ++k) out[k] = data_[pos_++];
    for (std::size_t i = k; i < n; ++i) out[i] = 0;
    return k;
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

/// Reports a broken property and aborts: libFuzzer saves the input as a
/// crash, and a regression run fails on it.
[[noreturn]] inline void fail(const char* file, int line, const char* what) {
  std::fprintf(stderr, "%s:%d: fuzz property failed: %s\n", file, line, what);
  std::fflush(stderr);
  std::abort();
}

}  // namespace sora::fuzz

#define SORA_FUZZ_CHECK(cond)                                   \
  do {                                                          \
    if (!(cond)) ::sora::fuzz::fail(__FILE__, __LINE__, #cond); \
  } while (false)
