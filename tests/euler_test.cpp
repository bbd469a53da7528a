// SPDX-License-Identifier: MIT
// Euler angles: all 24 conventions, against an independent matrix product.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "sora/euler.hpp"
#include "test_support.hpp"

namespace sora {
namespace {

using test::eps_of;
using test::reference_angle_between;

// Round trips through Euler angles: a few atan2/sqrt roundings of O(1) values.
constexpr double kRoundTrip = 32 * eps_of<double>();
// Angle comparisons away from gimbal lock: the outer angles' condition number
// is 1/cos(a2) (Tait–Bryan) or 1/sin(a2) (proper); cases below keep it <= 20.
constexpr double kAngleRoundTrip = 20 * kRoundTrip;
constexpr double kFloatRoundTrip = 32 * eps_of<float>();

struct Case {
  EulerAxes axes;
  EulerFrame frame;
};

std::vector<Case> all_conventions() {
  std::vector<Case> out;
  for (EulerAxes a : all_euler_axes) {
    out.push_back({a, EulerFrame::reference});
    out.push_back({a, EulerFrame::body});
  }
  return out;
}

std::string name(const Case& c) {
  return std::string(to_string(c.axes)) + (c.frame == EulerFrame::body ? "/body" : "/reference");
}

// Elementary rotation matrix about coordinate axis 0/1/2, built with libm.
Mat3<double> elementary(int axis, double a) {
  const double c = std::cos(a), s = std::sin(a);
  Mat3<double> r;
  const int i = (axis + 1) % 3, j = (axis + 2) % 3;
  r.m[i][i] = c;
  r.m[i][j] = -s;
  r.m[j][i] = s;
  r.m[j][j] = c;
  return r;
}

// Independent construction: extrinsic = later rotations multiply on the left;
// intrinsic = later rotations about the moved axes multiply on the right.
Mat3<double> reference_matrix(const EulerAngles<double>& e, const Case& c) {
  const EulerAxisIndices ax = axis_indices(c.axes);
  const Mat3<double> r1 = elementary(ax.first, e.a1);
  const Mat3<double> r2 = elementary(ax.second, e.a2);
  const Mat3<double> r3 = elementary(ax.third, e.a3);
  return c.frame == EulerFrame::body ? r1 * r2 * r3 : r3 * r2 * r1;
}

// The middle angle at which each kind of sequence locks.
std::vector<double> lock_angles(EulerAxes axes) {
  if (axis_indices(axes).proper()) return {0.0, M_PI};
  return {-M_PI / 2, M_PI / 2};
}

TEST(EulerTest, EveryConventionMatchesTheIndependentMatrixProduct) {
  for (const Case& c : all_conventions()) {
    for (int n = 0; n < 200; ++n) {
      const EulerAngles<double> e{test::uniform(-M_PI, M_PI), test::uniform(-M_PI, M_PI),
                                  test::uniform(-M_PI, M_PI)};
      const Mat3<double> mine = matrix_from_euler(e, {c.axes, c.frame});
      EXPECT_LE(max_abs_difference(mine, reference_matrix(e, c)), kRoundTrip) << name(c);
    }
  }
}

TEST(EulerTest, QuaternionToEulerToQuaternionIsExact) {
  for (const Case& c : all_conventions()) {
    const EulerConvention conv{c.axes, c.frame};
    const bool proper = axis_indices(c.axes).proper();
    for (int n = 0; n < 1000; ++n) {
      const Quat<double> q = test::random_unit_quat();
      const EulerAngles<double> e = euler_from_quat(q, conv);
      EXPECT_LE(reference_angle_between(q, quat_from_euler(e, conv)), kRoundTrip) << name(c);
      // Documented ranges.
      EXPECT_GT(e.a1, -M_PI);
      EXPECT_LE(e.a1, M_PI);
      EXPECT_GT(e.a3, -M_PI);
      EXPECT_LE(e.a3, M_PI);
      if (proper) {
        EXPECT_GE(e.a2, 0.0);
        EXPECT_LE(e.a2, M_PI);
      } else {
        EXPECT_GE(e.a2, -M_PI / 2);
        EXPECT_LE(e.a2, M_PI / 2);
      }
    }
  }
}

TEST(EulerTest, AnglesInRangeComeBackUnchanged) {
  for (const Case& c : all_conventions()) {
    const EulerConvention conv{c.axes, c.frame};
    const bool proper = axis_indices(c.axes).proper();
    for (int n = 0; n < 500; ++n) {
      // Middle angle at least 0.05 rad from lock: condition number <= 20.
      const double mid = proper ? test::uniform(0.05, M_PI - 0.05)
                                : test::uniform(-M_PI / 2 + 0.05, M_PI / 2 - 0.05);
      const EulerAngles<double> e{test::uniform(-M_PI + 1e-3, M_PI), mid,
                                  test::uniform(-M_PI + 1e-3, M_PI)};
      const EulerAngles<double> back = euler_from_quat(quat_from_euler(e, conv), conv);
      EXPECT_NEAR(back.a1, e.a1, kAngleRoundTrip) << name(c);
      EXPECT_NEAR(back.a2, e.a2, kAngleRoundTrip) << name(c);
      EXPECT_NEAR(back.a3, e.a3, kAngleRoundTrip) << name(c);
    }
  }
}

TEST(EulerTest, GimbalLockSetsTheThirdAngleToZeroInEveryConvention) {
  for (const Case& c : all_conventions()) {
    const EulerConvention conv{c.axes, c.frame};
    for (double lock : lock_angles(c.axes)) {
      for (double a1 : {-2.5, -0.3, 0.0, 1.1, 3.0}) {
        for (double a3 : {-1.7, 0.0, 0.4, 2.9}) {
          const EulerAngles<double> e{a1, lock, a3};
          const Quat<double> q = quat_from_euler(e, conv);
          const EulerAngles<double> back = euler_from_quat(q, conv);
          EXPECT_FALSE(std::isnan(back.a1) || std::isnan(back.a2) || std::isnan(back.a3));
          EXPECT_EQ(back.a3, 0.0) << name(c) << " lock " << lock;
          EXPECT_NEAR(back.a2, lock, kRoundTrip) << name(c);
          EXPECT_LE(reference_angle_between(q, quat_from_euler(back, conv)), kRoundTrip)
              << name(c) << " lock " << lock << " a1 " << a1 << " a3 " << a3;
        }
      }
    }
  }
}

TEST(EulerTest, NearGimbalLockStillReproducesTheRotation) {
  for (const Case& c : all_conventions()) {
    const EulerConvention conv{c.axes, c.frame};
    for (double lock : lock_angles(c.axes)) {
      for (double offset : {1e-15, 1e-12, 1e-9, 1e-6}) {
        const double mid = lock + (lock > 0 ? -offset : offset);
        const Quat<double> q = quat_from_euler(EulerAngles<double>{0.7, mid, -1.2}, conv);
        const EulerAngles<double> back = euler_from_quat(q, conv);
        EXPECT_LE(reference_angle_between(q, quat_from_euler(back, conv)), kRoundTrip)
            << name(c) << " offset " << offset;
      }
    }
  }
}

TEST(EulerTest, BodySequenceEqualsReversedReferenceSequence) {
  const EulerAngles<double> e{0.3, -0.8, 2.1};
  const struct {
    EulerAxes body, reference;
  } pairs[] = {{EulerAxes::xyz, EulerAxes::zyx},
               {EulerAxes::xzy, EulerAxes::yzx},
               {EulerAxes::yxz, EulerAxes::zxy},
               {EulerAxes::zxz, EulerAxes::zxz}};
  for (const auto& p : pairs) {
    const Quat<double> a = quat_from_euler(e, {p.body, EulerFrame::body});
    const Quat<double> b = quat_from_euler(EulerAngles<double>{e.a3, e.a2, e.a1},
                                           {p.reference, EulerFrame::reference});
    EXPECT_LE(reference_angle_between(a, b), kRoundTrip);
  }
}

TEST(EulerTest, AerospaceYawPitchRollIsBodyZyx) {
  // Yaw 90 deg, then pitch 30 deg nose-up about the new body y: the nose
  // (body x) points along reference +y, tilted by pitch.
  const double pitch = M_PI / 6;
  const Quat<double> q = quat_from_euler(EulerAngles<double>{M_PI / 2, -pitch, 0.0},
                                         {EulerAxes::zyx, EulerFrame::body});
  const Vec3<double> nose = rotate(q, Vec3<double>{1, 0, 0});
  EXPECT_NEAR(nose.x, 0.0, kRoundTrip);
  EXPECT_NEAR(nose.y, std::cos(pitch), kRoundTrip);
  EXPECT_NEAR(nose.z, std::sin(pitch), kRoundTrip);  // y rotation by -pitch lifts +x
}

TEST(EulerTest, DegenerateInputsGiveZeros) {
  const EulerConvention conv{EulerAxes::zyx, EulerFrame::body};
  const EulerAngles<double> z = euler_from_quat(Quat<double>{0, 0, 0, 0}, conv);
  EXPECT_EQ(z.a1, 0.0);
  EXPECT_EQ(z.a2, 0.0);
  EXPECT_EQ(z.a3, 0.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const EulerAngles<double> n = euler_from_quat(Quat<double>{nan, 0, 0, 0}, conv);
  EXPECT_EQ(n.a1, 0.0);
  EXPECT_EQ(quat_from_euler(EulerAngles<double>{nan, 0, 0}, conv), Quat<double>::identity());
  // A non-unit quaternion gives the angles of its direction.
  const Quat<double> q = test::random_unit_quat();
  const EulerAngles<double> a = euler_from_quat(q, conv);
  const EulerAngles<double> b = euler_from_quat(7.0 * q, conv);
  EXPECT_NEAR(a.a1, b.a1, kAngleRoundTrip);
  EXPECT_NEAR(a.a2, b.a2, kAngleRoundTrip);
  EXPECT_NEAR(a.a3, b.a3, kAngleRoundTrip);
}

TEST(EulerTest, FloatRoundTrip) {
  for (const Case& c : all_conventions()) {
    const EulerConvention conv{c.axes, c.frame};
    for (int n = 0; n < 200; ++n) {
      const Quat<double> qd = test::random_unit_quat();
      const Quat<float> q = quat_cast<float>(qd);
      const EulerAngles<float> e = euler_from_quat(q, conv);
      EXPECT_LE(reference_angle_between(qd, quat_cast<double>(quat_from_euler(e, conv))),
                kFloatRoundTrip)
          << name(c);
    }
    for (double lock : lock_angles(c.axes)) {
      const Quat<float> q =
          quat_from_euler(EulerAngles<float>{0.5f, static_cast<float>(lock), 0.2f}, conv);
      const EulerAngles<float> e = euler_from_quat(q, conv);
      EXPECT_FALSE(std::isnan(e.a1) || std::isnan(e.a2) || std::isnan(e.a3)) << name(c);
      EXPECT_LE(reference_angle_between(quat_cast<double>(q),
                                        quat_cast<double>(quat_from_euler(e, conv))),
                kFloatRoundTrip)
          << name(c);
    }
  }
}

TEST(EulerTest, MatrixConversionsAgreeWithQuaternionOnes) {
  for (const Case& c : all_conventions()) {
    const EulerConvention conv{c.axes, c.frame};
    const Quat<double> q = test::random_unit_quat();
    const EulerAngles<double> a = euler_from_quat(q, conv);
    const EulerAngles<double> b = euler_from_matrix(matrix_from_quat(q), conv);
    EXPECT_NEAR(a.a1, b.a1, kAngleRoundTrip) << name(c);
    EXPECT_NEAR(a.a2, b.a2, kAngleRoundTrip) << name(c);
    EXPECT_NEAR(a.a3, b.a3, kAngleRoundTrip) << name(c);
  }
}

}  // namespace
}  // namespace sora
