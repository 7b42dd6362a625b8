// The transmission lobes (shading/dielectric_btdf.h, shading/diffuse_transmission_lobe.h): sampling
// against the pdf (chi-square over the whole sphere), energy bounds of the dielectric base with
// them (directional albedo of reflection + transmission ≤ 1), the index-matched furnace, and
// reciprocity of diffuse transmission. Fixed seeds throughout.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "relief/shading/dielectric_btdf.h"
#include "relief/shading/diffuse_transmission_lobe.h"
#include "relief/shading/microfacet_normal_mapping.h"
#include "relief/shading/surface_bsdf.h"
#include "test_support.h"

using namespace relief;
using test::chi_square;
using test::ChiSquare;
using test::kPiD;
using test::spherical;
using test::UniformRng;

namespace {

// Histogram of sampled directions on the whole sphere, (cos θ in [-1, 1], φ) cells, against the
// integrated pdf (midpoint rule inside each cell; more θ points in the two pole rows, where smooth
// lobes are narrower than a cell), plus one cell for failed samples. Pearson's chi-square at
// significance 1e-3 (a correct sampler fails one configuration in a thousand).
// eval_pdf(wi, float* pdf) gives the density (its f is not used); sample(u) draws.
template <typename EvalPdf, typename Sample>
ChiSquare sphere_chi_square(EvalPdf eval_pdf, Sample sample, int n_samples, unsigned seed) {
  auto pdf = [&](Vec3f wi) {
    float p = 0;
    eval_pdf(wi, &p);
    return double(p);
  };
  const int n_cos = 20, n_phi = 20, sub_t_pole = 256, sub_t = 24, sub_p = 16;
  std::vector<double> expected(n_cos * n_phi + 1, 0.0), observed(n_cos * n_phi + 1, 0.0);
  double total = 0;
  for (int i = 0; i < n_cos; ++i) {
    const double ca = 1.0 - 2.0 * i / n_cos, cb = 1.0 - 2.0 * (i + 1) / n_cos;
    const double ta = std::acos(ca), tb = std::acos(cb);
    const int nt = i == 0 || i == n_cos - 1 ? sub_t_pole : sub_t;
    const double dt = (tb - ta) / nt;
    for (int j = 0; j < n_phi; ++j) {
      const double pa = 2 * kPiD * j / n_phi, dp = 2 * kPiD / n_phi / sub_p;
      double sum = 0;
      for (int a = 0; a < nt; ++a) {
        const double th = ta + (a + 0.5) * dt, st = std::sin(th);
        for (int b = 0; b < sub_p; ++b) sum += st * pdf(spherical(th, pa + (b + 0.5) * dp));
      }
      const double p = sum * dt * dp;
      expected[i * n_phi + j] = p * n_samples;
      total += p;
    }
  }
  expected.back() = std::max(0.0, 1.0 - total) * n_samples;
  UniformRng rng(seed);
  for (int s = 0; s < n_samples; ++s) {
    std::optional<BsdfSample> smp = sample(rng.next2());
    if (!smp) {
      observed.back() += 1;
      continue;
    }
    const Vec3f w = smp->wi;
    const int i = std::clamp(int((1.0 - w.z) * 0.5 * n_cos), 0, n_cos - 1);
    double phi = std::atan2(double(w.y), double(w.x));
    if (phi < 0) phi += 2 * kPiD;
    const int j = std::clamp(int(phi / (2 * kPiD) * n_phi), 0, n_phi - 1);
    observed[i * n_phi + j] += 1;
  }
  return chi_square(observed, expected, 1e-3);
}

DielectricBtdf btdf(float roughness, float eta, bool thin) {
  DielectricBtdf d;
  d.alpha = ggx_alpha(roughness);
  d.eta = eta;
  const float r = (eta - 1) / (eta + 1);
  d.f0 = Vec3f(r * r);
  d.f90 = Vec3f(1.f);
  d.tint = Vec3f(1.f);
  d.thin_walled = thin;
  return d;
}

// The dielectric base with transmission weight t and diffuse transmission dt, as shading_point.cpp
// fills it, in the flip mode (the plain BSDF: no microsurface).
BsdfParams glass(float roughness, float ior, bool thin, bool from_inside, float t = 1, float dt = 0) {
  BsdfParams p;
  p.base_color = Vec3f(1.f);
  p.metallic = 0;
  p.roughness = roughness;
  p.ior = ior;
  p.layers.transmission.weight = t;
  p.layers.transmission.thin_walled = thin;
  p.layers.transmission.from_inside = from_inside;
  p.layers.diffuse_transmission.weight = dt;
  p.diffuse_weight = (1 - t) * (1 - dt);
  return p;
}

ShadingNormalModel flat_model() {
  ShadingNormalModel m;
  m.mode = ShadingNormalMode::Flip;
  return m;
}

// Mean of the sample weights f |cos| / pdf over n samples (u_layer random too): the directional
// albedo, and its standard error. The BTDF is the radiance form, which scales radiance by 1/η² on
// crossing (η = the relative index of wi's side): energy conservation is about flux, so the
// transmitted samples count η² times their weight (the importance form's albedo, Veach 1997 §5.2).
void directional_albedo(const BsdfParams& p, const ShadingNormalModel& m, Vec3f wo, int n, unsigned seed, double* mean,
                        double* stderr_) {
  const float ior = p.layers.transmission.from_inside ? 1.f / p.ior : p.ior;
  const double eta2 = p.layers.transmission.thin_walled ? 1.0 : double(ior) * ior;
  UniformRng rng(seed);
  const SurfaceBsdfView v = surface_bsdf_view(p, m, wo);
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    const Vec3f u = rng.next3();
    const Vec2f uw = rng.next2();
    const float ul = rng.next();
    std::optional<BsdfSample> s = surface_bsdf_sample(v, u, uw, ul);
    double x = s ? double(max_component(s->value)) * (s->transmitted ? eta2 : 1.0) : 0.0;
    sum += x;
    sum2 += x * x;
  }
  *mean = sum / n;
  *stderr_ = std::sqrt(std::max(0.0, sum2 / n - *mean * *mean) / n);
}

}  // namespace

