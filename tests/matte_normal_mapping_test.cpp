// The matte shading-normal mode, the default (src/relief/shading/matte_normal_mapping.*): the
// closed-form norm of its matte lobe, energy, reciprocity, no Dirac lobe, sampling against its pdf
// (chi-square), and a render: a matte normal-mapped plane under a tiny bright light, seen at the
// tangent facet's mirror angle, shows no highlight above the matte bound.
#include "relief/shading/matte_normal_mapping.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "relief/math/frame.h"
#include "relief/render/renderer.h"
#include "relief/scene/mesh_shapes.h"
#include "relief/shading/surface_bsdf.h"
#include "relief/texture/texture.h"
#include "test_support.h"

namespace relief {
namespace {

using test::chi_square;
using test::ChiSquare;
using test::integrate_hemisphere;
using test::kPiD;
using test::spherical;
using Rng = test::UniformRng;

BsdfParams lambert(float albedo) {
  BsdfParams p;
  p.base_color = Vec3f(albedo);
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

// Perturbed normals tilted 3°, 30°, 60°, 80° and 89° from ωg, at an azimuth away from the axes.
const double kTilt[] = {0.05, 0.52, 1.05, 1.40, 1.55};

Vec3f eval(const BsdfParams& p, const MicrofacetSurface& s, Vec3f wo, Vec3f wi, float* pdf) {
  return matte_eval_pdf(p, s, MicrofacetView(p, s, wo), wi, pdf);
}
std::optional<BsdfSample> sample(const BsdfParams& p, const MicrofacetSurface& s, Vec3f wo, Vec3f u, Vec2f u_walk) {
  return matte_sample(p, s, MicrofacetView(p, s, wo), u, u_walk);
}

// M = ∫ m(ω) <ω,ωg> dω = π (1 - Ap), the header's flux argument, against midpoint quadrature of
// microfacet_mirror_weight on 2048 × 1024 (θ, φ) cells (m is piecewise smooth with kinks; the
// quadrature error measured below 1e-4 relative, except the 3° tilt, whose m lives in a sliver of
// about 6° above the horizon: 2e-3). A wrong closed form (π (1 - Ap)² or π At², say) is off by
// 10% or more at these tilts.
TEST(MatteNormalMapping, LobeNormIsClosedForm) {
  for (double tilt : kTilt) {
    const MicrofacetSurface s = make_microfacet_surface(spherical(tilt, 0.3));
    const double quad = integrate_hemisphere([&](Vec3f w) { return double(microfacet_mirror_weight(s, w)) * w.z; }, 2048, 1024);
    const double closed = matte_lobe_norm(s);
    std::printf("tilt %.2f: M quadrature %.6f, pi (1 - Ap) %.6f\n", tilt, quad, closed);
    EXPECT_NEAR(closed / quad, 1.0, 5e-3) << "tilt " << tilt;
  }
}

// An albedo-1 Lambertian on the microsurface reflects everything, now with no mirror lobe:
// ∫ f <ωi,ωg> dωi = 1 for every ωo (the furnace) where the lobe's cap C does not bind. For other
// materials, the matte lobe adds A m(ωo) to the walk's continuous albedo (the mirror's energy,
// coloured by A) less what the cap removes, A ∫ max(0, m(ωo) m(ωi) / M - C/π) <ωi,ωg> dωi, which is
// integrated here from microfacet_mirror_weight and matte_lobe_norm alone. Quadrature as in
// microfacet_normal_mapping_test, on 768 × 768 cells (error below 1e-3); tolerance 3e-3, while
// dropping the lobe loses m(ωo), 5-60% at these directions. The cap binds for grazing view only: it
// must remove nothing for θo ≤ 0.8 (46°); at θo 1.3-1.5 on a 30° tilt it removes up to a third of
// the mirror's energy (printed; the furnace's central region keeps p5 0.996, as without the cap).
TEST(MatteNormalMapping, AlbedoIsTheWalksPlusTheMirrorsEnergy) {
  double worst = 0, worst_loss = 0;
  for (const BsdfParams& p : {lambert(1.f), plastic(0.4f), conductor(0.3f)}) {
    const Vec3f a = matte_lobe_color(p);
    for (double tilt : {0.52, 1.05, 1.40}) {
      const MicrofacetSurface s = make_microfacet_surface(spherical(tilt, 0.3));
      const double norm = matte_lobe_norm(s);
      for (double t : {0.0, 0.8, 1.3, 1.5}) {
        for (double phi : {0.3, 0.3 + kPiD, 2.0}) {
          const Vec3f wo = spherical(t, phi);
          const MicrofacetView v(p, s, wo);
          const double matte = integrate_hemisphere([&](Vec3f wi) { float q; return double(matte_eval_pdf(p, s, v, wi, &q).y) * wi.z; }, 768, 768);
          const double walk = integrate_hemisphere([&](Vec3f wi) { float q; return double(microfacet_eval_pdf(p, s, v, wi, &q).y) * wi.z; }, 768, 768);
          const double m = microfacet_mirror_weight(s, wo);
          const double cut = m > 0 ? integrate_hemisphere([&](Vec3f wi) {
            return std::max(0.0, m * microfacet_mirror_weight(s, wi) / norm - kMatteLobeCap / kPiD) * wi.z;
          }, 768, 768) : 0.0;
          const double expected = walk + a.y * (m - cut);
          worst = std::max(worst, std::fabs(matte - expected));
          if (m > 0) worst_loss = std::max(worst_loss, cut / m);
          if (t <= 0.8) EXPECT_LT(cut, 1e-6) << "tilt " << tilt << " wo " << t << "," << phi;
          EXPECT_NEAR(matte, expected, 3e-3) << "tilt " << tilt << " wo " << t << "," << phi;
          if (p.base_color.y == 1.f && p.metallic == 0) EXPECT_NEAR(matte, 1.0 - cut, 3e-3) << "tilt " << tilt << " wo " << t;
        }
      }
    }
  }
  std::printf("matte albedo: worst |albedo - (walk + A (m - cut))| = %.2e, the cap's worst loss %.2f%% of m\n", worst,
              100 * worst_loss);
}

// Reciprocity, f(ωo, ωi) = f(ωi, ωo), on random pairs and perturbed normals (float arithmetic:
// relative 1e-3; a matte lobe of A m(ωo) / M without m(ωi), which is not symmetric, fails by
// factors).
TEST(MatteNormalMapping, Reciprocity) {
  Rng rng(5);
  int nonzero_lobe = 0;
  for (const BsdfParams& p : {lambert(0.8f), plastic(0.3f), conductor(0.5f)}) {
    for (int i = 0; i < 20000; ++i) {
      const MicrofacetSurface s = make_microfacet_surface(spherical(std::acos(0.05 + 0.95 * rng.next()), 2 * kPiD * rng.next()));
      const Vec3f a = spherical(std::acos(rng.next()), 2 * kPiD * rng.next());
      const Vec3f b = spherical(std::acos(rng.next()), 2 * kPiD * rng.next());
      float pa, pb;
      const Vec3f fab = eval(p, s, a, b, &pa), fba = eval(p, s, b, a, &pb);
      nonzero_lobe += microfacet_mirror_weight(s, a) > 0 && microfacet_mirror_weight(s, b) > 0;
      for (int c = 0; c < 3; ++c) ASSERT_NEAR(fab[c], fba[c], 1e-3f * std::max(fab[c], fba[c]) + 1e-6f) << i;
    }
  }
  EXPECT_GT(nonzero_lobe, 5000);  // the matte lobe was in play, not only the walk
}

// No Dirac lobe, whatever the material (a smooth conductor included): every sample is continuous
// and carries the mode's own f and pdf (value = f <ωi,ωg> / pdf), as MIS needs.
TEST(MatteNormalMapping, NoDiracLobeAndSamplesCarryEvalPdf) {
  Rng rng(9);
  int matte_branch = 0, checked = 0;
  for (const BsdfParams& p : {lambert(0.8f), plastic(0.01f), conductor(0.f), conductor(0.5f)}) {
    for (int i = 0; i < 20000; ++i) {
      const MicrofacetSurface s = make_microfacet_surface(spherical(std::acos(0.02 + 0.98 * rng.next()), 2 * kPiD * rng.next()));
      const Vec3f wo = spherical(std::acos(rng.next()), 2 * kPiD * rng.next());
      const MicrofacetView v(p, s, wo);
      const Vec2f u_walk = rng.next2();
      matte_branch += u_walk.x >= v.kp + v.kt && !s.flat;
      const auto smp = matte_sample(p, s, v, rng.next3(), u_walk);
      if (!smp) continue;
      ASSERT_FALSE(smp->delta);
      float pdf;
      const Vec3f f = matte_eval_pdf(p, s, v, smp->wi, &pdf);
      ASSERT_GT(pdf, 0.f);
      ASSERT_NEAR(smp->pdf, pdf, 1e-5f * pdf);
      const Vec3f value = f * (smp->wi.z / pdf);
      for (int c = 0; c < 3; ++c) ASSERT_NEAR(smp->value[c], value[c], 1e-4f * value[c] + 1e-7f);
      ++checked;
    }
  }
  EXPECT_GT(matte_branch, 4000);
  EXPECT_GT(checked, 60000);
}

// Histogram of sampled directions over (cos θ, φ) cells against the integrated pdf, with a cell
// for failed samples (expected: 1 - ∫ pdf, which includes the matte lobe's failed rejection
// tries); Pearson's chi-square at significance 1e-3, as microfacet_normal_mapping_test. The
// directions include ones where ωo sees only ωt (the matte lobe dominant).
TEST(MatteNormalMapping, SamplesMatchPdfChiSquare) {
  const int n_cos = 10, n_phi = 20, n_samples = 200000;
  const int sub_t = 48, sub_p = 24;
  Rng rng(43);
  for (const BsdfParams& p : {lambert(0.8f), plastic(0.5f), conductor(0.3f)}) {
    for (double tilt : {0.52, 1.05, 1.40}) {
      const MicrofacetSurface s = make_microfacet_surface(spherical(tilt, 0.3));
      for (double t : {0.0, 0.9, 1.4})
        for (double phi : {0.3, 0.3 + 2.6}) {
          const Vec3f wo = spherical(t, phi);
          const MicrofacetView v(p, s, wo);
          std::vector<double> expected(n_cos * n_phi + 1, 0.0), observed(n_cos * n_phi + 1, 0.0);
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
                  matte_eval_pdf(p, s, v, spherical(th, pa + (b + 0.5) * dp), &pdf);
                  sum += st * pdf;
                }
              }
              expected[i * n_phi + j] = sum * dt * dp * n_samples;
              total_p += sum * dt * dp;
            }
          }
          expected[n_cos * n_phi] = std::max(0.0, 1.0 - total_p) * n_samples;
          for (int k = 0; k < n_samples; ++k) {
            const auto smp = matte_sample(p, s, v, rng.next3(), rng.next2());
            if (!smp) {
              observed[n_cos * n_phi] += 1;
              continue;
            }
            const Vec3f wi = smp->wi;
            const int i = std::clamp(int((1.0 - wi.z) * n_cos), 0, n_cos - 1);
            double a = std::atan2(double(wi.y), double(wi.x));
            if (a < 0) a += 2 * kPiD;
            const int j = std::clamp(int(a / (2 * kPiD) * n_phi), 0, n_phi - 1);
            observed[i * n_phi + j] += 1;
          }
          const ChiSquare cs = chi_square(observed, expected, 1e-3);
          std::printf("matte chi2 roughness %.1f metallic %.0f tilt %.2f wo (%.1f, %.1f) m(wo) %.3f: statistic %8.2f dof %3d "
                      "critical %7.2f\n", p.roughness, p.metallic, tilt, t, phi, microfacet_mirror_weight(s, wo),
                      cs.statistic, cs.dof, cs.critical);
          EXPECT_FALSE(cs.sample_where_pdf_is_zero);
          EXPECT_LT(cs.statistic, cs.critical) << "tilt " << tilt << " wo theta " << t << " phi " << phi;
        }
    }
  }
}

