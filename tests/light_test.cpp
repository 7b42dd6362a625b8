// Lights against closed-form answers: a Lambertian floor seen straight down under a point, spot,
// directional and small area light; and environment maps read through --env.
#include <gtest/gtest.h>

#include <stb_image_write.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "relief/options/option_values.h"
#include "relief/math/frame.h"
#include "relief/math/rng.h"
#include "relief/lights/environment_light.h"
#include "relief/lights/light_set.h"
#include "relief/render/renderer.h"
#include "relief/scene/mesh_shapes.h"
#include "relief/texture/texture.h"
#include "test_support.h"

using namespace relief;

namespace {

constexpr float kAlbedo = 0.5f;

Scene lit_floor() {
  Scene s;
  s.meshes.push_back(make_floor(20.f, 0.f, 1.f));
  s.materials.push_back(test::diffuse_material(Vec3f(kAlbedo)));  // radiance = albedo/π · irradiance
  return s;
}

// Adds a square emitter (make_quad: centre, facing `normal`, side `size`) of radiance `le`.
void add_emitter_quad(Scene& s, Vec3f centre, Vec3f normal, float size, Vec3f le) {
  Mesh q = make_quad(centre, normal, size);
  q.material = int(s.materials.size());
  s.meshes.push_back(std::move(q));
  s.materials.push_back(test::emitter_material(le));
}

// Mean radiance of the central 4×4 pixels seen by a camera 1 unit above the origin looking down.
float centre_radiance(const Scene& s, int spp, float* spread = nullptr) {
  RenderSettings rs;
  rs.width = rs.height = 16;
  rs.spp = spp;
  rs.seed = 3;
  rs.progress = false;
  rs.path.max_depth = 1;
  Camera cam;
  cam.yfov = 0.02f;  // a narrow view: the pixels all look at (almost) the origin
  cam.camera_to_world = Mat4::look_at({0, 1, 0}, {0, 0, 0}, {0, 0, -1});
  Film f = render(s, cam, rs);
  double sum = 0, sum2 = 0;
  for (int y = 6; y < 10; ++y)
    for (int x = 6; x < 10; ++x) {
      float v = f.radiance.at(x, y, 1);
      sum += v;
      sum2 += double(v) * v;
    }
  if (spread) *spread = float(std::sqrt(std::max(0.0, sum2 / 16 - (sum / 16) * (sum / 16))));
  return float(sum / 16);
}

}  // namespace

TEST(Lights, PointLightInverseSquare) {
  Scene s = lit_floor();
  PunctualLight l;
  l.type = PunctualLight::Type::Point;
  l.position = {0, 2, 0};
  l.intensity = 8;  // candela: E = I / d² = 2 lux at the origin
  s.lights.push_back(l);
  // One delta light, no environment: every sample is the same exact estimate.
  EXPECT_NEAR(centre_radiance(s, 2), kAlbedo / kPi * 8 / 4, 1e-3f);
}

TEST(Lights, PointLightRangeWindow) {
  Scene s = lit_floor();
  PunctualLight l;
  l.position = {0, 2, 0};
  l.intensity = 8;
  l.range = 1.5f;  // the floor is beyond the range: no light
  s.lights.push_back(l);
  EXPECT_EQ(centre_radiance(s, 2), 0.f);
}

TEST(Lights, SpotLightConeEdges) {
  Scene s = lit_floor();
  PunctualLight l;
  l.type = PunctualLight::Type::Spot;
  l.position = {0, 2, 0};
  l.direction = {0, -1, 0};
  l.intensity = 8;
  l.inner_cone = 0.2f;
  l.outer_cone = 0.4f;
  s.lights.push_back(l);
  EXPECT_NEAR(centre_radiance(s, 2), kAlbedo / kPi * 2, 1e-3f);  // inside the inner cone: full
  s.lights[0].direction = normalize(Vec3f(1, -1, 0));             // origin at 45°, outside the cone
  EXPECT_EQ(centre_radiance(s, 2), 0.f);
}

