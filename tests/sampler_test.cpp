// Samplers: the Sobol' points are (0, m, 2)-nets before and after Owen scrambling, scrambled
// estimates are unbiased, the Z-order sampler is deterministic and differs per dimension and pixel,
// the independent sampler is the PCG32 stream it replaces, and --sampler parses.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <set>
#include <tuple>
#include <vector>

#include "relief/error.h"
#include "relief/math/rng.h"
#include "relief/sampling/independent_sampler.h"
#include "relief/render/renderer.h"
#include "relief/sampling/sampler.h"
#include "relief/sampling/zsobol_sampler.h"
#include "relief/scene/demo_scene.h"
#include "test_support.h"

using namespace relief;

namespace {

// True when the 2^k points (as 0.32 fractions) have exactly one point in every elementary interval
// [a/2^p, (a+1)/2^p) × [b/2^q, (b+1)/2^q) with p + q = k: a (0, k, 2)-net in base 2.
::testing::AssertionResult is_02_net(const std::vector<uint32_t>& xs, const std::vector<uint32_t>& ys, int k) {
  const size_t n = size_t(1) << k;
  if (xs.size() != n || ys.size() != n) return ::testing::AssertionFailure() << "need 2^k points";
  for (int p = 0; p <= k; ++p) {
    const int q = k - p;
    std::vector<int> count(n, 0);
    for (size_t i = 0; i < n; ++i) {
      const uint32_t cx = p == 0 ? 0 : xs[i] >> (32 - p), cy = q == 0 ? 0 : ys[i] >> (32 - q);
      ++count[(size_t(cx) << q) | cy];
    }
    for (size_t c = 0; c < n; ++c)
      if (count[c] != 1)
        return ::testing::AssertionFailure() << "k=" << k << ": interval shape 2^-" << p << " x 2^-" << q << ", cell " << c
                                             << " holds " << count[c] << " points";
  }
  return ::testing::AssertionSuccess();
}

// Floats in [0,1) with 24-bit resolution back to 0.32 fractions (exact).
uint32_t to_fraction(float u) { return uint32_t(double(u) * 4294967296.0); }

}  // namespace

TEST(Sobol, FirstPointsOfDimensionsZeroAndOneAreNets) {
  // Sobol' (0,1) is a (0,2)-sequence: every aligned block of 2^k consecutive points is a
  // (0,k,2)-net. The first 2^k for all k up to 14, and some later aligned blocks.
  for (int k = 0; k <= 14; ++k)
    for (uint32_t block : {0u, 1u, 5u, 1234u}) {
      std::vector<uint32_t> xs, ys;
      for (uint32_t i = 0; i < (1u << k); ++i) {
        const uint32_t index = (block << k) + i;
        xs.push_back(sobol::dim0(index));
        ys.push_back(sobol::dim1(index));
      }
      EXPECT_TRUE(is_02_net(xs, ys, k)) << "block " << block;
    }
  // The check can fail: 256 independent random points are not a net, nor are dimension 0 paired
  // with itself (all points on the diagonal).
  std::vector<uint32_t> rx, ry, dx;
  Rng rng(1, 2, 3);
  for (uint32_t i = 0; i < 256; ++i) rx.push_back(rng.next_u32()), ry.push_back(rng.next_u32()), dx.push_back(sobol::dim0(i));
  EXPECT_FALSE(is_02_net(rx, ry, 8));
  EXPECT_FALSE(is_02_net(dx, dx, 8));
  // The known start of both dimensions: 0, 1/2, 1/4, 3/4 and 0, 1/2, 3/4, 1/4.
  EXPECT_EQ(sobol::dim0(1), 0x80000000u);
  EXPECT_EQ(sobol::dim0(2), 0x40000000u);
  EXPECT_EQ(sobol::dim1(2), 0xc0000000u);
  EXPECT_EQ(sobol::dim1(3), 0x40000000u);
  // The bit-reversed tables the sampler reads dimension 1 through give reverse_bits(dim1(i)) (a
  // wrong table entry for any byte value of any byte would show on these random indices).
  Rng ri(4, 5, 6);
  for (int n = 0; n < 4096; ++n) {
    const uint32_t index = ri.next_u32();
    ASSERT_EQ(sobol::dim1_reversed(index), sobol::reverse_bits(sobol::dim1(index))) << index;
  }
}

