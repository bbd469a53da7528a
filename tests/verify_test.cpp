// SPDX-License-Identifier: MIT
// Tests for sora-verify's library: the SORA paper's eq. (24), the 1/n
// convergence of the approximating sequences (eq. (19)-(23)), the BCH
// prediction of their error, the body/reference equivalences, the powers used
// by the bisection, and the command-line parser.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <string>
#include <vector>

#include "sora/rotation.hpp"
#include "sora_verify/options.hpp"
#include "sora_verify/report.hpp"
#include "sora_verify/sequences.hpp"

namespace sora::verify {
namespace {

constexpr double eps = std::numeric_limits<double>::epsilon();

// The paper prints eq. (24) with 6 decimals, so a faithful print is within
// 0.5e-6 of the exact value; one element ([2][2]) has its last digit one unit
// off, so the whole matrix is asserted to one unit of the 6th decimal.
constexpr double kPaperPrintTolerance = 1e-6;
// Half a unit of the 6th decimal: what a correctly rounded print achieves.
constexpr double kCorrectRounding = 0.5e-6;
// High-precision value of R_SORA[2][2] for the paper's Phi (computed here
// with libm, agreeing with the core to ~1e-16), and a bound that separates
// it from the paper's 0.407280 while allowing for the 7 digits quoted.
constexpr double kExactR22 = 0.4072793;
constexpr double kExactR22Tolerance = 5e-8;
// Two independent double-precision evaluations of the same O(1) matrix
// elements (a few roundings each): agree to a few ulps.
constexpr double kIndependentEvaluation = 16 * eps;
// Each round is three 3x3 rotation products; each rounds an O(1) element by
// at most a few ulps, and the errors accumulate at worst linearly, so two
// differently ordered n-round computations of the same product agree to
// n * (3 products * 4 eps). Measured: below 1 eps per round.
constexpr double kRoundingPerRound = 3 * 4 * eps;
// Relative size of the terms the leading BCH term leaves out: the next
// exponent term is O(|Phi|^3 / n^2) against the O(|Phi|^2 / n) drift, so the
// relative error of the prediction is O(|Phi| / n); |Phi| = 1.32 here.
// Measured: 0.06 / n for the matrix error, 0.25 / n for the drift vector.
// bch_error_constant is a central difference with truncation ~1e-10 and
// rounding ~1e-11 relative (see sequences.cpp); 100x margin.
constexpr double kBchConstantRelative = 1e-8;
// The three distinct constants of the paper's Phi differ by more than 0.02
// (0.3888, 0.4223, 0.4497); anything above kBchConstantRelative separates them.
constexpr double kDistinctConstants = 1e-3;
// Share of the 6-decimal n that double rounding can move: the one-round
// matrix's ~eps error grows to ~n eps ~ 1e-10 at n ~ 8e5, i.e. 2e-4 of the
// 0.5e-6 threshold, so the found n may differ from C / 0.5e-6 by that share.
constexpr double kRoundingShare = 1e-3;
double bch_relative_tolerance(const Vec3d& phi, std::uint64_t n) {
  return norm(phi) / static_cast<double>(n);
}

double rounding_tolerance(std::uint64_t n) {
  return static_cast<double>(n + 1) * kRoundingPerRound;
}

// Rodrigues' formula evaluated with libm's sin/cos (independent of the core's
// freestanding scalar math): R = cI + (1-c) u u^T + s [u]x.
Mat3d libm_rodrigues(const Vec3d& phi) {
  const double theta = std::sqrt(phi.x * phi.x + phi.y * phi.y + phi.z * phi.z);
  const Vec3d u{phi.x / theta, phi.y / theta, phi.z / theta};
  const double c = std::cos(theta), s = std::sin(theta), t = 1.0 - c;
  Mat3d r;
  // clang-format off
  r.m[0][0] = c + t * u.x * u.x;       r.m[0][1] = t * u.x * u.y - s * u.z; r.m[0][2] = t * u.x * u.z + s * u.y;
  r.m[1][0] = t * u.x * u.y + s * u.z; r.m[1][1] = c + t * u.y * u.y;       r.m[1][2] = t * u.y * u.z - s * u.x;
  r.m[2][0] = t * u.x * u.z - s * u.y; r.m[2][1] = t * u.y * u.z + s * u.x; r.m[2][2] = c + t * u.z * u.z;
  // clang-format on
  return r;
}

Order reversed(Order order) {
  switch (order) {
    case Order::xyz:
      return Order::zyx;
    case Order::xzy:
      return Order::yzx;
    case Order::yxz:
      return Order::zxy;
    case Order::yzx:
      return Order::xzy;
    case Order::zxy:
      return Order::yxz;
    case Order::zyx:
      return Order::xyz;
  }
  return order;
}

// The body-axis recursion written with the post-multiplication identity,
// independently of the library: R <- R R_k(phi_k / n).
Mat3d body_post_multiplied(const Vec3d& phi, Order order, std::uint64_t n) {
  const EulerAxisIndices ix = axis_indices(euler_axes(order));
  const int axes[3] = {ix.first, ix.second, ix.third};
  Mat3d step[3];
  for (int k = 0; k < 3; ++k) {
    Vec3d v{};
    v[axes[k]] = phi[axes[k]] / static_cast<double>(n);
    step[k] = matrix_from_rotation_vector(v);
  }
  Mat3d r;
  for (std::uint64_t i = 0; i < n; ++i) r = ((r * step[0]) * step[1]) * step[2];
  return r;
}

std::string name(Sequence s) {
  return sequence_name(s);
}

// ---------------------------------------------------------------- eq. (24)

TEST(PaperEq24, RSoraMatchesThePrintedMatrix) {
  const Mat3d r = sora_matrix(paper_phi_rad);
  EXPECT_LT(max_abs_difference(r, paper_eq24_matrix()), kPaperPrintTolerance);
}

TEST(PaperEq24, OnlyElement22IsNotCorrectlyRounded) {
  const Mat3d r = sora_matrix(paper_phi_rad);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const double diff = std::fabs(r.m[i][j] - paper_eq24[i][j]);
      if (i == 2 && j == 2) {
        EXPECT_GT(diff, kCorrectRounding) << "the paper's [2][2] digit is one unit high";
      } else {
        EXPECT_LT(diff, kCorrectRounding) << "element " << i << "," << j;
      }
    }
  }
  EXPECT_NEAR(r.m[2][2], kExactR22, kExactR22Tolerance);
}

