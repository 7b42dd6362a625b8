// End-to-end renders of small scenes built in code, with fixed seeds.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "relief/render/camera_rays.h"
#include "relief/render/renderer.h"
#include "relief/scene/mesh_shapes.h"
#include "test_support.h"

using namespace relief;

namespace {

// A unit sphere at the origin, seen from +Z, with one material.
Scene sphere_scene(Material mat, Environment env) {
  Scene s;
  Mesh m = make_uv_sphere({0, 0, 0}, 1.f, 64, 32);
  m.material = 0;
  s.meshes.push_back(std::move(m));
  s.materials.push_back(mat);
  s.environment = env;
  return s;
}

Environment constant_env(float v) {
  Environment e;
  e.kind = Environment::Kind::Constant;
  e.color = Vec3f(v);
  return e;
}

// A glossy dielectric sphere (specular 1) of the given colour and roughness under the default sky.
Scene glossy_sphere_under_sky(Vec3f color, float roughness) {
  Material m = test::diffuse_material(color);
  m.specular = 1;
  m.roughness = roughness;
  Environment sky;
  sky.kind = Environment::Kind::DefaultSky;
  return sphere_scene(m, sky);
}

int add_constant_texture(Scene& s, Vec3f value) {
  Image img(4, 4, 3);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x)
      for (int c = 0; c < 3; ++c) img.at(x, y, c) = value[c];
  s.textures.push_back(make_texture(img, TextureRole::Data, "constant"));
  return int(s.textures.size()) - 1;
}

RenderSettings small_settings(int spp) {
  RenderSettings rs;
  rs.width = 48;
  rs.height = 48;
  rs.spp = spp;
  rs.seed = 1234;
  rs.progress = false;
  return rs;
}

Camera front_camera() {
  Camera c;
  c.yfov = 50.f * kPi / 180.f;
  c.camera_to_world = Mat4::look_at({0, 0, 3}, {0, 0, 0}, {0, 1, 0});
  return c;
}

}  // namespace

TEST(Render, FlatNormalMapRendersLikeNoNormalMap) {
  Scene plain = glossy_sphere_under_sky({0.8f, 0.5f, 0.3f}, 0.4f);
  Scene mapped = plain;
  mapped.materials[0].normal_texture.texture = add_constant_texture(mapped, {0.5f, 0.5f, 1.f});
  RenderSettings rs = small_settings(8);
  Film a = render(plain, front_camera(), rs);
  Film b = render(mapped, front_camera(), rs);
  // (0.5, 0.5, 1) decodes to exactly (0,0,1), so TBN·n is the vertex normal up to one rounding
  // of the normalisation; paths are then identical except where that last-bit difference flips a
  // decision. Demand the images agree to 1e-4 on average and 1e-2 in any pixel.
  double sum = 0, worst = 0;
  for (size_t i = 0; i < a.radiance.pixels.size(); ++i) {
    double d = std::fabs(a.radiance.pixels[i] - b.radiance.pixels[i]);
    sum += d;
    worst = std::max(worst, d);
  }
  EXPECT_LT(sum / a.radiance.pixels.size(), 1e-4);
  EXPECT_LT(worst, 1e-2);
}

TEST(Render, RedNormalMapTurnsShadingNormalIntoTangent) {
  Scene s = sphere_scene(test::diffuse_material(Vec3f(0.5f)), constant_env(1));
  s.materials[0].normal_texture.texture = add_constant_texture(s, {1.f, 0.5f, 0.5f});
  RenderSettings rs = small_settings(2);
  rs.aovs = {Aov::Normal, Aov::Tangent};
  Film f = render(s, front_camera(), rs);
  int hits = 0;
  for (int y = 0; y < f.height; ++y)
    for (int x = 0; x < f.width; ++x) {
      Vec3f n{f.aovs[0].at(x, y, 0), f.aovs[0].at(x, y, 1), f.aovs[0].at(x, y, 2)};
      Vec3f t{f.aovs[1].at(x, y, 0), f.aovs[1].at(x, y, 1), f.aovs[1].at(x, y, 2)};
      if (length(t) < 0.5f) continue;  // background or a pixel straddling a silhouette
      ++hits;
      EXPECT_LT(length(n - t), 2e-3f) << "pixel " << x << "," << y;
    }
  EXPECT_GT(hits, 500);
}

