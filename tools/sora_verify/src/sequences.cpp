// SPDX-License-Identifier: MIT
#include "sora_verify/sequences.hpp"

#include <cmath>

#include "sora/rotation.hpp"

namespace sora::verify {
namespace {

struct AxisList {
  int axis[3];  // coordinate indices in the order applied
};

AxisList axes_of(Order order) {
  const EulerAxisIndices ix = axis_indices(euler_axes(order));
  return {{ix.first, ix.second, ix.third}};
}

Vec3d unit_axis(int axis) {
  Vec3d e{};
  e[axis] = 1.0;
  return e;
}

// The small rotation vector about coordinate axis `axis`: (phi_axis / n) e_axis.
Vec3d small_step(const Vec3d& phi_rad, int axis, double inv_n) {
  return (phi_rad[axis] * inv_n) * unit_axis(axis);
}

}  // namespace

std::vector<Sequence> all_sequences() {
  std::vector<Sequence> out;
  constexpr EulerFrame frames[2] = {EulerFrame::reference, EulerFrame::body};
  for (const EulerFrame frame : frames) {
    for (const Order order : all_orders) out.push_back({order, frame});
  }
  return out;
}

Mat3d sora_matrix(const Vec3d& phi_rad) {
  return matrix_from_rotation_vector(phi_rad);
}

Mat3d sequence_literal(const Vec3d& phi_rad, Sequence seq, std::uint64_t n, BodyStep body_step) {
  Mat3d r = Mat3d::identity();
  if (n == 0) return r;
  const AxisList ax = axes_of(seq.order);
  const double inv_n = 1.0 / static_cast<double>(n);
  Mat3d step[3];
  for (int k = 0; k < 3; ++k) {
    step[k] = matrix_from_rotation_vector(small_step(phi_rad, ax.axis[k], inv_n));
  }
  if (seq.frame == EulerFrame::reference) {
    // Eq. (19)-(21): rotations about fixed axes are the same matrices every
    // round; each new one multiplies from the left.
    for (std::uint64_t i = 0; i < n; ++i) {
      r = step[0] * r;
      r = step[1] * r;
      r = step[2] * r;
    }
    return r;
  }
  if (body_step == BodyStep::post_multiplied) {
    for (std::uint64_t i = 0; i < n; ++i) {
      r = r * step[0];
      r = r * step[1];
      r = r * step[2];
    }
    return r;
  }
  // Eq. (22)-(23): each small rotation is about the body's current axis,
  // which in the reference frame is column k of the current R; Rodrigues'
  // formula about that axis, then multiply from the left like any rotation
  // expressed in the reference frame.
  double angle_rad[3];
  for (int k = 0; k < 3; ++k) angle_rad[k] = phi_rad[ax.axis[k]] * inv_n;
  for (std::uint64_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) {
      const Vec3d body_axis = r.column(ax.axis[k]);
      r = matrix_from_rotation_vector(angle_rad[k] * body_axis) * r;
    }
  }
  return r;
}

Mat3d sequence_round(const Vec3d& phi_rad, Sequence seq, std::uint64_t n) {
  if (n == 0) return Mat3d::identity();
  // The first round of sequence_literal (same steps, same order), written
  // out so that it costs O(1) whatever n is.
  const AxisList ax = axes_of(seq.order);
  const double inv_n = 1.0 / static_cast<double>(n);
  Mat3d r = Mat3d::identity();
  for (int k = 0; k < 3; ++k) {
    const int axis = ax.axis[k];
    if (seq.frame == EulerFrame::reference) {
      r = matrix_from_rotation_vector(small_step(phi_rad, axis, inv_n)) * r;
    } else {
      r = matrix_from_rotation_vector((phi_rad[axis] * inv_n) * r.column(axis)) * r;
    }
  }
  return r;
}

Mat3d matrix_power(const Mat3d& m, std::uint64_t n) {
  Mat3d result = Mat3d::identity();
  Mat3d base = m;
  while (n != 0) {
    if ((n & 1u) != 0) result = result * base;
    n >>= 1u;
    if (n != 0) base = base * base;
  }
  return result;
}

Mat3d sequence_by_powers(const Vec3d& phi_rad, Sequence seq, std::uint64_t n) {
  // Reference axes: every round pre-multiplies the same round matrix M, so n
  // rounds give M^n. Body axes: a rotation about the current axis R e_k is
  // R R_k R^T, so pre-multiplying by it equals post-multiplying by R_k; every
  // round post-multiplies the same M (the round from the identity), so again
  // n rounds give M^n.
  return matrix_power(sequence_round(phi_rad, seq, n), n);
}

Vec3d bch_drift(const Vec3d& phi_rad, Sequence seq) {
  const AxisList ax = axes_of(seq.order);
  // Full rotation vectors in the order their matrices appear, left to right,
  // in one round's product: reference rounds are R_c R_b R_a (the last one
  // applied is leftmost); body rounds are R_a R_b R_c.
  Vec3d p[3];
  for (int k = 0; k < 3; ++k) {
    const int slot = seq.frame == EulerFrame::reference ? 2 - k : k;
    p[slot] = phi_rad[ax.axis[k]] * unit_axis(ax.axis[k]);
  }
  // log(e^X1 e^X2 e^X3) = X1 + X2 + X3 + 1/2 ([X1,X2] + [X1,X3] + [X2,X3]) + ...
  // and [[u]x, [v]x] = [u x v]x; the round's exponent is [Phi/n + d/n^2]x,
  // so n rounds are exp([Phi + d/n]x) up to O(1/n^2) in the exponent.
  return 0.5 * (cross(p[0], p[1]) + cross(p[0], p[2]) + cross(p[1], p[2]));
}

