// sim/math/sincos.hpp against long-double sinl/cosl: within 2 ulp over the range
// joint angles take, bit for bit the same in the vector loop as one by one,
// odd and even exactly, and std::sin/cos beyond the reduction's range.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "sim/math/sincos.hpp"

namespace loopsim {
namespace {

// |a - b| in units of the last place of b (at least the ulp of 2^-1022).
double ulps(double a, long double b) {
  const double bd = static_cast<double>(b);
  const double ulp = std::nextafter(std::abs(bd), INFINITY) - std::abs(bd);
  return static_cast<double>(std::abs(static_cast<long double>(a) - b)) / std::max(ulp, 4.9e-324);
}

TEST(SinCos, WithinTwoUlpOfTheCorrectlyRoundedValue) {
  std::mt19937_64 rng(7);
  for (double range : {0.8, 4.0, 100.0, 1e4, 9e7}) {
    std::uniform_real_distribution<double> u(-range, range);
    double worst_s = 0.0, worst_c = 0.0;
    for (int i = 0; i < 200000; ++i) {
      const double x = u(rng);
      double s, c;
      sin_cos(x, s, c);
      const long double xl = x;
      worst_s = std::max(worst_s, ulps(s, std::sin(xl)));
      worst_c = std::max(worst_c, ulps(c, std::cos(xl)));
    }
    EXPECT_LT(worst_s, 2.0) << "range " << range;
    EXPECT_LT(worst_c, 2.0) << "range " << range;
  }
}

TEST(SinCos, QuadrantBoundariesAndSpecialValues) {
  // near multiples of pi/4, where the reduction switches quadrant
  for (int k = -40; k <= 40; ++k) {
    for (double dx : {-1e-9, 0.0, 1e-9}) {
      const double x = k * 0.78539816339744830962 + dx;
      double s, c;
      sin_cos(x, s, c);
      EXPECT_NEAR(s, std::sin(x), 4e-16) << x;
      EXPECT_NEAR(c, std::cos(x), 4e-16) << x;
    }
  }
  double s, c;
  sin_cos(0.0, s, c);
  EXPECT_EQ(s, 0.0);
  EXPECT_EQ(c, 1.0);
  sin_cos(std::nan(""), s, c);
  EXPECT_TRUE(std::isnan(s) && std::isnan(c));
  sin_cos(INFINITY, s, c);
  EXPECT_TRUE(std::isnan(s) && std::isnan(c));
  for (double big : {1e8, -3.5e12, 1e300}) {  // beyond the reduction: the library's values
    sin_cos(big, s, c);
    EXPECT_EQ(s, std::sin(big));
    EXPECT_EQ(c, std::cos(big));
  }
}

TEST(SinCos, OddEvenAndTheVectorLoopGiveTheSameBits) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-30.0, 30.0);
  constexpr int n = 36;
  double x[n], s[n], c[n];
  for (int trial = 0; trial < 2000; ++trial) {
    for (int i = 0; i < n; ++i) x[i] = u(rng);
    if (trial % 7 == 0) x[trial % n] = 2e9;  // one beyond the reduction's range
    sin_cos_all<n>(x, s, c);
    for (int i = 0; i < n; ++i) {
      double s1, c1, s2, c2;
      sin_cos(x[i], s1, c1);
      sin_cos(-x[i], s2, c2);
      ASSERT_EQ(s[i], s1) << x[i];
      ASSERT_EQ(c[i], c1) << x[i];
      ASSERT_EQ(s2, -s1) << x[i];
      ASSERT_EQ(c2, c1) << x[i];
    }
  }
}

}  // namespace
}  // namespace loopsim