TEST(Render, WhiteFurnaceSphereIsOneEverywhere) {
  // Albedo-1 Lambertian sphere under a uniform white sky: every pixel's expected value is exactly 1
  // (a convex object: each bounce leaves it and sees the sky). Tolerance from the estimator's own
  // variance: a 1-spp render gives single-sample estimates whose spread σ₁ we measure over the
  // image (background pixels are exactly 1, which only lowers σ₁ and makes the test stricter);
  // the N-spp pixel means then have standard error σ₁/√N and the image mean σ₁/√(N·P).
  Scene s = sphere_scene(test::diffuse_material(Vec3f(1)), constant_env(1));
  RenderSettings one = small_settings(1);
  one.seed = 99;
  Film f1 = render(s, front_camera(), one);
  double sum = 0, sum2 = 0;
  int n = 0;
  for (float v : f1.radiance.pixels) {
    sum += v;
    sum2 += double(v) * v;
    ++n;
  }
  const double mean1 = sum / n;
  const double sigma1 = std::sqrt(std::max(sum2 / n - mean1 * mean1, 1e-12));
  std::printf("white furnace: single-sample sigma %.4f over %d values\n", sigma1, n);
  ASSERT_GT(sigma1, 0.0);

  // Per pixel, the single-sample estimates are bounded but far from Gaussian: BSDF sampling alone
  // carries a constant sky above the horizon, so nearly all are exactly 1 and a rare one that
  // leaves below the geometric surface (the silhouette's smooth normals) is 0, a 1/N step in its
  // pixel, while σ₁ is the image's. So the pixel tolerance is Bernstein's inequality with σ₁ and
  // the range R = max|X - 1| ≥ 1 (a path that dies gives X = 0; the 1-spp render's largest
  // deviation if larger): |mean - 1| ≤ σ₁ √(2 ln(2/δ) / N) + 2 R ln(2/δ) / (3 N), δ = 1e-8 per
  // value (< 1e-4 false alarms over the image).
  double range = 1;
  for (float v : f1.radiance.pixels) range = std::max(range, std::fabs(double(v) - 1.0));
  const int spp = 256;
  Film f = render(s, front_camera(), small_settings(spp));
  const double log_term = std::log(2.0 / 1e-8);
  const double pixel_tol = sigma1 * std::sqrt(2 * log_term / spp) + 2 * range * log_term / (3.0 * spp);
  double total = 0;
  for (float v : f.radiance.pixels) {
    total += v;
    EXPECT_NEAR(v, 1.0, pixel_tol);
  }
  const double mean = total / f.radiance.pixels.size();
  EXPECT_NEAR(mean, 1.0, 4.0 * sigma1 / std::sqrt(double(spp) * f.radiance.pixels.size()));
}

TEST(Render, WhiteFurnaceCatchesEnergyLoss) {
  // The same measure must notice a 10 % darker albedo: shows the test above can fail.
  Scene s = sphere_scene(test::diffuse_material(Vec3f(0.9f)), constant_env(1));
  Film f = render(s, front_camera(), small_settings(16));
  int far = 0;
  for (float v : f.radiance.pixels) far += v < 0.97f;
  EXPECT_GT(far, 500);
}