TEST(Lights, DirectionalLightCosineLaw) {
  Scene s = lit_floor();
  PunctualLight l;
  l.type = PunctualLight::Type::Directional;
  l.direction = normalize(Vec3f(0, -1, 1));  // 45° incidence
  l.intensity = 3;                            // lux perpendicular to the beam
  s.lights.push_back(l);
  EXPECT_NEAR(centre_radiance(s, 2), kAlbedo / kPi * 3 * std::sqrt(0.5f), 1e-3f);
}

TEST(Lights, SmallAreaLightMatchesItsSolidAngle) {
  // A 0.1 × 0.1 emitter 2 units above the origin facing down: E ≈ Le·A/d² (to (size/d)² ≈ 0.3 %).
  // Estimates vary between samples (light sample points, MIS with BSDF hits); the tolerance is the
  // approximation error plus 5 standard errors of the 16-pixel mean, measured from the pixels.
  Scene s = lit_floor();
  add_emitter_quad(s, {0, 2, 0}, {0, -1, 0}, 0.1f, Vec3f(400));
  float spread = 0;
  const int spp = 256;
  float got = centre_radiance(s, spp, &spread);
  float expected = kAlbedo / kPi * 400 * 0.01f / 4;
  EXPECT_NEAR(got, expected, 0.004f * expected + 5 * spread / 4);
  EXPECT_GT(got, 0.9f * expected);
}

// An emitter with an emissive texture: a light sample's radiance is the texture at the point it
// landed on (LightSet works out that point's texture coordinates only for textured emitters). A
// quad whose two texels (nearest filter) are red on the u < 1/2 half and green on the other,
// sampled from points below it, both by solid angle (near) and by area (far): every sample away from
// the seam has the colour of its half, and both halves come up.
TEST(Lights, TexturedEmitterSamplesReadTheirPoint) {
  Scene s = lit_floor();
  const Vec3f centre{0, 2, 0}, normal{0, -1, 0};
  const float size = 0.5f;
  add_emitter_quad(s, centre, normal, size, Vec3f(3));
  Image img(2, 1, 3);
  img.at(0, 0, 0) = 1;  // texel (0, 0): red
  img.at(1, 0, 1) = 1;  // texel (1, 0): green
  Texture tex = make_texture(img, TextureRole::Data, "two texels");
  tex.filter = Filter::Nearest;
  s.textures.push_back(std::move(tex));
  s.materials.back().emissive_texture.texture = 0;
  const LightSet lights(s);
  const Frame f = Frame::from_normal(normal);  // make_quad's u runs along f.t
  Rng r(7, 0, 0);
  int halves[2] = {0, 0};
  for (float height : {1.9f, -40.f}) {  // 0.1 below it: solid angle; 42 below: area sampling
    const Vec3f p{0.05f, height, -0.03f};
    for (int k = 0; k < 2000; ++k) {
      LightSample ls;
      ASSERT_TRUE(lights.sample(p, {0, 1, 0}, {r.uniform(), r.uniform()}, &ls));
      const Vec3f q = p + ls.wi * ls.distance;
      const float u = 0.5f + dot(q - centre, f.t) / size;
      if (std::fabs(u - 0.5f) < 1e-3f) continue;
      const int half = u < 0.5f ? 0 : 1;
      ++halves[half];
      const Vec3f want = half == 0 ? Vec3f(3, 0, 0) : Vec3f(0, 3, 0);
      ASSERT_EQ(ls.radiance, want) << "u " << u << " height " << height;
    }
  }
  EXPECT_GT(halves[0], 1000);
  EXPECT_GT(halves[1], 1000);
}

