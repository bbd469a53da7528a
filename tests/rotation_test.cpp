// SPDX-License-Identifier: MIT
// Conversions between rotation vector, axis-angle, quaternion and matrix.
#include <cmath>
#include <limits>
#include <type_traits>
#include <vector>

#include <gtest/gtest.h>

#include "sora/euler.hpp"
#include "sora/integrator.hpp"
#include "sora/rotation.hpp"
#include "test_support.hpp"

namespace sora {
namespace {

using test::eps_of;
using test::hard_rotation_vectors;
using test::reference_angle_between;
using test::reference_exp;

// The paper prints eq. (24) to 6 decimals: agreement to 1e-6 is its criterion.
// (A 40-digit computation gives R[2][2] = 0.4072792795; the paper's 0.407280
// is 7.2e-7 away, still inside this tolerance.)
constexpr double kPaperDecimals = 1e-6;
// Double-precision conversions: a handful of roundings of O(1) values.
constexpr double kDoubleRoundTrip = 16 * eps_of<double>();
// Float conversions: the same count of roundings in float.
constexpr double kFloatRoundTrip = 16 * eps_of<float>();
// Near pi the rotation axis of a matrix is conditioned like 1/sin(theta):
// the quaternion route loses ~sqrt(eps) there, so compare rotations, not
// vectors, within this bound.
constexpr double kNearPiAxis = 1e-7;

TEST(RotationTest, PaperEquation24) {
  const double paper[3][3] = {{0.494730, -0.149651, 0.856065},
                              {0.732655, 0.601614, -0.318240},
                              {-0.467395, 0.784643, 0.407280}};
  const Vec3<double> phi{0.75, 0.90, 0.60};
  const Mat3<double> rodrigues = matrix_from_rotation_vector(phi);
  const Mat3<double> via_quat = matrix_from_quat(quat_from_rotation_vector(phi));
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(rodrigues(i, j), paper[i][j], kPaperDecimals) << i << "," << j;
      EXPECT_NEAR(via_quat(i, j), paper[i][j], kPaperDecimals) << i << "," << j;
    }
  }
  EXPECT_LE(max_abs_difference(rodrigues, via_quat), kDoubleRoundTrip);
  // The float path reproduces it too.
  const Mat3<float> f = matrix_from_rotation_vector(Vec3<float>{0.75f, 0.90f, 0.60f});
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(f(i, j), paper[i][j], kPaperDecimals);
  }
}

TEST(RotationTest, ExpMatchesLibmReferenceOnHardCases) {
  for (const Vec3<double>& phi : hard_rotation_vectors()) {
    const Quat<double> q = quat_from_rotation_vector(phi);
    const Quat<double> ref = reference_exp(phi);
    EXPECT_NEAR(q.w, ref.w, kDoubleRoundTrip);
    EXPECT_NEAR(q.x, ref.x, kDoubleRoundTrip);
    EXPECT_NEAR(q.y, ref.y, kDoubleRoundTrip);
    EXPECT_NEAR(q.z, ref.z, kDoubleRoundTrip);
    EXPECT_NEAR(squared_norm(q), 1.0, kDoubleRoundTrip);
  }
}

TEST(RotationTest, TinyAnglesKeepFullRelativePrecision) {
  // phi = 1e-9 rad: q = (1 - theta^2/8, phi/2) exactly to double precision.
  const Vec3<double> phi{1e-9, -2e-9, 3e-10};
  const Quat<double> q = quat_from_rotation_vector(phi);
  EXPECT_DOUBLE_EQ(q.x, 0.5e-9);
  EXPECT_DOUBLE_EQ(q.y, -1e-9);
  EXPECT_DOUBLE_EQ(q.z, 1.5e-10);
  const Vec3<double> back = rotation_vector_from_quat(q);
  EXPECT_DOUBLE_EQ(back.x, phi.x);
  EXPECT_DOUBLE_EQ(back.y, phi.y);
  EXPECT_DOUBLE_EQ(back.z, phi.z);
  const Vec3<double> denormal{1e-310, 0, 0};
  // Subnormal: halving then doubling may drop the last bit, nothing more.
  EXPECT_NEAR(rotation_vector_from_quat(quat_from_rotation_vector(denormal)).x, 1e-310,
              2 * std::numeric_limits<double>::denorm_min());
}

