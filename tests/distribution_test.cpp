// Tests of the sampling distributions (src/relief/math/distribution.h): discrete 1D tables,
// piecewise-constant 2D tables, the equirectangular mapping and environment sampler, and the warps.
#include "relief/math/distribution.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "test_support.h"

namespace relief {
namespace {

using test::kPiD;
using Rng = test::UniformRng;

using test::chi_square_critical;

// Pearson's statistic over cells with expected count >= 5 (the rest pooled); returns statistic and
// sets *dof.
double chi_square(const std::vector<double>& observed, const std::vector<double>& expected, int* dof) {
  double stat = 0, pool_o = 0, pool_e = 0;
  int cells = 0;
  for (size_t i = 0; i < observed.size(); ++i) {
    if (expected[i] < 5) {
      pool_o += observed[i];
      pool_e += expected[i];
      continue;
    }
    stat += (observed[i] - expected[i]) * (observed[i] - expected[i]) / expected[i];
    ++cells;
  }
  if (pool_e >= 5) {
    stat += (pool_o - pool_e) * (pool_o - pool_e) / pool_e;
    ++cells;
  }
  *dof = std::max(1, cells - 1);
  return stat;
}

// --- Distribution1D ---

TEST(Distribution1D, FrequenciesMatchWeights) {
  const std::vector<float> w = {1.f, 0.f, 3.f, 0.5f, 0.f, 2.f, 7.f, 0.f, 1e-3f, 4.f, 0.f};
  Distribution1D d(w);
  double total = 0;
  for (float x : w) total += x;
  EXPECT_NEAR(d.total(), total, 1e-5);
  ASSERT_EQ(d.size(), static_cast<int>(w.size()));
  const int n = 200000;
  Rng rng(2024);
  std::vector<double> counts(w.size(), 0.0), expected(w.size(), 0.0);
  double remap_sum = 0;
  for (int s = 0; s < n; ++s) {
    float mass = -1, ur = -1;
    int i = d.sample(rng.next(), &mass, &ur);
    ASSERT_GE(i, 0);
    ASSERT_LT(i, d.size());
    ASSERT_GT(w[static_cast<size_t>(i)], 0.f) << "sampled a zero-weight entry " << i;
    ASSERT_FLOAT_EQ(mass, d.pdf(i));
    ASSERT_GE(ur, 0.f);
    ASSERT_LT(ur, 1.f);
    remap_sum += ur;
    counts[static_cast<size_t>(i)] += 1;
  }
  for (size_t i = 0; i < w.size(); ++i) {
    expected[i] = n * w[i] / total;
    EXPECT_NEAR(d.pdf(static_cast<int>(i)), w[i] / total, 1e-6);
  }
  int dof = 0;
  const double stat = chi_square(counts, expected, &dof);
  const double crit = chi_square_critical(dof, 1e-3);
  std::printf("Distribution1D chi2 %.2f dof %d critical %.2f\n", stat, dof, crit);
  EXPECT_LT(stat, crit);
  // The remapped u is uniform: mean 1/2, standard error sqrt(1/12 / n).
  EXPECT_NEAR(remap_sum / n, 0.5, 4 * std::sqrt(1.0 / 12 / n));
}

TEST(Distribution1D, ZeroWeightsNeverSampledAtExtremes) {
  Distribution1D d({0.f, 0.f, 2.f, 0.f, 1e-30f, 1.f, 0.f, 0.f});
  const float us[] = {0.f, 1e-9f, 0.5f, 0.66666f, 0.6666667f, 0.9999f, 0x1.fffffep-1f, 1.f, 2.f, -1.f};
  for (float u : us) {
    int i = d.sample(u);
    EXPECT_TRUE(i == 2 || i == 4 || i == 5) << "u " << u << " -> " << i;
  }
  EXPECT_EQ(d.sample(0.f), 2);
  EXPECT_EQ(d.sample(0x1.fffffep-1f), 5);
  // Dense sweep of u.
  for (int k = 0; k <= 100000; ++k) {
    int i = d.sample(static_cast<float>(k) / 100000.f);
    ASSERT_TRUE(i == 2 || i == 4 || i == 5) << k;
  }
  EXPECT_EQ(d.pdf(0), 0.f);
  EXPECT_EQ(d.pdf(-1), 0.f);
  EXPECT_EQ(d.pdf(8), 0.f);
}

TEST(Distribution1D, AllZeroFallsBackToUniform) {
  Distribution1D d({0.f, 0.f, 0.f, 0.f});
  EXPECT_EQ(d.total(), 0.f);
  for (int i = 0; i < 4; ++i) EXPECT_FLOAT_EQ(d.pdf(i), 0.25f);
  EXPECT_EQ(d.sample(0.1f), 0);
  EXPECT_EQ(d.sample(0.3f), 1);
  EXPECT_EQ(d.sample(0.6f), 2);
  EXPECT_EQ(d.sample(0.99f), 3);
  float mass = 0, ur = 0;
  EXPECT_EQ(d.sample(0.375f, &mass, &ur), 1);
  EXPECT_FLOAT_EQ(mass, 0.25f);
  EXPECT_NEAR(ur, 0.5f, 1e-5f);
  // Negative / NaN weights count as zero.
  Distribution1D bad({-1.f, NAN, 2.f});
  EXPECT_EQ(bad.sample(0.f), 2);
  EXPECT_EQ(bad.sample(0.99f), 2);
  EXPECT_FLOAT_EQ(bad.pdf(2), 1.f);
  Distribution1D empty;
  EXPECT_EQ(empty.sample(0.5f), -1);
  EXPECT_EQ(empty.size(), 0);
}

// The guide table with its forward scan is a faster way to the same inverse CDF: sample() must
// return exactly the index and the remapped u of a plain binary search over the whole CDF (with the
// same fallback to the last weighted entry), over distributions of 1 to 700 entries with runs of
// zero weights, tiny weights next to huge ones (one guide cell spanning hundreds of entries), and
// at random u, at every CDF value and at its float neighbours.
TEST(Distribution1D, GuideTableEqualsBinarySearch) {
  Rng rng(77);
  int checked = 0, long_cells = 0;
  for (int t = 0; t < 400; ++t) {
    const int n = 1 + static_cast<int>(rng.next() * (t % 4 == 0 ? 700.f : 40.f));
    std::vector<float> w(static_cast<size_t>(n));
    const int kind = t % 5;
    for (int i = 0; i < n; ++i) {
      const float x = rng.next();
      if (kind == 0) w[size_t(i)] = x < 0.5f ? 0.f : x;                              // many zeros
      else if (kind == 1) w[size_t(i)] = i == n / 2 ? 1e6f : (x < 0.3f ? 0.f : 1e-3f * x);  // one huge
      else if (kind == 2) w[size_t(i)] = std::exp(40.f * (x - 0.5f));                // 17 decades
      else if (kind == 3) w[size_t(i)] = (i / 7) % 2 ? 0.f : x;                      // zero runs
      else w[size_t(i)] = x;
    }
    const Distribution1D d(w);
    const std::vector<float>& cdf = d.cdf();
    int last_nonzero = n - 1;
    if (d.total() > 0)
      while (!(w[size_t(last_nonzero)] > 0)) --last_nonzero;
    std::vector<float> us;
    for (int k = 0; k < 300; ++k) us.push_back(rng.next());
    for (float c : cdf)
      for (float x : {std::nextafter(c, -1.f), c, std::nextafter(c, 2.f)}) us.push_back(x);
    for (float u : us) {
      const float uc = std::min(std::max(u, 0.f), 0x1.fffffep-1f);
      int want = static_cast<int>(std::upper_bound(cdf.begin(), cdf.end(), uc) - cdf.begin()) - 1;
      if (want >= n || want > last_nonzero) want = last_nonzero;
      if (want < 0) want = 0;
      const float lo = cdf[size_t(want)], hi = cdf[size_t(want) + 1];
      const float want_u = hi > lo ? std::min(std::max((uc - lo) / (hi - lo), 0.f), 0x1.fffffep-1f) : 0.f;
      float got_u = -1, mass = -1;
      const int got = d.sample(u, &mass, &got_u);
      ASSERT_EQ(got, want) << "distribution " << t << " u " << u;
      ASSERT_EQ(got_u, want_u) << "distribution " << t << " u " << u;
      ASSERT_EQ(mass, d.pdf(got));
      ++checked;
      // Count lookups whose guide cell holds more than the scan's few entries.
      const int cell = std::min(static_cast<int>(uc * static_cast<float>(n)), n - 1);
      const int lo_i = static_cast<int>(std::upper_bound(cdf.begin(), cdf.end(), float(double(cell) / n)) - cdf.begin());
      const int hi_i = static_cast<int>(std::upper_bound(cdf.begin(), cdf.end(), float(double(cell + 1) / n)) - cdf.begin());
      if (hi_i - lo_i > 8) ++long_cells;
    }
  }
  EXPECT_GT(checked, 100000);
  EXPECT_GT(long_cells, 100);  // the binary-search continuation was exercised
}

// --- Distribution2D ---

std::vector<float> test_grid(int w, int h, unsigned seed) {
  Rng rng(seed);
  std::vector<float> g(static_cast<size_t>(w * h));
  for (float& x : g) x = rng.next() < 0.25f ? 0.f : rng.next() * 10.f;
  for (int x = 0; x < w; ++x) g[static_cast<size_t>(2 * w + x)] = 0.f;  // one empty row
  return g;
}

TEST(Distribution2D, PdfIntegratesToOne) {
  const int w = 7, h = 5;
  Distribution2D d(w, h, test_grid(w, h, 3));
  // Midpoint rule on a grid not aligned with the cells (only the boundary columns/rows see an error).
  const int n = 997;
  double sum = 0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) sum += d.pdf(Vec2f((i + 0.5f) / n, (j + 0.5f) / n));
  EXPECT_NEAR(sum / (double(n) * n), 1.0, 5e-3);
  // Exact on the cell centres: mean of the cell densities is 1.
  double cells = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) cells += d.pdf(Vec2f((x + 0.5f) / w, (y + 0.5f) / h));
  EXPECT_NEAR(cells / (w * h), 1.0, 1e-5);
}