TEST(Lights, BackOfSingleSidedEmitterIsDark) {
  Scene s = lit_floor();
  add_emitter_quad(s, {0, 2, 0}, {0, 1, 0}, 0.1f, Vec3f(400));  // faces away from the floor
  EXPECT_EQ(centre_radiance(s, 16), 0.f);
  s.materials[1].double_sided = true;  // double-sided emitters light both ways
  EXPECT_GT(centre_radiance(s, 16), 0.f);
}

// A black environment (`--env 0,0,0`, how the Cycles comparison says "none") is no light: the light
// samples all go to the area light, so the render is bit for bit the one without an environment
// (the same numbers reach the same light). It used to get half of the light samples, wasted.
TEST(Environment, BlackEnvironmentTakesNoLightSamples) {
  Scene s = lit_floor();
  add_emitter_quad(s, {0, 2, 0}, {0, -1, 0}, 0.5f, Vec3f(40));
  RenderSettings rs;
  rs.width = rs.height = 8;
  rs.spp = 4;
  rs.progress = false;
  Camera cam;
  cam.yfov = 1.f;
  cam.camera_to_world = Mat4::look_at({0, 1, 0}, {0, 0, 0}, {0, 0, -1});
  const Film none = render(s, cam, rs);
  s.environment.kind = Environment::Kind::Constant;
  s.environment.color = Vec3f(0);
  const Film black = render(s, cam, rs);
  ASSERT_EQ(none.radiance.pixels.size(), black.radiance.pixels.size());
  EXPECT_GT(none.radiance.at(4, 4, 1), 0.f);
  for (size_t i = 0; i < none.radiance.pixels.size(); ++i) ASSERT_EQ(none.radiance.pixels[i], black.radiance.pixels[i]) << i;
  // A constant that is not black is a light: it changes the image.
  s.environment.color = Vec3f(0.5f);
  EXPECT_GT(render(s, cam, rs).radiance.at(4, 4, 1), none.radiance.at(4, 4, 1));
}

// A constant environment seen from a receiver geometric normal n is light-sampled either only below
// n's horizon (below_horizon_only, where BSDF sampling is exact: uniform over that hemisphere, pdf
// 0 above it) or from a mixture (90 % cosine about n, 10 % uniform sphere); see
// EnvironmentLight::sample. The returned pdf is the one pdf(dir, n, ...) gives, bit for bit (MIS
// weights on BSDF-sampled escapes use it), and the directions follow it: Pearson's chi-square over
// 16 bands of cos θ (to n) × 8 sectors of φ against the exact cell probabilities (per band [a, b]:
// max(0, min(b, 0) - a) below the horizon only; 0.9 (max(b, 0)² - max(a, 0)²) + 0.1 (b - a) / 2
// for the mixture; a sector 1/8 of it), significance 1e-4 (fixed seed). Without n (Vec3f(0)) it
// is the uniform sphere either way.
TEST(Environment, ConstantColourLightSamplesFollowTheirPdf) {
  Environment env;
  env.kind = Environment::Kind::Constant;
  env.color = Vec3f(1.f);
  const EnvironmentLight light(env);
  const float share = EnvironmentLight::kConstantCosineShare;
  const int kBands = 16, kSectors = 8, kN = 200000;
  Rng r(21, 0, 0);
  for (bool below_only : {true, false})
    for (Vec3f n : {Vec3f(0, 0, 1), normalize(Vec3f(0.3f, -0.8f, 0.5f)), Vec3f(0.f)}) {
      const bool uniform = is_black(n);
      const Frame f = Frame::from_normal(uniform ? Vec3f(0, 0, 1) : n);
      if (!uniform && below_only) {
        EXPECT_EQ(light.pdf(n, n, true), 0.f);
        EXPECT_FLOAT_EQ(light.pdf(-n, n, true), 1.f / (2 * kPi));
      }
      std::vector<double> observed(size_t(kBands * kSectors), 0), expected(observed.size(), 0);
      for (int k = 0; k < kN; ++k) {
        float pdf = 0;
        Vec3f radiance;
        const Vec3f d = light.sample({r.uniform(), r.uniform()}, n, below_only, &radiance, &pdf);
        ASSERT_EQ(pdf, light.pdf(d, n, below_only));
        ASSERT_GT(pdf, 0.f);
        ASSERT_NEAR(length(d), 1.f, 1e-5f);
        const Vec3f l = f.to_local(d);
        // (pdf > 0 says dot(d, n) <= 0 in world space; the local frame's rounding may put a
        // horizon sample at z = +1e-8, which belongs to the band below 0.)
        const float z = uniform || !below_only ? l.z : std::min(l.z, -1e-6f);
        const int band = std::clamp(int((z + 1.f) * 0.5f * kBands), 0, kBands - 1);
        const float phi = std::atan2(l.y, l.x) + kPi;
        const int sector = std::clamp(int(phi / (2 * kPi) * kSectors), 0, kSectors - 1);
        observed[size_t(band * kSectors + sector)] += 1;
      }
      for (int b = 0; b < kBands; ++b) {
        const double lo = -1 + 2.0 * b / kBands, hi = -1 + 2.0 * (b + 1) / kBands;
        const double cos_part = std::max(hi, 0.0) * std::max(hi, 0.0) - std::max(lo, 0.0) * std::max(lo, 0.0);
        const double p = uniform      ? (hi - lo) / 2
                         : below_only ? std::max(0.0, std::min(hi, 0.0) - lo)
                                      : share * cos_part + (1 - share) * (hi - lo) / 2;
        for (int k = 0; k < kSectors; ++k) expected[size_t(b * kSectors + k)] = kN * p / kSectors;
      }
      const test::ChiSquare c = test::chi_square(observed, expected, 1e-4);
      EXPECT_FALSE(c.sample_where_pdf_is_zero);
      EXPECT_LT(c.statistic, c.critical) << "n = " << n.x << "," << n.y << "," << n.z << " below_only " << below_only;
    }
}

