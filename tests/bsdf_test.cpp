// Tests of the glTF metallic-roughness BSDF (src/relief/shading/bsdf.cpp): GGX normalisation, pdf
// normalisation, sampling vs. pdf (chi-square), sample value consistency, the Lambertian special
// case, white furnace, reciprocity and the horizon.
#include "relief/shading/bsdf.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "relief/math/vec.h"
#include "test_support.h"

namespace relief {
namespace {

using test::chi_square;
using test::ChiSquare;
using test::integrate_hemisphere;
using test::kPiD;
using test::spherical;
using Rng = test::UniformRng;

struct Material {
  const char* name;
  BsdfParams params;
};

std::vector<Material> test_materials(float roughness) {
  BsdfParams plastic;
  plastic.base_color = {0.6f, 0.3f, 0.2f};
  plastic.metallic = 0;
  plastic.roughness = roughness;
  plastic.specular = 1;
  BsdfParams metal;
  metal.base_color = {0.9f, 0.7f, 0.4f};
  metal.metallic = 1;
  metal.roughness = roughness;
  BsdfParams mixed;
  mixed.base_color = {0.8f, 0.8f, 0.8f};
  mixed.metallic = 0.5f;
  mixed.roughness = roughness;
  mixed.specular = 0.7f;
  mixed.specular_color = {1.f, 0.5f, 2.f};
  return {{"plastic", plastic}, {"metal", metal}, {"mixed", mixed}};
}

const float kRoughness[] = {0.2f, 0.5f, 1.0f};
const double kWoTheta[] = {0.0, 0.7, 1.3};  // radians: normal, ~40°, ~75°


// (b) GGX normalisation: ∫ D(m) (m·n) dω = 1, and the visible normal distribution integrates to 1.
TEST(Ggx, DistributionIsNormalised) {
  for (float r : kRoughness) {
    const float alpha = ggx_alpha(r);
    double d_int = integrate_hemisphere([&](Vec3f m) { return double(ggx_d(m, alpha)) * m.z; }, 8192, 4);
    EXPECT_NEAR(d_int, 1.0, 2e-3) << "roughness " << r;
    for (double t : kWoTheta) {
      const Vec3f wo = spherical(t, 0.3);
      double v_int = integrate_hemisphere([&](Vec3f m) { return double(ggx_vndf_pdf(wo, m, alpha)); }, 2048, 512);
      EXPECT_NEAR(v_int, 1.0, 3e-3) << "roughness " << r << " wo theta " << t;
    }
  }
}

TEST(Ggx, AlphaAndG1Ranges) {
  EXPECT_FLOAT_EQ(ggx_alpha(0.5f), 0.25f);
  EXPECT_FLOAT_EQ(ggx_alpha(0.f), 1e-3f);
  EXPECT_FLOAT_EQ(ggx_alpha(1.f), 1.f);
  for (float r : kRoughness) {
    const float alpha = ggx_alpha(r);
    EXPECT_FLOAT_EQ(ggx_g1(Vec3f(0, 0, 1), alpha), 1.f);
    float prev = 1.f;
    for (double t = 0; t < 1.57; t += 0.05) {
      float g = ggx_g1(spherical(t, 1.0), alpha);
      EXPECT_GE(g, 0.f);
      EXPECT_LE(g, prev + 1e-6f);  // masking grows toward grazing
      prev = g;
    }
    EXPECT_EQ(ggx_g1(Vec3f(0.6f, 0, -0.8f), alpha), 0.f);
  }
}

TEST(Ggx, VndfSamplesAreVisibleNormals) {
  Rng rng(7);
  for (float r : kRoughness) {
    const float alpha = ggx_alpha(r);
    for (double t : kWoTheta) {
      const Vec3f wo = spherical(t, 2.0);
      for (int i = 0; i < 2000; ++i) {
        float u1 = rng.next(), u2 = rng.next();
        Vec3f m = ggx_sample_vndf(wo, alpha, u1, u2);
        ASSERT_NEAR(length(m), 1.f, 1e-4f);
        ASSERT_GE(m.z, 0.f);
        ASSERT_GE(dot(wo, m), -1e-4f);
      }
    }
  }
}

// (a) bsdf_pdf integrates over the upper hemisphere to the probability that bsdf_sample returns a
// direction (the specular lobe loses the reflections that land below the horizon; the diffuse lobe
// loses nothing). Tolerance: 4 binomial standard errors of the acceptance estimate + 3e-3 quadrature.
TEST(Bsdf, PdfIntegratesToAcceptanceProbability) {
  Rng rng(1234);
  const int n = 100000;
  for (float r : kRoughness) {
    for (const Material& mat : test_materials(r)) {
      for (double t : kWoTheta) {
        const Vec3f wo = spherical(t, 0.5);
        double integral =
            integrate_hemisphere([&](Vec3f wi) { return double(bsdf_pdf(mat.params, wo, wi)); }, 1024, 512);
        int accepted = 0;
        for (int i = 0; i < n; ++i) accepted += bsdf_sample(mat.params, wo, rng.next3()).has_value();
        const double p = double(accepted) / n;
        const double se = std::sqrt(std::max(p * (1 - p), 1e-12) / n);
        EXPECT_NEAR(integral, p, 4 * se + 3e-3) << mat.name << " roughness " << r << " wo theta " << t;
        EXPECT_LE(integral, 1.0 + 3e-3);
      }
    }
  }
  // Pure diffuse: exactly normalised.
  BsdfParams diffuse;
  diffuse.specular = 0;
  double integral = integrate_hemisphere([&](Vec3f wi) { return double(bsdf_pdf(diffuse, Vec3f(0, 0, 1), wi)); }, 512, 64);
  EXPECT_NEAR(integral, 1.0, 1e-4);
}

// (c) Histogram of sampled directions over a (cos θ, φ) grid vs. the integrated pdf, plus one cell
// for rejected samples, with Pearson's chi-square at significance 1e-3.
TEST(Bsdf, SamplesMatchPdfChiSquare) {
  const int n_cos = 10, n_phi = 20, n_samples = 200000;
  // Quadrature points per cell; the cell around the normal gets many more θ points because a smooth
  // lobe around the pole (wo = n) is much narrower than the cell there.
  const int sub_t_pole = 512, sub_t = 48, sub_p = 24;
  const double significance = 1e-3;
  Rng rng(42);
  for (float r : kRoughness) {
    for (const Material& mat : test_materials(r)) {
      for (double t : kWoTheta) {
        const Vec3f wo = spherical(t, 0.5);
        // Expected counts: midpoint rule in (θ, φ) inside each cell (cells are uniform in cos θ).
        std::vector<double> expected(n_cos * n_phi + 1, 0.0), observed(n_cos * n_phi + 1, 0.0);
        double total_p = 0;
        for (int i = 0; i < n_cos; ++i) {
          // Cell row i spans cos θ in [1 - (i+1)/n, 1 - i/n], i.e. θ in [ta, tb].
          const double ta = std::acos(1.0 - double(i) / n_cos), tb = std::acos(1.0 - double(i + 1) / n_cos);
          const int nt = i == 0 ? sub_t_pole : sub_t;
          const double dt = (tb - ta) / nt;
          for (int j = 0; j < n_phi; ++j) {
            const double pa = 2 * kPiD * j / n_phi, dp = 2 * kPiD / n_phi / sub_p;
            double sum = 0;
            for (int a = 0; a < nt; ++a) {
              const double th = ta + (a + 0.5) * dt, st = std::sin(th);
              for (int b = 0; b < sub_p; ++b)
                sum += st * bsdf_pdf(mat.params, wo, spherical(th, pa + (b + 0.5) * dp));
            }
            const double prob = sum * dt * dp;
            expected[i * n_phi + j] = prob * n_samples;
            total_p += prob;
          }
        }
        expected.back() = std::max(0.0, 1.0 - total_p) * n_samples;
        for (int s = 0; s < n_samples; ++s) {
          auto smp = bsdf_sample(mat.params, wo, rng.next3());
          if (!smp) {
            observed.back() += 1;
            continue;
          }
          const Vec3f wi = smp->wi;
          int i = std::clamp(static_cast<int>((1.0 - wi.z) * n_cos), 0, n_cos - 1);
          double phi = std::atan2(double(wi.y), double(wi.x));
          if (phi < 0) phi += 2 * kPiD;
          int j = std::clamp(static_cast<int>(phi / (2 * kPiD) * n_phi), 0, n_phi - 1);
          observed[i * n_phi + j] += 1;
        }
        ChiSquare cs = chi_square(observed, expected, significance);
        std::printf("chi2 %-7s roughness %.1f wo_theta %.1f: statistic %8.2f  dof %3d  critical %7.2f\n", mat.name, r,
                    t, cs.statistic, cs.dof, cs.critical);
        EXPECT_FALSE(cs.sample_where_pdf_is_zero) << mat.name << " roughness " << r << " wo theta " << t;
        EXPECT_LT(cs.statistic, cs.critical) << mat.name << " roughness " << r << " wo theta " << t;
      }
    }
  }
}

// (d) sample().value == f cos / pdf, and sample().pdf == bsdf_pdf, for the sampled direction.
TEST(Bsdf, SampleValueIsEvalCosOverPdf) {
  Rng rng(99);
  for (float r : kRoughness) {
    for (const Material& mat : test_materials(r)) {
      for (double t : kWoTheta) {
        const Vec3f wo = spherical(t, 1.1);
        for (int i = 0; i < 2000; ++i) {
          auto s = bsdf_sample(mat.params, wo, rng.next3());
          if (!s) continue;
          ASSERT_GT(s->wi.z, 0.f);
          ASSERT_NEAR(length(s->wi), 1.f, 1e-4f);
          const float pdf = bsdf_pdf(mat.params, wo, s->wi);
          ASSERT_GT(pdf, 0.f);
          ASSERT_NEAR(s->pdf, pdf, 1e-5f * pdf);
          const Vec3f expect = bsdf_eval(mat.params, wo, s->wi) * s->wi.z / pdf;
          ASSERT_TRUE(is_finite(s->value));
          for (int c = 0; c < 3; ++c) ASSERT_NEAR(s->value[c], expect[c], 1e-5f * std::max(1.f, expect[c]));
        }
      }
    }
  }
}

// (e) specular = 0, metallic = 0 is exactly Lambertian.
TEST(Bsdf, ZeroSpecularIsExactlyLambertian) {
  BsdfParams p;
  p.base_color = {0.7f, 0.2f, 0.05f};
  p.metallic = 0;
  p.specular = 0;
  const Vec3f lambert = p.base_color * kInvPi;
  Rng rng(5);
  for (float r : kRoughness) {
    p.roughness = r;
    for (int i = 0; i < 1000; ++i) {
      Vec3f wo = spherical(rng.next() * 1.5, rng.next() * 6.28);
      Vec3f wi = spherical(rng.next() * 1.5, rng.next() * 6.28);
      Vec3f f = bsdf_eval(p, wo, wi);
      ASSERT_EQ(f.x, lambert.x);
      ASSERT_EQ(f.y, lambert.y);
      ASSERT_EQ(f.z, lambert.z);
      ASSERT_FLOAT_EQ(f.x, p.base_color.x / kPi);
      ASSERT_FLOAT_EQ(bsdf_pdf(p, wo, wi), wi.z / kPi);
      auto s = bsdf_sample(p, wo, rng.next3());
      if (s) {
        ASSERT_FLOAT_EQ(s->pdf, s->wi.z / kPi);
      }
    }
  }
}

// (f) White furnace: a white Lambertian (metallic 0, specular 0) reflects everything, E[value] = 1
// (Monte Carlo mean within 4 standard errors from the sample variance; the variance is ~0, so with a
// 1e-4 floor). For the other materials the estimator must agree with the directional albedo
// ∫ f cos dω from quadrature (4 standard errors + 3e-3), and a white metal can only lose energy
// (single scattering: E <= 1).
double mc_albedo(const BsdfParams& p, Vec3f wo, unsigned seed, double* se) {
  Rng rng(seed);
  const int n = 100000;
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    auto s = bsdf_sample(p, wo, rng.next3());
    double v = s ? s->value.x : 0.0;
    sum += v;
    sum2 += v * v;
  }
  const double mean = sum / n;
  *se = std::sqrt(std::max(0.0, (sum2 - n * mean * mean) / (n - 1)) / n);
  return mean;
}

TEST(Bsdf, WhiteFurnace) {
  BsdfParams white;
  white.base_color = Vec3f(1.f);
  white.metallic = 0;
  white.specular = 0;
  for (float r : kRoughness) {
    white.roughness = r;
    for (double t : kWoTheta) {
      double se = 0, mean = mc_albedo(white, spherical(t, 0.2), 11, &se);
      EXPECT_NEAR(mean, 1.0, std::max(4 * se, 1e-4)) << "roughness " << r << " wo theta " << t;
    }
  }
  for (float r : kRoughness) {
    for (Material mat : test_materials(r)) {
      if (std::string(mat.name) == "metal") mat.params.base_color = Vec3f(1.f);
      for (double t : kWoTheta) {
        const Vec3f wo = spherical(t, 0.2);
        double se = 0, mean = mc_albedo(mat.params, wo, 12, &se);
        double quad = integrate_hemisphere(
            [&](Vec3f wi) { return double(bsdf_eval(mat.params, wo, wi).x) * wi.z; }, 1024, 512);
        std::printf("albedo %-7s roughness %.1f wo_theta %.1f: MC %.4f +- %.1e, quadrature %.4f\n", mat.name, r, t,
                    mean, se, quad);
        EXPECT_NEAR(mean, quad, 4 * se + 3e-3) << mat.name << " roughness " << r << " wo theta " << t;
        if (std::string(mat.name) == "metal") {
          EXPECT_LE(mean, 1.0 + 4 * se);
        }
      }
    }
  }
}

TEST(Bsdf, Reciprocity) {
  Rng rng(77);
  for (float r : kRoughness) {
    for (const Material& mat : test_materials(r)) {
      for (int i = 0; i < 2000; ++i) {
        Vec3f a = spherical(std::acos(rng.next()), rng.next() * 2 * kPiD);
        Vec3f b = spherical(std::acos(rng.next()), rng.next() * 2 * kPiD);
        if (a.z <= 0 || b.z <= 0) continue;
        Vec3f fab = bsdf_eval(mat.params, a, b), fba = bsdf_eval(mat.params, b, a);
        for (int c = 0; c < 3; ++c) ASSERT_NEAR(fab[c], fba[c], 1e-5f * std::max(1.f, fab[c])) << mat.name;
      }
    }
  }
}

TEST(Bsdf, ZeroBelowHorizon) {
  Rng rng(3);
  for (float r : kRoughness) {
    for (const Material& mat : test_materials(r)) {
      for (int i = 0; i < 500; ++i) {
        Vec3f up = spherical(rng.next() * 1.5, rng.next() * 6.28);
        Vec3f down = spherical(kPiD - rng.next() * 1.5, rng.next() * 6.28);
        EXPECT_TRUE(is_black(bsdf_eval(mat.params, up, down)));
        EXPECT_TRUE(is_black(bsdf_eval(mat.params, down, up)));
        EXPECT_TRUE(is_black(bsdf_eval(mat.params, down, down)));
        EXPECT_EQ(bsdf_pdf(mat.params, up, down), 0.f);
        EXPECT_EQ(bsdf_pdf(mat.params, down, up), 0.f);
        EXPECT_FALSE(bsdf_sample(mat.params, down, rng.next3()).has_value());
        auto s = bsdf_sample(mat.params, up, rng.next3());
        if (s) {
          EXPECT_GT(s->wi.z, 0.f);
        }
      }
      EXPECT_TRUE(is_black(bsdf_eval(mat.params, Vec3f(1, 0, 0), Vec3f(0, 0, 1))));
      EXPECT_FALSE(bsdf_sample(mat.params, Vec3f(1, 0, 0), Vec3f(0.5f)).has_value());
    }
  }
}

TEST(Bsdf, LobeSelectionExtremes) {
  // Pure metal: the pdf is the specular lobe alone, D_wo(h) / (4 wo·h); no cosine lobe.
  BsdfParams metal;
  metal.metallic = 1;
  Rng rng(8);
  for (float r : kRoughness) {
    metal.roughness = r;
    const float alpha = ggx_alpha(r);
    for (int i = 0; i < 500; ++i) {
      Vec3f wo = spherical(rng.next() * 1.5, rng.next() * 6.28);
      Vec3f wi = spherical(rng.next() * 1.5, rng.next() * 6.28);
      Vec3f h = normalize(wo + wi);
      float expect = ggx_vndf_pdf(wo, h, alpha) / (4 * dot(wo, h));
      ASSERT_NEAR(bsdf_pdf(metal, wo, wi), expect, 1e-5f * expect);
    }
  }
}

// The BSDF in parts (BsdfLobes, BsdfView, BsdfDir) is the same BSDF bit for bit: the prepared
// bsdf_eval_pdf equals the plain one, and bsdf_sample_direction returns a direction exactly when
// bsdf_sample returns a sample, and the same one. Directions cover grazing and below-horizon wo
// (z down to -0.1), and the lobe numbers include the ends of [0, 1).
TEST(Bsdf, PartsAreTheSameBsdfBitForBit) {
  Rng rng(21);
  const float kEdges[] = {0.f, 0x1.fffffep-1f, 1.f};
  int sampled = 0;
  for (float r : {0.f, 0.2f, 0.5f, 1.0f}) {
    std::vector<Material> mats = test_materials(r);
    BsdfParams lambert;
    lambert.specular = 0;
    lambert.roughness = r;
    mats.push_back({"lambert", lambert});
    for (const Material& mat : mats) {
      const BsdfLobes l = bsdf_lobes(mat.params);
      for (int i = 0; i < 4000; ++i) {
        const Vec3f wo = spherical(std::acos(1.1 * rng.next() - 0.1), 6.28 * rng.next());
        const Vec3f wi = spherical(std::acos(1.1 * rng.next() - 0.1), 6.28 * rng.next());
        const BsdfView o = bsdf_view(mat.params, l, wo);
        float pa = -1, pb = -2;
        const Vec3f fa = bsdf_eval_pdf(mat.params, wo, wi, &pa);
        const Vec3f fb = bsdf_eval_pdf(mat.params, l, o, bsdf_dir(l, wi), &pb);
        ASSERT_EQ(pa, pb) << mat.name;
        ASSERT_TRUE(fa == fb) << mat.name;
        Vec3f u = rng.next3();
        if (i % 8 == 0) u.y = kEdges[(i / 8) % 3];
        const std::optional<BsdfSample> s = bsdf_sample(mat.params, wo, u);
        const std::optional<Vec3f> d = bsdf_sample_direction(l, o, u);
        ASSERT_EQ(s.has_value(), d.has_value()) << mat.name << " wo.z " << wo.z;
        if (!s) continue;
        ++sampled;
        ASSERT_TRUE(s->wi == *d) << mat.name;
      }
    }
  }
  EXPECT_GT(sampled, 40000);  // most of the 64000 draws have wo above the horizon
}

}  // namespace
}  // namespace relief
