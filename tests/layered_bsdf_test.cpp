// The layered glTF BSDF (shading/layered_bsdf.h) and its lobes: the clearcoat (clearcoat_lobe.h)
// and the Charlie sheen (sheen_lobe.h). Sampling against the claimed densities (chi-square, each
// lobe and the composite in the microsurface and flip modes), reciprocity of the lobes and of the
// composite's sheen-over-base, energy bounds (directional albedo ≤ 1 by quadrature), the sheen
// albedo table against an independent Monte Carlo estimate, finite bounded values under every
// shading-normal mode, and the furnace rows (tools/material_furnace.h).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "lobe_chi_square.h"
#include "relief/shading/clearcoat_lobe.h"
#include "relief/shading/layered_bsdf.h"
#include "relief/shading/sheen_lobe.h"
#include "relief/tools/material_furnace.h"
#include "test_support.h"

using namespace relief;
using test::ChiSquare;
using test::hemisphere_sampling_chi_square;
using test::integrate_hemisphere;
using test::kPiD;
using test::spherical;
using Rng = test::UniformRng;

namespace {

double mean3(Vec3f v) { return (double(v.x) + v.y + v.z) / 3.0; }

BsdfParams white_lambert() {
  BsdfParams p;
  p.base_color = Vec3f(1.f);
  p.metallic = 0;
  p.roughness = 1;
  p.specular = 0;
  return p;
}

BsdfParams coated(float coat_roughness, Vec3f coat_normal = {0, 0, 1}) {
  BsdfParams p = white_lambert();
  p.layers.clearcoat.weight = 1.f;
  p.layers.clearcoat.roughness = coat_roughness;
  p.layers.clearcoat.normal = normalize(coat_normal);
  return p;
}

BsdfParams sheened(float sheen_roughness, Vec3f color = Vec3f(1.f)) {
  BsdfParams p = white_lambert();
  p.layers.sheen.color = color;
  p.layers.sheen.roughness = sheen_roughness;
  return p;
}

// A plastic with coat and sheen: every layer at once.
BsdfParams car_paint() {
  BsdfParams p;
  p.base_color = {0.6f, 0.1f, 0.1f};
  p.metallic = 0.3f;
  p.roughness = 0.5f;
  p.layers.clearcoat.weight = 0.8f;
  p.layers.clearcoat.roughness = 0.2f;
  p.layers.clearcoat.normal = normalize(Vec3f(0.2f, -0.1f, 1.f));
  p.layers.sheen.color = {0.5f, 0.6f, 0.9f};
  p.layers.sheen.roughness = 0.4f;
  return p;
}

ShadingNormalModel model_for(ShadingNormalMode mode, Vec3f tilt = {0, 0, 1}) {
  ShadingNormalModel m;
  m.mode = mode;
  if (uses_microsurface(mode)) m.micro = make_microfacet_surface(normalize(tilt));
  m.ng = normalize(Vec3f(-0.3f * tilt.x, -0.3f * tilt.y, 1.f));
  return m;
}

// ∫ f |cos| over the upper hemisphere (reflection lobes), by the midpoint rule.
template <typename F>
double albedo(F f) {
  return integrate_hemisphere([&](Vec3f wi) { return f(wi) * wi.z; }, 256, 256);
}

}  // namespace

// --- The clearcoat lobe ---

// Fixed seed; Pearson's chi-square at significance 1e-3 over 200 (cos θ, φ) cells and a failure
// cell, as the other BSDF sampling tests; coat normals straight and tilted 0.5 rad.
TEST(ClearcoatLobe, SamplesMatchPdfChiSquare) {
  Rng rng(11);
  for (float r : {0.3f, 0.6f, 1.f})
    for (Vec3f n : {Vec3f(0, 0, 1), spherical(0.5, 1.0)})
      for (double t : {0.1, 0.8, 1.3}) {
        ClearcoatParams c{1.f, r, n};
        const ClearcoatLobe l = clearcoat_lobe(c, spherical(t, 2.0));
        const ChiSquare cs = hemisphere_sampling_chi_square(
            [&](Vec3f w) {
              float pdf;
              clearcoat_eval_pdf(l, w, &pdf);
              return pdf;
            },
            [&]() { return clearcoat_sample(l, rng.next2()); }, 200000, 1e-3);
        std::printf("coat chi2 r %.1f n.z %.2f wo theta %.1f: %8.2f dof %3d critical %7.2f\n", r, n.z, t, cs.statistic, cs.dof,
                    cs.critical);
        // A tilted coat normal's horizon cuts through cells whose sub-cell midpoints all lie below
        // it: samples in the sliver above are legitimate there, so the flag is checked untilted.
        if (n.z == 1.f) EXPECT_FALSE(cs.sample_where_pdf_is_zero);
        EXPECT_LT(cs.statistic, cs.critical) << "r " << r << " n.z " << n.z << " theta " << t;
      }
}

