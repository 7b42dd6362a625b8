// A chi-square test of a direction sampler against the density it claims, shared by the lobe tests
// (layered_bsdf_test): sampled directions are binned over (cos θ, φ) cells of the upper hemisphere
// plus one cell for failed samples; each cell's expected count is the density integrated over it by
// the midpoint rule on sub × sub sub-cells of (θ, φ) (dω = sin θ dθ dφ: fine near the pole, where
// peaked lobes seen head-on put their mass), the failure cell's is 1 - ∫ pdf. Pearson's statistic with test_support's chi_square (pooled small cells).
#pragma once

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include "test_support.h"

namespace relief::test {

// pdf(Vec3f) -> float: the density; sample() -> std::optional<Vec3f>: one draw (nullopt = failed).
template <typename Pdf, typename Sample>
ChiSquare hemisphere_sampling_chi_square(Pdf pdf, Sample sample, int n_samples, double significance, int n_cos = 10,
                                         int n_phi = 20, int sub = 16) {
  std::vector<double> expected(n_cos * n_phi + 1, 0.0), observed(n_cos * n_phi + 1, 0.0);
  double total = 0;
  const double dp = 2 * kPiD / n_phi / sub;
  for (int i = 0; i < n_cos; ++i) {
    const double ta = std::acos(1.0 - double(i) / n_cos), tb = std::acos(1.0 - double(i + 1) / n_cos);
    const double dt = (tb - ta) / sub;
    for (int j = 0; j < n_phi; ++j) {
      double sum = 0;
      for (int a = 0; a < sub; ++a) {
        const double th = ta + (a + 0.5) * dt, st = std::sin(th);
        for (int b = 0; b < sub; ++b) sum += st * pdf(spherical(th, 2 * kPiD * (j + (b + 0.5) / sub) / n_phi));
      }
      expected[i * n_phi + j] = sum * dt * dp * n_samples;
      total += sum * dt * dp;
    }
  }
  expected[n_cos * n_phi] = std::max(0.0, 1.0 - total) * n_samples;
  for (int k = 0; k < n_samples; ++k) {
    const std::optional<Vec3f> w = sample();
    if (!w) {
      observed[n_cos * n_phi] += 1;
      continue;
    }
    const int i = std::clamp(int((1.0 - w->z) * n_cos), 0, n_cos - 1);
    double a = std::atan2(double(w->y), double(w->x));
    if (a < 0) a += 2 * kPiD;
    const int j = std::clamp(int(a / (2 * kPiD) * n_phi), 0, n_phi - 1);
    observed[i * n_phi + j] += 1;
  }
  return chi_square(observed, expected, significance);
}

}  // namespace relief::test