TEST(RotationTest, LogOfExpIsIdentityUpToPi) {
  for (const Vec3<double>& phi : hard_rotation_vectors()) {
    const Vec3<double> back = rotation_vector_from_quat(quat_from_rotation_vector(phi));
    const double theta = std::sqrt(dot(phi, phi));
    if (theta < M_PI - 1e-9) {
      EXPECT_NEAR(back.x, phi.x, kDoubleRoundTrip * (1 + theta));
      EXPECT_NEAR(back.y, phi.y, kDoubleRoundTrip * (1 + theta));
      EXPECT_NEAR(back.z, phi.z, kDoubleRoundTrip * (1 + theta));
    } else {
      // At pi, +phi and -phi are the same rotation; either is correct.
      EXPECT_NEAR(std::sqrt(dot(back, back)), M_PI, kNearPiAxis);
      EXPECT_NEAR(std::fabs(dot(back, phi)) / (theta * theta), 1.0, kNearPiAxis);
    }
  }
}

TEST(RotationTest, LogWrapsNegativeScalarAndAnglesBeyondPi) {
  // -q is the same rotation: the log must not grow past pi.
  const Vec3<double> phi{0.3, -0.2, 0.9};
  const Quat<double> q = quat_from_rotation_vector(phi);
  const Vec3<double> from_neg = rotation_vector_from_quat(-q);
  EXPECT_NEAR(from_neg.x, phi.x, kDoubleRoundTrip);
  EXPECT_NEAR(from_neg.y, phi.y, kDoubleRoundTrip);
  EXPECT_NEAR(from_neg.z, phi.z, kDoubleRoundTrip);
  // A rotation by 1.5 pi about n is a rotation by 0.5 pi about -n.
  const Vec3<double> n{0, 0.6, 0.8};
  const Vec3<double> wrapped = rotation_vector_from_quat(quat_from_rotation_vector(1.5 * M_PI * n));
  EXPECT_NEAR(wrapped.y, -0.5 * M_PI * n.y, kDoubleRoundTrip);
  EXPECT_NEAR(wrapped.z, -0.5 * M_PI * n.z, kDoubleRoundTrip);
  // A full turn is the identity (exp gives -1, log gives zero).
  const Vec3<double> full = rotation_vector_from_quat(quat_from_rotation_vector(2 * M_PI * n));
  EXPECT_NEAR(std::sqrt(dot(full, full)), 0.0, kDoubleRoundTrip);
}

TEST(RotationTest, ExpOfLogIsTheSameRotation) {
  for (int i = 0; i < 2000; ++i) {
    const Quat<double> q = test::random_unit_quat();
    const Quat<double> back = quat_from_rotation_vector(rotation_vector_from_quat(q));
    EXPECT_LE(reference_angle_between(q, back), kDoubleRoundTrip);
    EXPECT_GE(back.w, 0.0);  // the log chose |phi| <= pi
  }
  const Quat<double> minus_one{-1, 0, 0, 0};
  EXPECT_EQ(rotation_vector_from_quat(minus_one), (Vec3<double>{0, 0, 0}));
  const Quat<double> half_turn{0, 0, 1, 0};  // exactly pi about y
  const Vec3<double> pi_y = rotation_vector_from_quat(half_turn);
  EXPECT_NEAR(pi_y.y, M_PI, kDoubleRoundTrip);
}

