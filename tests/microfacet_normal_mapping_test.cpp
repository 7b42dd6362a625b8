// Microfacet-based normal mapping (src/relief/shading/microfacet_normal_mapping.*): energy, reciprocity,
// sampling vs. pdf (chi-square, as for the GGX BSDF in bsdf_test), finite values at grazing angles.
#include "relief/shading/microfacet_normal_mapping.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "relief/shading/surface_bsdf.h"
#include "test_support.h"

namespace relief {
namespace {

using test::chi_square;
using test::ChiSquare;
using test::integrate_hemisphere;
using test::kPiD;
using test::spherical;
using Rng = test::UniformRng;

BsdfParams lambert() {
  BsdfParams p;
  p.base_color = Vec3f(1.f);
  p.specular = 0;
  p.roughness = 1;
  return p;
}
BsdfParams plastic(float r) {
  BsdfParams p;
  p.base_color = {0.6f, 0.3f, 0.2f};
  p.roughness = r;
  return p;
}
BsdfParams conductor(float r) {  // F = 1
  BsdfParams p;
  p.base_color = Vec3f(1.f);
  p.metallic = 1;
  p.roughness = r;
  return p;
}

// Perturbed normals tilted 30°, 60° and 80° from ωg, at an azimuth away from the test's axes.
const double kTilt[] = {0.52, 1.05, 1.40};

// An albedo-1 Lambertian BSDF on the microsurface reflects everything: ∫ f <ωi,ωg> dωi plus the
// mirror lobe's weight is 1 for every ωo. Midpoint quadrature on 1024 × 1024 (θ, φ) cells; f has
// kinks (where G1 stops being 1) but no singularities, so the quadrature error is below 1e-3
// (measured: the worst case printed); the tolerance 3e-3 fails for a lost term (each carries
// 5-50% of the energy for these normals).
TEST(MicrofacetNormalMapping, LambertianAlbedoIsOne) {
  const BsdfParams p = lambert();
  double worst = 0;
  for (double tilt : kTilt) {
    const MicrofacetSurface s = make_microfacet_surface(spherical(tilt, 0.3));
    for (double t : {0.0, 0.6, 1.2, 1.5}) {
      for (double phi : {0.3, 0.3 + kPiD, 2.0}) {  // toward ωp, toward ωt, across
        const Vec3f wo = spherical(t, phi);
        const double albedo = integrate_hemisphere(
                                  [&](Vec3f wi) {
                                    float pdf;
                                    return double(microfacet_eval_pdf(p, s, wo, wi, &pdf).x) * wi.z;
                                  },
                                  1024, 1024) +
                              microfacet_mirror_weight(s, wo);
        worst = std::max(worst, std::fabs(albedo - 1));
        EXPECT_NEAR(albedo, 1.0, 3e-3) << "tilt " << tilt << " wo theta " << t << " phi " << phi;
      }
    }
  }
  std::printf("microfacet Lambertian albedo: worst |albedo - 1| = %.2e\n", worst);
}

// The continuous pdf integrates to the probability that a sample is continuous (not the mirror
// lobe, not rejected by the wrapped BSDF).
TEST(MicrofacetNormalMapping, PdfIntegratesToContinuousSampleProbability) {
  Rng rng(7);
  const int n = 100000;
  for (const BsdfParams& p : {lambert(), plastic(0.5f), conductor(0.4f)}) {
    for (double tilt : kTilt) {
      const MicrofacetSurface s = make_microfacet_surface(spherical(tilt, 0.3));
      for (double t : {0.2, 1.0, 1.4}) {
        const Vec3f wo = spherical(t, 0.3 + 2.3);
        const double integral = integrate_hemisphere(
            [&](Vec3f wi) {
              float pdf;
              microfacet_eval_pdf(p, s, wo, wi, &pdf);
              return double(pdf);
            },
            1024, 512);
        int continuous = 0;
        for (int i = 0; i < n; ++i) {
          auto smp = microfacet_sample(p, s, wo, rng.next3(), rng.next2());
          continuous += smp && !smp->delta;
        }
        const double q = double(continuous) / n, se = std::sqrt(std::max(q * (1 - q), 1e-12) / n);
        EXPECT_NEAR(integral, q, 4 * se + 4e-3) << "tilt " << tilt << " wo theta " << t;
      }
    }
  }
}

// Reciprocity, f(ωo, ωi) = f(ωi, ωo), on random direction pairs and random perturbed normals.
// float arithmetic: relative 1e-3 (a wrong pairing of the ωt terms is off by tens of percent).
TEST(MicrofacetNormalMapping, Reciprocity) {
  Rng rng(2024);
  int checked = 0;
  double worst = 0;
  for (const BsdfParams& p : {lambert(), plastic(0.3f), conductor(0.5f)}) {
    for (int i = 0; i < 20000; ++i) {
      const MicrofacetSurface s = make_microfacet_surface(spherical(std::acos(0.15 + 0.85 * rng.next()), 2 * kPiD * rng.next()));
      const Vec3f wo = spherical(std::acos(rng.next()), 2 * kPiD * rng.next());
      const Vec3f wi = spherical(std::acos(rng.next()), 2 * kPiD * rng.next());
      float pa, pb;
      const Vec3f a = microfacet_eval_pdf(p, s, wo, wi, &pa), b = microfacet_eval_pdf(p, s, wi, wo, &pb);
      for (int c = 0; c < 3; ++c) {
        const double scale = std::max({double(a[c]), double(b[c]), 1e-3});
        const double rel = std::fabs(a[c] - b[c]) / scale;
        worst = std::max(worst, rel);
        ASSERT_LT(rel, 1e-3) << "pair " << i << " channel " << c << ": " << a[c] << " vs " << b[c];
      }
      checked += a.x > 0;
    }
  }
  std::printf("microfacet reciprocity: worst relative difference %.2e over %d nonzero pairs\n", worst, checked);
  EXPECT_GT(checked, 30000);
}

// Histogram of sampled directions over (cos θ, φ) cells against the integrated pdf, with a cell for
// mirror-lobe samples (expected: its weight) and one for rejected samples; Pearson's chi-square
// at significance 1e-3, as bsdf_test's SamplesMatchPdfChiSquare.
TEST(MicrofacetNormalMapping, SamplesMatchPdfChiSquare) {
  const int n_cos = 10, n_phi = 20, n_samples = 200000;
  const int sub_t = 48, sub_p = 24;
  Rng rng(42);
  for (const BsdfParams& p : {lambert(), plastic(0.5f), conductor(0.5f)}) {
    for (double tilt : kTilt) {
      const MicrofacetSurface s = make_microfacet_surface(spherical(tilt, 0.3));
      for (double t : {0.0, 0.8, 1.3})
      for (double phi : {0.3, 0.3 + 2.3}) {  // toward ωp; mostly toward ωt (seeing both facets or only ωt)
        const Vec3f wo = spherical(t, phi);
        std::vector<double> expected(n_cos * n_phi + 2, 0.0), observed(n_cos * n_phi + 2, 0.0);
        double total_p = 0;
        for (int i = 0; i < n_cos; ++i) {
          const double ta = std::acos(1.0 - double(i) / n_cos), tb = std::acos(1.0 - double(i + 1) / n_cos);
          const double dt = (tb - ta) / sub_t;
          for (int j = 0; j < n_phi; ++j) {
            const double pa = 2 * kPiD * j / n_phi, dp = 2 * kPiD / n_phi / sub_p;
            double sum = 0;
            for (int a = 0; a < sub_t; ++a) {
              const double th = ta + (a + 0.5) * dt, st = std::sin(th);
              for (int b = 0; b < sub_p; ++b) {
                float pdf;
                microfacet_eval_pdf(p, s, wo, spherical(th, pa + (b + 0.5) * dp), &pdf);
                sum += st * pdf;
              }
            }
            expected[i * n_phi + j] = sum * dt * dp * n_samples;
            total_p += sum * dt * dp;
          }
        }
        const double mirror = microfacet_mirror_weight(s, wo);
        expected[n_cos * n_phi] = mirror * n_samples;
        expected[n_cos * n_phi + 1] = std::max(0.0, 1.0 - total_p - mirror) * n_samples;
        for (int k = 0; k < n_samples; ++k) {
          auto smp = microfacet_sample(p, s, wo, rng.next3(), rng.next2());
          if (!smp) {
            observed[n_cos * n_phi + 1] += 1;
            continue;
          }
          if (smp->delta) {
            observed[n_cos * n_phi] += 1;
            continue;
          }
          const Vec3f wi = smp->wi;
          int i = std::clamp(int((1.0 - wi.z) * n_cos), 0, n_cos - 1);
          double phi = std::atan2(double(wi.y), double(wi.x));
          if (phi < 0) phi += 2 * kPiD;
          int j = std::clamp(int(phi / (2 * kPiD) * n_phi), 0, n_phi - 1);
          observed[i * n_phi + j] += 1;
        }
        ChiSquare cs = chi_square(observed, expected, 1e-3);
        std::printf("chi2 roughness %.1f metallic %.0f tilt %.2f wo (%.1f, %.1f) mirror %.3f: statistic %8.2f dof %3d "
                    "critical %7.2f\n", p.roughness, p.metallic, tilt, t, phi, mirror, cs.statistic, cs.dof, cs.critical);
        EXPECT_FALSE(cs.sample_where_pdf_is_zero);
        EXPECT_LT(cs.statistic, cs.critical) << "tilt " << tilt << " wo theta " << t;
      }
    }
  }
}

// 20000 random walks (perturbed normal up to 78° from ωg, ωo over the hemisphere) of material p:
// `check(i, sample, f, pdf)` for every non-Dirac sample, with microfacet_eval_pdf's f and pdf
// for its direction. Returns how many were checked.
template <class Check>
int for_each_walk_sample(unsigned seed, const BsdfParams& p, Check check) {
  Rng rng(seed);
  int checked = 0;
  for (int i = 0; i < 20000; ++i) {
    const MicrofacetSurface s = make_microfacet_surface(spherical(std::acos(0.2 + 0.8 * rng.next()), 2 * kPiD * rng.next()));
    const Vec3f wo = spherical(std::acos(rng.next()), 2 * kPiD * rng.next());
    auto smp = microfacet_sample(p, s, wo, rng.next3(), rng.next2());
    if (!smp || smp->delta) continue;
    float pdf;
    const Vec3f f = microfacet_eval_pdf(p, s, wo, smp->wi, &pdf);
    check(i, *smp, f, pdf);
    if (::testing::Test::HasFatalFailure()) return checked;
    ++checked;
  }
  return checked;
}

// A sample's value is f <ωi,ωg> / pdf with the pdf of microfacet_eval_pdf (what MIS uses).
TEST(MicrofacetNormalMapping, SampleValueIsEvalCosOverPdf) {
  for_each_walk_sample(5, plastic(0.4f), [](int, const BsdfSample& smp, Vec3f f, float pdf) {
    ASSERT_NEAR(smp.pdf, pdf, 1e-5f * std::max(1.f, pdf));
    for (int c = 0; c < 3; ++c) ASSERT_NEAR(smp.value[c], f[c] * smp.wi.z / pdf, 1e-4f * std::max(1.f, smp.value[c]));
  });
}

// The walk's sample carries microfacet_eval_pdf's own f and pdf, bit for bit (microfacet_sample
// reuses what its walk computed, ωo's view and G1(ωi), rather than evaluating afresh).
TEST(MicrofacetNormalMapping, SampleCarriesEvalPdfBitForBit) {
  const int checked = for_each_walk_sample(11, plastic(0.3f), [](int i, const BsdfSample& smp, Vec3f f, float pdf) {
    ASSERT_EQ(smp.pdf, pdf) << i;
    for (int c = 0; c < 3; ++c) ASSERT_EQ(smp.value[c], f[c] * (smp.wi.z / pdf)) << i;
  });
  EXPECT_GT(checked, 10000);
}

// Grazing views and grazing perturbed normals: every value finite and non-negative, through the
// SurfaceBsdf dispatch the path tracer uses.
TEST(MicrofacetNormalMapping, FiniteAtGrazingAngles) {
  Rng rng(11);
  const float zs[] = {0.f, 1e-8f, 1e-6f, 1e-4f, 1e-2f};
  int samples = 0;
  for (const BsdfParams& p : {lambert(), plastic(0.01f), conductor(0.f), conductor(1.f)}) {
    for (float zp : zs) {
      for (float zo : zs) {
        ShadingNormalModel m;
        m.mode = ShadingNormalMode::Schussler;
        m.micro = make_microfacet_surface(normalize(Vec3f(std::sqrt(std::max(0.f, 1 - zp * zp)), 0.f, zp)));
        for (int k = 0; k < 200; ++k) {
          const float phi = 2 * kPi * rng.next();
          const float so = std::sqrt(std::max(0.f, 1 - zo * zo));
          const Vec3f wo{so * std::cos(phi), so * std::sin(phi), zo};
          const Vec3f wi = spherical(std::acos(rng.next()), 2 * kPiD * rng.next());
          float pdf = -1;
          const Vec3f f = surface_bsdf_eval_pdf(p, m, wo, wi, &pdf);
          ASSERT_TRUE(is_finite(f) && f.x >= 0 && f.y >= 0 && f.z >= 0) << zp << " " << zo;
          ASSERT_TRUE(std::isfinite(pdf) && pdf >= 0);
          auto smp = surface_bsdf_sample(p, m, wo, rng.next3(), rng.next2());
          if (!smp) continue;
          ++samples;
          ASSERT_TRUE(is_finite(smp->value) && is_finite(smp->wi) && std::isfinite(smp->pdf));
          ASSERT_TRUE(smp->value.x >= 0 && smp->wi.z > 0);
        }
      }
    }
  }
  EXPECT_GT(samples, 5000);
}

// Without a perturbation the wrapper is the plain BSDF, bit for bit.
TEST(MicrofacetNormalMapping, FlatSurfaceIsThePlainBsdf) {
  const MicrofacetSurface s = make_microfacet_surface({0, 0, 1});
  EXPECT_TRUE(s.flat);
  const BsdfParams p = plastic(0.3f);
  Rng rng(3);
  for (int i = 0; i < 1000; ++i) {
    const Vec3f wo = spherical(std::acos(rng.next()), 6.28 * rng.next()), wi = spherical(std::acos(rng.next()), 6.28 * rng.next());
    float a, b;
    const Vec3f fa = microfacet_eval_pdf(p, s, wo, wi, &a), fb = bsdf_eval_pdf(p, wo, wi, &b);
    ASSERT_EQ(a, b);
    ASSERT_TRUE(fa == fb);
  }
}

// The path tracer makes one SurfaceBsdfView per vertex and uses it for the light sample's
// evaluation and then the BSDF sample (or only the sample). Whichever it does first, and whatever
// the view made on first use, each result must be the one a fresh computation gives, bit for bit:
// flip's against the plain BSDF (bsdf_eval_pdf, bsdf_sample), the other modes' against the
// per-call surface_bsdf_* functions.
TEST(MicrofacetNormalMapping, SharedSurfaceBsdfViewIsBitIdentical) {
  auto same_sample = [](const std::optional<BsdfSample>& a, const std::optional<BsdfSample>& b) {
    if (a.has_value() != b.has_value()) return false;
    if (!a) return true;
    return a->wi == b->wi && a->value == b->value && a->pdf == b->pdf && a->delta == b->delta;
  };
  Rng rng(17);
  int samples = 0, evaluated = 0;
  for (ShadingNormalMode mode : kAllShadingNormalModes) {
    for (const BsdfParams& p : {lambert(), plastic(0.3f), conductor(0.2f)}) {
      for (int i = 0; i < 3000; ++i) {
        ShadingNormalModel m;
        m.mode = mode;
        m.micro = make_microfacet_surface(spherical(std::acos(0.2 + 0.8 * rng.next()), 2 * kPiD * rng.next()));
        m.ng = spherical(std::acos(0.5 + 0.5 * rng.next()), 2 * kPiD * rng.next());
        // Some wo below the horizon too (no walk, nothing to sample).
        const Vec3f wo = spherical(std::acos(1.1 * rng.next() - 0.1), 2 * kPiD * rng.next());
        const Vec3f wi = spherical(std::acos(rng.next()), 2 * kPiD * rng.next());
        const Vec3f u = rng.next3();
        const Vec2f u_walk = rng.next2();
        float pdf_ref = -1;
        const Vec3f f_ref = mode == ShadingNormalMode::Flip ? bsdf_eval_pdf(p, wo, wi, &pdf_ref)
                                                            : surface_bsdf_eval_pdf(p, m, wo, wi, &pdf_ref);
        const std::optional<BsdfSample> s_ref =
            mode == ShadingNormalMode::Flip ? bsdf_sample(p, wo, u) : surface_bsdf_sample(p, m, wo, u, u_walk);
        const bool eval_first = i % 3 != 0, eval_at_all = i % 3 != 2;
        const SurfaceBsdfView view = surface_bsdf_view(p, m, wo);
        float pdf = -2;
        Vec3f f(-1.f);
        if (eval_first) f = surface_bsdf_eval_pdf(view, wi, &pdf);
        const std::optional<BsdfSample> smp = surface_bsdf_sample(view, u, u_walk);
        if (!eval_first && eval_at_all) f = surface_bsdf_eval_pdf(view, wi, &pdf);
        ASSERT_TRUE(same_sample(smp, s_ref)) << int(mode) << " " << i;
        samples += smp.has_value();
        if (!eval_at_all) continue;
        ASSERT_EQ(pdf, pdf_ref) << int(mode) << " " << i;
        ASSERT_TRUE(f == f_ref) << int(mode) << " " << i;
        evaluated += pdf > 0;
      }
    }
  }
  EXPECT_GT(samples, 20000);  // of 36000: the comparisons were not all of empty results
  EXPECT_GT(evaluated, 15000);
}

// microfacet_eval_pdf evaluates the wrapped BSDF twice for the walk's four branches, using the
// tangent facet's mirror symmetry (f(ωo', ωi') = f(ωo, ωi) for the isotropic BSDF; see eval_walk).
// Its f and pdf must equal the header's four-term sum with each term evaluated on its own by the
// plain BSDF in the facet frame. The two differ by float rounding only: directions rounded to
// ~1e-7 move D(h) of a rough-0.2 lobe (α = 0.04) by up to ~1e-7 · 2 tanθ/α² relative, which is
// measured at a few 1e-5 (the worst printed); 1e-3 of the larger value still fails by far for a
// lost or doubled term, which carries 5-50% of f for these normals.
TEST(MicrofacetNormalMapping, TwoEvaluationsEqualTheFourBranchSum) {
  Rng rng(17);
  double worst = 0;
  int nonzero = 0;
  for (const BsdfParams& p : {plastic(0.2f), plastic(0.4f), plastic(1.f), conductor(0.3f)}) {
    for (int i = 0; i < 20000; ++i) {
      const MicrofacetSurface s =
          make_microfacet_surface(spherical(std::acos(0.2 + 0.8 * rng.next()), 2 * kPiD * rng.next()));
      const Vec3f wo = spherical(std::acos(rng.next()), 2 * kPiD * rng.next());
      const Vec3f wi = spherical(std::acos(rng.next()), 2 * kPiD * rng.next());
      if (!(wo.z > 0) || !(wi.z > 0)) continue;
      const float kp = microfacet_lambda_p(s, wo);
      const float kt = std::max(0.f, 1.f - kp - microfacet_mirror_weight(s, wo));
      auto mirror = [&](Vec3f w) { return w - s.wt * (2.f * dot(w, s.wt)); };
      const Vec3f wo_t = mirror(wo), wi_t = mirror(wi);
      const float g_direct = dot(wi, s.wp) > 0 ? microfacet_g1(s, wi) : 0.f;
      const float g_via_t = dot(wi_t, s.wp) > 0 ? 1.f - microfacet_g1(s, wi_t) : 0.f;
      double ref_f = 0, ref_pdf = 0;
      auto term = [&](float k, Vec3f w_in, Vec3f w_out, float g) {
        const Vec3f a = s.fp.to_local(w_in), b = s.fp.to_local(w_out);
        float q = 0;
        const Vec3f f = bsdf_eval_pdf(p, a, b, &q);
        ref_f += double(f.y) * std::max(b.z, 0.f) * k * g;
        ref_pdf += double(q) * k * g;
      };
      term(kp, wo, wi, g_direct);
      term(kp, wo, wi_t, g_via_t);
      term(kt, wo_t, wi, g_direct);
      term(kt, wo_t, wi_t, g_via_t);
      ref_f /= wi.z;
      float pdf = -1;
      const float f = microfacet_eval_pdf(p, s, wo, wi, &pdf).y;
      if (ref_pdf > 0) ++nonzero;
      const double df = std::fabs(f - ref_f) / std::max(ref_f, 1e-3);
      const double dp = std::fabs(pdf - ref_pdf) / std::max(ref_pdf, 1e-3);
      worst = std::max({worst, df, dp});
      ASSERT_LT(df, 1e-3) << "f " << f << " four-branch sum " << ref_f;
      ASSERT_LT(dp, 1e-3) << "pdf " << pdf << " four-branch sum " << ref_pdf;
    }
  }
  std::printf("microfacet two evaluations vs four-branch sum: worst relative difference %.3g over %d nonzero\n", worst,
              nonzero);
  EXPECT_GT(nonzero, 40000);
}

}  // namespace
}  // namespace relief