TEST(Render, SameImageForOneAndTwoThreads) {
  Scene s = glossy_sphere_under_sky({0.7f, 0.6f, 0.5f}, 0.3f);
  s.materials[0].normal_texture.texture = add_constant_texture(s, {0.6f, 0.45f, 0.9f});
  RenderSettings rs = small_settings(4);
  rs.aovs = {Aov::Normal};
  rs.threads = 1;
  Film a = render(s, front_camera(), rs);
  rs.threads = 2;
  Film b = render(s, front_camera(), rs);
  EXPECT_EQ(a.radiance.pixels, b.radiance.pixels);
  EXPECT_EQ(a.aovs[0].pixels, b.aovs[0].pixels);
  rs.seed = 4321;
  Film c = render(s, front_camera(), rs);
  EXPECT_NE(a.radiance.pixels, c.radiance.pixels);  // the seed matters
}

TEST(Render, NoLightLeaksUnderAGroundPlane) {
  // A camera under a floor lit only from above must see black: light from above cannot pass through
  // the geometric surface, whatever the shading normals say. The floor's normal map tilts strongly.
  // Every shading-normal mode, with the sun on either side of the tilt.
  for (ShadingNormalMode mode : kAllShadingNormalModes) {
    double lit = 0;
    for (Vec3f sun_dir : {Vec3f(0.3f, -1, 0.2f), Vec3f(-0.3f, -1, -0.2f)}) {
      Scene s;
      Mesh floor = make_floor(50.f, 0.f, 8.f);
      s.meshes.push_back(floor);
      Material m = test::diffuse_material(Vec3f(0.8f));
      m.double_sided = false;
      s.materials.push_back(m);
      s.materials[0].normal_texture.texture = add_constant_texture(s, {0.95f, 0.5f, 0.6f});
      PunctualLight sun;
      sun.type = PunctualLight::Type::Directional;
      sun.direction = normalize(sun_dir);
      sun.intensity = 5;
      s.lights.push_back(sun);
      RenderSettings rs = small_settings(4);
      rs.path.shading.shading_normals = mode;
      Camera below;
      below.yfov = 1.f;
      below.camera_to_world = Mat4::look_at({0, -1, 0}, {0, 0, 0.001f}, {0, 0, 1});
      Film f = render(s, below, rs);
      for (float v : f.radiance.pixels) ASSERT_EQ(v, 0.f) << shading_normal_mode_name(mode);
      // And from above the same floor is lit (so the scene is not simply dark). (In schussler mode
      // the 77°-tilted facets face away from one of the two suns, directly and by way of the
      // mirror facet, and that floor is black: the model's answer, hence the sum over both suns.)
      Camera above;
      above.camera_to_world = Mat4::look_at({0, 2, 0}, {0, 0, 0.001f}, {0, 0, -1});
      Film g = render(s, above, rs);
      for (float v : g.radiance.pixels) lit += v / g.radiance.pixels.size();
    }
    EXPECT_GT(lit, 0.1) << shading_normal_mode_name(mode);
  }
}

TEST(Render, EachSamplerGivesTheSameImageForOneAndTwoThreads) {
  // Long paths (Russian roulette from bounce 3) under the sky, with a normal map: both samplers are
  // deterministic per (seed, pixel, sample), and they give different images.
  Scene s = glossy_sphere_under_sky({0.8f, 0.7f, 0.6f}, 0.5f);
  s.materials[0].normal_texture.texture = add_constant_texture(s, {0.6f, 0.45f, 0.9f});
  s.meshes.push_back(make_floor(5.f, -1.f, 2.f));
  std::vector<float> per_kind[2];
  for (SamplerKind kind : {SamplerKind::Independent, SamplerKind::Sobol}) {
    RenderSettings rs = small_settings(3);
    rs.sampler = kind;
    rs.threads = 1;
    Film a = render(s, front_camera(), rs);
    rs.threads = 2;
    Film b = render(s, front_camera(), rs);
    EXPECT_EQ(a.radiance.pixels, b.radiance.pixels) << sampler_kind_name(kind);
    per_kind[int(kind)] = a.radiance.pixels;
  }
  EXPECT_NE(per_kind[0], per_kind[1]);
}