double bch_predicted_error(const Vec3d& phi_rad, Sequence seq, std::uint64_t n) {
  const Vec3d d = bch_drift(phi_rad, seq);
  const double inv_n = 1.0 / static_cast<double>(n);
  return max_abs_difference(sora_matrix(phi_rad + inv_n * d), sora_matrix(phi_rad));
}

double bch_error_constant(const Vec3d& phi_rad, Sequence seq) {
  // Central difference of R_SORA along d, with a step of h rad whatever |d|
  // is: truncation O(h^2) ~ 1e-10 and rounding ~ eps / h ~ 1e-11, relative.
  constexpr double h_rad = 1e-5;
  const Vec3d d = bch_drift(phi_rad, seq);
  const double d_norm = norm(d);
  if (!(d_norm > 0.0)) return 0.0;  // commuting rotations: no 1/n term
  const double t = h_rad / d_norm;
  const Mat3d plus = sora_matrix(phi_rad + t * d);
  const Mat3d minus = sora_matrix(phi_rad - t * d);
  return max_abs_difference(plus, minus) / (2.0 * t);
}

SmallestN smallest_matching_n(const Vec3d& phi_rad, Sequence seq, double tolerance) {
  const Mat3d target = sora_matrix(phi_rad);
  const auto meets = [&](std::uint64_t n) {
    return max_abs_difference(sequence_by_powers(phi_rad, seq, n), target) < tolerance;
  };
  // Doubling: lo fails (or is 0), hi meets.
  std::uint64_t lo = 0;
  std::uint64_t hi = 1;
  while (!meets(hi)) {
    if (hi >= max_searched_n) return {};
    lo = hi;
    hi *= 2;
  }
  while (hi - lo > 1) {
    const std::uint64_t mid = lo + (hi - lo) / 2;
    if (meets(mid))
      hi = mid;
    else
      lo = mid;
  }
  return {true, hi};
}

Mat3d paper_eq24_matrix() {
  Mat3d r;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r.m[i][j] = paper_eq24[i][j];
  }
  return r;
}

ExampleRun example_run(const Vec3d& phi_rad, std::uint64_t n) {
  ExampleRun run;
  run.phi_rad = phi_rad;
  run.n = n;
  run.r_sora = sora_matrix(phi_rad);
  run.is_paper_phi = phi_rad == paper_phi_rad;
  run.eq24_difference = max_abs_difference(run.r_sora, paper_eq24_matrix());
  constexpr Sequence shown[3] = {{Order::xyz, EulerFrame::reference},
                                 {Order::yzx, EulerFrame::reference},
                                 {Order::xyz, EulerFrame::body}};
  for (const Sequence seq : shown) {
    const Mat3d product = sequence_literal(phi_rad, seq, n, BodyStep::axis_rodrigues);
    run.products.push_back({seq, product, max_abs_difference(product, run.r_sora)});
  }
  return run;
}

ConvergenceTable convergence_table(const Vec3d& phi_rad, int max_exponent, BodyStep body_step) {
  if (max_exponent < 1) max_exponent = 1;
  if (max_exponent > 9) max_exponent = 9;
  ConvergenceTable table;
  table.phi_rad = phi_rad;
  table.body_step = body_step;
  std::uint64_t n = 1;
  for (int e = 1; e <= max_exponent; ++e) {
    n *= 10;
    table.n_values.push_back(n);
  }
  const Mat3d target = sora_matrix(phi_rad);
  for (const Sequence seq : all_sequences()) {
    ConvergenceRow row;
    row.seq = seq;
    for (const std::uint64_t n_rounds : table.n_values) {
      row.error.push_back(
          max_abs_difference(sequence_literal(phi_rad, seq, n_rounds, body_step), target));
    }
    // Least squares of y = log10(error) on x = log10(n) over the points with
    // a positive error (a zero error, e.g. Phi = 0, has no logarithm).
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    int count = 0;
    for (std::size_t i = 0; i < row.error.size(); ++i) {
      if (!(row.error[i] > 0.0)) continue;
      const double x = std::log10(static_cast<double>(table.n_values[i]));
      const double y = std::log10(row.error[i]);
      sx += x;
      sy += y;
      sxx += x * x;
      sxy += x * y;
      ++count;
    }
    const double denom = count * sxx - sx * sx;
    row.slope_defined = count >= 2 && denom > 0.0;
    row.fitted_slope = row.slope_defined ? (count * sxy - sx * sy) / denom : 0.0;
    row.bch_constant = bch_error_constant(phi_rad, seq);
    row.bch_six_decimals_n =
        static_cast<std::uint64_t>(std::floor(row.bch_constant / six_decimal_tolerance)) + 1;
    row.six_decimals = smallest_matching_n(phi_rad, seq, six_decimal_tolerance);
    table.rows.push_back(row);
  }
  return table;
}

}  // namespace sora::verify