TEST(Sobol, OwenScramblingAndShufflingKeepNets) {
  // Nested scrambling of the coordinates, and nested shuffling of the index (which maps aligned
  // blocks onto aligned blocks), both preserve the net property; the scrambled points differ.
  for (uint32_t seed : {1u, 0xdeadbeefu, 0x12345678u, 777u}) {
    const uint32_t sx = uint32_t(mix64(seed)), sy = uint32_t(mix64(seed + 1)), si = uint32_t(mix64(seed + 2));
    for (int k = 0; k <= 12; ++k) {
      std::vector<uint32_t> xs, ys, shuffled_xs, shuffled_ys;
      for (uint32_t i = 0; i < (1u << k); ++i) {
        xs.push_back(sobol::nested_uniform_scramble(sobol::dim0(i), sx));
        ys.push_back(sobol::nested_uniform_scramble(sobol::dim1(i), sy));
        const uint32_t j = sobol::nested_uniform_scramble((7u << k) + i, si);
        shuffled_xs.push_back(sobol::nested_uniform_scramble(sobol::dim0(j), sx));
        shuffled_ys.push_back(sobol::nested_uniform_scramble(sobol::dim1(j), sy));
      }
      EXPECT_TRUE(is_02_net(xs, ys, k)) << "seed " << seed;
      EXPECT_TRUE(is_02_net(shuffled_xs, shuffled_ys, k)) << "seed " << seed;
    }
    EXPECT_NE(sobol::nested_uniform_scramble(sobol::dim0(3), sx), sobol::dim0(3));
  }
}

TEST(ZSobol, EveryPowerOfTwoPrefixOfAPixelIsANet) {
  // What the renderer gets: for a pixel, the first 2^k samples of any 2D request form a
  // (0,k,2)-net (shuffle + scramble included), and of any 1D request one point per 2^-k interval.
  const ZSobolSampler base(42, 16);
  for (auto [x, y] : {std::pair{0, 0}, {3, 5}, {255, 17}, {300, 1000}})
    for (uint32_t dim : {sample_dim::kPixel, sample_dim::light_point(0), sample_dim::bsdf_direction(3), 901u})
      for (int k = 0; k <= 10; ++k) {
        ZSobolSampler s = base;
        std::vector<uint32_t> xs, ys;
        std::vector<int> strata(size_t(1) << k, 0);
        for (uint32_t i = 0; i < (1u << k); ++i) {
          s.start_pixel_sample(x, y, i);
          const Vec2f u = s.get_2d(dim);
          xs.push_back(to_fraction(u.x));
          ys.push_back(to_fraction(u.y));
          ++strata[size_t(k == 0 ? 0 : to_fraction(s.get_1d(dim + 1)) >> (32 - k))];
        }
        EXPECT_TRUE(is_02_net(xs, ys, k)) << "pixel " << x << "," << y << " dim " << dim;
        for (int c : strata) ASSERT_EQ(c, 1) << "1D, pixel " << x << "," << y << " dim " << dim + 1 << " k " << k;
      }
}