TEST(Render, KeptSamplersCrossingBlocksGiveTheSameImageForOneAndTwoThreads) {
  // Each thread keeps its samplers across tiles and passes (renderer.cpp, TileSamplers). An image
  // 2 × 256 pixels wide with a part-tile edge: one thread's samplers cross from one 256 × 256 Sobol'
  // block to the next in every pass and two threads' take other tile orders; three passes (budget
  // 4) and a fourth past it (a new epoch). Every order must give the same sums.
  Scene s = glossy_sphere_under_sky({0.8f, 0.7f, 0.6f}, 0.4f);
  for (SamplerKind kind : {SamplerKind::Independent, SamplerKind::Sobol}) {
    RenderSettings rs = small_settings(3);
    rs.width = 2 * 256 + 5;
    rs.height = 20;
    rs.sampler = kind;
    rs.threads = 1;
    Accumulation a(rs.width, rs.height, rs.aovs, 0);
    render_progressive(s, front_camera(), rs, a, RenderControl{}, nullptr);
    rs.spp = 5;  // continued past the budget of 4: the next epoch
    render_progressive(s, front_camera(), rs, a, RenderControl{}, nullptr);
    rs.threads = 2;
    rs.spp = 3;
    Accumulation b(rs.width, rs.height, rs.aovs, 0);
    render_progressive(s, front_camera(), rs, b, RenderControl{}, nullptr);
    rs.spp = 5;
    render_progressive(s, front_camera(), rs, b, RenderControl{}, nullptr);
    EXPECT_EQ(a.samples_done, 5u);
    EXPECT_EQ(a.radiance, b.radiance) << sampler_kind_name(kind);
  }
}

TEST(Render, SobolHasLowerErrorThanIndependentAtEqualSamples) {
  // A Lambertian floor under a square area light with an occluder (a soft shadow: a discontinuous
  // integrand), direct light only. 16 spp of each sampler against a 2048-spp reference (Sobol',
  // another seed, so its scrambles are independent of the test renders'); the reference's own
  // error is about 1/11 of a 16-spp independent render's, too small to change the verdict. With a
  // fixed seed this is deterministic; it fails if the Sobol' points were not stratified.
  Scene s;
  s.meshes.push_back(make_floor(3.f, 0.f, 1.f));
  s.materials.push_back(test::diffuse_material(Vec3f(0.5f)));
  Mesh light = make_quad({0, 1.5f, 0}, {0, -1, 0}, 0.6f);
  light.material = 1;
  s.meshes.push_back(light);
  Material e = test::diffuse_material(Vec3f(0));
  e.emissive = Vec3f(4);
  s.materials.push_back(e);
  Mesh blocker = make_quad({0.25f, 0.5f, 0.1f}, {0, 1, 0}, 0.4f);
  blocker.material = 0;
  s.meshes.push_back(blocker);
  Camera cam;
  cam.yfov = 45.f * kPi / 180.f;
  cam.camera_to_world = Mat4::look_at({0, 1.2f, 2.5f}, {0, 0.2f, 0}, {0, 1, 0});
  auto render_with = [&](SamplerKind kind, int spp, uint64_t seed) {
    RenderSettings rs = small_settings(spp);
    rs.width = rs.height = 32;
    rs.path.max_depth = 1;
    rs.sampler = kind;
    rs.seed = seed;
    return render(s, cam, rs).radiance.pixels;
  };
  const std::vector<float> ref = render_with(SamplerKind::Sobol, 2048, 777);
  auto rmse = [&](const std::vector<float>& img) {
    double sum = 0;
    for (size_t i = 0; i < img.size(); ++i) sum += (double(img[i]) - ref[i]) * (double(img[i]) - ref[i]);
    return std::sqrt(sum / img.size());
  };
  const double sobol = rmse(render_with(SamplerKind::Sobol, 16, 1));
  const double independent = rmse(render_with(SamplerKind::Independent, 16, 1));
  std::printf("16 spp RMSE against 2048 spp: sobol %.5f, independent %.5f (ratio %.2f)\n", sobol, independent,
              independent / sobol);
  EXPECT_GT(independent, 0.0);
  EXPECT_LT(sobol, independent);
}
