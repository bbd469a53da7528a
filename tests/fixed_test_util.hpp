// SPDX-License-Identifier: MIT
// Test helpers for the fixed-point core: failure messages that show raw
// values in two's-complement hex of their storage width and in decimal.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <string>

namespace sora_test {

/// "0x80000000 (-2147483648)": v as a `bits`-wide two's-complement hex
/// number, then in decimal.
inline std::string raw_str(std::int64_t v, int bits = 32) {
  const std::uint64_t mask = bits >= 64 ? ~std::uint64_t{0} : ((std::uint64_t{1} << bits) - 1);
  char buf[64];
  std::snprintf(buf, sizeof buf, "0x%0*llX (%lld)", bits / 4,
                static_cast<unsigned long long>(static_cast<std::uint64_t>(v) & mask),
                static_cast<long long>(v));
  return buf;
}

/// An unsigned value (binary angle) in hex and decimal.
inline std::string uraw_str(std::uint64_t v, int bits = 32) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "0x%0*llX (%llu)", bits / 4, static_cast<unsigned long long>(v),
                static_cast<unsigned long long>(v));
  return buf;
}

/// The raw value of a Q in its storage width.
template <typename QT>
std::string show(QT q) {
  return raw_str(q.raw(), QT::value_bits + 1);
}

/// Predicate-format for EXPECT_Q_RAW: q.raw() == want, printing both in hex.
template <typename QT>
::testing::AssertionResult RawEq(const char* got_expr, const char* want_expr, QT got,
                                 std::int64_t want) {
  if (static_cast<std::int64_t>(got.raw()) == want) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << got_expr << " has raw " << show(got) << ", want "
                                       << want_expr << " = " << raw_str(want, QT::value_bits + 1);
}

}  // namespace sora_test

/// EXPECT that the Q value `q` has raw value `raw` (hex + decimal on failure).
#define EXPECT_Q_RAW(q, raw) EXPECT_PRED_FORMAT2(::sora_test::RawEq, q, raw)