TEST(ZSobol, SampleIndexIsMortonOrderAboveTheSampleNumber) {
  ZSobolSampler s(1, 16);
  auto index = [&](int x, int y, uint64_t i) {
    s.start_pixel_sample(x, y, i);
    return s.index();
  };
  EXPECT_EQ(index(0, 0, 0), 0u);
  EXPECT_EQ(index(0, 0, 5), 5u);
  EXPECT_EQ(index(1, 0, 0), 1u << 16);
  EXPECT_EQ(index(0, 1, 0), 2u << 16);
  EXPECT_EQ(index(1, 1, 3), (3u << 16) | 3u);
  EXPECT_EQ(index(2, 0, 0), 4u << 16);
  EXPECT_EQ(index(255, 255, 0xffff), 0xffffffffu);
  // Blocks of 256 × 256 pixels and epochs of 2^16 samples reuse indices, with other hash seeds.
  EXPECT_EQ(index(256 + 3, 512 + 9, 0x10007), index(3, 9, 7));
}

TEST(ZSobol, BudgetComesFromThePlannedSppAndEpochsFollowIt) {
  EXPECT_EQ(sample_budget_log2_for(0), 0);
  EXPECT_EQ(sample_budget_log2_for(1), 0);
  EXPECT_EQ(sample_budget_log2_for(2), 1);
  EXPECT_EQ(sample_budget_log2_for(6), 3);
  EXPECT_EQ(sample_budget_log2_for(64), 6);
  EXPECT_EQ(sample_budget_log2_for(65), 7);
  EXPECT_EQ(sample_budget_log2_for(1u << 20), 16);
  ZSobolSampler s(1, 3);
  s.start_pixel_sample(1, 0, 5);
  EXPECT_EQ(s.index(), (1u << 3) | 5u);
  s.start_pixel_sample(1, 1, 8 + 5);  // the second epoch reuses the index with other seeds
  EXPECT_EQ(s.index(), (3u << 3) | 5u);
}

TEST(ZSobol, ZOrderQuadsOfPixelsAreJointlyStratified) {
  // Ahmed & Wonka's blue-noise structure: with a budget of 2^k samples, the 2^k samples of each
  // pixel of an aligned 2×2 (4×4, ...) quad of pixels together form a (0, k+2, 2)-net
  // ((0, k+4, 2) ...) in every 2D request, shuffle and scramble included. Independent pixels
  // would not be: the test fails for any per-pixel randomisation that ignores the Z order.
  for (int k : {0, 2, 4})
    for (int levels : {1, 2})
      for (uint32_t dim : {sample_dim::kPixel, sample_dim::bsdf_direction(1)}) {
        ZSobolSampler s(9, k);
        const int side = 1 << levels, x0 = 8, y0 = 24;
        std::vector<uint32_t> xs, ys;
        for (int y = y0; y < y0 + side; ++y)
          for (int x = x0; x < x0 + side; ++x)
            for (uint32_t i = 0; i < (1u << k); ++i) {
              s.start_pixel_sample(x, y, i);
              const Vec2f u = s.get_2d(dim);
              xs.push_back(to_fraction(u.x));
              ys.push_back(to_fraction(u.y));
            }
        EXPECT_TRUE(is_02_net(xs, ys, k + 2 * levels)) << "k " << k << " levels " << levels << " dim " << dim;
      }
  // The control: the same pixels of two different seeds' streams (unrelated scrambles) are not a net.
  std::vector<uint32_t> xs, ys;
  for (int p = 0; p < 4; ++p) {
    ZSobolSampler s(100 + p, 2);
    s.start_pixel_sample(0, 0, 0);
    for (uint32_t i = 0; i < 4; ++i) {
      s.start_pixel_sample(0, 0, i);
      const Vec2f u = s.get_2d(sample_dim::kPixel);
      xs.push_back(to_fraction(u.x));
      ys.push_back(to_fraction(u.y));
    }
  }
  EXPECT_FALSE(is_02_net(xs, ys, 4));
}

