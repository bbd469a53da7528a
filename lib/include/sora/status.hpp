// SPDX-License-Identifier: MIT
// sora — status codes shared by the core, the port layer and the simulator.
//
// One small enum: every operation that can fail returns it, and the enum
// itself is [[nodiscard]] so an ignored status is a compile-time warning (an
// error under -Werror). The codes are a subset of the canonical status codes
// of gRPC / absl::StatusCode / Pigweed's pw_status, with the same numbers and
// meanings, so a log line or a C caller (sora.h, sora_port.h export them)
// reads them as everyone else in the field does. Codes sora never returns are
// not declared.
#pragma once

#include "sora/detail/require_cxx17.hpp"  // first: a clear error below C++17

#include <cstdint>

namespace sora {

enum class [[nodiscard]] Status : std::uint8_t{
    ok = 0,
    invalid_argument = 3,     ///< NaN/Inf input, dt <= 0, a malformed value.
    deadline_exceeded = 4,    ///< Timed out (reset never finished, no data-ready).
    failed_precondition = 9,  ///< Wrong device identity, not configured, etc.
    out_of_range = 11,        ///< Finite input whose result would not fit the type.
    unavailable = 14,         ///< Bus error or NACK: the device did not answer.
    data_loss = 15,           ///< Samples were lost (FIFO overflow, clipped input).
};

/// Largest numeric value of a Status (for tables indexed by status).
inline constexpr int max_status_value = 15;

/// Returns the status of `expr` from the enclosing function unless it is ok.
/// For the chains of bus and configuration steps where any failure ends the
/// operation with that failure; the expression is evaluated exactly once.
#define SORA_TRY(expr)                                                   \
  do {                                                                   \
    const ::sora::Status sora_try_status_ = (expr);                      \
    if (sora_try_status_ != ::sora::Status::ok) return sora_try_status_; \
  } while (false)

/// Short, stable, lower-case name of a status, for logs and test messages.
constexpr const char* to_string(Status s) {
  switch (s) {
    case Status::ok:
      return "ok";
    case Status::invalid_argument:
      return "invalid_argument";
    case Status::out_of_range:
      return "out_of_range";
    case Status::unavailable:
      return "unavailable";
    case Status::deadline_exceeded:
      return "deadline_exceeded";
    case Status::data_loss:
      return "data_loss";
    case Status::failed_precondition:
      return "failed_precondition";
  }
  return "unknown";
}

}  // namespace sora