TEST(Distribution2D, SamplesAgreeWithPdf) {
  const int w = 7, h = 5;
  const std::vector<float> g = test_grid(w, h, 3);
  Distribution2D d(w, h, g);
  double total = 0;
  for (float x : g) total += x;
  Rng rng(11);
  const int n = 200000;
  std::vector<double> counts(g.size(), 0.0), expected(g.size(), 0.0);
  for (int s = 0; s < n; ++s) {
    float pdf = 0;
    Vec2f p = d.sample(rng.next2(), &pdf);
    ASSERT_GE(p.x, 0.f);
    ASSERT_LT(p.x, 1.f);
    ASSERT_GE(p.y, 0.f);
    ASSERT_LT(p.y, 1.f);
    const float q = d.pdf(p);
    ASSERT_GT(pdf, 0.f);
    ASSERT_NEAR(pdf, q, 1e-5f * q);
    const int cx = std::min(static_cast<int>(p.x * w), w - 1), cy = std::min(static_cast<int>(p.y * h), h - 1);
    ASSERT_GT(g[static_cast<size_t>(cy * w + cx)], 0.f) << "sampled a zero-weight cell";
    counts[static_cast<size_t>(cy * w + cx)] += 1;
  }
  for (size_t i = 0; i < g.size(); ++i) expected[i] = n * g[i] / total;
  int dof = 0;
  const double stat = chi_square(counts, expected, &dof);
  const double crit = chi_square_critical(dof, 1e-3);
  std::printf("Distribution2D chi2 %.2f dof %d critical %.2f\n", stat, dof, crit);
  EXPECT_LT(stat, crit);
}