TEST(RotationTest, NonUnitZeroAndNonFiniteInputsHaveDocumentedResults) {
  const Quat<double> q = quat_from_rotation_vector(Vec3<double>{0.1, 0.2, -0.3});
  const Vec3<double> a = rotation_vector_from_quat(q);
  const Vec3<double> b = rotation_vector_from_quat(3.5 * q);
  EXPECT_NEAR(a.x, b.x, kDoubleRoundTrip);
  EXPECT_NEAR(a.z, b.z, kDoubleRoundTrip);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const Vec3<double> zero{};
  EXPECT_EQ(rotation_vector_from_quat(Quat<double>{0, 0, 0, 0}), zero);
  EXPECT_EQ(rotation_vector_from_quat(Quat<double>{nan, 0, 0, 0}), zero);
  EXPECT_EQ(quat_from_rotation_vector(Vec3<double>{inf, 0, 0}), Quat<double>::identity());
  EXPECT_EQ(normalized(Quat<double>{0, 0, 0, 0}), Quat<double>::identity());
  EXPECT_EQ(normalized(Quat<double>{inf, 1, 0, 0}), Quat<double>::identity());
  const Mat3<double> eye = Mat3<double>::identity();
  EXPECT_EQ(max_abs_difference(matrix_from_quat(Quat<double>{0, 0, 0, 0}), eye), 0.0);
  EXPECT_EQ(max_abs_difference(matrix_from_rotation_vector(Vec3<double>{nan, 0, 0}), eye), 0.0);
  EXPECT_EQ(quat_from_matrix(Mat3<double>{{{0, 0, 0}, {0, 0, 0}, {0, 0, 0}}}),
            Quat<double>::identity());
  EXPECT_EQ(quat_from_matrix(Mat3<double>{{{nan, 0, 0}, {0, 1, 0}, {0, 0, 1}}}),
            Quat<double>::identity());
  // A scaled quaternion gives the matrix of its direction.
  EXPECT_LE(max_abs_difference(matrix_from_quat(q), matrix_from_quat(0.01 * q)), kDoubleRoundTrip);
}

TEST(RotationTest, HugeFiniteAnglesStillGiveRotations) {
  // |phi|^2 overflows (1e200) or sincos is past its accurate range (4e6):
  // the angle means little, but the results must be rotations, not NaN/inf.
  for (double big : {4e6, 1e30, 1e200, 1.7e308}) {
    const Vec3<double> phi{big, -0.5 * big, 0.25 * big};
    const Quat<double> q = quat_from_rotation_vector(phi);
    EXPECT_NEAR(squared_norm(q), 1.0, kDoubleRoundTrip) << big;
    const Mat3<double> r = matrix_from_rotation_vector(phi);
    EXPECT_TRUE(is_finite(r)) << big;
    EXPECT_LE(max_abs_difference(r * transpose(r), Mat3<double>::identity()), kDoubleRoundTrip)
        << big;
  }
  const Quat<float> qf = quat_from_rotation_vector(Vec3<float>{1e20f, 3e20f, -1e20f});
  EXPECT_NEAR(squared_norm(qf), 1.0f, kFloatRoundTrip);
}

// Issue 12, item 2: conversions of finite non-zero inputs whose squared norm
// under- or overflows. Before the power-of-two rescaling: normalized()
// returned the identity for (0, 1e-200, 0, 0) and |q| = 0.954 for (x, x, x,
// x), x = 0x1.59843e8c86a09p-537 (float: 0.80 for (3e-23, 0, 0, 0));
// matrix_from_quat gave NaN for double |q| ~ 1e-155..1e-162 (float
// 1e-20..1e-23); quat_from_axis_angle with axis (1e-200, 0, 0) gave the
// identity; rotation_vector_from_axis_angle({{0.5, 0, 0}, 1e308}) gave
// (inf, NaN, NaN).

// A unit quaternion component after normalisation: the rounding of |q|^2
// (2 ulps), of sqrt and of the reciprocal (1 each), and of the product.
constexpr double kUnitComponentUlps = 4.0;
// The matrix entries: kUnitComponentUlps on each of the two factors of a
// product plus the roundings of 2/|q|^2 and of the sums, well inside 16.
constexpr double kMatrixUlps = 16.0;