TEST(ZSobol, DeterministicAndDifferentPerDimensionPixelAndSample) {
  ZSobolSampler a(7, 16), b(7, 16), other_seed(8, 16);
  a.start_pixel_sample(10, 20, 3);
  b.start_pixel_sample(10, 20, 3);
  other_seed.start_pixel_sample(10, 20, 3);
  std::set<float> seen;
  for (uint32_t d = 0; d < 200; ++d) {
    const float u = a.get_1d(d);
    EXPECT_EQ(u, b.get_1d(d));           // the same (seed, pixel, sample, dim): the same number
    EXPECT_EQ(u, a.get_1d(d));           // and asking twice changes nothing
    EXPECT_NE(u, other_seed.get_1d(d));  // the seed matters
    seen.insert(u);
    const Vec2f v = a.get_2d(d), w = b.get_2d(d);
    EXPECT_EQ(v.x, w.x);
    EXPECT_EQ(v.y, w.y);
    EXPECT_NE(v.x, v.y);
  }
  EXPECT_GE(seen.size(), 199u);  // 200 dimensions: (practically) all different numbers
  // Different pixels (neighbours, and the same place in another 256 × 256 block) and samples.
  for (auto [x, y, i] : {std::tuple{11, 20, 3}, {10, 21, 3}, {10, 20, 4}, {266, 20, 3}, {10, 20, 3 + 65536}}) {
    b.start_pixel_sample(x, y, uint64_t(i));
    int same = 0;
    for (uint32_t d = 0; d < 50; ++d) same += a.get_1d(d) == b.get_1d(d);
    EXPECT_LE(same, 1) << "pixel " << x << "," << y << " sample " << i;
  }
}

TEST(ZSobol, ValuesAreInTheUnitIntervalForAnyIndex) {
  ZSobolSampler s(3, 16);
  double sum = 0;
  int n = 0;
  for (uint64_t i : {uint64_t(0), uint64_t(1), uint64_t(65535), uint64_t(65536), uint64_t(1) << 32, (uint64_t(1) << 40) + 17,
                     ~uint64_t(0)})
    for (int y : {0, 1, 255, 256, 16383})
      for (int x : {0, 7, 16383})
        for (uint32_t d = 0; d < 64; ++d) {
          s.start_pixel_sample(x, y, i);
          const float u = s.get_1d(d);
          const Vec2f v = s.get_2d(d);
          for (float w : {u, v.x, v.y}) {
            ASSERT_GE(w, 0.f);
            ASSERT_LT(w, 1.f);
            sum += w;
            ++n;
          }
        }
  EXPECT_NEAR(sum / n, 0.5, 0.02);
  // The largest fraction maps below 1.
  EXPECT_LT(sobol::to_unit_float(0xffffffffu), 1.f);
  // The second epoch (samples 2^16 ...) is a full Sobol' sequence too.
  std::vector<uint32_t> xs, ys;
  for (uint64_t i = 0; i < 256; ++i) {
    s.start_pixel_sample(5, 6, 65536 + i);
    const Vec2f v = s.get_2d(sample_dim::light_point(1));
    xs.push_back(to_fraction(v.x));
    ys.push_back(to_fraction(v.y));
  }
  EXPECT_TRUE(is_02_net(xs, ys, 8));
}

namespace {

struct Estimates {
  double mean = 0, sd = 0;  // over seeds: the mean of the per-seed estimates and their spread
};

// M independent scrambles (render seeds 0..M-1) of one pixel's first N samples of a 2D request
// (or, with pair_1d, two 1D requests of different dimensions), each giving an estimate of ∫f.
Estimates scrambled_estimates(const std::function<double(double, double)>& f, int n, int m, bool pair_1d = false) {
  double sum = 0, sum2 = 0;
  for (int seed = 0; seed < m; ++seed) {
    ZSobolSampler s{uint64_t(seed) * 7919 + 11, 16};
    double est = 0;
    for (int i = 0; i < n; ++i) {
      s.start_pixel_sample(3, 5, uint64_t(i));
      Vec2f u = pair_1d ? Vec2f(s.get_1d(sample_dim::bsdf_lobe(2)), s.get_1d(sample_dim::roulette(2)))
                        : s.get_2d(sample_dim::bsdf_direction(2));
      est += f(u.x, u.y);
    }
    est /= n;
    sum += est;
    sum2 += est * est;
  }
  Estimates e;
  e.mean = sum / m;
  e.sd = std::sqrt(std::max(0.0, (sum2 - sum * sum / m) / (m - 1)));
  return e;
}

}  // namespace