// Flat (no perturbation): the plain BSDF, bit for bit, as Schüssler's mode.
TEST(MatteNormalMapping, FlatSurfaceIsThePlainBsdf) {
  const MicrofacetSurface s = make_microfacet_surface({0, 0, 1});
  const BsdfParams p = plastic(0.3f);
  Rng rng(3);
  for (int i = 0; i < 1000; ++i) {
    const Vec3f wo = spherical(std::acos(rng.next()), 6.28 * rng.next()), wi = spherical(std::acos(rng.next()), 6.28 * rng.next());
    float a, b;
    const Vec3f fa = eval(p, s, wo, wi, &a), fb = bsdf_eval_pdf(p, wo, wi, &b);
    ASSERT_EQ(a, b);
    ASSERT_TRUE(fa == fb);
  }
}

// A matte (Lambert ρ = 0.8) plane with a constant normal map tilted θp = 60° along its tangent,
// under a tiny bright quad light, seen from the direction into which the tangent facet ωt mirrors
// the light: Schüssler's mode shows the light's mirror image there (m(ωo) Le ≈ 0.35 Le); the
// matte mode must stay below the matte bound.
//
// The bound. A pixel's value is the mean over its footprint of L(x) = ∫_light f(ωo,ωi) <ωi,ωg> Le dωi
// (max depth 1: direct light only, and the plane sees nothing else) ≤ Le Ω(x) sup(f <ωi,ωg>),
// where Ω(x) ≤ A_light / h², h the light's height above the plane. In the matte mode
// f <ωi,ωg> = f_walk <ωi,ωg> + A m(ωo) m(ωi) <ωi,ωg> / M:
//   f_walk <ωi,ωg> = ρ/π (w_same <ωi,ωp>⁺ + w_cross <ωi',ωp>⁺) with w_same, w_cross ≤ kp + kt ≤ 1
//     (microfacet_normal_mapping.cpp, eval_walk), so at most 2ρ/π;
//   m(ωo) ≤ 1 and m(ωi) <ωi,ωg> ≤ At <ωi,ωt> ≤ At (matte_normal_mapping.h), and M = π At²/(1+Ap),
//     so the lobe gives at most A (1 + Ap) / (π At).
// B = Le A_light / h² · (2ρ + A (1 + Ap)/At) / π. (Per sample, the light sample is at most B and
// the MIS-weighted BSDF sample that hits the light at most B/2, so no pixel can exceed 1.5 B even
// by noise; in expectation it is below B.) For θp = 60°: (1.6 + 0.8 · 1.5 / 0.866) / π = 0.95.
TEST(MatteNormalMapping, MatteNormalMappedPlaneShowsNoHighlightAtTheMirrorAngle) {
  const float tilt = 60.f * kPi / 180.f;
  const float rho = 0.8f;
  Scene scene;
  Image map(4, 4, 3);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) {
      map.at(x, y, 0) = 0.5f + 0.5f * std::sin(tilt);
      map.at(x, y, 1) = 0.5f;
      map.at(x, y, 2) = 0.5f + 0.5f * std::cos(tilt);
    }
  scene.textures.push_back(make_texture(map, TextureRole::Normal, "tilted"));
  Material m;
  m.base_color = Vec3f(rho);
  m.metallic = 0;
  m.roughness = 1;
  m.specular = 0;
  m.normal_texture.texture = 0;
  scene.materials.push_back(m);
  Mesh plane = make_quad({0, 0, 0}, {0, 0, 1}, 4.f);
  plane.material = 0;
  scene.meshes.push_back(std::move(plane));
  // World directions in the plane's frame: the map's x is the quad's tangent (∂P/∂u).
  const Frame f = Frame::from_normal({0, 0, 1});
  auto world = [&](float angle) { return f.t * std::sin(angle) + f.n * std::cos(angle); };
  // ωt is tilted 30° the other way; the light 40° beyond it, the camera 40° before it (10° off ωg).
  const float at_t = -(kPi / 2 - tilt), off = 40.f * kPi / 180.f;
  const Vec3f to_light = world(at_t - off), to_camera = world(at_t + off);
  const float light_size = 0.05f, light_distance = 2.f, le = 200.f;
  Material lamp;
  lamp.base_color = Vec3f(0.f);
  lamp.specular = 0;
  lamp.emissive = Vec3f(le);
  scene.materials.push_back(lamp);
  Mesh light = make_quad(to_light * light_distance, -to_light, light_size);
  light.material = 1;
  scene.meshes.push_back(std::move(light));
  scene.environment.kind = Environment::Kind::None;
  Camera cam;
  cam.yfov = 15.f * kPi / 180.f;
  cam.camera_to_world = Mat4::look_at(to_camera * 2.f, {0, 0, 0}, f.b);
  const float h = light_distance * to_light.z;
  const float ap = std::cos(tilt), at = std::sin(tilt);
  const float a = rho;  // matte_lobe_color of a specular-0 Lambertian: its base colour
  const double bound = le * light_size * light_size / (h * h) * (2 * rho + a * (1 + ap) / at) / kPiD;
  double brightest[2] = {0, 0}, mean[2] = {0, 0}, centre = 0;
  const ShadingNormalMode modes[2] = {ShadingNormalMode::Matte, ShadingNormalMode::Schussler};
  for (int k = 0; k < 2; ++k) {
    RenderSettings rs;
    rs.width = rs.height = 64;
    rs.spp = 64;
    rs.progress = false;
    rs.path.max_depth = 1;
    rs.path.shading.shading_normals = modes[k];
    const Film film = render(scene, cam, rs);
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 64; ++x) {
        const double v = film.radiance.at(x, y, 1);
        brightest[k] = std::max(brightest[k], v);
        mean[k] += v / (64.0 * 64.0);
        if (k == 0 && (x == 31 || x == 32) && (y == 31 || y == 32)) centre += v / 4;
      }
  }
  // The matte image is not just dark: at the plane's centre, seen from exactly ωo = the mirror
  // direction, it is Le Ω f(ωo, ωi) <ωi,ωg> with the mode's own f (Ω = A_light / d², the light
  // facing the centre). The 2×2 central pixels span ±0.12° of view: the value varies by a few
  // per mille over them; light-sampling noise at 64 spp is below 1%; tolerance 5%.
  const MicrofacetSurface s = make_microfacet_surface({std::sin(tilt), 0.f, std::cos(tilt)});
  const Vec3f wo_l{std::sin(at_t + off), 0.f, std::cos(at_t + off)}, wi_l{std::sin(at_t - off), 0.f, std::cos(at_t - off)};
  float pdf = 0;
  const double exact = le * light_size * light_size / (light_distance * light_distance) *
                       matte_eval_pdf(lambert(rho), s, MicrofacetView(lambert(rho), s, wo_l), wi_l, &pdf).y * wi_l.z;
  std::printf("matte bound %.3f; brightest pixel: matte %.3f, schussler %.3f; mean: matte %.4f, schussler %.4f; "
              "matte centre %.5f, exact %.5f\n", bound, brightest[0], brightest[1], mean[0], mean[1], centre, exact);
  EXPECT_EQ(matte_lobe_color(lambert(rho)).y, a);
  EXPECT_LE(brightest[0], bound);
  EXPECT_GT(exact, 0.0);
  EXPECT_NEAR(centre, exact, 0.05 * exact);
  EXPECT_GT(brightest[1], 10 * bound);  // Schüssler's mirror glint: the setup does show one
}

}  // namespace
}  // namespace relief