TEST(ClearcoatLobe, ReciprocalAndNothingBelowEitherHorizon) {
  Rng rng(12);
  const Vec3f n = spherical(0.6, 0.4);
  const ClearcoatParams c{1.f, 0.4f, n};
  int below = 0;
  for (int k = 0; k < 20000; ++k) {
    const Vec3f a = spherical(std::acos(2 * rng.next() - 1), 2 * kPiD * rng.next());
    const Vec3f b = spherical(std::acos(2 * rng.next() - 1), 2 * kPiD * rng.next());
    float pa, pb;
    const float fab = clearcoat_eval_pdf(clearcoat_lobe(c, a), b, &pa);
    const float fba = clearcoat_eval_pdf(clearcoat_lobe(c, b), a, &pb);
    ASSERT_TRUE(std::isfinite(fab) && fab >= 0);
    ASSERT_NEAR(fab, fba, 1e-4f * std::max(fab, 1.f));
    if (a.z <= 0 || b.z <= 0 || dot(a, n) <= 0 || dot(b, n) <= 0) {
      ++below;
      ASSERT_EQ(fab, 0.f);
      ASSERT_EQ(pa, 0.f);
    }
  }
  EXPECT_GT(below, 10000);
}

// The lobe alone (no Fresnel) loses energy only by masking: ∫ f cos ≤ 1, and near 1 where smooth.
TEST(ClearcoatLobe, AlbedoAtMostOne) {
  for (float r : {0.2f, 0.5f, 1.f})
    for (double t : {0.0, 0.7, 1.2, 1.45}) {
      const ClearcoatLobe l = clearcoat_lobe(ClearcoatParams{1.f, r, {0, 0, 1}}, spherical(t, 0.0));
      const double a = albedo([&](Vec3f wi) {
        float pdf;
        return double(clearcoat_eval_pdf(l, wi, &pdf));
      });
      EXPECT_LE(a, 1.0 + 2e-3) << r << " " << t;
      // Smooth and not grazing: almost no masking; rough and grazing: GGX masks up to ~70%.
      EXPECT_GT(a, r < 0.3f && t < 1.0 ? 0.97 : 0.25) << r << " " << t;
    }
  EXPECT_FLOAT_EQ(clearcoat_fresnel(1.f), 0.04f);
  EXPECT_FLOAT_EQ(clearcoat_fresnel(0.f), 1.f);
}

// --- The sheen lobe ---

TEST(SheenLobe, SamplesMatchPdfChiSquare) {
  Rng rng(21);
  for (Vec3f n : {Vec3f(0, 0, 1), spherical(0.7, 2.0)})
    for (double t : {0.2, 1.2}) {
      const SheenLobe l = sheen_lobe(SheenParams{Vec3f(1.f), 0.5f}, n, spherical(t, 1.0));
      const ChiSquare cs = hemisphere_sampling_chi_square(
          [&](Vec3f w) {
            float pdf;
            sheen_eval_pdf(l, w, &pdf);
            return pdf;
          },
          [&]() { return sheen_sample(l, rng.next2()); }, 200000, 1e-3);
      if (n.z == 1.f) EXPECT_FALSE(cs.sample_where_pdf_is_zero);  // as for the coat
      EXPECT_LT(cs.statistic, cs.critical) << n.z << " " << t;
    }
}