TEST(PaperEq24, CoreRodriguesAgreesWithLibmAndQuaternionRoutes) {
  const Mat3d core = sora_matrix(paper_phi_rad);
  EXPECT_LT(max_abs_difference(core, libm_rodrigues(paper_phi_rad)), kIndependentEvaluation);
  const Mat3d via_quat = matrix_from_quat(quat_from_rotation_vector(paper_phi_rad));
  EXPECT_LT(max_abs_difference(core, via_quat), kIndependentEvaluation);
}

TEST(PaperEq24, ExampleRunAtPaperNMatchesToSixDecimals) {
  // The paper's own check at n = 10^7 is the tool's default run; here the
  // same code at n = 10^6 (C/n <= 4.5e-7), where all three already match.
  const ExampleRun run = example_run(paper_phi_rad, 1'000'000);
  EXPECT_TRUE(run.is_paper_phi);
  EXPECT_LT(run.eq24_difference, kPaperPrintTolerance);
  ASSERT_EQ(run.products.size(), 3u);
  for (const Comparison& c : run.products) {
    EXPECT_LT(c.max_difference, six_decimal_tolerance) << name(c.seq);
  }
}

// --------------------------------------------------------- the 1/n law

TEST(Convergence, ErrorTimesNIsConstantFrom1e2To1e5) {
  const Mat3d target = sora_matrix(paper_phi_rad);
  const std::uint64_t ns[] = {100, 1000, 10'000, 100'000};
  for (const Sequence seq : all_sequences()) {
    std::vector<double> scaled;
    for (const std::uint64_t n : ns) {
      const double err = max_abs_difference(sequence_literal(paper_phi_rad, seq, n), target);
      scaled.push_back(static_cast<double>(n) * err);
    }
    // n * error must be the same constant to the relative size of the
    // neglected terms at the smallest n.
    const double tolerance = bch_relative_tolerance(paper_phi_rad, ns[0]);
    for (const double s : scaled) {
      EXPECT_NEAR(s / scaled.back(), 1.0, tolerance) << name(seq);
    }
    // Equivalently, the log-log slope of the error over three decades is -1.
    const double n_first = static_cast<double>(ns[0]);
    const double n_last = static_cast<double>(ns[3]);
    const double slope = std::log10((scaled.back() / n_last) / (scaled.front() / n_first)) /
                         std::log10(n_last / n_first);
    EXPECT_NEAR(slope, -1.0, tolerance) << name(seq);
  }
}