TEST(Environment, HdrFileBecomesLinearMap) {
  test::TempDir dir;
  const int w = 8, h = 4;
  std::vector<float> px(w * h * 3, 0.25f);
  px[0] = 4.f;  // a bright texel
  ASSERT_TRUE(stbi_write_hdr(dir.file("sky.hdr").c_str(), w, h, 3, px.data()));
  Environment env = parse_environment(dir.file("sky.hdr"));
  EXPECT_EQ(env.kind, Environment::Kind::Map);
  ASSERT_EQ(env.map.width, w);
  EXPECT_NEAR(env.map.at(0, 0, 0), 4.f, 0.05f);   // HDR values kept linear, not sRGB-decoded
  EXPECT_NEAR(env.map.at(3, 2, 1), 0.25f, 0.01f);
}

TEST(Environment, UniformMapLightsLikeConstant) {
  // A diffuse floor under a uniform 1.0 environment map sees irradiance π from the upper
  // hemisphere: radiance = albedo. Importance sampling of the map must not bias that.
  test::TempDir dir;
  std::vector<float> px(16 * 8 * 3, 1.f);
  ASSERT_TRUE(stbi_write_hdr(dir.file("white.hdr").c_str(), 16, 8, 3, px.data()));
  Scene s = lit_floor();
  s.environment = parse_environment(dir.file("white.hdr"));
  float spread = 0;
  float got = centre_radiance(s, 256, &spread);
  EXPECT_NEAR(got, kAlbedo, 0.01f + 5 * spread / 4);
}

