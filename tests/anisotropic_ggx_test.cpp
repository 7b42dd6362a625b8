// KHR_materials_anisotropy's lobe (src/relief/shading/anisotropic_ggx.*, bsdf.cpp's extended
// path): the roughness mapping, the reduction to the isotropic lobe, D's and the VNDF's
// normalisation, sampling against the pdf (chi-square) for the VNDF, the whole BSDF and the
// microfacet walk over a tilted facet, reciprocity, energy bounds, and an image-moment test: the
// highlight's long axis turns with anisotropyRotation and with the mesh's tangents.
#include "relief/shading/anisotropic_ggx.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "relief/image/image.h"
#include "relief/render/renderer.h"
#include "relief/scene/mesh_shapes.h"
#include "relief/shading/bsdf.h"
#include "relief/shading/microfacet_normal_mapping.h"
#include "relief/texture/texture.h"
#include "test_support.h"

namespace relief {
namespace {

using test::kPiD;
using test::spherical;
using Rng = test::UniformRng;

BsdfParams brushed(float roughness, float strength, float angle, float metallic) {
  BsdfParams p;
  p.base_color = metallic > 0 ? Vec3f(0.9f, 0.7f, 0.5f) : Vec3f(0.3f, 0.5f, 0.7f);
  p.metallic = metallic;
  p.roughness = roughness;
  p.layers.anisotropy.strength = strength;
  p.layers.anisotropy.direction = {std::cos(angle), std::sin(angle)};
  return p;
}

// A histogram of sampled unit vectors over (1 - cos θ, φ) cells of the upper hemisphere against
// the density integrated over each cell (midpoint rule on 48×48 sub-cells: 16×16 is too coarse
// for a lobe of α = 0.3 near the pole, its expected counts then fail the test on their own), with one more cell for
// failed samples (expected: 1 - ∫ pdf); Pearson's chi-square at significance 1e-3 (test_support),
// printed with `label` and expected below the critical value.
void expect_samples_match_pdf(const std::string& label, const std::function<double(Vec3f)>& pdf,
                              const std::function<std::optional<Vec3f>()>& draw) {
  constexpr int n_samples = 200000;
  constexpr int kCos = 10, kPhi = 20, kSub = 48;
  std::vector<double> expected(kCos * kPhi + 1, 0.0), observed(kCos * kPhi + 1, 0.0);
  double total = 0;
  for (int cell = 0; cell < kCos * kPhi; ++cell) {
    const int i = cell / kPhi, j = cell % kPhi;
    double sum = 0;  // ∫ pdf over the cell, in (z, φ): dω = dz dφ
    for (int a = 0; a < kSub; ++a)
      for (int b = 0; b < kSub; ++b) {
        const double z = 1.0 - (i + (a + 0.5) / kSub) / kCos, phi = 2 * kPiD * (j + (b + 0.5) / kSub) / kPhi;
        sum += pdf(spherical(std::acos(z), phi));
      }
    const double mass = sum / (kSub * kSub) * (1.0 / kCos) * (2 * kPiD / kPhi);
    expected[cell] = mass * n_samples;
    total += mass;
  }
  expected.back() = std::max(0.0, 1.0 - total) * n_samples;
  for (int k = 0; k < n_samples; ++k) {
    const std::optional<Vec3f> w = draw();
    if (!w || !(w->z > 0)) {
      observed.back() += 1;
      continue;
    }
    const int i = std::clamp(int((1.0 - w->z) * kCos), 0, kCos - 1);
    double a = std::atan2(double(w->y), double(w->x));
    if (a < 0) a += 2 * kPiD;
    observed[i * kPhi + std::clamp(int(a / (2 * kPiD) * kPhi), 0, kPhi - 1)] += 1;
  }
  const test::ChiSquare cs = test::chi_square(observed, expected, 1e-3);
  std::printf("%s: chi2 %8.2f (dof %d, critical %.2f)\n", label.c_str(), cs.statistic, cs.dof, cs.critical);
  EXPECT_FALSE(cs.sample_where_pdf_is_zero) << label;
  EXPECT_LT(cs.statistic, cs.critical) << label;
}

std::string describe(const char* what, double a, double b, double c) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s (%.2f, %.2f, %.2f)", what, a, b, c);
  return buf;
}

TEST(AnisotropicGgx, RoughnessesFollowTheExtension) {
  AnisotropyParams a;
  a.strength = 0.6f;
  a.direction = {0.f, 2.f};  // not unit: normalised
  const AnisotropicGgx g = anisotropic_ggx(0.25f, a);
  EXPECT_FLOAT_EQ(g.alpha_b, 0.25f);
  EXPECT_FLOAT_EQ(g.alpha_t, 0.25f + 0.75f * 0.36f);  // mix(α, 1, strength²)
  EXPECT_FLOAT_EQ(g.dir_x, 0.f);
  EXPECT_FLOAT_EQ(g.dir_y, 1.f);
  a.strength = 1.f;
  EXPECT_FLOAT_EQ(anisotropic_ggx(0.25f, a).alpha_t, 1.f);
}

// α_t = α_b: D, G1, the VNDF and its samples are the isotropic lobe's (any direction).
TEST(AnisotropicGgx, EqualRoughnessesAreTheIsotropicLobe) {
  Rng rng(5);
  for (float alpha : {0.05f, 0.3f, 0.9f})
    for (float angle : {0.f, 0.7f, 2.5f}) {
      AnisotropicGgx g;
      g.alpha_t = g.alpha_b = alpha;
      g.dir_x = std::cos(angle);
      g.dir_y = std::sin(angle);
      for (int k = 0; k < 200; ++k) {
        const Vec3f wo = spherical(std::acos(std::max(rng.next(), 0.02f)), 2 * kPiD * rng.next());
        const Vec3f m = spherical(std::acos(std::max(rng.next(), 0.02f)), 2 * kPiD * rng.next());
        EXPECT_NEAR(anisotropic_ggx_d(g, m), ggx_d(m, alpha), 2e-5f * ggx_d(m, alpha));
        EXPECT_NEAR(anisotropic_ggx_g1(g, wo), ggx_g1(wo, alpha), 2e-6f);
        EXPECT_NEAR(anisotropic_ggx_vndf_pdf(g, wo, m), ggx_vndf_pdf(wo, m, alpha), 2e-5f * ggx_vndf_pdf(wo, m, alpha) + 1e-7f);
        const float u1 = rng.next(), u2 = rng.next();
        const Vec3f a = anisotropic_ggx_sample_vndf(g, wo, u1, u2), b = ggx_sample_vndf(wo, alpha, u1, u2);
        EXPECT_NEAR(length(a - b), 0.f, 2e-5f);
      }
    }
  // And through the BSDF: strength 1e-7 (α_t - α within rounding of α) gives the isotropic f and pdf.
  for (float metallic : {0.f, 1.f}) {
    BsdfParams iso = brushed(0.4f, 0.f, 0.f, metallic), aniso = brushed(0.4f, 1e-7f, 1.1f, metallic);
    const Vec3f wo = spherical(0.6, 0.4), wi = spherical(1.1, 2.9);
    float pi = 0, pa = 0;
    const Vec3f fi = bsdf_eval_pdf(iso, wo, wi, &pi), fa = bsdf_eval_pdf(aniso, wo, wi, &pa);
    EXPECT_NEAR(fa.x, fi.x, 1e-5f * fi.x);
    EXPECT_NEAR(pa, pi, 1e-5f * pi);
  }
}

// ∫ D(m) cos θm dm = 1 and ∫ D_wo(m) dm = 1 (Heitz 2014 eq. 4, Heitz 2018 eq. 1), by quadrature;
// midpoint rule with 800×800 cells: error below 1e-3 for these roughnesses (α_b ≥ 0.2).
TEST(AnisotropicGgx, DistributionsAreNormalised) {
  for (float alpha : {0.2f, 0.5f})
    for (float strength : {0.5f, 1.f}) {
      AnisotropyParams a;
      a.strength = strength;
      a.direction = {std::cos(0.8f), std::sin(0.8f)};
      const AnisotropicGgx g = anisotropic_ggx(alpha, a);
      const Vec3f wo = spherical(1.0, 2.0);
      const double proj = test::integrate_hemisphere([&](Vec3f m) { return double(anisotropic_ggx_d(g, m)) * m.z; }, 800, 800);
      const double vis = test::integrate_hemisphere([&](Vec3f m) { return double(anisotropic_ggx_vndf_pdf(g, wo, m)); }, 800, 800);
      EXPECT_NEAR(proj, 1.0, 1e-3) << alpha << " " << strength;
      EXPECT_NEAR(vis, 1.0, 1e-3) << alpha << " " << strength;
    }
}

// Visible normals drawn by anisotropic_ggx_sample_vndf against anisotropic_ggx_vndf_pdf.
TEST(AnisotropicGgx, VisibleNormalSamplesMatchPdfChiSquare) {
  Rng rng(7);
  for (float strength : {0.f, 0.5f, 1.f})
    for (float angle : {0.3f, 1.9f})
      for (double theta_o : {0.2, 1.2}) {
        AnisotropyParams a;
        a.strength = strength;
        a.direction = {std::cos(angle), std::sin(angle)};
        const AnisotropicGgx g = anisotropic_ggx(0.3f, a);
        const Vec3f wo = spherical(theta_o, 0.5);
        expect_samples_match_pdf(
            describe("vndf strength, angle, theta_o", strength, angle, theta_o),
            [&](Vec3f m) { return double(anisotropic_ggx_vndf_pdf(g, wo, m)); },
            [&]() -> std::optional<Vec3f> { return anisotropic_ggx_sample_vndf(g, wo, rng.next(), rng.next()); });
      }
}

// The whole base BSDF (diffuse + anisotropic specular, dielectric and metal): bsdf_sample's
// directions against bsdf_pdf.
TEST(AnisotropicGgx, BsdfSamplesMatchPdfChiSquare) {
  Rng rng(11);
  for (float metallic : {0.f, 1.f})
    for (float strength : {0.4f, 0.9f})
      for (float angle : {0.f, 2.2f}) {
        const BsdfParams p = brushed(0.45f, strength, angle, metallic);
        const Vec3f wo = spherical(0.9, 1.3);
        expect_samples_match_pdf(describe("bsdf metallic, strength, angle", metallic, strength, angle),
                                 [&](Vec3f wi) { return double(bsdf_pdf(p, wo, wi)); },
                                 [&]() -> std::optional<Vec3f> {
                                   const auto smp = bsdf_sample(p, wo, rng.next3());
                                   if (!smp) return std::nullopt;
                                   return smp->wi;
                                 });
      }
}

// The microfacet walk (schussler; matte shares its continuous part) over a facet tilted 40°:
// the four-term evaluation of an anisotropic lobe is the density the walk samples.
TEST(AnisotropicGgx, MicrofacetWalkSamplesMatchPdfChiSquare) {
  Rng rng(13);
  const MicrofacetSurface s = make_microfacet_surface(spherical(0.7, 0.4));
  for (float angle : {0.3f, 1.6f}) {
    const BsdfParams p = brushed(0.35f, 0.9f, angle, 1.f);
    for (double theta_o : {0.3, 0.9}) {
      const Vec3f wo = spherical(theta_o, 1.6);  // beside the facet's azimuth (0.4): ωo sees both facets
      const MicrofacetView v(p, s, wo);
      expect_samples_match_pdf(
          describe("walk angle, theta_o, tilt", angle, theta_o, 0.7),
          [&](Vec3f wi) {
            float pdf = 0;
            microfacet_eval_pdf(p, s, v, wi, &pdf);
            return double(pdf);
          },
          [&]() -> std::optional<Vec3f> {
            const auto smp = microfacet_sample(p, s, v, rng.next3(), rng.next2());
            if (!smp || smp->delta) return std::nullopt;  // the mirror lobe: outside the continuous density
            return smp->wi;
          });
    }
  }
}

// f(wo, wi) = f(wi, wo): the plain BSDF and the walk over a tilted facet.
TEST(AnisotropicGgx, Reciprocal) {
  Rng rng(17);
  const MicrofacetSurface s = make_microfacet_surface(spherical(0.6, 1.0));
  for (float metallic : {0.f, 0.5f, 1.f}) {
    const BsdfParams p = brushed(0.3f, 0.8f, 0.9f, metallic);
    for (int k = 0; k < 300; ++k) {
      const Vec3f a = spherical(std::acos(std::max(rng.next(), 0.05f)), 2 * kPiD * rng.next());
      const Vec3f b = spherical(std::acos(std::max(rng.next(), 0.05f)), 2 * kPiD * rng.next());
      const Vec3f fab = bsdf_eval(p, a, b), fba = bsdf_eval(p, b, a);
      EXPECT_NEAR(fab.y, fba.y, 1e-4f * fab.y + 1e-7f);
      float q = 0;
      const float wab = microfacet_eval_pdf(p, s, a, b, &q).y, wba = microfacet_eval_pdf(p, s, b, a, &q).y;
      EXPECT_NEAR(wab, wba, 1e-4f * wab + 1e-7f);
    }
  }
}

// Directional albedo ∫ f cos dωi ≤ 1 for a white F = 1 conductor (the lobe's own loss is its
// multiple scattering, missing from single-scattering GGX), and ≥ 0.5 for these roughnesses
// (single scattering keeps most of the energy); quadrature 400×800 cells, error < 1e-2 where
// the lobe is this wide.
TEST(AnisotropicGgx, EnergyBounded) {
  for (float strength : {0.5f, 1.f})
    for (double theta_o : {0.1, 0.8, 1.3}) {
      BsdfParams p = brushed(0.4f, strength, 0.5f, 1.f);
      p.base_color = Vec3f(1.f);
      const Vec3f wo = spherical(theta_o, 1.0);
      const double albedo = test::integrate_hemisphere([&](Vec3f wi) { return double(bsdf_eval(p, wo, wi).y) * wi.z; }, 400, 800);
      std::printf("albedo strength %.1f theta_o %.1f: %.4f\n", strength, theta_o, albedo);
      EXPECT_LE(albedo, 1.0 + 1e-2);
      EXPECT_GE(albedo, 0.5);
    }
}

// --- The image-moment test ---
// A brushed metal plane (z = 0, normal up, tangents along `tangent`) seen straight down from above,
// with a small light behind the camera: the highlight is where the half vector meets the
// distribution's wide direction, a streak along the anisotropy direction (α_t > α_b along it).
// Its luminance-weighted second moments give the long axis: angle ½ atan2(2 μ11, μ20 - μ02).
struct Highlight {
  double angle_deg = 0;  // of the long axis, in world xy, in (-90, 90]
  double elongation = 0;  // √(λ_max / λ_min)
};

// Optional: an anisotropyTexture of one texel (RG direction, B strength), and a normal map of one
// texel tilting the normal by `tilt_y` radians toward the bitangent (the matte default mode then
// evaluates the lobe on the tilted facet, the direction projected onto it).
struct HighlightCase {
  float rotation = 0;
  Vec3f tangent{1, 0, 0};
  double expected = 0;          // the long axis's angle, degrees
  const char* png = nullptr;
  bool texture = false;
  Vec3f texel{0.5f, 1.f, 1.f};  // RG = (0, 1) after [0,1] → [-1,1]: the bitangent
  float tilt_y = 0;
};

Highlight render_highlight(const HighlightCase& c) {
  const float rotation = c.rotation;
  const Vec3f tangent = c.tangent;
  const char* png = c.png;
  Scene scene;
  Material metal;
  metal.base_color = Vec3f(0.95f);
  metal.metallic = 1;
  metal.roughness = 0.35f;
  metal.anisotropy.strength = 0.9f;
  metal.anisotropy.rotation = rotation;
  auto one_texel = [&](Vec3f v, TextureRole role) {
    Image img(1, 1, 3);
    for (int k = 0; k < 3; ++k) img.at(0, 0, k) = v[k];
    scene.textures.push_back(make_texture(img, role, "texel"));
    return int(scene.textures.size()) - 1;
  };
  if (c.texture) metal.anisotropy.texture.texture = one_texel(c.texel, TextureRole::Data);
  if (c.tilt_y != 0)
    metal.normal_texture.texture =
        one_texel({0.5f, 0.5f + 0.5f * std::sin(c.tilt_y), 0.5f + 0.5f * std::cos(c.tilt_y)}, TextureRole::Normal);
  scene.materials.push_back(metal);
  Mesh plane = make_quad({0, 0, 0}, {0, 0, 1}, 6.f);
  plane.tangents.assign(plane.positions.size(), Vec4f(tangent, 1.f));
  plane.material = 0;
  scene.meshes.push_back(std::move(plane));
  Material lamp;
  lamp.base_color = Vec3f(0.f);
  lamp.specular = 0;
  lamp.emissive = Vec3f(400.f);
  scene.materials.push_back(lamp);
  Mesh light = make_quad({0, 0, 4}, {0, 0, -1}, 0.15f);
  light.material = 1;
  scene.meshes.push_back(std::move(light));
  scene.environment.kind = Environment::Kind::None;
  Camera cam;
  cam.yfov = 70.f * kPi / 180.f;
  cam.camera_to_world = Mat4::look_at({0, 0, 2}, {0, 0, 0}, {0, 1, 0});
  RenderSettings rs;
  rs.width = rs.height = 64;
  rs.spp = 16;
  rs.progress = false;
  rs.path.max_depth = 1;
  const Film film = render(scene, cam, rs);
  if (png) {
    Image img(64, 64, 3);
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 64; ++x)
        for (int c = 0; c < 3; ++c) img.at(x, y, c) = std::min(1.f, film.radiance.at(x, y, c) * 0.5f);
    write_png(png, img);
  }
  // Moments in world xy: image x = world x, image rows go toward -y (up = +y).
  double w = 0, mx = 0, my = 0, sxx = 0, syy = 0, sxy = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      const double v = film.radiance.at(x, y, 1);
      const double px = x + 0.5 - 32, py = 32 - (y + 0.5);
      w += v;
      mx += v * px;
      my += v * py;
      sxx += v * px * px;
      syy += v * py * py;
      sxy += v * px * py;
    }
  mx /= w;
  my /= w;
  const double cxx = sxx / w - mx * mx, cyy = syy / w - my * my, cxy = sxy / w - mx * my;
  Highlight h;
  h.angle_deg = 0.5 * std::atan2(2 * cxy, cxx - cyy) * 180.0 / kPiD;
  const double mean = 0.5 * (cxx + cyy), dev = std::sqrt(0.25 * (cxx - cyy) * (cxx - cyy) + cxy * cxy);
  h.elongation = std::sqrt((mean + dev) / std::max(mean - dev, 1e-9));
  return h;
}

