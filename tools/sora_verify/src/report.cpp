// SPDX-License-Identifier: MIT
#include "sora_verify/report.hpp"

#include <cmath>
#include <cstdarg>
#include <cstdio>

namespace sora::verify {
namespace {

// printf into a std::string (every line here is far below the buffer size).
// The attribute lets -Wformat check each call's arguments against its format.
// NOLINTNEXTLINE(cert-dcl50-cpp): C varargs so -Wformat checks every call; forwards to vsnprintf
[[gnu::format(printf, 1, 2)]] std::string format(const char* fmt, ...) {
  char buffer[512];
  std::va_list args;
  va_start(args, fmt);
  const int length = std::vsnprintf(buffer, sizeof buffer, fmt, args);
  va_end(args);
  if (length < 0) return {};
  return std::string(buffer);
}

// "1e7" for powers of ten, the plain number otherwise.
std::string short_n(std::uint64_t n) {
  int exponent = 0;
  std::uint64_t rest = n;
  while (rest >= 10 && rest % 10 == 0) {
    rest /= 10;
    ++exponent;
  }
  if (rest == 1 && exponent > 0) return format("1e%d", exponent);
  return format("%llu", static_cast<unsigned long long>(n));
}

const char* body_step_description(BodyStep step) {
  return step == BodyStep::axis_rodrigues
             ? "Rodrigues about the current body axis (column of R), pre-multiplied"
             : "R <- R R_k(phi_k/n), post-multiplied (equal to the axis-column form)";
}

}  // namespace

std::string sequence_name(Sequence seq) {
  return std::string(seq.frame == EulerFrame::body ? "R'_" : "R_") +
         to_string(euler_axes(seq.order)) + "(n)";
}

std::string format_matrix(const std::string& title, const Mat3d& m) {
  std::string out = title + "\n";
  for (int i = 0; i < 3; ++i) {
    out += format("  %13.9f %13.9f %13.9f\n", m.m[i][0], m.m[i][1], m.m[i][2]);
  }
  return out;
}

std::string format_example(const ExampleRun& run) {
  const Vec3d& p = run.phi_rad;
  std::string out = format("Phi = (%.9g, %.9g, %.9g) rad, |Phi| = %.9f rad, n = %llu\n\n", p.x, p.y,
                           p.z, std::sqrt(dot(p, p)), static_cast<unsigned long long>(run.n));
  out += format_matrix("R_SORA, eq. (3)-(4): rotation by |Phi| about Phi/|Phi|", run.r_sora);
  if (run.is_paper_phi) {
    out += format(
        "  vs the paper's eq. (24) (6 decimals): max |diff| = %.2e (%s 1e-6);\n"
        "  its [2][2] = 0.407280 should read 0.407279 (exact 0.40727928...)\n",
        run.eq24_difference, run.eq24_difference < 1e-6 ? "<" : "NOT <");
  }
  for (const Comparison& c : run.products) {
    const char* kind = c.seq.frame == EulerFrame::body
                           ? "body axes, eq. (22)-(23), literal: Rodrigues about the current axis"
                           : "reference axes, eq. (19)-(21)";
    out += "\n";
    out += format_matrix(sequence_name(c.seq) + ", " + kind + ":", c.product);
    out += format("  max |%s - R_SORA| = %.3e  (%s to 6 decimals)\n", sequence_name(c.seq).c_str(),
                  c.max_difference,
                  c.max_difference < six_decimal_tolerance ? "matches" : "does NOT match");
  }
  return out;
}

std::string format_table(const ConvergenceTable& table) {
  std::string out;
  out += "Convergence: error(n) = max_ij |R(n) - R_SORA|_ij, literal n-round recursion\n";
  out += "  reference rows: fixed-axis small rotations, pre-multiplied\n";
  out += std::string("  body rows:      ") + body_step_description(table.body_step) + "\n";
  out += "  slope: least-squares slope of log10 error vs log10 n (1/n law: -1)\n";
  out += "  n(6dp): smallest n with error < 0.5e-6 (agreement to 6 decimals), found by\n";
  out += "          doubling + bisection on powers M^n of the one-round matrix M\n";
  out += "          (none: not reached for n <= 2^40, e.g. when rounding, ~n eps, is larger)\n\n";

  out += format("%-10s", "sequence");
  for (const std::uint64_t n : table.n_values) out += format(" %9s", ("n=" + short_n(n)).c_str());
  out += format(" %7s %9s\n", "slope", "n(6dp)");
  for (const ConvergenceRow& row : table.rows) {
    out += format("%-10s", sequence_name(row.seq).c_str());
    for (const double e : row.error) out += format(" %9.3e", e);
    if (row.slope_defined) {
      out += format(" %7.4f", row.fitted_slope);
    } else {
      out += format(" %7s", "n/a");
    }
    if (row.six_decimals.found) {
      out += format(" %9llu\n", static_cast<unsigned long long>(row.six_decimals.n));
    } else {
      out += format(" %9s\n", "none");
    }
  }

  out += "\nn * error(n): constant if error ~ C/n; BCH = C predicted by the leading\n";
  out += "Baker-Campbell-Hausdorff term, R(n) ~ R_SORA(Phi + d/n) (docs/sora_verify.md),\n";
  out += "and n(6dp) = the smallest n with C/n < 0.5e-6 (compare n(6dp) above)\n\n";
  out += format("%-10s", "sequence");
  for (const std::uint64_t n : table.n_values) out += format(" %9s", ("n=" + short_n(n)).c_str());
  out += format(" %9s %9s\n", "BCH C", "n(6dp)");
  for (const ConvergenceRow& row : table.rows) {
    out += format("%-10s", sequence_name(row.seq).c_str());
    for (std::size_t i = 0; i < row.error.size(); ++i) {
      out += format(" %9.6f", static_cast<double>(table.n_values[i]) * row.error[i]);
    }
    out += format(" %9.6f %9llu\n", row.bch_constant,
                  static_cast<unsigned long long>(row.bch_six_decimals_n));
  }
  return out;
}

}  // namespace sora::verify
