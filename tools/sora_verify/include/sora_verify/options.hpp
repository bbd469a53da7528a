// SPDX-License-Identifier: MIT
// sora-verify — command-line options. Parsing is pure (strings in, a result
// out) so every bad-argument case is testable without running the tool.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sora_verify/sequences.hpp"

namespace sora::verify {

/// Process exit codes (documented in --help).
inline constexpr int exit_ok = 0;     ///< ran (or printed --help)
inline constexpr int exit_usage = 2;  ///< bad command line; message on stderr

/// Largest accepted --n: the literal recursion costs O(n), roughly 0.1-0.2 us
/// per round, so 10^9 is minutes already.
inline constexpr std::uint64_t max_cli_n = 1'000'000'000;

/// Largest accepted |phi_k| in rad. Far beyond any per-sample gyro angle, and
/// well inside the range where the core's sincos is accurate (|x| <= 2^19 pi/2
/// for double) and |Phi|^2 cannot overflow.
inline constexpr double max_cli_phi_rad = 1000.0;

struct Options {
  Vec3d phi_rad = paper_phi_rad;
  std::uint64_t n = paper_n;
  /// Print the convergence table. Default: on for the paper's example (no
  /// --phi and no --n given), off otherwise; --table / --no-table override.
  bool table = true;
  /// Table body rows with the literal axis-column Rodrigues step instead of
  /// the (equal, faster) post-multiplied one.
  bool literal_body_table = false;
};

enum class ParseOutcome : std::uint8_t {
  run,          ///< options are valid: run the tool
  help,         ///< --help was given: print usage_text(), exit_ok
  usage_error,  ///< error holds a one-line message: print it, exit_usage
};

struct ParseResult {
  ParseOutcome outcome = ParseOutcome::run;
  Options options{};
  std::string error;  ///< set for usage_error only, e.g. "--n: expected ..."
};

/// Parses the arguments after the program name. Accepts "--flag value" and
/// "--flag=value". Never throws, never aborts.
ParseResult parse_arguments(const std::vector<std::string>& args);

/// The --help text (ends with a newline).
std::string usage_text();

}  // namespace sora::verify
