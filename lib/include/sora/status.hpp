// SPDX-License-Identifier: MIT
// sora — status codes shared by the core, the port layer and the simulator.
//
// One small enum with canonical meanings (after Pigweed's pw_status): every
// operation that can fail returns it, and the enum itself is [[nodiscard]] so
// an ignored status is a compile-time warning (an error under -Werror).
#pragma once

#include "sora/detail/require_cxx17.hpp"  // first: a clear error below C++17

#include <cstdint>

namespace sora {

enum class [[nodiscard]] Status : std::uint8_t {
  ok = 0,
  invalid_argument,     ///< NaN/Inf input, dt <= 0, a malformed value.
  out_of_range,         ///< Finite input whose result would not fit the type.
  unavailable,          ///< Bus error or NACK: the device did not answer.
  deadline_exceeded,    ///< Timed out (reset never finished, no data-ready).
  data_loss,            ///< Samples were lost (FIFO overflow, clipped input).
  failed_precondition,  ///< Wrong device identity, not configured, etc.
};

/// Short, stable, lower-case name of a status, for logs and test messages.
constexpr const char* to_string(Status s) {
  switch (s) {
    case Status::ok: return "ok";
    case Status::invalid_argument: return "invalid_argument";
    case Status::out_of_range: return "out_of_range";
    case Status::unavailable: return "unavailable";
    case Status::deadline_exceeded: return "deadline_exceeded";
    case Status::data_loss: return "data_loss";
    case Status::failed_precondition: return "failed_precondition";
  }
  return "unknown";
}

}  // namespace sora