TEST(DielectricBtdf, SamplesMatchPdfChiSquare) {
  // Rough refraction from outside (η > 1), from inside (η < 1: total internal reflection beyond
  // the critical angle), and the thin-walled lobe.
  for (float r : {0.3f, 0.6f}) {
    for (float eta : {1.5f, 1.33f, 1.f / 1.5f, 1.f / 1.33f}) {
      for (bool thin : {false, true}) {
        if (thin && eta < 1) continue;
        for (double t : {0.2, 0.9, 1.35}) {
          const DielectricBtdf d = btdf(r, eta, thin);
          const Vec3f wo = spherical(t, 0.3);
          ChiSquare cs = sphere_chi_square([&](Vec3f wi, float* pdf) { return dielectric_btdf_eval_pdf(d, wo, wi, pdf); },
                                           [&](Vec2f u) { return dielectric_btdf_sample(d, wo, u); }, 200000, 7);
          std::printf("btdf r %.1f eta %.3f thin %d theta %.2f: chi2 %.1f dof %d critical %.1f\n", r, eta, thin, t,
                      cs.statistic, cs.dof, cs.critical);
          EXPECT_FALSE(cs.sample_where_pdf_is_zero) << r << " " << eta << " " << thin << " " << t;
          EXPECT_LT(cs.statistic, cs.critical) << r << " " << eta << " " << thin << " " << t;
        }
      }
    }
  }
}

TEST(DielectricBtdf, SampleValueIsEvalCosOverPdf) {
  UniformRng rng(3);
  for (float eta : {1.5f, 1.f / 1.5f}) {
    for (bool thin : {false, true}) {
      const DielectricBtdf d = btdf(0.4f, eta, thin);
      const Vec3f wo = spherical(0.5, 1.0);  // inside the critical angle from inside (41.8°)
      int refracted = 0;
      for (int i = 0; i < 2000; ++i) {
        std::optional<BsdfSample> s = dielectric_btdf_sample(d, wo, rng.next2());
        if (!s) continue;
        float pdf = 0;
        const Vec3f f = dielectric_btdf_eval_pdf(d, wo, s->wi, &pdf);
        EXPECT_NEAR(s->pdf, pdf, 1e-4f * pdf);
        EXPECT_NEAR(s->value.x, f.x * std::fabs(s->wi.z) / pdf, 1e-4f);
        EXPECT_EQ(s->transmitted, s->wi.z < 0);
        refracted += s->transmitted;
      }
      EXPECT_GT(refracted, 500);
    }
  }
}