TEST(ZSobol, ScrambledEstimatesAreUnbiased) {
  // Each per-seed estimate uses one independent random scramble, so the M estimates are i.i.d.
  // with the true integral as their expectation; their mean has standard error sd/√M (sd measured
  // from the same M estimates). By the central limit theorem the mean lies within 5 standard
  // errors of the integral except with probability ≈ 6e-7 per check: a tolerance that a biased
  // sampler (e.g. one not uniform on [0,1)², or correlated 1D dimensions) fails, while a correct
  // one practically never does. Each check also needs sd > 0 (a degenerate sampler would pass
  // the mean test with sd = 0 only if exact).
  const int n = 64, m = 2000;
  struct Case {
    const char* name;
    std::function<double(double, double)> f;
    double integral;
    bool pair_1d;
  };
  const double pi = 3.14159265358979323846;
  const std::vector<Case> cases = {
      {"(x+y)^2", [](double x, double y) { return (x + y) * (x + y); }, 7.0 / 6.0, false},
      {"sin(pi x) sin(pi y)", [pi](double x, double y) { return std::sin(pi * x) * std::sin(pi * y); }, 4 / (pi * pi), false},
      {"exp(x) y^3", [](double x, double y) { return std::exp(x) * y * y * y; }, (std::exp(1.0) - 1) / 4, false},
      {"disk x^2+y^2<1", [](double x, double y) { return x * x + y * y < 1 ? 1.0 : 0.0; }, pi / 4, false},
      {"step x+y<0.7", [](double x, double y) { return x + y < 0.7 ? 1.0 : 0.0; }, 0.245, false},
      {"1D pair x*y (two dimensions)", [](double x, double y) { return x * y; }, 0.25, true},
      {"1D pair x^2", [](double x, double) { return x * x; }, 1.0 / 3.0, true},
  };
  for (const Case& c : cases) {
    const Estimates e = scrambled_estimates(c.f, n, m, c.pair_1d);
    const double se = e.sd / std::sqrt(double(m));
    std::printf("%-30s mean %.6f (exact %.6f), sd of %d-point estimates %.2e\n", c.name, e.mean, c.integral, n, e.sd);
    EXPECT_GT(e.sd, 0.0) << c.name;
    EXPECT_NEAR(e.mean, c.integral, 5 * se) << c.name;
  }
}

TEST(ZSobol, LowerVarianceThanIndependentSamples) {
  // The point of it: 64 scrambled Sobol' points have far less variance than 64 independent ones
  // (whose estimate has sd σ/√64, σ² the integrand's variance, computed on a fine grid below).
  // Owen-scrambled nets of smooth functions have sd O(N^-3/2) against Monte Carlo's N^-1/2, so a
  // factor of several at N = 64 is expected; demand 4. For a discontinuous indicator (sd
  // O(N^-3/4), a factor of about N^(1/4) ≈ 2.8) demand 1.5.
  auto f_smooth = [](double x, double y) { return (x + y) * (x + y); };
  auto f_disk = [](double x, double y) { return x * x + y * y < 1 ? 1.0 : 0.0; };
  const int n = 64, m = 1000;
  // Variance of one independent sample, by a fine midpoint grid.
  auto variance = [](const std::function<double(double, double)>& f) {
    const int g = 1000;
    double s = 0, s2 = 0;
    for (int i = 0; i < g; ++i)
      for (int j = 0; j < g; ++j) {
        const double v = f((i + 0.5) / g, (j + 0.5) / g);
        s += v, s2 += v * v;
      }
    const double mean = s / (double(g) * g);
    return s2 / (double(g) * g) - mean * mean;
  };
  const double mc_sd_smooth = std::sqrt(variance(f_smooth) / n), mc_sd_disk = std::sqrt(variance(f_disk) / n);
  const double sobol_sd_smooth = scrambled_estimates(f_smooth, n, m).sd, sobol_sd_disk = scrambled_estimates(f_disk, n, m).sd;
  std::printf("64-point estimate sd: smooth %.2e (independent %.2e), disk %.2e (independent %.2e)\n", sobol_sd_smooth,
              mc_sd_smooth, sobol_sd_disk, mc_sd_disk);
  EXPECT_LT(sobol_sd_smooth * 4, mc_sd_smooth);
  EXPECT_LT(sobol_sd_disk * 1.5, mc_sd_disk);
}