TEST(Distribution2D, ContinuousWithinCellAndUniformFallback) {
  // One cell: positions inside it are uniform (u maps linearly), density w*h.
  Distribution2D one(4, 2, {0, 0, 0, 0, 0, 0, 5, 0});
  float pdf = 0;
  Vec2f p = one.sample(Vec2f(0.25f, 0.75f), &pdf);
  EXPECT_NEAR(p.x, (2 + 0.25f) / 4, 1e-6f);
  EXPECT_NEAR(p.y, (1 + 0.75f) / 2, 1e-6f);
  EXPECT_FLOAT_EQ(pdf, 8.f);
  Distribution2D zero(3, 3, std::vector<float>(9, 0.f));
  Vec2f q = zero.sample(Vec2f(0.4f, 0.9f), &pdf);
  EXPECT_FLOAT_EQ(pdf, 1.f);
  EXPECT_NEAR(q.x, 0.4f, 1e-6f);
  EXPECT_NEAR(q.y, 0.9f, 1e-6f);
  EXPECT_FLOAT_EQ(zero.pdf(Vec2f(0.1f, 0.7f)), 1.f);
}

// --- equirectangular mapping ---

TEST(Equirect, RoundTripAndConvention) {
  for (int j = 1; j < 100; ++j) {
    for (int i = 1; i < 200; ++i) {
      const Vec2f uv(i / 200.f, j / 100.f);
      const Vec3f d = equirect_direction(uv);
      ASSERT_NEAR(length(d), 1.f, 1e-5f);
      const Vec2f back = equirect_uv(d);
      ASSERT_NEAR(back.x, uv.x, 2e-5f) << i << " " << j;
      ASSERT_NEAR(back.y, uv.y, 2e-5f) << i << " " << j;
    }
  }
  // v = 0 is +Y, the centre of the image looks down -Z, u = 0.75 is +X, u = 0.25 is -X.
  EXPECT_NEAR(equirect_uv(Vec3f(0, 1, 0)).y, 0.f, 1e-6f);
  EXPECT_NEAR(equirect_uv(Vec3f(0, -1, 0)).y, 1.f, 1e-6f);
  Vec2f c = equirect_uv(Vec3f(0, 0, -1));
  EXPECT_NEAR(c.x, 0.5f, 1e-6f);
  EXPECT_NEAR(c.y, 0.5f, 1e-6f);
  EXPECT_NEAR(equirect_uv(Vec3f(1, 0, 0)).x, 0.75f, 1e-6f);
  EXPECT_NEAR(equirect_uv(Vec3f(-1, 0, 0)).x, 0.25f, 1e-6f);
  Vec3f top = equirect_direction(Vec2f(0.3f, 0.f));
  EXPECT_NEAR(top.y, 1.f, 1e-6f);
  // Direction round trip.
  Rng rng(4);
  for (int k = 0; k < 10000; ++k) {
    const Vec3f d = sample_uniform_sphere(rng.next2());
    const Vec3f back = equirect_direction(equirect_uv(d));
    ASSERT_NEAR(back.x, d.x, 1e-5f);
    ASSERT_NEAR(back.y, d.y, 1e-5f);
    ASSERT_NEAR(back.z, d.z, 1e-5f);
  }
}

