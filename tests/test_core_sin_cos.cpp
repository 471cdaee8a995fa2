// engine/core/sin_cos.hpp against libm's sin and cos over the angles the rigid interpolation meets
// (turns of up to several times 2 pi) and far beyond.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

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