TEST(IndependentSampler, IsThePcg32StreamInCallOrder) {
  IndependentSampler s(99, 640);
  s.start_pixel_sample(12, 34, 5);
  Rng rng(99, 34 * 640 + 12, 5);
  for (uint32_t d = 0; d < 20; ++d) {
    EXPECT_EQ(s.get_1d(d), rng.uniform());
    const Vec2f v = s.get_2d(d);
    const float a = rng.uniform(), b = rng.uniform();
    EXPECT_EQ(v.x, a);
    EXPECT_EQ(v.y, b);
  }
}

TEST(SamplerKind, ParsesNamesAndRejectsOthers) {
  EXPECT_EQ(parse_sampler_kind("sobol"), SamplerKind::Sobol);
  EXPECT_EQ(parse_sampler_kind("independent"), SamplerKind::Independent);
  EXPECT_STREQ(sampler_kind_name(SamplerKind::Sobol), "sobol");
  EXPECT_STREQ(sampler_kind_name(SamplerKind::Independent), "independent");
  try {
    parse_sampler_kind("halton");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "--sampler: unknown sampler 'halton' (known: independent, sobol)");
  }
  EXPECT_EQ(RenderSettings{}.sampler, SamplerKind::Sobol);  // the default
}

TEST(SamplerKind, IsPartOfTheSettingsHash) {
  Scene scene = make_demo_scene();
  RenderSettings a, b;
  b.sampler = SamplerKind::Independent;
  EXPECT_NE(render_settings_hash(scene, scene.cameras[0], a), render_settings_hash(scene, scene.cameras[0], b));
}

TEST(SamplerCli, FlagChoosesTheSamplerAndRejectsBadValues) {
  test::TempDir dir;
  const std::string common = "render --width 24 --height 16 --spp 2 -q ";
  auto sobol = test::run_cli(common + "--sampler sobol -o " + dir.file("s.exr"));
  ASSERT_EQ(sobol.exit_code, 0) << sobol.output;
  auto dflt = test::run_cli(common + "-o " + dir.file("d.exr"));
  ASSERT_EQ(dflt.exit_code, 0) << dflt.output;
  auto indep = test::run_cli(common + "--sampler independent -o " + dir.file("i.exr"));
  ASSERT_EQ(indep.exit_code, 0) << indep.output;
  EXPECT_TRUE(std::filesystem::exists(dir.file("i.exr")));
  auto bad = test::run_cli(common + "--sampler halton -o " + dir.file("x.png"));
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_EQ(std::count(bad.output.begin(), bad.output.end(), '\n'), 1) << bad.output;
  EXPECT_CONTAINS(bad.output, "--sampler");
  EXPECT_CONTAINS(bad.output, "halton");
  EXPECT_FALSE(std::filesystem::exists(dir.file("x.png")));
}

TEST(Sobol, ReverseBitsReversesEveryBit) {
  // The bswap-based reversal against the definition, bit by bit.
  std::mt19937 rng(77);
  for (int n = 0; n < 20000; ++n) {
    const uint32_t v = n < 32 ? (1u << n) : uint32_t(rng());
    uint32_t expected = 0;
    for (int b = 0; b < 32; ++b) expected |= ((v >> b) & 1u) << (31 - b);
    ASSERT_EQ(sobol::reverse_bits(v), expected) << v;
  }
  static_assert(sobol::reverse_bits(1u) == 0x80000000u && sobol::reverse_bits(0x0000f00du) == 0xb00f0000u);
}