// --- EnvironmentSampler ---

std::vector<float> test_env(int w, int h) {
  Rng rng(9);
  std::vector<float> lum(static_cast<size_t>(w * h));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float v = rng.next();
      lum[static_cast<size_t>(y * w + x)] = v < 0.2f ? 0.f : v * v * 50.f;
    }
  // A bright sun and an empty row.
  lum[static_cast<size_t>(4 * w + 20)] = 5000.f;
  for (int x = 0; x < w; ++x) lum[static_cast<size_t>(10 * w + x)] = 0.f;
  return lum;
}

TEST(EnvironmentSampler, PdfIntegratesToOneOverSphere) {
  const int w = 32, h = 16;
  EnvironmentSampler env(w, h, test_env(w, h));
  // Midpoint rule in (θ, φ) on a grid finer than the texels and with no point on a texel edge: the
  // midpoints (2i + 1)/(2·nt) of θ/π and (2j + 1)/(2·np) of φ/2π are odd multiples of 1/2048 and
  // 1/4096, the edges k/16 and k/32 even ones. (With 1000 × 2000 a row of midpoints lay on the
  // sun's texel edge, and which side it fell on was a matter of the last bit of acos.)
  const int nt = 1024, np = 2048;
  double sum = 0;
  for (int i = 0; i < nt; ++i) {
    const double t = (i + 0.5) * kPiD / nt;
    double row = 0;
    for (int j = 0; j < np; ++j) {
      const double p = (j + 0.5) * 2 * kPiD / np;
      const Vec3f d(static_cast<float>(std::sin(t) * std::sin(p)), static_cast<float>(std::cos(t)),
                    static_cast<float>(-std::sin(t) * std::cos(p)));
      row += env.pdf(d);
    }
    sum += row * std::sin(t);
  }
  sum *= (kPiD / nt) * (2 * kPiD / np);
  EXPECT_NEAR(sum, 1.0, 5e-3);
}

