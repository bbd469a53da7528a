// SPDX-License-Identifier: MIT
// sora-verify — the SORA paper's numerical check of its central claim.
//
// Claim (Tomazic & Stancin, "Simultaneous orthogonal rotation angle",
// Elektrotehniski vestnik 78(1-2), 2011): three simultaneous rotations about
// the x, y and z axes by phi_x, phi_y, phi_z are one rotation by |Phi| about
// Phi = (phi_x, phi_y, phi_z), R_SORA (its eq. (3)-(4)).
//
// Check (its eq. (19)-(23)): approximate the simultaneous rotations by n
// rounds of three small rotations, phi_a/n, phi_b/n, phi_c/n, about the axes
// a, b, c of one of the six orders, and watch the product approach R_SORA.
//   reference axes, eq. (19)-(21): each small rotation is about a fixed
//     reference axis, so it pre-multiplies:  R <- R_a(phi_a/n) R.
//   body axes, eq. (22)-(23): each small rotation is about the body's current
//     axis (the current column of R), so it is built with Rodrigues' formula
//     about that column and pre-multiplied: R <- Rod(R e_a, phi_a/n) R.
// Everything is double precision and uses the core's types and math; nothing
// here prints (see sora_verify/report.hpp).
#pragma once

#include <cstdint>
#include <vector>

#include "sora/euler.hpp"
#include "sora/mat3.hpp"
#include "sora/vec3.hpp"