TEST(Sobol, TableDrivenReversalGivesTheDefinitionsValues) {
  // reversed_to_unit_float(v) == to_unit_float(reverse_bits(v)) for every low 24 bits of v (the
  // float depends on no others), each under a different top byte. (The Morton tables of the
  // reversed index are checked by ZSobol.ReversedIndexFromTablesIsTheReversedIndex.)
  for (uint32_t low = 0; low < (1u << 24); ++low) {
    const uint32_t v = ((low * 0x9e3779b9u) & 0xff000000u) | low;
    ASSERT_EQ(sobol::reversed_to_unit_float(v), sobol::to_unit_float(sobol::reverse_bits(v))) << v;
  }
  static_assert(sobol::reversed_to_unit_float(1u) == 0.5f && sobol::reversed_to_unit_float(0x800000u) == 0x1p-24f);
}

TEST(ZSobol, CachedDimensionSeedsGiveTheNumbersOfTheDefinition) {
  // The sampler keeps each request's seeds in tables refilled when the stream (block, epoch)
  // changes. Whatever the order of pixels, blocks and epochs visited, every number must be the one
  // the header's definition gives, recomputed here from sobol:: and mix64 alone.
  const uint64_t seed = 1234;
  const int k = 4;
  auto expected_2d = [&](int x, int y, uint64_t i, uint32_t dim) {
    const uint32_t index = (sobol::morton2_8bit(uint32_t(x) & 255u, uint32_t(y) & 255u) << k) | (uint32_t(i) & 15u);
    const uint64_t block = (uint64_t(uint32_t(y) >> 8) << 32) | uint64_t(uint32_t(x) >> 8);
    const uint64_t stream = mix64(seed ^ mix64(block ^ mix64((i >> k) + 0x5a0b01d5eed5ull)));
    const uint64_t h = mix64(stream ^ uint64_t(dim)), h2 = mix64(h);
    const uint32_t shuffled = sobol::nested_uniform_scramble(index, uint32_t(h));
    const uint32_t ux = sobol::nested_uniform_scramble(sobol::dim0(shuffled), uint32_t(h >> 32));
    const uint32_t uy = sobol::nested_uniform_scramble(sobol::dim1(shuffled), uint32_t(h2));
    return Vec2f(sobol::to_unit_float(ux), sobol::to_unit_float(uy));
  };
  ZSobolSampler s(seed, k);
  const std::vector<uint32_t> dims = {0, 1, 2, 9, 40, 71, 72, 73, 500, sample_dim::shading_walk(0), sample_dim::shading_walk(9),
                                      sample_dim::shading_walk(10), sample_dim::shading_walk(0) + 1};
  int checked = 0;
  for (auto [x, y, i] : {std::tuple{3, 5, uint64_t(0)}, {3, 5, uint64_t(1)}, {300, 5, uint64_t(1)}, {3, 5, uint64_t(1)},
                         {3, 5, uint64_t(17)}, {3, 600, uint64_t(17)}, {3, 5, uint64_t(2)}, {255, 255, uint64_t(15)}})
    for (uint32_t d : dims) {
      s.start_pixel_sample(x, y, i);
      const Vec2f want = expected_2d(x, y, i, d), got = s.get_2d(d);
      ASSERT_EQ(got.x, want.x) << x << "," << y << " sample " << i << " dim " << d;
      ASSERT_EQ(got.y, want.y) << x << "," << y << " sample " << i << " dim " << d;
      ASSERT_EQ(s.get_1d(d), want.x);  // a 1D request is the 2D request's first coordinate
      ++checked;
    }
  EXPECT_EQ(checked, 8 * 13);
}