TEST(Convergence, OrdersHaveDifferentConstantsReversedOrdersEqualOnes) {
  // From the BCH term: reversing an order negates d, which leaves |error|
  // unchanged; the three reversal pairs have three different constants.
  const Vec3d phi = paper_phi_rad;
  const auto c = [&](Order o) { return bch_error_constant(phi, {o, EulerFrame::reference}); };
  for (const Order o : all_orders) {
    EXPECT_NEAR(c(o) / c(reversed(o)), 1.0, kBchConstantRelative) << to_string(euler_axes(o));
  }
  EXPECT_GT(std::fabs(c(Order::xyz) - c(Order::xzy)), kDistinctConstants);
  EXPECT_GT(std::fabs(c(Order::xyz) - c(Order::yxz)), kDistinctConstants);
  EXPECT_GT(std::fabs(c(Order::xzy) - c(Order::yxz)), kDistinctConstants);
}

// ------------------------------------------------------------- BCH check

TEST(Bch, DriftOfReferenceXyzMatchesHandDerivation) {
  // Reference xyz round = R_z R_y R_x, so d = 1/2 (z x y + z x x + y x x)
  // with the full vectors phi_z e_z etc.: 1/2 (-phi_y phi_z, phi_x phi_z, -phi_x phi_y).
  const Vec3d p = paper_phi_rad;
  const Vec3d d = bch_drift(p, {Order::xyz, EulerFrame::reference});
  EXPECT_NEAR(d.x, -0.5 * p.y * p.z, kIndependentEvaluation);
  EXPECT_NEAR(d.y, 0.5 * p.x * p.z, kIndependentEvaluation);
  EXPECT_NEAR(d.z, -0.5 * p.x * p.y, kIndependentEvaluation);
  const Vec3d d_body = bch_drift(p, {Order::xyz, EulerFrame::body});
  EXPECT_EQ(d_body, -d);
}