TEST(DielectricBtdf, EnergyBoundsOfReflectionPlusTransmission) {
  // The dielectric base with transmission 1: F reflected by the base's specular lobe, 1 - F
  // refracted (or totally reflected), tinted white. Its directional albedo (of flux: see
  // directional_albedo) is at most 1 (the microfacet lobes lose their multiple scattering, never
  // gain) and at least 0.9 (0.8 at grazing) for the smoother lobes, whose single scattering loses little. Bounds:
  // 4 standard errors of the estimate (40000 samples).
  for (float r : {0.f, 0.3f, 0.7f}) {
    for (float ior : {1.5f, 1.33f, 2.f}) {
      for (bool inside : {false, true}) {
        for (bool thin : {false, true}) {
          if (thin && inside) continue;
          for (double t : {0.1, 0.7, 1.2, 1.5}) {
            double mean = 0, se = 0;
            directional_albedo(glass(r, ior, thin, inside), flat_model(), spherical(t, 0.2), 40000, 11, &mean, &se);
            EXPECT_LE(mean, 1.0 + 4 * se + 1e-6) << r << " " << ior << " " << inside << " " << t;
            // (Grazing views lose more to masking: 0.8 at 86°.)
            if (r <= 0.3f) EXPECT_GT(mean, t < 1.3 ? 0.9 : 0.8) << r << " " << ior << " " << inside << " " << thin << " " << t;
          }
        }
      }
    }
  }
}

TEST(DielectricBtdf, IndexMatchedFurnaceIsOne) {
  // IOR 1, no absorption, smooth: the glTF layering's F reflects (Schlick with F0 = 0, F90 = 1)
  // and 1 - F goes straight through, so every wo keeps all of its energy: 1 within 1% (the
  // smooth lobes' masking at roughness 0, alpha 1e-3, costs less than 0.1%).
  for (double t : {0.0, 0.5, 1.0, 1.3, 1.45}) {
    double mean = 0, se = 0;
    directional_albedo(glass(0.f, 1.f, false, false), flat_model(), spherical(t, 0.4), 20000, 5, &mean, &se);
    EXPECT_NEAR(mean, 1.0, 0.01) << t;
  }
}

TEST(DiffuseTransmission, SamplesMatchPdfChiSquare) {
  const Vec3f color{0.8f, 0.5f, 0.2f};
  for (double t : {0.3, 1.2}) {
    const Vec3f wo = spherical(t, 0.7);
    ChiSquare cs = sphere_chi_square([&](Vec3f wi, float* pdf) { return diffuse_transmission_eval_pdf(color, wo, wi, pdf); },
                                     [&](Vec2f u) { return diffuse_transmission_sample(color, wo, u); }, 100000, 9);
    EXPECT_FALSE(cs.sample_where_pdf_is_zero);
    EXPECT_LT(cs.statistic, cs.critical) << t;
  }
}

TEST(DiffuseTransmission, LobeAndCompositeAreReciprocal) {
  // Seen from the other side the whole frame is reversed (shading_point.cpp), so reciprocity of a
  // transmission is f(wo, wi) = f(-wi, -wo). The lobe alone and inside the dielectric base (with
  // its (1 - F) at the mirrored half vector).
  const Vec3f color{0.9f, 0.6f, 0.3f};
  BsdfParams p = glass(0.5f, 1.5f, true, false, 0.f, 0.7f);
  p.base_color = Vec3f(0.7f, 0.7f, 0.5f);
  const ShadingNormalModel m = flat_model();
  p.layers.diffuse_transmission.color = color;
  UniformRng rng(21);
  for (int i = 0; i < 200; ++i) {
    const Vec3f wo = spherical(std::acos(0.05 + 0.9 * rng.next()), 2 * kPiD * rng.next());
    Vec3f wi = spherical(std::acos(0.05 + 0.9 * rng.next()), 2 * kPiD * rng.next());
    wi.z = -wi.z;
    float pa = 0, pb = 0;
    const Vec3f fa = diffuse_transmission_eval_pdf(color, wo, wi, &pa), fb = diffuse_transmission_eval_pdf(color, -wi, -wo, &pb);
    EXPECT_EQ(fa, fb);
    EXPECT_GT(fa.x, 0.f);
    const Vec3f ca = surface_bsdf_eval_pdf(p, m, wo, wi, &pa), cb = surface_bsdf_eval_pdf(p, m, -wi, -wo, &pb);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(ca[c], cb[c], 1e-5f * std::max(1.f, ca[c]));
    EXPECT_GT(ca.x, 0.f);
  }
  // Same side: nothing.
  float pdf = 1;
  EXPECT_EQ(diffuse_transmission_eval_pdf(color, Vec3f(0, 0, 1), normalize(Vec3f(0.3f, 0, 1)), &pdf), Vec3f(0.f));
  EXPECT_EQ(pdf, 0.f);
}