// The renderer keeps its samplers across tiles and passes (render/renderer.cpp, TileSamplers): that
// is only right if what a sampler draws depends on what it was last started on and nothing else.
// Each sampler, after being started elsewhere (another pixel, 256 × 256 block, epoch) and drawing
// numbers there, draws exactly the numbers of a fresh sampler started on the same pixel sample.
template <class Sampler>
void expect_restart_forgets_the_past(Sampler fresh, Sampler used) {
  for (auto [x, y, i] : {std::tuple{3, 4, 0}, {300, 4, 1}, {3, 700, 9}, {12, 13, 5 + 65536}}) {
    used.start_pixel_sample(x + 1, y, uint64_t(i) + 1);  // a neighbour, another sample
    for (uint32_t d = 0; d < 40; ++d) (void)used.get_2d(d);
    used.start_pixel_sample(x, y, uint64_t(i));
    Sampler reference = fresh;
    reference.start_pixel_sample(x, y, uint64_t(i));
    for (uint32_t d : {0u, 1u, 2u, 3u, 7u, 30u, 71u, 72u, 500u, sample_dim::shading_walk(0), sample_dim::shading_walk(12)}) {
      const Vec2f a = used.get_2d(d), b = reference.get_2d(d);
      EXPECT_EQ(a.x, b.x) << "pixel " << x << "," << y << " sample " << i << " dim " << d;
      EXPECT_EQ(a.y, b.y) << "pixel " << x << "," << y << " sample " << i << " dim " << d;
      EXPECT_EQ(used.get_1d(d), reference.get_1d(d));
    }
  }
}

TEST(Samplers, RestartedSamplerDrawsWhatAFreshOneDraws) {
  expect_restart_forgets_the_past(IndependentSampler(11, 1024), IndependentSampler(11, 1024));
  expect_restart_forgets_the_past(ZSobolSampler(11, 3), ZSobolSampler(11, 3));
}

TEST(ZSobol, SameStreamMeansSameSeedBudgetBlockAndEpoch) {
  ZSobolSampler a(5, 2), b(5, 2);
  EXPECT_FALSE(a.same_stream(b));  // never started: no seed tables yet
  a.start_pixel_sample(0, 0, 0);
  b.start_pixel_sample(255, 17, 3);  // the same 256 × 256 block, the same epoch (budget 4)
  EXPECT_TRUE(a.same_stream(b));
  b.start_pixel_sample(256, 17, 3);  // the next block
  EXPECT_FALSE(a.same_stream(b));
  b.start_pixel_sample(0, 0, 4);  // the next epoch
  EXPECT_FALSE(a.same_stream(b));
  ZSobolSampler other_seed(6, 2), other_budget(5, 3);
  other_seed.start_pixel_sample(0, 0, 0);
  other_budget.start_pixel_sample(0, 0, 0);
  EXPECT_FALSE(a.same_stream(other_seed));
  EXPECT_FALSE(a.same_stream(other_budget));
}

// start_pixel_sample builds the reversed sequence index from tables (sobol::reversed_morton_index);
// it must be reverse_bits of the index THE SAMPLE INDEX defines, (morton(x, y) << k) | s, for every
// 8-bit (x, y), every budget k and samples s below 2^k (the lowest, the highest, and others).
TEST(ZSobol, ReversedIndexFromTablesIsTheReversedIndex) {
  int checked = 0;
  for (int k = 0; k <= ZSobolSampler::kMaxLog2SampleBudget; ++k) {
    const uint32_t top = (1u << k) - 1;
    for (uint32_t s : {0u, top, top / 3, top & 0x0f0fu})
      for (uint32_t y = 0; y < 256; ++y)
        for (uint32_t x = 0; x < 256; ++x) {
          const uint32_t index = (sobol::morton2_8bit(x, y) << k) | s;
          ASSERT_EQ(sobol::reversed_morton_index(x, y, k, s), sobol::reverse_bits(index)) << x << "," << y << " k " << k;
          ++checked;
        }
  }
  EXPECT_EQ(checked, 17 * 4 * 65536);
}
