// SPDX-License-Identifier: MIT
#include "sora_verify/options.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <utility>

namespace sora::verify {
namespace {

// Parses one decimal floating-point number that fills the whole text (no
// leading blanks, no trailing characters). Infinity and NaN parse here and
// are rejected by the callers, which can then name them.
bool parse_double(const std::string& text, double& out) {
  if (text.empty()) return false;
  const char first = text.front();
  if (first == ' ' || first == '\t' || first == '\n') return false;
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size()) return false;
  out = value;
  return true;
}

std::string quoted(const std::string& s) {
  return "'" + s + "'";
}

bool parse_phi(const std::string& text, Vec3d& out, std::string& error) {
  std::vector<std::string> parts;
  std::string current;
  for (const char c : text) {
    if (c == ',') {
      parts.push_back(current);
      current.clear();
    } else {
      current.push_back(c);
    }
  }
  parts.push_back(current);
  if (parts.size() != 3) {
    error = "--phi: expected 3 comma-separated components X,Y,Z (rad), got " +
            std::to_string(parts.size()) + " in " + quoted(text);
    return false;
  }
  static const char* const names[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k) {
    const std::string& part = parts[static_cast<std::size_t>(k)];
    double value = 0.0;
    if (!parse_double(part, value)) {
      error = std::string("--phi: component ") + names[k] + " " + quoted(part) + " is not a number";
      return false;
    }
    if (!std::isfinite(value)) {
      error = std::string("--phi: component ") + names[k] + " " + quoted(part) + " is not finite";
      return false;
    }
    if (std::fabs(value) > max_cli_phi_rad) {
      error = std::string("--phi: component ") + names[k] + " " + quoted(part) +
              " is out of range (|phi| <= 1000 rad)";
      return false;
    }
    out[k] = value;
  }
  return true;
}

bool parse_n(const std::string& text, std::uint64_t& out, std::string& error) {
  double value = 0.0;
  if (!parse_double(text, value)) {
    error = "--n: " + quoted(text) + " is not a number";
    return false;
  }
  if (!std::isfinite(value)) {
    error = "--n: " + quoted(text) + " is not finite";
    return false;
  }
  if (value != std::floor(value)) {
    error = "--n: " + quoted(text) + " is not an integer";
    return false;
  }
  if (value < 1.0) {
    error = "--n: " + quoted(text) + " is below 1 (n is a number of rounds)";
    return false;
  }
  if (value > static_cast<double>(max_cli_n)) {
    error = "--n: " + quoted(text) + " is above the limit 1000000000";
    return false;
  }
  out = static_cast<std::uint64_t>(value);  // exact: an integer below 2^53
  return true;
}

}  // namespace

ParseResult parse_arguments(const std::vector<std::string>& args) {
  ParseResult result;
  const auto fail = [&result](std::string message) {
    result.outcome = ParseOutcome::usage_error;
    result.error = std::move(message);
    return result;
  };
  bool seen_phi = false;
  bool seen_n = false;
  bool seen_table = false;
  bool seen_no_table = false;
  bool seen_literal = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    std::string flag = args[i];
    std::string value;
    bool has_inline_value = false;
    const std::size_t eq = flag.find('=');
    if (flag.rfind("--", 0) == 0 && eq != std::string::npos) {
      value = flag.substr(eq + 1);
      flag.resize(eq);
      has_inline_value = true;
    }
    const bool takes_value = flag == "--phi" || flag == "--n";
    if (!takes_value && has_inline_value) {
      return fail(flag + ": takes no value (got " + quoted(args[i]) + ")");
    }
    if (takes_value && !has_inline_value) {
      // A following option is not a value (no number starts with "--").
      if (i + 1 >= args.size() || args[i + 1].rfind("--", 0) == 0) {
        return fail(flag + ": missing value");
      }
      value = args[++i];
    }
    if (flag == "--help" || flag == "-h") {
      result.outcome = ParseOutcome::help;
      return result;
    }
    if (flag == "--phi") {
      if (seen_phi) return fail("--phi: given more than once");
      seen_phi = true;
      std::string error;
      if (!parse_phi(value, result.options.phi_rad, error)) return fail(error);
    } else if (flag == "--n") {
      if (seen_n) return fail("--n: given more than once");
      seen_n = true;
      std::string error;
      if (!parse_n(value, result.options.n, error)) return fail(error);
    } else if (flag == "--table") {
      seen_table = true;
    } else if (flag == "--no-table") {
      seen_no_table = true;
    } else if (flag == "--literal-body-table") {
      seen_literal = true;
    } else if (!flag.empty() && flag.front() == '-') {
      return fail("unknown option " + quoted(flag) + " (see --help)");
    } else {
      return fail("unexpected argument " + quoted(flag) + " (see --help)");
    }
  }
  if (seen_no_table && (seen_table || seen_literal)) {
    return fail(std::string("--no-table conflicts with ") +
                (seen_table ? "--table" : "--literal-body-table"));
  }
  result.options.literal_body_table = seen_literal;
  if (seen_table || seen_literal) {
    result.options.table = true;
  } else if (seen_no_table) {
    result.options.table = false;
  } else {
    result.options.table = !seen_phi && !seen_n;
  }
  return result;
}

std::string usage_text() {
  return "usage: sora-verify [--phi X,Y,Z] [--n N] [--table | --no-table]\n"
         "                   [--literal-body-table] [--help]\n"
         "\n"
         "Checks the SORA paper's claim (Tomazic & Stancin 2011): three simultaneous\n"
         "rotations phi_x, phi_y, phi_z equal one rotation by |Phi| about Phi, R_SORA\n"
         "(eq. (3)-(4)). Prints R_SORA and its approximations by n rounds of small\n"
         "rotations, R_xyz(n) and R_yzx(n) about reference axes (eq. (19)-(21)) and\n"
         "R'_xyz(n) about body axes (eq. (22)-(23)), with max_ij |R(n) - R_SORA|_ij.\n"
         "\n"
         "  --phi X,Y,Z   rotation vector in rad, |component| <= 1000\n"
         "                (default 0.75,0.90,0.60, the paper's eq. (24) example)\n"
         "  --n N         rounds, 1 <= N <= 1000000000; 1e7 is accepted\n"
         "                (default 10000000); cost O(N): the default takes ~2.5 s\n"
         "  --table       also print the convergence table: n = 1e1..1e7 for all 6\n"
         "                orders about reference and body axes, n * error, the fitted\n"
         "                log-log slope, the BCH-predicted limit of n * error, and the\n"
         "                smallest n matching R_SORA to 6 decimals (max |diff| <\n"
         "                0.5e-6; found by bisection on powers M^n of the one-round\n"
         "                matrix, while the table's errors use the literal n-round\n"
         "                recursion). Default: on when neither --phi nor --n is given.\n"
         "  --no-table    do not print the table\n"
         "  --literal-body-table\n"
         "                table body rows with the literal axis-column Rodrigues step\n"
         "                (as R'_xyz(n) above) instead of the equal post-multiplied\n"
         "                step R <- R R_k; several times slower. Implies --table.\n"
         "  -h, --help    print this help\n"
         "\n"
         "Exit status: 0 success (or --help), 2 bad command line (message on stderr).\n"
         "See docs/sora_verify.md.\n";
}

}  // namespace sora::verify