template <typename T>
class RotationRangeTest : public ::testing::Test {};
using RotationRangeTypes = ::testing::Types<float, double>;
TYPED_TEST_SUITE(RotationRangeTest, RotationRangeTypes);

// q / |q| computed in long double (range to 2^16383: nothing under- or
// overflows for float or double inputs), from the T components as they are.
template <typename T>
Quat<long double> long_double_unit(const Quat<T>& q) {
  const Quat<long double> l = quat_cast<long double>(q);
  const long double n = std::sqrt(l.w * l.w + l.x * l.x + l.y * l.y + l.z * l.z);
  return {l.w / n, l.x / n, l.y / n, l.z / n};
}

// Powers of two spanning T's whole exponent range, subnormals included.
template <typename T>
std::vector<T> all_binades() {
  std::vector<T> out;
  for (int e = std::numeric_limits<T>::min_exponent - std::numeric_limits<T>::digits;
       e < std::numeric_limits<T>::max_exponent; e += 3) {
    out.push_back(std::ldexp(T(1), e));
  }
  return out;
}

TYPED_TEST(RotationRangeTest, NormalizedAndMatrixHoldAtEveryMagnitude) {
  using T = TypeParam;
  const double eps = eps_of<T>();
  const Quat<T> directions[] = {
      {T(0), T(1), T(0), T(0)},
      {T(0.5), T(0.5), T(0.5), T(0.5)},
      quat_cast<T>(quat_from_rotation_vector(Vec3<double>{0.3, -1.1, 2.0}))};
  for (const Quat<T>& u : directions) {
    for (T scale : all_binades<T>()) {
      const Quat<T> q = scale * u;  // exact, except where components go subnormal
      if (q == Quat<T>{T(0), T(0), T(0), T(0)}) continue;  // every component flushed
      const Quat<long double> ref = long_double_unit(q);
      const Quat<T> n = normalized(q);
      const double got[4] = {double(n.w), double(n.x), double(n.y), double(n.z)};
      const long double want[4] = {ref.w, ref.x, ref.y, ref.z};
      for (int i = 0; i < 4; ++i) {
        EXPECT_NEAR(got[i], static_cast<double>(want[i]), kUnitComponentUlps * eps)
            << scale << " " << i;
      }
      // The matrix of q is the matrix of its direction, entry by entry from
      // the long double unit quaternion (R = (w^2 - v.v) I + 2 v v^T + 2 w [v]x).
      const Mat3<T> r = matrix_from_quat(q);
      const long double v[3] = {ref.x, ref.y, ref.z};
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
          long double e = 2 * v[i] * v[j];
          if (i == j) e += ref.w * ref.w - (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
          const int k = 3 - i - j;  // the third index when i != j
          if (i != j) e += 2 * ref.w * v[k] * ((j - i + 3) % 3 == 1 ? -1 : 1);
          EXPECT_NEAR(double(r(i, j)), static_cast<double>(e), kMatrixUlps * eps)
              << scale << " (" << i << "," << j << ")";
        }
      }
    }
  }
}