TEST(SheenLobe, ReciprocalFiniteAndAlbedoAtMostOne) {
  Rng rng(22);
  for (int k = 0; k < 20000; ++k) {
    const Vec3f n = spherical(1.2 * rng.next(), 6.28 * rng.next());
    const SheenParams s{Vec3f(1.f), rng.next()};
    const Vec3f a = spherical(std::acos(rng.next()), 2 * kPiD * rng.next());
    const Vec3f b = spherical(std::acos(rng.next()), 2 * kPiD * rng.next());
    float pa, pb;
    const float fab = sheen_eval_pdf(sheen_lobe(s, n, a), b, &pa);
    const float fba = sheen_eval_pdf(sheen_lobe(s, n, b), a, &pb);
    ASSERT_TRUE(std::isfinite(fab) && fab >= 0);
    ASSERT_NEAR(fab, fba, 1e-4f * std::max(fab, 1.f));
  }
  for (float r : {0.f, 0.3f, 0.7f, 1.f})
    for (double t : {0.0, 0.8, 1.5}) {
      const SheenLobe l = sheen_lobe(SheenParams{Vec3f(1.f), r}, {0, 0, 1}, spherical(t, 0.0));
      const double a = albedo([&](Vec3f wi) {
        float pdf;
        return double(sheen_eval_pdf(l, wi, &pdf));
      });
      EXPECT_LE(a, 1.0) << r << " " << t;
      EXPECT_GT(a, 0.0) << r << " " << t;
    }
  // The Λ fit is continuous at μ = 1/2, where its two branches meet.
  for (float alpha : {0.01f, 0.3f, 1.f}) EXPECT_NEAR(charlie_lambda(0.4999f, alpha), charlie_lambda(0.5001f, alpha), 1e-2f * charlie_lambda(0.5f, alpha));
}

// The table against an independent estimate: Monte Carlo with uniform hemisphere directions from a
// fixed seed (not the table's midpoint grid), tolerance 4 standard errors of that estimate plus the
// table's interpolation error, 1.5% of the value, at points between the table's nodes.
TEST(SheenLobe, AlbedoTableMatchesIndependentEstimate) {
  Rng rng(23);
  for (float r : {0.05f, 0.27f, 0.5f, 0.83f})
    for (float mu : {0.07f, 0.33f, 0.61f, 0.95f}) {
      const Vec3f wo(std::sqrt(1 - mu * mu), 0.f, mu);
      const SheenLobe l = sheen_lobe(SheenParams{Vec3f(1.f), r}, {0, 0, 1}, wo);
      const int n = 400000;
      double sum = 0, sum2 = 0;
      for (int k = 0; k < n; ++k) {
        const Vec3f wi = spherical(std::acos(rng.next()), 2 * kPiD * rng.next());
        float pdf;
        const double v = sheen_eval_pdf(l, wi, &pdf) * wi.z * 2 * kPiD;
        sum += v;
        sum2 += v * v;
      }
      const double mean = sum / n, se = std::sqrt(std::max(0.0, sum2 / n - mean * mean) / n);
      const double table = sheen_albedo(mu, r);
      // 1e-3 absolute: at small roughness E is tiny and varies by decades between nodes; an error
      // of 1e-3 in E changes the light reaching the base by 0.1%.
      EXPECT_NEAR(table, mean, 4 * se + 0.015 * mean + 1e-3) << "mu " << mu << " r " << r;
    }
}

// --- The composite ---

namespace {

float layered_pdf(const SurfaceBsdfView& v, Vec3f w) {
  float pdf;
  layered_bsdf_eval_pdf(v, w, &pdf);
  return pdf;
}

}  // namespace

TEST(LayeredBsdf, SamplesMatchPdfChiSquare) {
  Rng rng(31);
  for (ShadingNormalMode mode : {ShadingNormalMode::Matte, ShadingNormalMode::Flip})
    for (const BsdfParams& p : {coated(0.3f), sheened(0.4f), car_paint()})
      for (double t : {0.2, 1.2}) {
        const ShadingNormalModel m = model_for(mode, spherical(0.5, 0.3));
        const SurfaceBsdfView v = surface_bsdf_view(p, m, spherical(t, 2.5));
        const ChiSquare cs = hemisphere_sampling_chi_square(
            [&](Vec3f w) { return layered_pdf(v, w); },
            [&]() -> std::optional<Vec3f> {
              const auto s = layered_bsdf_sample(v, rng.next3(), rng.next2(), rng.next());
              if (!s) return std::nullopt;
              return s->wi;
            },
            200000, 1e-3);
        std::printf("layered chi2 %s wo theta %.1f: %8.2f dof %3d critical %7.2f\n", shading_normal_mode_name(mode), t, cs.statistic,
                    cs.dof, cs.critical);
        EXPECT_FALSE(cs.sample_where_pdf_is_zero);
        EXPECT_LT(cs.statistic, cs.critical) << shading_normal_mode_name(mode) << " theta " << t;
      }
}