TEST(EnvironmentSampler, SampledPdfMatchesPdf) {
  const int w = 32, h = 16;
  const std::vector<float> lum = test_env(w, h);
  EnvironmentSampler env(w, h, lum);
  Rng rng(21);
  const int n = 50000;
  int mismatches = 0, in_sun = 0;
  for (int s = 0; s < n; ++s) {
    float pdf = 0;
    const Vec3f d = env.sample(rng.next2(), &pdf);
    ASSERT_NEAR(length(d), 1.f, 1e-5f);
    ASSERT_GT(pdf, 0.f);
    const float q = env.pdf(d);
    // A sample within float rounding of a texel edge may land in the neighbour when mapped back.
    if (std::fabs(q - pdf) > 1e-3f * pdf) ++mismatches;
    const Vec2f uv = equirect_uv(d);
    const int x = std::min(static_cast<int>(uv.x * w), w - 1), y = std::min(static_cast<int>(uv.y * h), h - 1);
    if (lum[static_cast<size_t>(y * w + x)] <= 0) ++mismatches;
    in_sun += (x == 20 && y == 4);
  }
  EXPECT_LE(mismatches, n / 1000);
  // The sun's share of the weight, luminance * sin θ.
  double total = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) total += lum[static_cast<size_t>(y * w + x)] * std::sin(kPiD * (y + 0.5) / h);
  const double p_sun = 5000.0 * std::sin(kPiD * 4.5 / h) / total;
  EXPECT_NEAR(double(in_sun) / n, p_sun, 4 * std::sqrt(p_sun * (1 - p_sun) / n) + 1e-3);
}

TEST(EnvironmentSampler, SingleBrightTexel) {
  const int w = 32, h = 16, tx = 5, ty = 3;
  std::vector<float> lum(static_cast<size_t>(w * h), 0.f);
  lum[static_cast<size_t>(ty * w + tx)] = 1.f;
  EnvironmentSampler env(w, h, lum);
  // The texel's solid angle: Δφ (cos θ0 - cos θ1).
  const double t0 = kPiD * ty / h, t1 = kPiD * (ty + 1) / h;
  const double omega = 2 * kPiD / w * (std::cos(t0) - std::cos(t1));
  Rng rng(5);
  const int n = 20000;
  double inv_sum = 0, inv_sum2 = 0;
  for (int s = 0; s < n; ++s) {
    float pdf = 0;
    const Vec3f d = env.sample(rng.next2(), &pdf);
    const Vec2f uv = equirect_uv(d);
    ASSERT_GE(uv.x, float(tx) / w - 1e-5f);
    ASSERT_LE(uv.x, float(tx + 1) / w + 1e-5f);
    ASSERT_GE(uv.y, float(ty) / h - 1e-5f);
    ASSERT_LE(uv.y, float(ty + 1) / h + 1e-5f);
    const double theta = std::acos(std::clamp(double(d.y), -1.0, 1.0));
    ASSERT_GE(theta, t0 - 1e-4);
    ASSERT_LE(theta, t1 + 1e-4);
    ASSERT_GT(pdf, 0.f);
    inv_sum += 1.0 / pdf;
    inv_sum2 += 1.0 / (double(pdf) * pdf);
  }
  // E[1 / pdf] over the support = its solid angle.
  const double mean = inv_sum / n, se = std::sqrt(std::max(0.0, inv_sum2 / n - mean * mean) / n);
  EXPECT_NEAR(mean, omega, 4 * se + 1e-6);
  // Outside the texel the density is 0.
  EXPECT_EQ(env.pdf(equirect_direction(Vec2f((tx + 1.5f) / w, (ty + 0.5f) / h))), 0.f);
  EXPECT_GT(env.pdf(equirect_direction(Vec2f((tx + 0.5f) / w, (ty + 0.5f) / h))), 0.f);
}