TYPED_TEST(RotationRangeTest, TheIssuesExamples) {
  using T = TypeParam;
  using L = std::numeric_limits<T>;
  const double eps = eps_of<T>();
  // 180 degrees about x, at a magnitude whose |q|^2 underflows to 0.
  const T tiny = std::is_same_v<T, float> ? T(1e-30) : T(1e-200);
  const Quat<T> about_x{T(0), tiny, T(0), T(0)};
  EXPECT_EQ(normalized(about_x), (Quat<T>{T(0), T(1), T(0), T(0)}));
  EXPECT_NEAR(double(rotation_vector_from_quat(about_x).x), M_PI, 4 * eps);
  EXPECT_EQ(SoraIntegrator<T>(about_x).orientation(), (Quat<T>{T(0), T(1), T(0), T(0)}));
  SoraIntegrator<T> integ;
  integ.reset(about_x);
  EXPECT_EQ(integ.orientation(), (Quat<T>{T(0), T(1), T(0), T(0)}));
  // |q|^2 subnormal: the rounded sum lost most of its bits.
  const T x = std::is_same_v<T, float> ? T(3e-23) : T(0x1.59843e8c86a09p-537);
  const Quat<T> n4 = normalized(Quat<T>{x, x, x, x});
  EXPECT_NEAR(double(n4.w), 0.5, kUnitComponentUlps * eps);
  EXPECT_NEAR(double(normalized(Quat<T>{x, T(0), T(0), T(0)}).w), 1.0, kUnitComponentUlps * eps);
  // Axis-angle with a tiny axis: the direction counts, not its length.
  const Quat<T> q = quat_from_axis_angle(AxisAngle<T>{{tiny, T(0), T(0)}, T(1)});
  EXPECT_NEAR(double(q.w), std::cos(0.5), 4 * eps);
  EXPECT_NEAR(double(q.x), std::sin(0.5), 4 * eps);
  const Vec3<T> phi_tiny_axis =
      rotation_vector_from_axis_angle(AxisAngle<T>{{tiny, T(0), T(0)}, T(2)});
  EXPECT_EQ(phi_tiny_axis, (Vec3<T>{T(2), T(0), T(0)}));
  // angle / |axis| beyond the largest T: the unit axis times the angle.
  const T huge = std::is_same_v<T, float> ? T(3e38) : T(1e308);
  EXPECT_EQ(rotation_vector_from_axis_angle(AxisAngle<T>{{T(0.5), T(0), T(0)}, huge}),
            (Vec3<T>{huge, T(0), T(0)}));
  const Vec3<T> phi_big =
      rotation_vector_from_axis_angle(AxisAngle<T>{{T(0.25), T(0.25), T(0)}, L::max()});
  EXPECT_TRUE(is_finite(phi_big));
  EXPECT_NEAR(double(phi_big.x) / double(L::max()), std::sqrt(0.5), 4 * eps);
  // Axis-angle of rotation vectors whose |phi|^2 under- or overflows.
  const AxisAngle<T> small = axis_angle_from_rotation_vector(Vec3<T>{T(0), tiny, T(0)});
  EXPECT_EQ(small.axis, (Vec3<T>{T(0), T(1), T(0)}));
  EXPECT_NEAR(double(small.angle_rad) / double(tiny), 1.0, 2 * eps);
  const AxisAngle<T> denorm = axis_angle_from_rotation_vector(Vec3<T>{L::denorm_min(), T(0), T(0)});
  EXPECT_EQ(denorm.axis, (Vec3<T>{T(1), T(0), T(0)}));
  EXPECT_EQ(denorm.angle_rad, L::denorm_min());
  const AxisAngle<T> large = axis_angle_from_rotation_vector(Vec3<T>{huge / 4, huge / 4, T(0)});
  EXPECT_NEAR(double(large.axis.x), std::sqrt(0.5), 2 * eps);
  EXPECT_NEAR(double(large.angle_rad) / (double(huge / 4) * std::sqrt(2.0)), 1.0, 4 * eps);
  // |phi| itself beyond the largest T: saturated, never Inf.
  const AxisAngle<T> beyond =
      axis_angle_from_rotation_vector(Vec3<T>{L::max(), L::max(), L::max()});
  EXPECT_EQ(beyond.angle_rad, L::max());
  EXPECT_NEAR(double(beyond.axis.z), 1 / std::sqrt(3.0), 2 * eps);
  // Euler angles of a tiny quaternion are those of its direction.
  const Quat<T> unit = quat_cast<T>(quat_from_rotation_vector(Vec3<double>{0.3, -1.1, 2.0}));
  const EulerConvention zyx{EulerAxes::zyx, EulerFrame::body};
  const EulerAngles<T> e_unit = euler_from_quat(unit, zyx);
  const EulerAngles<T> e_tiny = euler_from_quat(tiny * unit, zyx);
  EXPECT_NEAR(double(e_tiny.a1), double(e_unit.a1), 8 * eps);
  EXPECT_NEAR(double(e_tiny.a3), double(e_unit.a3), 8 * eps);
}