// A sample's pdf and weight are the evaluation's at its direction: the mixture density is exact.
TEST(LayeredBsdf, SampleAgreesWithEvaluation) {
  Rng rng(32);
  int checked = 0;
  for (ShadingNormalMode mode : kAllShadingNormalModes)
    for (const BsdfParams& p : {coated(0.2f), sheened(0.7f), car_paint()})
      for (int k = 0; k < 3000; ++k) {
        const ShadingNormalModel m = model_for(mode, spherical(1.2 * rng.next(), 6.28 * rng.next()));
        const SurfaceBsdfView v = surface_bsdf_view(p, m, spherical(std::acos(rng.next()), 6.28 * rng.next()));
        const auto s = layered_bsdf_sample(v, rng.next3(), rng.next2(), rng.next());
        if (!s || s->delta) continue;
        float pdf;
        const Vec3f f = layered_bsdf_eval_pdf(v, s->wi, &pdf);
        ASSERT_NEAR(s->pdf, pdf, 1e-5f * pdf);
        for (int c = 0; c < 3; ++c) ASSERT_NEAR(s->value[c], f[c] * std::fabs(s->wi.z) / pdf, 1e-4f * (s->value[c] + 1e-3f));
        ++checked;
      }
  EXPECT_GT(checked, 30000);
}

// Reciprocity where the model has it: sheen over the base (the extension's min-form albedo scaling
// is symmetric) in the flip mode; with a coat, the extension's layering weight depends on wo only,
// so f(wo, wi) - f(wi, wo) is exactly that weight's difference acting on coat minus the rest.
TEST(LayeredBsdf, ReciprocityOfTheComposite) {
  Rng rng(33);
  const ShadingNormalModel m = model_for(ShadingNormalMode::Flip);
  BsdfParams sheen_plastic = sheened(0.5f, {0.8f, 0.6f, 0.9f});
  sheen_plastic.roughness = 0.4f;
  sheen_plastic.specular = 1;
  const BsdfParams coat = coated(0.3f);
  for (int k = 0; k < 20000; ++k) {
    const Vec3f a = spherical(std::acos(rng.next()), 2 * kPiD * rng.next());
    const Vec3f b = spherical(std::acos(rng.next()), 2 * kPiD * rng.next());
    float pa, pb;
    const Vec3f fab = surface_bsdf_eval_pdf(sheen_plastic, m, a, b, &pa), fba = surface_bsdf_eval_pdf(sheen_plastic, m, b, a, &pb);
    for (int c = 0; c < 3; ++c) ASSERT_NEAR(fab[c], fba[c], 1e-4f * std::max(fab[c], 1.f)) << k;
    // With the coat: f = k(wo) coat + (1 - k(wo)) base, both parts reciprocal.
    const Vec3f gab = surface_bsdf_eval_pdf(coat, m, a, b, &pa), gba = surface_bsdf_eval_pdf(coat, m, b, a, &pb);
    float dummy;
    const float lobe = clearcoat_eval_pdf(clearcoat_lobe(coat.layers.clearcoat, a), b, &dummy);
    const float base = a.z > 0 && b.z > 0 ? float(1.0 / kPiD) : 0.f;
    const float ka = clearcoat_fresnel(a.z), kb = clearcoat_fresnel(b.z);
    ASSERT_NEAR(gab.x - gba.x, (ka - kb) * (lobe - base), 1e-4f * std::max(lobe, 1.f)) << k;
  }
}

// Directional albedo ≤ 1 for white bases under every layer combination (quadrature), in the
// default mode with a tilted microsurface and in flip; and the furnace's exact row.
TEST(LayeredBsdf, AlbedoAtMostOne) {
  BsdfParams both = coated(0.4f);
  both.layers.sheen = SheenParams{Vec3f(1.f), 0.5f};
  for (ShadingNormalMode mode : {ShadingNormalMode::Matte, ShadingNormalMode::Flip})
    for (const BsdfParams& p : {coated(0.1f), coated(0.6f), coated(0.3f, spherical(0.4, 0.0)), sheened(0.2f), sheened(1.f), both})
      for (double t : {0.0, 0.6, 1.1, 1.47}) {
        const ShadingNormalModel m = model_for(mode, spherical(0.3, 1.0));
        const SurfaceBsdfView v = surface_bsdf_view(p, m, spherical(t, 0.0));
        const double a = albedo([&](Vec3f wi) {
          float pdf;
          return mean3(layered_bsdf_eval_pdf(v, wi, &pdf));
        });
        const std::string what = std::string(shading_normal_mode_name(mode)) + " theta " + std::to_string(t) + " coat " +
                                 std::to_string(p.layers.clearcoat.weight) + " r " + std::to_string(p.layers.clearcoat.roughness) +
                                 " n.z " + std::to_string(p.layers.clearcoat.normal.z) + " sheen r " + std::to_string(p.layers.sheen.roughness);
        EXPECT_LE(a, 1.0 + 3e-3) << what;
        EXPECT_GT(a, 0.4) << what;
      }
}

