// SPDX-License-Identifier: MIT
// sora-verify — text formatting of the results. Host-only: the computations
// in sequences.hpp never print; main.cpp writes these strings to stdout.
#pragma once

#include <string>

#include "sora_verify/sequences.hpp"

namespace sora::verify {

/// "R_xyz(n)" for reference axes, "R'_xyz(n)" for body axes (paper notation).
std::string sequence_name(Sequence seq);

/// A titled matrix, one row per line, 9 decimals.
std::string format_matrix(const std::string& title, const Mat3d& m);

/// R_SORA, the eq. (24) check (paper's phi only) and the three products.
std::string format_example(const ExampleRun& run);

/// The convergence table: errors, fitted slope, smallest 6-decimal n, and
/// n * error against the BCH-predicted limit.
std::string format_table(const ConvergenceTable& table);

}  // namespace sora::verify