TEST(RotationTest, QuaternionAndMatrixAgreeOnEveryVector) {
  for (int i = 0; i < 1000; ++i) {
    const Quat<double> q = test::random_unit_quat();
    const Mat3<double> r = matrix_from_quat(q);
    const Vec3<double> v = test::random_unit_vec();
    const Vec3<double> by_q = rotate(q, v);
    const Vec3<double> by_r = r * v;
    EXPECT_NEAR(by_q.x, by_r.x, kDoubleRoundTrip);
    EXPECT_NEAR(by_q.y, by_r.y, kDoubleRoundTrip);
    EXPECT_NEAR(by_q.z, by_r.z, kDoubleRoundTrip);
    // Orthonormal with determinant +1.
    const Mat3<double> rrt = r * transpose(r);
    EXPECT_LE(max_abs_difference(rrt, Mat3<double>::identity()), kDoubleRoundTrip);
    EXPECT_NEAR(dot(cross(r.column(0), r.column(1)), r.column(2)), 1.0, kDoubleRoundTrip);
  }
}

TEST(RotationTest, MatrixToQuaternionRoundTripCoversAllFourBranches) {
  // Rotations by near pi about each axis force the x, y and z branches; small
  // rotations force the trace branch.
  std::vector<Quat<double>> cases;
  for (const Vec3<double>& phi : hard_rotation_vectors())
    cases.push_back(quat_from_rotation_vector(phi));
  for (int i = 0; i < 1000; ++i) cases.push_back(test::random_unit_quat());
  for (const Quat<double>& q : cases) {
    const Quat<double> back = quat_from_matrix(matrix_from_quat(q));
    EXPECT_LE(reference_angle_between(q, back), kDoubleRoundTrip);
    EXPECT_GE(back.w, 0.0);
    EXPECT_NEAR(squared_norm(back), 1.0, kDoubleRoundTrip);
  }
}

TEST(RotationTest, RodriguesAndQuaternionRoutesAgree) {
  for (const Vec3<double>& phi : hard_rotation_vectors()) {
    const Mat3<double> a = matrix_from_rotation_vector(phi);
    const Mat3<double> b = matrix_from_quat(quat_from_rotation_vector(phi));
    EXPECT_LE(max_abs_difference(a, b), kDoubleRoundTrip);
  }
  const Vec3<double> n{0.48, -0.6, 0.64};
  const Vec3<double> back = rotation_vector_from_matrix(matrix_from_rotation_vector(0.7 * n));
  EXPECT_NEAR(back.x, 0.7 * n.x, kDoubleRoundTrip);
  EXPECT_NEAR(back.y, 0.7 * n.y, kDoubleRoundTrip);
}

TEST(RotationTest, AxisAngleRoundTrips) {
  const AxisAngle<double> aa = axis_angle_from_rotation_vector(Vec3<double>{0, 0, -2.0});
  EXPECT_NEAR(aa.angle_rad, 2.0, kDoubleRoundTrip);
  EXPECT_NEAR(aa.axis.z, -1.0, kDoubleRoundTrip);
  const AxisAngle<double> zero = axis_angle_from_rotation_vector(Vec3<double>{});
  EXPECT_EQ(zero.angle_rad, 0.0);
  EXPECT_EQ(zero.axis, (Vec3<double>{1, 0, 0}));  // documented choice
  // A non-unit axis is normalised.
  const Vec3<double> phi = rotation_vector_from_axis_angle(AxisAngle<double>{{0, 3, 4}, 0.5});
  EXPECT_NEAR(phi.y, 0.3, kDoubleRoundTrip);
  EXPECT_NEAR(phi.z, 0.4, kDoubleRoundTrip);
  EXPECT_EQ(rotation_vector_from_axis_angle(AxisAngle<double>{{0, 0, 0}, 1.0}), (Vec3<double>{}));
  for (int i = 0; i < 500; ++i) {
    const Quat<double> q = test::random_unit_quat();
    const AxisAngle<double> a = axis_angle_from_quat(q);
    EXPECT_GE(a.angle_rad, 0.0);
    EXPECT_LE(a.angle_rad, M_PI);
    EXPECT_LE(reference_angle_between(q, quat_from_axis_angle(a)), kDoubleRoundTrip);
  }
}

