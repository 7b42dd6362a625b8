// The polynomial atan2 and acos (math/fast_inverse_trig.h) against double-precision libm over their
// whole domains: dense sweeps plus the floats next to the ends and the reduction's seams, and the
// signed-zero and axis cases of atan2. The bound asserted is the one the header states.
#include "relief/math/fast_inverse_trig.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

namespace relief {
namespace {

constexpr double kBound = 4e-7;  // radians, fast_inverse_trig.h

TEST(FastInverseTrig, Atan2WithinBoundAllAround) {
  double worst = 0;
  const int n = 2000000;
  for (double scale : {1.0, 1e-30, 3e25}) {
    for (int k = 0; k <= n; ++k) {
      const double t = -M_PI + 2 * M_PI * k / n;
      const float y = float(scale * std::sin(t)), x = float(scale * std::cos(t));
      const double err = std::fabs(double(fast_atan2(y, x)) - std::atan2(double(y), double(x)));
      worst = std::max(worst, err);
      ASSERT_LE(err, kBound) << "atan2(" << y << ", " << x << ")";
    }
  }
  // The reduction's seams at tan(π/8) and tan(3π/8), float by float.
  for (double seam : {std::tan(M_PI / 8), std::tan(3 * M_PI / 8)}) {
    float y = float(seam);
    for (int k = 0; k < 20000; ++k) y = std::nextafter(y, 0.f);
    for (int k = 0; k < 40000; ++k, y = std::nextafter(y, 10.f)) {
      for (float x : {1.f, -1.f}) {
        const double err = std::fabs(double(fast_atan2(y, x)) - std::atan2(double(y), double(x)));
        worst = std::max(worst, err);
        ASSERT_LE(err, kBound) << "atan2(" << y << ", " << x << ")";
      }
    }
  }
  std::printf("fast_atan2: max error %.3g rad\n", worst);
}

TEST(FastInverseTrig, Atan2ZerosAxesAndNaN) {
  // atan2's values for signed zeros (C99 Annex F.9.1.4) and on the axes.
  EXPECT_EQ(fast_atan2(0.f, 1.f), 0.f);
  EXPECT_TRUE(std::signbit(fast_atan2(-0.f, 1.f)));
  EXPECT_EQ(fast_atan2(0.f, 0.f), 0.f);
  EXPECT_TRUE(std::signbit(fast_atan2(-0.f, 0.f)));
  EXPECT_FLOAT_EQ(fast_atan2(0.f, -0.f), float(M_PI));
  EXPECT_FLOAT_EQ(fast_atan2(-0.f, -0.f), -float(M_PI));
  EXPECT_FLOAT_EQ(fast_atan2(0.f, -1.f), float(M_PI));
  EXPECT_FLOAT_EQ(fast_atan2(-0.f, -1.f), -float(M_PI));
  EXPECT_FLOAT_EQ(fast_atan2(1.f, 0.f), float(M_PI / 2));
  EXPECT_FLOAT_EQ(fast_atan2(1.f, -0.f), float(M_PI / 2));
  EXPECT_FLOAT_EQ(fast_atan2(-1.f, 0.f), -float(M_PI / 2));
  EXPECT_TRUE(std::isnan(fast_atan2(NAN, 1.f)));
  EXPECT_TRUE(std::isnan(fast_atan2(1.f, NAN)));
  EXPECT_TRUE(std::isnan(fast_atan2(NAN, 0.f)));
}

TEST(FastInverseTrig, AcosWithinBoundOnMinusOneToOne) {
  double worst = 0;
  std::vector<float> xs;
  const int n = 4000000;
  for (int k = 0; k <= n; ++k) xs.push_back(float(-1.0 + 2.0 * k / n));
  // The floats next to ±1 (acos' square-root end) and around 0.
  for (float start : {1.f, -1.f}) {
    float x = start;
    for (int k = 0; k < 100000; ++k, x = std::nextafter(x, 0.f)) xs.push_back(x);
  }
  float x = -1e-3f;
  for (int k = 0; k < 100000; ++k, x = std::nextafter(x, 1.f)) xs.push_back(x);
  for (float v : xs) {
    const double err = std::fabs(double(fast_acos(v)) - std::acos(double(v)));
    worst = std::max(worst, err);
    ASSERT_LE(err, kBound) << "acos(" << v << ")";
  }
  EXPECT_EQ(fast_acos(1.f), 0.f);
  EXPECT_FLOAT_EQ(fast_acos(-1.f), float(M_PI));
  EXPECT_TRUE(std::isnan(fast_acos(NAN)));
  std::printf("fast_acos: max error %.3g rad\n", worst);
}

}  // namespace
}  // namespace relief