// The difference of two axis angles modulo 180°, in [0, 90].
double axis_difference(double a, double b) {
  double d = std::fmod(std::fabs(a - b), 180.0);
  return std::min(d, 180.0 - d);
}

// The axis turns with anisotropyRotation (0, 90°, 45°), with the tangents (rotated 90° and 30°,
// rotation 0), with anisotropyTexture's direction (the bitangent: 90°, and rotated by a further
// 90°: 180° ≡ 0°), and stays along the tangent over a normal map that tilts the facet 8° toward
// the bitangent (the matte mode's walk, the direction projected onto the facet). Tolerance 6°:
// the 64² image's pixel grid and the 16 spp noise move the moments' angle by a degree or two for
// a streak this elongated (at least 1.5:1 asserted too: 2.6:1 and more on the flat plane, 1.7:1
// over the normal map, whose streak lies off the image centre, cut shorter by the image's edges).
TEST(AnisotropicGgx, HighlightLongAxisTurnsWithRotationAndTangents) {
  const Vec3f tx(1, 0, 0), ty(0, 1, 0), t30(std::cos(0.5236f), std::sin(0.5236f), 0);
  std::vector<HighlightCase> cases(8);
  cases[0].png = "/tmp/m20e_aniso_rot0.png";
  cases[1].rotation = 0.5f * kPi, cases[1].expected = 90, cases[1].png = "/tmp/m20e_aniso_rot90.png";
  cases[2].rotation = 0.25f * kPi, cases[2].expected = 45;
  cases[3].tangent = ty, cases[3].expected = 90, cases[3].png = "/tmp/m20e_aniso_tangent_y.png";
  cases[4].tangent = t30, cases[4].expected = 30;
  cases[5].texture = true, cases[5].expected = 90;
  cases[6].texture = true, cases[6].rotation = 0.5f * kPi, cases[6].expected = 0;
  cases[7].tilt_y = 8.f * kPi / 180.f, cases[7].expected = 0, cases[7].png = "/tmp/m20e_aniso_normal_map.png";
  for (const HighlightCase& c : cases) {
    const Highlight h = render_highlight(c);
    std::printf("rotation %.3f tangent (%.2f, %.2f) texture %d tilt %.2f: long axis %.2f° (expected %.0f°), "
                "elongation %.2f\n", c.rotation, c.tangent.x, c.tangent.y, int(c.texture), c.tilt_y, h.angle_deg,
                c.expected, h.elongation);
    EXPECT_LT(axis_difference(h.angle_deg, c.expected), 6.0);
    EXPECT_GT(h.elongation, 1.5);
  }
}

}  // namespace
}  // namespace relief
