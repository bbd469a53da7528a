// SPDX-License-Identifier: MIT
// Each item of sora/conventions.hpp, checked numerically.
#include <cmath>

#include <gtest/gtest.h>

#include "sora/sora.hpp"
#include "test_support.hpp"

namespace sora {
namespace {

constexpr double kTol = 8 * test::eps_of<double>();  // a few roundings

void expect_vec_near(const Vec3<double>& a, const Vec3<double>& b) {
  EXPECT_NEAR(a.x, b.x, kTol);
  EXPECT_NEAR(a.y, b.y, kTol);
  EXPECT_NEAR(a.z, b.z, kTol);
}

TEST(ConventionsTest, HamiltonProductRules) {
  const Quat<double> i{0, 1, 0, 0}, j{0, 0, 1, 0}, k{0, 0, 0, 1}, minus_one{-1, 0, 0, 0};
  EXPECT_EQ(i * j, k);
  EXPECT_EQ(j * k, i);
  EXPECT_EQ(k * i, j);
  EXPECT_EQ(i * i, minus_one);
  EXPECT_EQ(i * j * k, minus_one);  // ijk = -1: Hamilton, not JPL
}

TEST(ConventionsTest, QuaternionMapsBodyToReference) {
  // 90 deg about z: the body x axis points along reference y.
  const Quat<double> q = quat_from_rotation_vector(Vec3<double>{0, 0, M_PI / 2});
  expect_vec_near(rotate(q, Vec3<double>{1, 0, 0}), Vec3<double>{0, 1, 0});
  // rotate() is q (x) v (x) q*.
  const Vec3<double> v{0.3, -1.2, 2.0};
  const Quat<double> qvq = q * Quat<double>{0, v.x, v.y, v.z} * conjugate(q);
  expect_vec_near(rotate(q, v), qvq.vec());
}

TEST(ConventionsTest, MatrixColumnsAreBodyAxesInTheReferenceFrame) {
  const Quat<double> q = test::random_unit_quat();
  const Mat3<double> r = matrix_from_quat(q);
  expect_vec_near(r.column(0), rotate(q, Vec3<double>{1, 0, 0}));
  expect_vec_near(r.column(1), rotate(q, Vec3<double>{0, 1, 0}));
  expect_vec_near(r.column(2), rotate(q, Vec3<double>{0, 0, 1}));
}

TEST(ConventionsTest, BodyStepRotatesAboutTheBodyAxisReferenceStepAboutTheReferenceAxis) {
  // Start yawed 90 deg (body x = reference y). A roll-rate sample about body
  // x turns the body about reference y; the same sample as a reference-frame
  // rate turns it about reference x.
  const Quat<double> yaw90 = quat_from_rotation_vector(Vec3<double>{0, 0, M_PI / 2});
  SoraIntegrator<double> body(yaw90), ref(yaw90);
  const Vec3<double> roll{M_PI / 2, 0, 0};
  ASSERT_EQ(body.update(roll, 1.0), Status::ok);
  ASSERT_EQ(ref.update_reference(roll, 1.0), Status::ok);
  const Quat<double> about_ref_y = quat_from_rotation_vector(Vec3<double>{0, M_PI / 2, 0}) * yaw90;
  const Quat<double> about_ref_x = quat_from_rotation_vector(Vec3<double>{M_PI / 2, 0, 0}) * yaw90;
  EXPECT_LE(angle_between(body.orientation(), about_ref_y), kTol);
  EXPECT_LE(angle_between(ref.orientation(), about_ref_x), kTol);
  // Formally: body step is q (x) exp(phi/2), reference step exp(phi/2) (x) q.
  const Quat<double> dq = quat_from_rotation_vector(roll);
  EXPECT_LE(angle_between(body.orientation(), yaw90 * dq), kTol);
  EXPECT_LE(angle_between(ref.orientation(), dq * yaw90), kTol);
}

TEST(ConventionsTest, SoraVectorIsRateTimesDt) {
  // A gyro reading (rad/s) held for dt seconds rotates by |w| dt about w/|w|.
  SoraIntegrator<double> integ;
  const Vec3<double> rate_rad_s{0.75, 0.90, 0.60};
  ASSERT_EQ(integ.update(rate_rad_s, 1.0), Status::ok);
  const AxisAngle<double> aa = axis_angle_from_quat(integ.orientation());
  const double theta = std::sqrt(dot(rate_rad_s, rate_rad_s));
  EXPECT_NEAR(aa.angle_rad, theta, kTol);
  expect_vec_near(aa.axis, (1.0 / theta) * rate_rad_s);
}

}  // namespace
}  // namespace sora
