// engine/core/sin_cos.hpp against libm's sin and cos over the angles the rigid interpolation meets
// (turns of up to several times 2 pi) and far beyond, and its vectorized form against its scalar one.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "engine/core/sin_cos.hpp"

TEST(SinCos, WithinTwoUlpOfLibm) {
  std::mt19937_64 rng(1);
  for (double range : {1.0, 10.0, 100.0, 1e4, 1e6, 1e9}) {  // beyond 1e6: libm's own
    std::uniform_real_distribution<double> u(-range, range);
    double worst = 0.0;
    for (int i = 0; i < 200000; ++i) {
      const double x = u(rng);
      double s, c;
      mm::sin_cos(x, s, c);
      // Error in units of the last place of a value of magnitude 1 (sin and cos are bounded by 1).
      worst = std::max({worst, std::abs(s - std::sin(x)) / 0x1p-53, std::abs(c - std::cos(x)) / 0x1p-53});
    }
    EXPECT_LE(worst, 2.0) << "|x| < " << range;
  }
}

TEST(SinCos, ExactAtZeroAndSignsInEveryQuadrant) {
  double s, c;
  mm::sin_cos(0.0, s, c);
  EXPECT_EQ(s, 0.0);
  EXPECT_EQ(c, 1.0);
  for (int q = -8; q <= 8; ++q) {
    const double x = q * M_PI / 2 + 0.3;
    mm::sin_cos(x, s, c);
    EXPECT_NEAR(s, std::sin(x), 1e-15) << q;
    EXPECT_NEAR(c, std::cos(x), 1e-15) << q;
  }
}

// The vectorized form (the rigid interpolation's right-hand sides) against the scalar one, bit for bit:
// every quadrant, both signs, the quadrant boundaries, and the libm range beyond 1e6 (NaN included).
TEST(SinCos, EightAtOnceAreTheScalarBits) {
  std::mt19937_64 rng(2);
  std::vector<double> x;
  for (int q = -9; q <= 9; ++q)
    for (double d : {-1e-17, 0.0, 1e-17, 0.5, -0.5, M_PI / 4})
      x.push_back(q * M_PI / 2 + d);
  for (double range : {10.0, 1e3, 1e7}) {
    std::uniform_real_distribution<double> u(-range, range);
    for (int i = 0; i < 20000; ++i) x.push_back(u(rng));
  }
  x.push_back(std::nan(""));
  x.push_back(-0.0);
  x.push_back(1e6);
  while (x.size() % 8) x.push_back(1.0);
  for (size_t i = 0; i < x.size(); i += 8) {
    double s[8], c[8];
    mm::sin_cos<8>(&x[i], s, c);
    for (int k = 0; k < 8; ++k) {
      double s1, c1;
      mm::sin_cos(x[i + k], s1, c1);
      ASSERT_EQ(std::memcmp(&s[k], &s1, sizeof s1), 0) << "sin " << x[i + k];
      ASSERT_EQ(std::memcmp(&c[k], &c1, sizeof c1), 0) << "cos " << x[i + k];
    }
  }
}