TEST(Bch, PredictedErrorMatchesMeasuredError) {
  const Mat3d target = sora_matrix(paper_phi_rad);
  for (const Sequence seq : all_sequences()) {
    for (const std::uint64_t n : {std::uint64_t{1000}, std::uint64_t{10'000}}) {
      const double measured = max_abs_difference(sequence_literal(paper_phi_rad, seq, n), target);
      const double predicted = bch_predicted_error(paper_phi_rad, seq, n);
      EXPECT_NEAR(measured / predicted, 1.0, bch_relative_tolerance(paper_phi_rad, n))
          << name(seq) << " n=" << n;
    }
  }
}

TEST(Bch, ProductIsARotationAboutTheDriftedVector) {
  // Stronger than the matrix error: log(R(n)) = Phi + d/n + O(1/n^2).
  for (const Sequence seq : all_sequences()) {
    const std::uint64_t n = 1000;
    const Vec3d log_r = rotation_vector_from_matrix(sequence_literal(paper_phi_rad, seq, n));
    const Vec3d d = bch_drift(paper_phi_rad, seq);
    const Vec3d measured_d = static_cast<double>(n) * (log_r - paper_phi_rad);
    EXPECT_LT(norm(measured_d - d) / norm(d), bch_relative_tolerance(paper_phi_rad, n))
        << name(seq);
  }
}

TEST(Bch, ErrorConstantIsTheLimitOfNTimesThePrediction) {
  for (const Sequence seq : all_sequences()) {
    const std::uint64_t n = 1'000'000;
    const double scaled = static_cast<double>(n) * bch_predicted_error(paper_phi_rad, seq, n);
    EXPECT_NEAR(scaled / bch_error_constant(paper_phi_rad, seq), 1.0,
                bch_relative_tolerance(paper_phi_rad, n))
        << name(seq);
  }
}

TEST(Bch, ErrorConstantHoldsForLargeDrift) {
  // |d| = 3.5e4 here: the constant's finite-difference step must follow |d|.
  // n * prediction differs from the limit by the second-order term, relative
  // about |d| / n (measured: 4e-7 at n = 1e9).
  const Vec3d phi{300.0, -200.0, 100.0};
  const std::uint64_t n = 1'000'000'000;
  for (const Sequence seq : all_sequences()) {
    const double scaled = static_cast<double>(n) * bch_predicted_error(phi, seq, n);
    const double second_order = norm(bch_drift(phi, seq)) / static_cast<double>(n);
    EXPECT_NEAR(scaled / bch_error_constant(phi, seq), 1.0, second_order) << name(seq);
  }
}

TEST(Bch, SingleAxisRotationHasNoDrift) {
  const Vec3d phi{0.0, 1.25, 0.0};
  for (const Sequence seq : all_sequences()) {
    EXPECT_EQ(bch_drift(phi, seq), (Vec3d{}));
    EXPECT_EQ(bch_error_constant(phi, seq), 0.0);
  }
}

// ------------------------------------------------ body-axis equivalences

TEST(BodyAxes, LiteralAxisRodriguesEqualsPostMultipliedForm) {
  const std::uint64_t n = 1000;
  for (const Order order : all_orders) {
    const Sequence body{order, EulerFrame::body};
    const Mat3d literal = sequence_literal(paper_phi_rad, body, n, BodyStep::axis_rodrigues);
    EXPECT_LT(max_abs_difference(literal, body_post_multiplied(paper_phi_rad, order, n)),
              rounding_tolerance(n))
        << name(body);
    EXPECT_LT(max_abs_difference(
                  literal, sequence_literal(paper_phi_rad, body, n, BodyStep::post_multiplied)),
              rounding_tolerance(n))
        << name(body);
  }
}

TEST(BodyAxes, BodyOrderEqualsReversedReferenceOrder) {
  // Body xyz post-multiplies R_x, R_y, R_z: round R_x R_y R_z. Reference zyx
  // pre-multiplies R_z, R_y, R_x: round R_x R_y R_z. Same product.
  for (const std::uint64_t n : {std::uint64_t{1}, std::uint64_t{10}, std::uint64_t{1000}}) {
    for (const Order order : all_orders) {
      const Sequence body{order, EulerFrame::body};
      const Sequence ref{reversed(order), EulerFrame::reference};
      EXPECT_LT(max_abs_difference(sequence_literal(paper_phi_rad, body, n),
                                   sequence_literal(paper_phi_rad, ref, n)),
                rounding_tolerance(n))
          << name(body) << " vs " << name(ref) << " n=" << n;
    }
  }
}

// ----------------------------------------------------------------- powers

TEST(Powers, MatrixPowerSmallCases) {
  const Mat3d m = sora_matrix(Vec3d{0.3, -0.2, 0.1});
  EXPECT_EQ(max_abs_difference(matrix_power(m, 0), Mat3d::identity()), 0.0);
  EXPECT_EQ(max_abs_difference(matrix_power(m, 1), m), 0.0);
  Mat3d repeated;
  for (std::uint64_t k = 1; k <= 9; ++k) {
    repeated = repeated * m;
    EXPECT_LT(max_abs_difference(matrix_power(m, k), repeated), rounding_tolerance(k)) << k;
  }
  // m is a rotation by |v| about v: its k-th power is the rotation by k|v|.
  EXPECT_LT(max_abs_difference(matrix_power(m, 9), sora_matrix(Vec3d{2.7, -1.8, 0.9})),
            rounding_tolerance(9));
}

TEST(Powers, AgreeWithLiteralRecursion) {
  for (const Sequence seq : all_sequences()) {
    for (const std::uint64_t n :
         {std::uint64_t{1}, std::uint64_t{2}, std::uint64_t{3}, std::uint64_t{7},
          std::uint64_t{1000}, std::uint64_t{4097}, std::uint64_t{12'345}}) {
      EXPECT_LT(max_abs_difference(sequence_by_powers(paper_phi_rad, seq, n),
                                   sequence_literal(paper_phi_rad, seq, n)),
                rounding_tolerance(n))
          << name(seq) << " n=" << n;
    }
  }
}

TEST(SmallestN, IsTheThresholdAndMatchesTheBchEstimate) {
  const Mat3d target = sora_matrix(paper_phi_rad);
  for (const Sequence seq : all_sequences()) {
    const SmallestN s = smallest_matching_n(paper_phi_rad, seq, six_decimal_tolerance);
    ASSERT_TRUE(s.found) << name(seq);
    ASSERT_GT(s.n, 1u);
    EXPECT_LT(max_abs_difference(sequence_by_powers(paper_phi_rad, seq, s.n), target),
              six_decimal_tolerance);
    EXPECT_GE(max_abs_difference(sequence_by_powers(paper_phi_rad, seq, s.n - 1), target),
              six_decimal_tolerance);
    // The BCH estimate C / 0.5e-6 is off by the relative size of the omitted
    // terms and by rounding.
    const double estimate = bch_error_constant(paper_phi_rad, seq) / six_decimal_tolerance;
    EXPECT_NEAR(static_cast<double>(s.n) / estimate, 1.0,
                bch_relative_tolerance(paper_phi_rad, s.n) + kRoundingShare)
        << name(seq);
  }
}

TEST(SmallestN, ZeroPhiNeedsOneRound) {
  const SmallestN s =
      smallest_matching_n(Vec3d{}, {Order::xyz, EulerFrame::reference}, six_decimal_tolerance);
  EXPECT_TRUE(s.found);
  EXPECT_EQ(s.n, 1u);
}

TEST(ConvergenceTable, SmallTableHasAllRowsAndSlopeMinusOne) {
  const ConvergenceTable t = convergence_table(paper_phi_rad, 3, BodyStep::axis_rodrigues);
  ASSERT_EQ(t.n_values, (std::vector<std::uint64_t>{10, 100, 1000}));
  ASSERT_EQ(t.rows.size(), 12u);
  for (const ConvergenceRow& row : t.rows) {
    ASSERT_EQ(row.error.size(), 3u);
    // Includes n = 10, where the neglected terms are |Phi|/10 ~ 13% relative.
    EXPECT_NEAR(row.fitted_slope, -1.0, bch_relative_tolerance(paper_phi_rad, 10)) << name(row.seq);
    EXPECT_TRUE(row.six_decimals.found);
    EXPECT_NEAR(
        static_cast<double>(row.six_decimals.n) / static_cast<double>(row.bch_six_decimals_n), 1.0,
        kRoundingShare)
        << name(row.seq);
  }
  const std::string text = format_table(t);
  EXPECT_NE(text.find("R'_zyx(n)"), std::string::npos);
  EXPECT_NE(text.find("bisection on powers"), std::string::npos);
}

// ---------------------------------------------------------------- parser

ParseResult parse(std::vector<std::string> args) {
  return parse_arguments(args);
}

TEST(Options, NoArgumentsRunThePaperExampleWithTheTable) {
  const ParseResult r = parse({});
  ASSERT_EQ(r.outcome, ParseOutcome::run);
  EXPECT_EQ(r.options.phi_rad, paper_phi_rad);
  EXPECT_EQ(r.options.n, paper_n);
  EXPECT_TRUE(r.options.table);
  EXPECT_FALSE(r.options.literal_body_table);
}

TEST(Options, PhiAndNAreParsedAndTurnTheTableOff) {
  const ParseResult r = parse({"--phi", "0.75,0.90,0.60", "--n", "10000000"});
  ASSERT_EQ(r.outcome, ParseOutcome::run) << r.error;
  EXPECT_EQ(r.options.phi_rad, paper_phi_rad);
  EXPECT_EQ(r.options.n, 10'000'000u);
  EXPECT_FALSE(r.options.table);
}

TEST(Options, EqualsFormNegativeValuesScientificNAndTableFlags) {
  const ParseResult r = parse({"--phi=-0.1,2e-1,-3", "--n=1e3", "--table"});
  ASSERT_EQ(r.outcome, ParseOutcome::run) << r.error;
  EXPECT_EQ(r.options.phi_rad, (Vec3d{-0.1, 0.2, -3.0}));
  EXPECT_EQ(r.options.n, 1000u);
  EXPECT_TRUE(r.options.table);
  EXPECT_FALSE(parse({"--no-table"}).options.table);
  const ParseResult lit = parse({"--n", "5", "--literal-body-table"});
  EXPECT_TRUE(lit.options.table);
  EXPECT_TRUE(lit.options.literal_body_table);
}

TEST(Options, HelpWins) {
  EXPECT_EQ(parse({"--help"}).outcome, ParseOutcome::help);
  EXPECT_EQ(parse({"--n", "5", "-h"}).outcome, ParseOutcome::help);
  const std::string help = usage_text();
  EXPECT_NE(help.find("Exit status: 0"), std::string::npos);
  EXPECT_NE(help.find("2 bad command line"), std::string::npos);
}

struct BadCase {
  std::vector<std::string> args;
  const char* expected_in_message;  // the problem must be named
};

TEST(Options, EveryBadArgumentIsAUsageErrorNamingTheProblem) {
  const BadCase cases[] = {
      {{"--phi", "a,b,c"}, "not a number"},
      {{"--phi", "0.1,0.2,0.3x"}, "not a number"},
      {{"--phi", "0.1,,0.3"}, "not a number"},
      {{"--phi", " 0.1,0.2,0.3"}, "not a number"},
      {{"--phi", "nan,0.2,0.3"}, "not finite"},
      {{"--phi", "0.1,inf,0.3"}, "not finite"},
      {{"--phi", "0.1,0.2,-infinity"}, "not finite"},
      {{"--phi", "1e400,0,0"}, "not finite"},
      {{"--phi", "2000,0,0"}, "out of range"},
      {{"--phi", "0.1,0.2"}, "got 2"},
      {{"--phi", "0.1,0.2,0.3,0.4"}, "got 4"},
      {{"--phi", ""}, "got 1"},
      {{"--phi"}, "missing value"},
      {{"--phi", "--n", "5"}, "missing value"},
      {{"--n"}, "missing value"},
      {{"--n", "0"}, "below 1"},
      {{"--n", "-3"}, "below 1"},
      {{"--n", "2.5"}, "not an integer"},
      {{"--n", "ten"}, "not a number"},
      {{"--n", "nan"}, "not finite"},
      {{"--n", "inf"}, "not finite"},
      {{"--n", "1e10"}, "above the limit"},
      {{"--n", ""}, "not a number"},
      {{"--n", "5", "--n", "6"}, "more than once"},
      {{"--phi", "1,2,3", "--phi", "1,2,3"}, "more than once"},
      {{"--frobnicate"}, "unknown option"},
      {{"-n", "5"}, "unknown option"},
      {{"stray"}, "unexpected argument"},
      {{"--table=yes"}, "takes no value"},
      {{"--table", "--no-table"}, "conflicts"},
      {{"--no-table", "--literal-body-table"}, "conflicts"},
  };
  for (const BadCase& c : cases) {
    std::string joined;
    for (const std::string& a : c.args) joined += "[" + a + "]";
    const ParseResult r = parse(c.args);
    EXPECT_EQ(r.outcome, ParseOutcome::usage_error) << joined;
    EXPECT_NE(r.error.find(c.expected_in_message), std::string::npos)
        << joined << " gave: " << r.error;
  }
  EXPECT_EQ(exit_usage, 2);
  EXPECT_EQ(exit_ok, 0);
}

// ---------------------------------------------------------------- report

TEST(Report, ExampleShowsRSoraAndTheThreeProducts) {
  const std::string text = format_example(example_run(paper_phi_rad, 10));
  EXPECT_NE(text.find("0.494729878"), std::string::npos);
  EXPECT_NE(text.find("R_xyz(n)"), std::string::npos);
  EXPECT_NE(text.find("R_yzx(n)"), std::string::npos);
  EXPECT_NE(text.find("R'_xyz(n)"), std::string::npos);
  EXPECT_NE(text.find("eq. (24)"), std::string::npos);
  EXPECT_EQ(format_example(example_run(Vec3d{0.1, 0.2, 0.3}, 10)).find("eq. (24)"),
            std::string::npos);
}

}  // namespace
}  // namespace sora::verify