// --- warps ---

TEST(Warps, UniformSphere) {
  Rng rng(6);
  const int n = 100000;
  double sx = 0, sy = 0, sz = 0, sz2 = 0;
  for (int i = 0; i < n; ++i) {
    Vec3f d = sample_uniform_sphere(rng.next2());
    ASSERT_NEAR(length(d), 1.f, 1e-5f);
    sx += d.x, sy += d.y, sz += d.z, sz2 += d.z * d.z;
  }
  const double se = std::sqrt(1.0 / 3 / n);  // Var of a coordinate = 1/3
  EXPECT_NEAR(sx / n, 0, 4 * se);
  EXPECT_NEAR(sy / n, 0, 4 * se);
  EXPECT_NEAR(sz / n, 0, 4 * se);
  EXPECT_NEAR(sz2 / n, 1.0 / 3, 4 * std::sqrt((1.0 / 5 - 1.0 / 9) / n));
  EXPECT_FLOAT_EQ(uniform_sphere_pdf(), 1.f / (4 * kPi));
}

TEST(Warps, CosineHemisphere) {
  Rng rng(7);
  const int n = 100000;
  double sz = 0;
  std::vector<double> counts(10, 0.0), expected(10, 0.0);
  for (int i = 0; i < n; ++i) {
    Vec2f u = rng.next2();
    Vec3f d = sample_cosine_hemisphere(u);
    Vec3f d2 = sample_cosine_hemisphere(u.x, u.y);
    ASSERT_EQ(d.x, d2.x);
    ASSERT_NEAR(length(d), 1.f, 1e-5f);
    ASSERT_GE(d.z, 0.f);
    sz += d.z;
    // P(cos θ < c) = c² for the cosine density: bin by cos² θ, which is then uniform.
    counts[std::min(9, static_cast<int>(d.z * d.z * 10))] += 1;
  }
  for (double& e : expected) e = n / 10.0;
  // E[cos θ] = 2/3, Var = 1/2 - 4/9.
  EXPECT_NEAR(sz / n, 2.0 / 3, 4 * std::sqrt((0.5 - 4.0 / 9) / n));
  int dof = 0;
  double stat = chi_square(counts, expected, &dof);
  EXPECT_LT(stat, chi_square_critical(dof, 1e-3));
  EXPECT_FLOAT_EQ(cosine_hemisphere_pdf(0.5f), 0.5f / kPi);
  EXPECT_EQ(cosine_hemisphere_pdf(-0.5f), 0.f);
}

TEST(Warps, UniformTriangle) {
  Rng rng(8);
  const int n = 100000;
  double s0 = 0, s1 = 0;
  int in_corner = 0;
  for (int i = 0; i < n; ++i) {
    Vec2f b = sample_uniform_triangle(rng.next2());
    ASSERT_GE(b.x, 0.f);
    ASSERT_GE(b.y, 0.f);
    ASSERT_LE(b.x + b.y, 1.f + 1e-6f);
    s0 += b.x;
    s1 += b.y;
    in_corner += (b.x + b.y < 0.5f);  // the sub-triangle near vertex 2 has 1/4 of the area
  }
  const double se = std::sqrt(1.0 / 18 / n);  // Var(b0) = 1/18 for a uniform triangle
  EXPECT_NEAR(s0 / n, 1.0 / 3, 4 * se);
  EXPECT_NEAR(s1 / n, 1.0 / 3, 4 * se);
  EXPECT_NEAR(double(in_corner) / n, 0.25, 4 * std::sqrt(0.25 * 0.75 / n));
}

}  // namespace
}  // namespace relief