// Every shading-normal mode: finite, non-negative values and densities, and sample weights
// bounded (the layers only scale the base's weights, or add lobes whose weight f cos / pdf of the
// mixture is at most 1 / q of the chosen lobe), for random normals, directions and materials.
TEST(LayeredBsdf, FiniteAndBoundedUnderEveryMode) {
  Rng rng(34);
  for (ShadingNormalMode mode : kAllShadingNormalModes) {
    double worst = 0;
    for (int k = 0; k < 20000; ++k) {
      BsdfParams p = car_paint();
      p.layers.clearcoat.roughness = rng.next();
      p.layers.clearcoat.normal = spherical(1.4 * rng.next(), 6.28 * rng.next());
      p.layers.sheen.roughness = rng.next();
      const ShadingNormalModel m = model_for(mode, spherical(1.5 * rng.next(), 6.28 * rng.next()));
      const Vec3f wo = spherical(std::acos(rng.next()) , 6.28 * rng.next());
      const SurfaceBsdfView v = surface_bsdf_view(p, m, wo);
      const Vec3f wi = spherical(std::acos(2 * rng.next() - 1), 6.28 * rng.next());
      float pdf;
      const Vec3f f = surface_bsdf_eval_pdf(v, wi, &pdf);
      ASSERT_TRUE(std::isfinite(f.x + f.y + f.z) && std::isfinite(pdf)) << shading_normal_mode_name(mode);
      ASSERT_GE(std::min({f.x, f.y, f.z}), 0.f) << shading_normal_mode_name(mode) << " " << k;
      ASSERT_GE(pdf, 0.f);
      const auto s = surface_bsdf_sample(v, rng.next3(), rng.next2(), rng.next());
      if (!s) continue;
      ASSERT_TRUE(std::isfinite(s->value.x + s->value.y + s->value.z)) << shading_normal_mode_name(mode);
      worst = std::max(worst, double(max_component(s->value)));
    }
    std::printf("%s: largest sample weight %.3f\n", shading_normal_mode_name(mode), worst);
    EXPECT_LT(worst, 50.0) << shading_normal_mode_name(mode);
  }
}

// A layer only changes the layered path: without layers surface_bsdf_* are the base bit for bit.
TEST(LayeredBsdf, NoLayersIsThePlainBase) {
  Rng rng(35);
  BsdfParams p = car_paint();
  p.layers = BsdfLayers{};
  for (ShadingNormalMode mode : kAllShadingNormalModes)
    for (int k = 0; k < 500; ++k) {
      const ShadingNormalModel m = model_for(mode, spherical(1.0 * rng.next(), 6.28 * rng.next()));
      const SurfaceBsdfView v = surface_bsdf_view(p, m, spherical(std::acos(rng.next()), 6.28 * rng.next()));
      const Vec3f wi = spherical(std::acos(rng.next()), 6.28 * rng.next());
      float a, b;
      ASSERT_TRUE(surface_bsdf_eval_pdf(v, wi, &a) == base_surface_bsdf_eval_pdf(v, wi, &b));
      ASSERT_EQ(a, b);
    }
}

// --- The furnace per extension ---

// The rows whose lobes this build has: exact ones at 1 within 1%, the others ≤ 1 and at their
// quadrature albedo (run_material_furnace_row's criterion, sampled within 1% + 4 standard errors).
TEST(MaterialFurnace, RowsPass) {
  MaterialFurnaceOptions o;
  o.samples = 100000;
  int active = 0;
  for (const MaterialFurnaceConfig& c : material_furnace_configs()) {
    const MaterialFurnaceRow r = run_material_furnace_row(c, o);
    std::printf("%-46s mean %.4f min %.4f expected %.4f %.4f max %.4f %s\n", r.name.c_str(), r.mean, r.min, r.expected_mean,
                r.expected_min, r.max, r.layer_active ? (r.pass ? "ok" : "FAIL") : "(lobe not in this build)");
    if (!r.layer_active) continue;
    ++active;
    EXPECT_TRUE(r.pass) << r.name;
    if (c.exact) EXPECT_NEAR(r.mean, 1.0, 0.01) << r.name;
    else EXPECT_LE(r.max, 1.0 + 0.01) << r.name;
  }
  EXPECT_GE(active, 6);  // base, two coats, two sheens, coat + sheen
}
