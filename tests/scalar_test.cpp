// SPDX-License-Identifier: MIT
// The core's own sqrt / sincos / atan2 against libm (double references).
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "sora/scalar.hpp"
#include "test_support.hpp"

namespace sora {
namespace {

using test::eps_of;

// sqrt: Newton's last step is correctly rounded or 1 ulp off.
constexpr double kSqrtMaxUlps = 1.0;
// sincos: polynomial truncation < 0.5 ulp plus ~2 ulps of Horner rounding in
// the reduced range; the value is compared in absolute terms (|result| <= 1).
constexpr double kSinCosMaxAbsEps = 2.0;
// atan2: result up to pi, series + reduction rounding: 2 ulps of pi.
constexpr double kAtan2MaxAbsEps = 2.0 * M_PI;

template <typename T>
class ScalarTest : public ::testing::Test {};
using ScalarTypes = ::testing::Types<float, double>;
TYPED_TEST_SUITE(ScalarTest, ScalarTypes);

TYPED_TEST(ScalarTest, SqrtMatchesLibmAcrossTheExponentRange) {
  using T = TypeParam;
  const double tol = kSqrtMaxUlps * eps_of<T>();
  double worst = 0;
  // Geometric sweep in double (a T multiply by 1.01 would stall on the
  // smallest subnormals), each point rounded to T.
  for (double xd = static_cast<double>(std::numeric_limits<T>::min());
       xd < static_cast<double>(std::numeric_limits<T>::max()) / 1.01; xd *= 1.01) {
    const T x = static_cast<T>(xd);
    const double ref = std::sqrt(static_cast<double>(x));
    worst = std::max(worst, std::fabs(static_cast<double>(sora::sqrt(x)) - ref) / ref);
  }
  EXPECT_LE(worst, tol);
  // Dense sweep of one binade pair, where the linear first guess is worst.
  for (T x = T(0.5); x < T(2); x += T(1) / T(4096)) {
    const double ref = std::sqrt(static_cast<double>(x));
    EXPECT_LE(std::fabs(static_cast<double>(sora::sqrt(x)) - ref) / ref, tol) << x;
  }
}

TYPED_TEST(ScalarTest, SqrtEdgeCases) {
  using T = TypeParam;
  using L = std::numeric_limits<T>;
  EXPECT_EQ(sora::sqrt(T(0)), T(0));
  EXPECT_TRUE(std::signbit(sora::sqrt(-T(0))));
  EXPECT_TRUE(std::isnan(sora::sqrt(T(-1))));
  EXPECT_TRUE(std::isnan(sora::sqrt(-L::infinity())));
  EXPECT_TRUE(std::isnan(sora::sqrt(L::quiet_NaN())));
  EXPECT_EQ(sora::sqrt(L::infinity()), L::infinity());
  EXPECT_EQ(sora::sqrt(T(4)), T(2));
  EXPECT_EQ(sora::sqrt(T(1)), T(1));
  const double big = std::sqrt(static_cast<double>(L::max()));
  EXPECT_NEAR(static_cast<double>(sora::sqrt(L::max())), big, big * eps_of<T>());
  const double tiny = std::sqrt(static_cast<double>(L::denorm_min()));
  EXPECT_NEAR(static_cast<double>(sora::sqrt(L::denorm_min())), tiny, tiny * eps_of<T>());
}

TYPED_TEST(ScalarTest, SinCosMatchLibmOverManyTurns) {
  using T = TypeParam;
  const double tol = kSinCosMaxAbsEps * eps_of<T>();
  double worst = 0;
  for (int i = -200000; i <= 200000; ++i) {
    const T x = static_cast<T>(i) * T(0.0005);  // [-100, 100] rad
    const SinCos<T> sc = sora::sincos(x);
    const double xd = static_cast<double>(x);
    worst = std::max(worst, std::fabs(static_cast<double>(sc.sin) - std::sin(xd)));
    worst = std::max(worst, std::fabs(static_cast<double>(sc.cos) - std::cos(xd)));
  }
  EXPECT_LE(worst, tol);
}

TYPED_TEST(ScalarTest, SinCosAtQuadrantBoundariesAndEdges) {
  using T = TypeParam;
  const double tol = kSinCosMaxAbsEps * eps_of<T>();
  for (int k = -8; k <= 8; ++k) {
    for (T off : {T(0), std::numeric_limits<T>::epsilon(), -std::numeric_limits<T>::epsilon()}) {
      const T x = static_cast<T>(k) * Constants<T>::half_pi + off;
      const double xd = static_cast<double>(x);
      EXPECT_NEAR(static_cast<double>(sora::sin(x)), std::sin(xd), tol) << x;
      EXPECT_NEAR(static_cast<double>(sora::cos(x)), std::cos(xd), tol) << x;
    }
  }
  EXPECT_EQ(sora::sin(T(0)), T(0));
  EXPECT_EQ(sora::cos(T(0)), T(1));
  EXPECT_EQ(sora::sin(T(1e-30)), T(1e-30));  // sin x = x below the first term
  EXPECT_TRUE(std::isnan(sora::sin(std::numeric_limits<T>::infinity())));
  EXPECT_TRUE(std::isnan(sora::cos(-std::numeric_limits<T>::infinity())));
  EXPECT_TRUE(std::isnan(sora::sin(std::numeric_limits<T>::quiet_NaN())));
  // Beyond the accurate range the result is still a bounded number.
  const SinCos<T> far = sora::sincos(T(1e30));
  EXPECT_LE(std::fabs(static_cast<double>(far.sin)), 1.0 + tol);
  EXPECT_LE(std::fabs(static_cast<double>(far.cos)), 1.0 + tol);
}

TYPED_TEST(ScalarTest, Atan2MatchesLibmInEveryQuadrant) {
  using T = TypeParam;
  const double tol = kAtan2MaxAbsEps * eps_of<T>();
  double worst = 0;
  for (int iy = -300; iy <= 300; ++iy) {
    for (int ix = -300; ix <= 300; ++ix) {
      const T y = static_cast<T>(iy) * T(0.01);
      const T x = static_cast<T>(ix) * T(0.01);
      const double ref = std::atan2(static_cast<double>(y), static_cast<double>(x));
      worst = std::max(worst, std::fabs(static_cast<double>(sora::atan2(y, x)) - ref));
    }
  }
  EXPECT_LE(worst, tol);
  // Extreme ratios.
  for (T r : {T(1e-30), T(1e-10), T(1e10), T(1e30)}) {
    EXPECT_NEAR(static_cast<double>(sora::atan2(r, T(1))), std::atan2(double(r), 1.0), tol);
    EXPECT_NEAR(static_cast<double>(sora::atan2(T(-1), r)), std::atan2(-1.0, double(r)), tol);
  }
}

TYPED_TEST(ScalarTest, Atan2SignedZerosAndInfinitiesFollowC) {
  using T = TypeParam;
  const T inf = std::numeric_limits<T>::infinity();
  const T specials[] = {T(0), -T(0), T(1), T(-1), inf, -inf};
  for (T y : specials) {
    for (T x : specials) {
      const double ref = std::atan2(static_cast<double>(y), static_cast<double>(x));
      const T got = sora::atan2(y, x);
      EXPECT_NEAR(static_cast<double>(got), ref, kAtan2MaxAbsEps * eps_of<T>()) << y << "," << x;
      EXPECT_EQ(std::signbit(got), std::signbit(ref)) << y << "," << x;
    }
  }
  EXPECT_TRUE(std::isnan(sora::atan2(std::numeric_limits<T>::quiet_NaN(), T(1))));
}

TEST(ScalarTest, IsFiniteWithoutLibm) {
  EXPECT_TRUE(is_finite(0.0));
  EXPECT_TRUE(is_finite(std::numeric_limits<double>::max()));
  EXPECT_TRUE(is_finite(std::numeric_limits<float>::denorm_min()));
  EXPECT_FALSE(is_finite(std::numeric_limits<double>::infinity()));
  EXPECT_FALSE(is_finite(-std::numeric_limits<float>::infinity()));
  EXPECT_FALSE(is_finite(std::numeric_limits<double>::quiet_NaN()));
}

// The functions are constexpr: usable for compile-time tables.
static_assert(sora::sqrt(16.0) == 4.0);
static_assert(sora::sincos(0.0).cos == 1.0);

}  // namespace
}  // namespace sora