namespace sora::verify {

using Mat3d = Mat3<double>;
using Vec3d = Vec3<double>;

/// The paper's worked example (its Section 4): Phi in rad.
inline constexpr Vec3d paper_phi_rad{0.75, 0.90, 0.60};

/// R_SORA for paper_phi_rad as the paper prints it, eq. (24), 6 decimals.
/// The exact value of element [2][2] is 0.4072793..., so the paper's last
/// digit there is one unit of the 6th decimal high (0.407279 rounds down).
inline constexpr double paper_eq24[3][3] = {
    {0.494730, -0.149651, 0.856065},
    {0.732655, 0.601614, -0.318240},
    {-0.467395, 0.784643, 0.407280},
};

/// The paper's match criterion: two matrices agree "to the 6th decimal" when
/// their largest element-wise difference is below half a unit of it.
inline constexpr double six_decimal_tolerance = 0.5e-6;

/// The paper's n for its example run.
inline constexpr std::uint64_t paper_n = 10'000'000;

/// The six orders with one small rotation about each axis per round (the
/// Tait-Bryan orders; an order names the axes in the order applied).
enum class Order : std::uint8_t { xyz, xzy, yxz, yzx, zxy, zyx };

inline constexpr Order all_orders[6] = {Order::xyz, Order::xzy, Order::yxz,
                                        Order::yzx, Order::zxy, Order::zyx};

/// The core's name for the same axis sequence (for axis_indices, to_string).
constexpr EulerAxes euler_axes(Order order) {
  switch (order) {
    case Order::xyz:
      return EulerAxes::xyz;
    case Order::xzy:
      return EulerAxes::xzy;
    case Order::yxz:
      return EulerAxes::yxz;
    case Order::yzx:
      return EulerAxes::yzx;
    case Order::zxy:
      return EulerAxes::zxy;
    case Order::zyx:
      return EulerAxes::zyx;
  }
  return EulerAxes::xyz;
}

/// One approximating sequence: an order and the kind of axes it turns about
/// (EulerFrame::reference: fixed axes, the paper's R_abc(n);
///  EulerFrame::body: the body's moving axes, the paper's R'_abc(n)).
struct Sequence {
  Order order;
  EulerFrame frame;
};

/// The twelve sequences, reference ones first, each in all_orders order.
std::vector<Sequence> all_sequences();

/// R_SORA, eq. (3)-(4): the rotation by |phi| about phi/|phi|.
Mat3d sora_matrix(const Vec3d& phi_rad);

/// One round from the identity: the three small rotations phi_k/n of the
/// sequence, applied exactly as the literal recursion applies them.
/// Precondition: n >= 1 (n = 0 gives the identity).
Mat3d sequence_round(const Vec3d& phi_rad, Sequence seq, std::uint64_t n);

/// How a body-axis recursion applies each small rotation about the body's
/// current axis k (reference-axis sequences ignore it).
enum class BodyStep : std::uint8_t {
  /// The paper's form, literally: the axis is column k of the running R, the
  /// small rotation about it is built with Rodrigues' formula (the core's
  /// matrix_from_rotation_vector) and pre-multiplies R.
  axis_rodrigues,
  /// The equivalent shortcut R <- R R_k(phi_k/n): a rotation about R e_k is
  /// R R_k R^T, so pre-multiplying by it is post-multiplying by R_k. One
  /// matrix product per step instead of Rodrigues + product (about 7x faster).
  post_multiplied,
};

/// The literal n-round recursion of eq. (19)-(23): 3n small rotations, each
/// applied to the running matrix in turn. O(n). n = 0 gives the identity.
Mat3d sequence_literal(const Vec3d& phi_rad, Sequence seq, std::uint64_t n,
                       BodyStep body_step = BodyStep::axis_rodrigues);

/// matrix_power(sequence_round(phi_rad, seq, n), n): the same product by
/// exponentiation by squaring, O(log n). Equal to sequence_literal up to rounding because
/// every round, for either kind of axes, multiplies the running matrix by the
/// same round matrix (for body axes on the right, see docs/sora_verify.md).
Mat3d sequence_by_powers(const Vec3d& phi_rad, Sequence seq, std::uint64_t n);

/// m^n by repeated squaring; m^0 is the identity.
Mat3d matrix_power(const Mat3d& m, std::uint64_t n);

/// First-order Baker-Campbell-Hausdorff drift d of a sequence: its n-round
/// product is exactly a rotation, exp([Phi + d/n + O(1/n^2)]x), with
///   d = 1/2 sum_{i<j} p_i x p_j,
/// p_1, p_2, p_3 the full rotation vectors phi_k e_k of the three axes in the
/// order their matrices appear in the round's product (left to right).
Vec3d bch_drift(const Vec3d& phi_rad, Sequence seq);

/// The error the BCH leading term predicts for n rounds:
/// max_ij |R_SORA(Phi + d/n) - R_SORA(Phi)|_ij. Independent of the recursion.
double bch_predicted_error(const Vec3d& phi_rad, Sequence seq, std::uint64_t n);

/// lim n * error(n) as n -> infinity from the BCH term: the largest element of
/// the derivative of R_SORA along d (central difference, relative accuracy
/// about 1e-9). 0 when d = 0 (e.g. rotation about one axis only).
double bch_error_constant(const Vec3d& phi_rad, Sequence seq);

/// Result of a search for the smallest n meeting a tolerance.
struct SmallestN {
  bool found = false;   ///< false: not reached for n <= max_searched_n
  std::uint64_t n = 0;  ///< smallest n with error(n) < tolerance (if found)
};

/// Largest n smallest_matching_n examines (2^40, about 1.1e12).
inline constexpr std::uint64_t max_searched_n = std::uint64_t{1} << 40;

/// The smallest n whose product matches R_SORA to the tolerance
/// (max_abs_difference < tolerance), computed with sequence_by_powers: n is
/// doubled until the error drops below the tolerance, then bisected between
/// the last two candidates. Assumes the error decreases with n near the
/// threshold, which the 1/n law gives; the result n satisfies
/// error(n) < tolerance <= error(n - 1).
SmallestN smallest_matching_n(const Vec3d& phi_rad, Sequence seq, double tolerance);

/// One approximating product compared with R_SORA.
struct Comparison {
  Sequence seq{};
  Mat3d product{};
  double max_difference = 0.0;  ///< max_abs_difference(product, R_SORA)
};

/// The paper's example computation (its eq. (24) and the check after it).
struct ExampleRun {
  Vec3d phi_rad{};
  std::uint64_t n = 0;
  Mat3d r_sora{};
  /// max_abs_difference(r_sora, paper_eq24); meaningful when phi is the
  /// paper's (is_paper_phi).
  bool is_paper_phi = false;
  double eq24_difference = 0.0;
  /// R_xyz(n) and R_yzx(n) about reference axes, R'_xyz(n) about body axes
  /// (BodyStep::axis_rodrigues), all by the literal recursion.
  std::vector<Comparison> products;
};

/// The paper's eq. (24) as a matrix.
Mat3d paper_eq24_matrix();

/// Computes the example for any phi and n (O(n): about 3n small rotations
/// per product).
ExampleRun example_run(const Vec3d& phi_rad, std::uint64_t n);

/// One sequence's convergence data.
struct ConvergenceRow {
  Sequence seq{};
  std::vector<double> error;  ///< max_abs_difference at each table n
  /// Least-squares slope of log10(error) vs log10(n) over the table n with a
  /// positive error; slope_defined is false if fewer than two have one.
  bool slope_defined = false;
  double fitted_slope = 0.0;
  double bch_constant = 0.0;  ///< bch_error_constant
  /// Smallest n with bch_constant / n < six_decimal_tolerance: the BCH
  /// term's independent estimate of six_decimals.n.
  std::uint64_t bch_six_decimals_n = 0;
  SmallestN six_decimals{};  ///< smallest n with error < six_decimal_tolerance
};

struct ConvergenceTable {
  Vec3d phi_rad{};
  BodyStep body_step = BodyStep::axis_rodrigues;  ///< how the body rows were computed
  std::vector<std::uint64_t> n_values;            ///< 10^1 .. 10^max_exponent
  std::vector<ConvergenceRow> rows;               ///< one per all_sequences() entry
};

/// The table for n = 10^1 .. 10^max_exponent: errors from sequence_literal
/// (body rows with the given BodyStep), the 6-decimal n from
/// smallest_matching_n. max_exponent is clamped to [1, 9].
ConvergenceTable convergence_table(const Vec3d& phi_rad, int max_exponent, BodyStep body_step);

}  // namespace sora::verify