TEST(DielectricBase, WithoutTransmissionTheBaseIsUnchanged) {
  // diffuse_weight 1 and ior 1.5 (the defaults) leave the base BSDF's bits as they were: the
  // KHR_materials_ior F0 is the literal 0.04 there, and the weight multiplies by 1 exactly.
  EXPECT_EQ(dielectric_f0(1.5f), 0.04f);
  EXPECT_NEAR(dielectric_f0(1.33f), 0.02006f, 1e-5f);
  EXPECT_EQ(dielectric_f0(1.f), 0.f);
  BsdfParams p;
  p.base_color = {0.6f, 0.4f, 0.2f};
  p.metallic = 0;
  p.roughness = 0.5f;
  EXPECT_FALSE(bsdf_transmits(p));
  BsdfParams q = p;
  q.diffuse_weight = 0.5f;
  const Vec3f wo = normalize(Vec3f(0.2f, 0.1f, 1)), wi = normalize(Vec3f(-0.4f, 0.3f, 1));
  float pp = 0, pq = 0;
  const Vec3f fp = bsdf_eval_pdf(p, wo, wi, &pp), fq = bsdf_eval_pdf(q, wo, wi, &pq);
  EXPECT_LT(fq.x, fp.x);  // the weight acts on the diffuse
}

namespace {

// The matte mode (the default) on a facet tilted by `tilt` radians: the lobes act on the facet.
ShadingNormalModel tilted_matte(float tilt) {
  ShadingNormalModel m;
  m.mode = ShadingNormalMode::Matte;
  m.micro = make_microfacet_surface(Vec3f(std::sin(tilt), 0.f, std::cos(tilt)));
  return m;
}

}  // namespace

TEST(DielectricBase, SamplesMatchMixturePdfChiSquare) {
  // The dielectric base's one-sample MIS over {base, btdf, diffuse transmission}: the directions it
  // draws have exactly the mixture density it reports, in the flip mode and in the matte mode on
  // a tilted facet (where the lobes act on the facet and the base is the microsurface walk).
  struct Case {
    BsdfParams p;
    ShadingNormalModel m;
    const char* name;
  };
  std::vector<Case> cases = {
      {glass(0.4f, 1.5f, false, false), flat_model(), "glass flip"},
      {glass(0.4f, 1.5f, false, true), flat_model(), "glass from inside flip"},
      {glass(0.5f, 1.5f, false, false, 0.5f, 0.5f), flat_model(), "half glass, diffuse transmission flip"},
      {glass(0.4f, 1.5f, true, false), tilted_matte(0.3f), "thin glass matte"},
      {glass(0.5f, 1.5f, false, false, 0.3f, 0.6f), tilted_matte(0.4f), "mixed matte"},
  };
  for (const Case& c : cases) {
    for (double t : {0.4, 1.1}) {
      const Vec3f wo = spherical(t, 0.3);
      const SurfaceBsdfView v = surface_bsdf_view(c.p, c.m, wo);
      UniformRng lobe_rng(17);
      ChiSquare cs = sphere_chi_square([&](Vec3f wi, float* pdf) { return surface_bsdf_eval_pdf(v, wi, pdf); },
                                       [&](Vec2f u) {
                                         const Vec2f uw = lobe_rng.next2();
                                         return surface_bsdf_sample(v, Vec3f(0.f, u.x, u.y), uw, lobe_rng.next());
                                       },
                                       200000, 13);
      std::printf("%s theta %.1f: chi2 %.1f dof %d critical %.1f\n", c.name, t, cs.statistic, cs.dof, cs.critical);
      EXPECT_FALSE(cs.sample_where_pdf_is_zero) << c.name << " " << t;
      EXPECT_LT(cs.statistic, cs.critical) << c.name << " " << t;
    }
  }
}

TEST(DielectricBase, EnergyBoundsInTheMatteMode) {
  // On a tilted facet of the default mode, reflection + transmission still conserve energy (flux,
  // as in EnergyBoundsOfReflectionPlusTransmission: ≤ 1 within 4 standard errors).
  for (float tilt : {0.2f, 0.6f}) {
    for (bool thin : {false, true}) {
      for (double t : {0.2, 0.8, 1.3}) {
        double mean = 0, se = 0;
        directional_albedo(glass(0.3f, 1.5f, thin, false, 0.8f, 0.5f), tilted_matte(tilt), spherical(t, 2.0), 40000, 23, &mean,
                           &se);
        EXPECT_LE(mean, 1.0 + 4 * se + 1e-6) << tilt << " " << thin << " " << t;
        EXPECT_GT(mean, 0.3) << tilt << " " << thin << " " << t;
      }
    }
  }
}