TEST(RotationTest, AngleBetweenIsAccurateNearZeroAndPi) {
  const Quat<double> q = test::random_unit_quat();
  for (double angle : {1e-12, 1e-8, 1e-3, 1.0, 3.0, M_PI}) {
    const Quat<double> r = q * quat_from_rotation_vector(angle * Vec3<double>{0.6, 0.0, 0.8});
    EXPECT_NEAR(angle_between(q, r), angle, kDoubleRoundTrip * (1 + angle)) << angle;
    EXPECT_NEAR(angle_between(q, -r), angle, kDoubleRoundTrip * (1 + angle)) << angle;
  }
}

TEST(RotationTest, FloatInstantiationMatchesDouble) {
  for (const Vec3<double>& phi : hard_rotation_vectors()) {
    const Quat<double> qd = quat_from_rotation_vector(phi);
    const Quat<float> qf = quat_from_rotation_vector(vec3_cast<float>(phi));
    EXPECT_LE(reference_angle_between(qd, quat_cast<double>(qf)), kFloatRoundTrip);
    const Quat<float> qm = quat_from_matrix(matrix_from_quat(qf));
    EXPECT_LE(reference_angle_between(qd, quat_cast<double>(qm)), kFloatRoundTrip);
    const Vec3<float> back = rotation_vector_from_quat(qf);
    if (dot(phi, phi) < (M_PI - 1e-3) * (M_PI - 1e-3)) {
      EXPECT_NEAR(back.x, phi.x, kFloatRoundTrip * 4);
      EXPECT_NEAR(back.y, phi.y, kFloatRoundTrip * 4);
      EXPECT_NEAR(back.z, phi.z, kFloatRoundTrip * 4);
    }
  }
}

TEST(RotationTest, HalfAngleSeriesAndGeneralPathMeetAtTheThreshold) {
  for (double limit : {static_cast<double>(half_angle_series_limit_sq<double>)}) {
    const HalfAngle<double> below = half_angle_series(limit);
    const double theta = std::sqrt(limit);
    EXPECT_NEAR(below.cos_half, std::cos(theta / 2), eps_of<double>());
    EXPECT_NEAR(below.sin_half_over_theta, std::sin(theta / 2) / theta, eps_of<double>());
  }
  const double limit_f = static_cast<double>(half_angle_series_limit_sq<float>);
  const HalfAngle<float> f = half_angle_series(half_angle_series_limit_sq<float>);
  EXPECT_NEAR(f.cos_half, std::cos(std::sqrt(limit_f) / 2), 2 * eps_of<float>());
  EXPECT_NEAR(f.sin_half_over_theta, std::sin(std::sqrt(limit_f) / 2) / std::sqrt(limit_f),
              2 * eps_of<float>());
  // The limit is derived from the type: float covers far larger steps.
  EXPECT_GT(half_angle_series_limit_sq<float>, 0.5f);
  EXPECT_GT(half_angle_series_limit_sq<double>, 0.1);
  // Out-of-contract arguments give the identity factors, never NaN.
  EXPECT_EQ(half_angle(-1.0).cos_half, 1.0);
  EXPECT_EQ(half_angle(std::numeric_limits<double>::quiet_NaN()).sin_half_over_theta, 0.5);
}

}  // namespace
}  // namespace sora