// A constant environment sampled below the horizon only, told where below the horizon light counts
// (lit_below: a smooth mesh's interpolated normal m): the samples it makes must be those of the
// uniform lower hemisphere that land where dot(d, m) > 0, and no others. So (1) every sample lies
// below n's horizon and above m's, with the uniform hemisphere's pdf 1/(2π), the one pdf() gives;
// (2) the fraction of successful samples is the lune's share θ/π of the hemisphere (θ the angle
// between n and m), within 5 binomial standard deviations (fixed seed); (3) the samples are
// uniform in the lune: Pearson's chi-square over 8 bands of d·e3 (e3 = n × m normalised, the
// lune's axis, along which a uniform spherical sample is uniform: Archimedes) × 4 sectors of the
// angle ψ = atan2(d·e2, d·n) ∈ [π/2, π/2 + θ] (e2 = m's part normal to n), at significance 1e-4;
// (4) m = n refuses every sample, m = -n gives the whole hemisphere, and lit_below = 0 nothing.
TEST(Environment, BelowHorizonSamplesAreMadeOnlyWhereLightCounts) {
  Environment env;
  env.kind = Environment::Kind::Constant;
  env.color = Vec3f(1.f);
  const EnvironmentLight light(env);
  Rng r(77, 0, 0);
  const Vec3f n = normalize(Vec3f(0.2f, 0.3f, 0.9f));
  for (float theta_deg : {2.f, 20.f, 90.f, 150.f}) {
    const float theta = theta_deg * kPi / 180.f;
    const Vec3f t = normalize(cross(n, Vec3f(1, 0, 0)));
    const Vec3f m = normalize(n * std::cos(theta) + t * std::sin(theta));
    const Vec3f e2 = normalize(m - n * dot(n, m)), e3 = cross(n, e2);
    const int kN = 400000, kBands = 8, kSectors = 4;
    std::vector<double> observed(size_t(kBands * kSectors), 0), expected(observed.size(), 0);
    int made = 0;
    for (int k = 0; k < kN; ++k) {
      float pdf = -1;
      Vec3f radiance;
      const Vec3f d = light.sample({r.uniform(), r.uniform()}, n, true, &radiance, &pdf, &m);
      if (!(pdf > 0)) {
        ASSERT_EQ(pdf, 0.f);
        continue;
      }
      ++made;
      ASSERT_EQ(pdf, light.pdf(d, n, true));
      ASSERT_FLOAT_EQ(pdf, 1.f / (2 * kPi));
      ASSERT_NEAR(length(d), 1.f, 1e-5f);
      ASSERT_LE(dot(d, n), 1e-6f);
      ASSERT_GE(dot(d, m), -1e-6f);
      const int band = std::clamp(int((dot(d, e3) + 1.f) * 0.5f * kBands), 0, kBands - 1);
      const float psi = std::atan2(dot(d, e2), dot(d, n));  // in [π/2, π/2 + θ] (mod 2π)
      const float psi_wrapped = psi < 0 ? psi + 2 * kPi : psi;
      const int sector = std::clamp(int((psi_wrapped - 0.5f * kPi) / theta * kSectors), 0, kSectors - 1);
      observed[size_t(band * kSectors + sector)] += 1;
    }
    const double share = theta / kPi, sd = std::sqrt(kN * share * (1 - share));
    EXPECT_NEAR(made, kN * share, 5 * sd) << theta_deg;
    for (double& e : expected) e = double(made) / (kBands * kSectors);
    const test::ChiSquare c = test::chi_square(observed, expected, 1e-4);
    EXPECT_LT(c.statistic, c.critical) << "theta " << theta_deg;
  }
  // The degenerate lunes.
  int same = 0, opposite = 0, none = 0;
  const Vec3f minus_n = -n, zero(0.f);
  for (int k = 0; k < 2000; ++k) {
    const Vec2f u{r.uniform(), r.uniform()};
    float pdf = -1;
    Vec3f radiance;
    light.sample(u, n, true, &radiance, &pdf, &n);
    same += pdf > 0;
    const Vec3f d = light.sample(u, n, true, &radiance, &pdf, &minus_n);
    opposite += pdf > 0 && dot(d, n) <= 1e-6f;
    light.sample(u, n, true, &radiance, &pdf, &zero);
    none += pdf > 0;
  }
  EXPECT_EQ(same, 0);
  EXPECT_EQ(opposite, 2000);
  EXPECT_EQ(none, 0);
}
