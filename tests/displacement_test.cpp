// Displacement (displacement/displacement.*): silhouettes, shadows, cracks, the memory budget,
// attributes carried to micro-vertices, determinism. The tests of the displaced surface (silhouette,
// shadow, cracks and seams, budget, mode Both, bad input) run for both --displacement-method
// tessellate and direct (DisplacementMethods); those of the micro-mesh itself for tessellate only.
#include "relief/displacement/displacement.h"
#include "relief/error.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <functional>
#include <random>

#include "relief/render/accel.h"
#include "relief/render/renderer.h"
#include "relief/render/shading_point.h"
#include "relief/render/surface_hit.h"
#include "relief/scene/mesh_shapes.h"
#include "test_support.h"

using namespace relief;

namespace {

int add_height(Scene& s, int w, int h, const std::function<float(float, float)>& f) {
  Image img(w, h, 1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) img.at(x, y, 0) = f((x + 0.5f) / w, (y + 0.5f) / h);
  s.textures.push_back(make_texture(img, TextureRole::Data, "height"));
  return int(s.textures.size()) - 1;
}

Material displacing(int texture, float scale, float midlevel, HeightMode mode = HeightMode::Displacement) {
  Material m = test::diffuse_material({0.8f, 0.8f, 0.8f});
  m.height_texture.texture = texture;
  m.displacement_scale = m.bump_scale = scale;
  m.height_midlevel = midlevel;
  m.height_mode = mode;
  return m;
}

using test::ortho_camera;

float deg(float a) { return a * kPi / 180.f; }

// The message of the relief::Error f throws ("" if none).
template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

class DisplacementMethods : public ::testing::TestWithParam<DisplacementMethod> {};

std::string method_name(const ::testing::TestParamInfo<DisplacementMethod>& info) {
  return displacement_method_name(info.param);
}

}  // namespace

INSTANTIATE_TEST_SUITE_P(Both, DisplacementMethods,
                         ::testing::Values(DisplacementMethod::Tessellate, DisplacementMethod::Direct), method_name);

TEST_P(DisplacementMethods, SphereSilhouetteMatchesTheDisplacedRadius) {
  // A unit sphere (pole axis +Y) displaced by s·h(u), h = 0.5 + 0.5 cos(8πu), midlevel 0: seen from
  // above (orthographic), the silhouette at azimuth φ = 2πu lies on the equator, at R + s·h(u).
  constexpr float R = 1, s = 0.2f, kHalf = 1.5f;
  constexpr int kPixels = 200;
  const float pixel = 2 * kHalf / kPixels;
  Scene scene;
  scene.meshes.push_back(make_uv_sphere({0, 0, 0}, R, 64, 32));
  const int tex = add_height(scene, 256, 4, [](float u, float) { return 0.5f + 0.5f * std::cos(8 * kPi * u); });
  scene.materials.push_back(displacing(tex, s, 0));
  const Camera cam = ortho_camera({0, 5, 0}, {0, 0, 0}, {0, 0, -1}, kHalf);
  DisplacementSettings ds;
  ds.method = GetParam();
  ds.width = ds.height = kPixels;
  ds.rate = 1;
  const DisplacementStats stats = displace_scene(scene, cam, ds);
  ASSERT_EQ(stats.meshes, 1u);
  if (GetParam() == DisplacementMethod::Tessellate) {
    EXPECT_GT(stats.micro_triangles, 4 * stats.base_triangles);
  } else {
    EXPECT_EQ(stats.direct_meshes, 1u);
    EXPECT_EQ(stats.micro_triangles, 0u);
  }
  Accel accel(scene);
  auto covered = [&](float phi, float rho) {
    return accel.intersect({{rho * std::cos(phi), 5.f, -rho * std::sin(phi)}, {0, -1, 0}}).hit;
  };
  float worst = 0, spread = 0;
  for (int k = 0; k < 96; ++k) {
    const float phi = 2 * kPi * (k + 0.25f) / 96;
    const float expected = R + s * (0.5f + 0.5f * std::cos(4 * phi));
    // Walk in from outside by a tenth of a pixel to the first covered point, then bisect.
    float rho = R + s + 5 * pixel;
    while (!covered(phi, rho) && rho > 0.5f) rho -= 0.1f * pixel;
    float lo = rho, hi = rho + 0.1f * pixel;
    for (int i = 0; i < 20; ++i) (covered(phi, 0.5f * (lo + hi)) ? lo : hi) = 0.5f * (lo + hi);
    worst = std::max(worst, std::abs(lo - expected) / pixel);
    spread = std::max(spread, std::abs(expected - R) / pixel);
  }
  EXPECT_LT(worst, 1.f) << "silhouette off by " << worst << " px";
  EXPECT_GT(spread, 10.f);  // the displaced radius differs from the undisplaced one by >10 px
}

namespace {

// A 2×2 plane in z = 0 facing +Z with a ridge along y at x = 0 (u = 0.5), lit by a sun 15° above
// the horizon travelling toward +x, seen from above. Direct light only (max_depth 1, no sky).
Film ridge_render(HeightMode mode, DisplacementMethod method = DisplacementMethod::Tessellate) {
  Scene scene;
  scene.meshes.push_back(make_parametric_mesh([](float u, float v) { return Vec3f(2 * u - 1, 1 - 2 * v, 0.f); }, 8, 8));
  const int tex = add_height(scene, 256, 4, [](float u, float) { return std::exp(-std::pow((u - 0.5f) / 0.03f, 2.f)); });
  scene.textures[tex].wrap_s = scene.textures[tex].wrap_t = Wrap::ClampToEdge;
  scene.materials.push_back(displacing(tex, 0.3f, 0, mode));
  PunctualLight sun;
  sun.type = PunctualLight::Type::Directional;
  sun.direction = normalize(Vec3f(std::cos(deg(15)), 0, -std::sin(deg(15))));
  sun.intensity = 3;
  scene.lights.push_back(sun);
  const Camera cam = ortho_camera({0, 0, 5}, {0, 0, 0}, {0, 1, 0}, 1);
  RenderSettings rs;
  rs.width = rs.height = 64;
  rs.spp = 4;
  rs.seed = 3;
  rs.progress = false;
  rs.path.max_depth = 1;
  if (mode != HeightMode::Bump) {
    DisplacementSettings ds;
    ds.method = method;
    ds.width = ds.height = 64;
    displace_scene(scene, cam, ds);
  }
  return render(scene, cam, rs);
}

// Mean radiance (channel 0) of the pixels with x in [x0, x1) and y in [16, 48).
float mean(const Film& f, int x0, int x1) {
  double sum = 0;
  int n = 0;
  for (int y = 16; y < 48; ++y)
    for (int x = x0; x < x1; ++x) sum += f.radiance.at(x, y, 0), ++n;
  return float(sum / n);
}

}  // namespace

TEST_P(DisplacementMethods, RidgeCastsAShadowWithDisplacementAndNoneWithBump) {
  // The ridge (0.3 high) shadows the plane behind it (x > 0) out to 0.3 / tan 15° = 1.1, the whole
  // right half; x in [0.25, 0.75] is pixels [40, 56). In front of it (x in [-0.75, -0.25], pixels
  // [8, 24)) the plane is flat and lit either way: E cos 75° · 0.8/π = 0.198.
  const Film bump = ridge_render(HeightMode::Bump), disp = ridge_render(HeightMode::Displacement, GetParam());
  const float lit = 3 * std::cos(deg(75)) * 0.8f / kPi;
  EXPECT_NEAR(mean(bump, 8, 24), lit, 0.02f * lit);
  EXPECT_NEAR(mean(disp, 8, 24), lit, 0.02f * lit);
  EXPECT_NEAR(mean(bump, 40, 56), lit, 0.02f * lit);  // bump: no shadow behind the ridge
  EXPECT_LT(mean(disp, 40, 56), 0.02f * lit);         // displacement: shadowed
}

namespace {

// Two triangles sharing the edge (0,-2)-(0,2): a small one to the left (apex (-2, 0)) and a long one
// to the right (apex (10, 0)), so their interiors are tessellated at different levels; a noisy height.
// split: the right triangle uses its own copies of the shared edge's vertices (same position,
// normal and UV: the edge is shared by position only, as at a seam of the input).
Scene two_triangles(bool separate_meshes, bool split = false) {
  Scene scene;
  Mesh m;
  const Vec3f p[6] = {{0, -2, 0}, {0, 2, 0}, {-2, 0, 0}, {10, 0, 0}, {0, -2, 0}, {0, 2, 0}};
  for (Vec3f q : p) {
    m.positions.push_back(q);
    m.normals.push_back({0, 0, 1});
    m.uv0.push_back({(q.x + 2) / 12, (2 - q.y) / 4});
  }
  const uint32_t left[3] = {0, 1, 2}, right[3] = {split ? 5u : 1u, split ? 4u : 0u, 3};
  std::mt19937 rng(11);  // fixed seed
  std::uniform_real_distribution<float> d(0, 1);
  Image noise(48, 16, 1);
  for (float& v : noise.pixels) v = d(rng);
  scene.textures.push_back(make_texture(noise, TextureRole::Data, "noise"));
  scene.materials.push_back(displacing(0, 0.3f, 0.5f));
  if (!separate_meshes) {
    m.indices = {left[0], left[1], left[2], right[0], right[1], right[2]};
    scene.meshes.push_back(m);
  } else {
    Mesh a = m, b = m;
    a.indices = {left[0], left[1], left[2]};
    b.indices = {right[0], right[1], right[2]};
    scene.meshes.push_back(a);
    scene.meshes.push_back(b);
  }
  return scene;
}

// Rays that cross the vertical plane over the shared edge obliquely, from above the highest to below
// the lowest displaced point, within both triangles: over a crack-free (continuous) height field each
// must hit. Returns how many miss.
int crossing_misses(const Scene& scene, int count) {
  Accel accel(scene);
  std::mt19937 rng(5);  // fixed seed
  std::uniform_real_distribution<float> d(0, 1);
  int misses = 0;
  for (int i = 0; i < count; ++i) {
    const float y = -1 + 2 * d(rng), z = -0.15f + 0.3f * d(rng);
    const float beta = deg(50 + 30 * d(rng));  // below the horizontal
    const float az = (d(rng) < 0.5f ? 0 : kPi) + deg(-40 + 80 * d(rng));  // across the edge, either way
    const Vec3f dir = normalize(Vec3f(std::cos(az) * std::cos(beta), std::sin(az) * std::cos(beta), -std::sin(beta)));
    const Vec3f target{0, y, z};
    const float back = (0.16f - z) / std::sin(beta), ahead = (z + 0.16f) / std::sin(beta);
    Ray ray{target - dir * back, dir, back + ahead};
    if (!accel.intersect(ray).hit) ++misses;
  }
  return misses;
}

}  // namespace

TEST_P(DisplacementMethods, DifferentlyTessellatedNeighboursLeaveNoCracks) {
  Scene scene = two_triangles(false);
  const Camera cam = ortho_camera({0, 0, 10}, {0, 0, 0}, {0, 1, 0}, 6);
  DisplacementSettings ds;
  ds.method = GetParam();
  ds.width = ds.height = 400;
  ds.rate = 4;
  // The premise: the shared edge's level is below the long triangle's interior level.
  const EdgeMetric metric(cam, 400, 400, 0.15f);
  const int shared = metric.level({0, -2, 0}, {0, 2, 0}, ds.rate, ds.max_level);
  const int long_edge = metric.level({0, 2, 0}, {10, 0, 0}, ds.rate, ds.max_level);
  const int short_edge = metric.level({0, 2, 0}, {-2, 0, 0}, ds.rate, ds.max_level);
  EXPECT_GT(long_edge, 2 * shared);
  EXPECT_LT(short_edge, shared);
  displace_scene(scene, cam, ds);
  EXPECT_EQ(crossing_misses(scene, 20000), 0);
  // The same with the edge shared by position only (split vertices): the two sides compute the
  // edge's points in the same canonical order, so they still meet exactly.
  Scene seam = two_triangles(false, true);
  displace_scene(seam, cam, ds);
  EXPECT_EQ(crossing_misses(seam, 20000), 0);
  // And with the two triangles in two meshes (each side on its own).
  Scene apart = two_triangles(true);
  displace_scene(apart, cam, ds);
  if (GetParam() == DisplacementMethod::Direct) EXPECT_EQ(crossing_misses(apart, 20000), 0);
}

TEST(Displacement, NeighboursTessellatedAtDifferentEdgeLevelsCrack) {
  // Negative control of the crack test: the same two triangles as two meshes at different rates
  // give the shared edge two different levels (T-junctions), and rays do pass through the cracks.
  const Camera cam = ortho_camera({0, 0, 10}, {0, 0, 0}, {0, 1, 0}, 6);
  const EdgeMetric metric(cam, 400, 400, 0.15f);
  Scene cracked = two_triangles(true);
  Mesh a = displace_mesh(cracked.meshes[0], cracked.materials[0], cracked.textures[0], metric, 4, 1024);
  Mesh b = displace_mesh(cracked.meshes[1], cracked.materials[0], cracked.textures[0], metric, 13, 1024);
  cracked.meshes = {a, b};
  EXPECT_GT(crossing_misses(cracked, 20000), 0);
}

TEST_P(DisplacementMethods, OverTheBudgetTheRateIsCoarsenedWithAWarning) {
  // tessellate: coarsened to fit, with a warning. direct: its memory (pyramid + base triangles) is
  // far below the same budget, so nothing is coarsened and no warning; under a budget below even
  // that, the warning says so. auto (here with the tessellate budget): the mesh goes direct.
  Scene scene;
  scene.meshes.push_back(make_uv_sphere({0, 0, 0}, 1, 32, 16));
  scene.materials.push_back(displacing(add_height(scene, 8, 8, [](float u, float v) { return u * v; }), 0.1f, 0));
  const Camera cam = ortho_camera({0, 0, 5}, {0, 0, 0}, {0, 1, 0}, 1.5f);
  DisplacementSettings ds;
  ds.method = DisplacementMethod::Tessellate;
  ds.width = ds.height = 400;
  ds.rate = 0.5f;
  Scene roomy = scene;
  const DisplacementStats full = displace_scene(roomy, cam, ds);
  EXPECT_TRUE(full.warnings.empty());
  EXPECT_FLOAT_EQ(full.rate, 0.5f);
  ds.budget_bytes = full.bytes / 10;
  ds.method = GetParam();
  Scene auto_scene = scene;
  const DisplacementStats tight = displace_scene(scene, cam, ds);
  if (GetParam() == DisplacementMethod::Tessellate) {
    ASSERT_EQ(tight.warnings.size(), 1u);
    EXPECT_CONTAINS(tight.warnings[0], "exceeds --displacement-budget");
    EXPECT_CONTAINS(tight.warnings[0], "coarsened");
    EXPECT_GT(tight.rate, 0.5f);
    EXPECT_LE(tight.bytes, ds.budget_bytes);
    EXPECT_LT(tight.micro_triangles, full.micro_triangles / 5);
    EXPECT_EQ(tight.micro_triangles, scene.meshes[0].triangle_count());
  } else {
    EXPECT_TRUE(tight.warnings.empty());
    EXPECT_EQ(tight.direct_meshes, 1u);
    EXPECT_LE(tight.bytes, ds.budget_bytes);
    EXPECT_EQ(tight.bytes, tight.direct_bytes);
    Scene starved = auto_scene;
    DisplacementSettings tiny = ds;
    tiny.budget_bytes = tight.direct_bytes - 1;
    const DisplacementStats over = displace_scene(starved, cam, tiny);
    ASSERT_EQ(over.warnings.size(), 1u);
    EXPECT_CONTAINS(over.warnings[0], "over --displacement-budget");
  }
  ds.method = DisplacementMethod::Auto;
  const DisplacementStats automatic = displace_scene(auto_scene, cam, ds);
  EXPECT_EQ(automatic.direct_meshes, 1u);
  ASSERT_EQ(automatic.warnings.size(), 1u);
  EXPECT_CONTAINS(automatic.warnings[0], "displaced directly (--displacement-method auto)");
}

TEST(Displacement, AutoTessellatesWhatFitsTheBudget) {
  Scene scene;
  scene.meshes.push_back(make_uv_sphere({0, 0, 0}, 1, 32, 16));
  scene.materials.push_back(displacing(add_height(scene, 8, 8, [](float u, float v) { return u * v; }), 0.1f, 0));
  const Camera cam = ortho_camera({0, 0, 5}, {0, 0, 0}, {0, 1, 0}, 1.5f);
  DisplacementSettings ds;
  ds.width = ds.height = 400;
  ds.rate = 0.5f;
  EXPECT_EQ(ds.method, DisplacementMethod::Auto);  // the default
  const DisplacementStats stats = displace_scene(scene, cam, ds);
  EXPECT_EQ(stats.direct_meshes, 0u);
  EXPECT_GT(stats.micro_triangles, 0u);
  EXPECT_TRUE(stats.warnings.empty());
  EXPECT_EQ(parse_displacement_method("direct"), DisplacementMethod::Direct);
  EXPECT_THROW(parse_displacement_method("micro"), Error);
}

TEST(Displacement, AnEmittingMeshIsTessellatedEvenUnderDirect) {
  // Light sampling picks points on a mesh's triangles: a directly displaced emitter would be
  // sampled on its base triangles, off the surface that rays hit.
  Scene scene;
  scene.meshes.push_back(make_uv_sphere({0, 0, 0}, 1, 32, 16));
  scene.meshes.back().name = "lamp";
  Material lamp = displacing(add_height(scene, 8, 8, [](float u, float v) { return u * v; }), 0.1f, 0);
  lamp.emissive = {1, 1, 1};
  scene.materials.push_back(lamp);
  const Camera cam = ortho_camera({0, 0, 5}, {0, 0, 0}, {0, 1, 0}, 1.5f);
  DisplacementSettings ds;
  ds.width = ds.height = 100;
  ds.method = DisplacementMethod::Direct;
  const DisplacementStats stats = displace_scene(scene, cam, ds);
  EXPECT_EQ(stats.direct_meshes, 0u);
  EXPECT_GT(stats.micro_triangles, 0u);
  ASSERT_EQ(stats.warnings.size(), 1u);
  EXPECT_NE(stats.warnings[0].find("mesh 'lamp' emits light"), std::string::npos) << stats.warnings[0];
  EXPECT_FALSE(scene.materials[scene.meshes[0].material].direct_displacement.valid());
}

TEST(Displacement, CountsArePredictedExactly) {
  Scene scene = two_triangles(false);
  const Camera cam = ortho_camera({0, 0, 10}, {0, 0, 0}, {0, 1, 0}, 6);
  const EdgeMetric metric(cam, 300, 300, 0.15f);
  uint64_t tris = 0, verts = 0;
  count_displaced(scene.meshes[0], metric, 2, 1024, tris, verts);
  Mesh micro = displace_mesh(scene.meshes[0], scene.materials[0], scene.textures[0], metric, 2, 1024);
  EXPECT_EQ(micro.triangle_count(), tris);
  EXPECT_EQ(micro.positions.size(), verts);
  EXPECT_GT(tris, 100u);
  // Every micro-vertex but the two unused input vertices (4 and 5) is used by a micro-triangle,
  // and the shared edge's points exist once (sharing across input triangles).
  std::vector<int> uses(micro.positions.size());
  for (uint32_t i : micro.indices) uses.at(i)++;
  for (size_t v = 0; v < uses.size(); ++v) EXPECT_EQ(uses[v] == 0, v == 4 || v == 5) << "vertex " << v;
  for (size_t a = 0; a < micro.positions.size(); ++a)
    for (size_t b = a + 1; b < micro.positions.size(); ++b)
      if (uses[a] && uses[b]) ASSERT_FALSE(micro.positions[a] == micro.positions[b]) << a << " " << b;
  // No degenerate micro-triangles, all wound like the input (facing +Z before displacement: check
  // the undisplaced version, scale 0).
  Material flat = scene.materials[0];
  flat.displacement_scale = 0;
  Mesh plane = displace_mesh(scene.meshes[0], flat, scene.textures[0], metric, 2, 1024);
  for (size_t t = 0; t < plane.triangle_count(); ++t) {
    const Vec3f e = cross(plane.vertex(uint32_t(t), 1) - plane.vertex(uint32_t(t), 0),
                          plane.vertex(uint32_t(t), 2) - plane.vertex(uint32_t(t), 0));
    ASSERT_GT(e.z, 0.f) << "micro-triangle " << t;
  }
}

TEST(Displacement, AttributesAreCarriedToMicroVertices) {
  // A plane with UVs linear in x, y, tangent +X, and a ramp h = u: micro-vertices keep the linear UVs
  // and the tangent, move by (u - 0.5)·s along +Z, and (mode Displacement) get the normal of the
  // displaced surface, tilted toward -T by atan(s / Lu).
  Scene scene;
  scene.meshes.push_back(make_parametric_mesh([](float u, float v) { return Vec3f(u, -v, 0.f); }, 2, 2));
  const int tex = add_height(scene, 64, 64, [](float u, float) { return u; });
  scene.textures[tex].wrap_s = scene.textures[tex].wrap_t = Wrap::ClampToEdge;
  scene.materials.push_back(displacing(tex, 0.2f, 0.5f));
  const Camera cam = ortho_camera({0.5f, -0.5f, 5}, {0.5f, -0.5f, 0}, {0, 1, 0}, 0.6f);
  DisplacementSettings ds;
  ds.width = ds.height = 100;
  ds.rate = 4;
  displace_scene(scene, cam, ds);
  const Mesh& m = scene.meshes[0];
  ASSERT_GT(m.positions.size(), 100u);
  const float tilt = std::atan(0.2f);
  for (size_t i = 0; i < m.positions.size(); ++i) {
    const Vec2f uv = m.uv0[i];
    ASSERT_NEAR(m.positions[i].x, uv.x, 1e-5f);
    ASSERT_NEAR(m.positions[i].y, -uv.y, 1e-5f);
    if (uv.x > 0.05f && uv.x < 0.95f) {
      ASSERT_NEAR(m.positions[i].z, (sample_texture(scene.textures[tex], uv).x - 0.5f) * 0.2f, 1e-5f);
      ASSERT_NEAR(m.normals[i].x, -std::sin(tilt), 1e-3f);
      ASSERT_NEAR(m.normals[i].z, std::cos(tilt), 1e-3f);
    }
    ASSERT_NEAR(m.tangents[i].x, 1.f, 1e-5f);
    ASSERT_EQ(m.tangents[i].w, 1.f);
  }
  // Mode Displacement: the micro-mesh's material has no bump left (the normals carry the detail).
  EXPECT_FALSE(scene.materials[m.material].height_texture.valid());
}

TEST_P(DisplacementMethods, ModeBothKeepsThePerPixelBumpOnTheDisplacedSurface) {
  Scene scene;
  scene.meshes.push_back(make_parametric_mesh([](float u, float v) { return Vec3f(u, -v, 0.f); }, 2, 2));
  const int tex = add_height(scene, 64, 64, [](float u, float) { return u; });
  scene.textures[tex].wrap_s = scene.textures[tex].wrap_t = Wrap::ClampToEdge;
  scene.materials.push_back(displacing(tex, 0.2f, 0.5f, HeightMode::Both));
  scene.materials[0].bump_scale = 7;  // mode Both bumps with the displacement scale, not this
  const Camera cam = ortho_camera({0.5f, -0.5f, 5}, {0.5f, -0.5f, 0}, {0, 1, 0}, 0.6f);
  DisplacementSettings ds;
  ds.method = GetParam();
  ds.width = ds.height = 100;
  ds.rate = 4;
  displace_scene(scene, cam, ds);
  const Material& mat = scene.materials[scene.meshes[0].material];
  ASSERT_TRUE(mat.height_texture.valid());
  EXPECT_EQ(mat.height_mode, HeightMode::Bump);
  EXPECT_FLOAT_EQ(mat.bump_scale, 0.2f);
  // The shading normal at a hit is the displaced surface's: tilted by atan(0.2) toward -X.
  Accel accel(scene);
  Ray ray{{0.5f, -0.5f, 3}, {0, 0, -1}};
  RayHit rh = accel.intersect(ray);
  ASSERT_TRUE(rh.hit);
  const ShadingPoint sp = make_shading_point(scene, make_surface_hit(scene, ray, rh), -ray.dir, ShadingOptions{});
  EXPECT_NEAR(sp.normal_aov.x, -std::sin(std::atan(0.2f)), 2e-3f);
  EXPECT_NEAR(rh.t, 3.f, 1e-3f);  // h(0.5) - midlevel = 0: the surface stays at z = 0 there
}

TEST(Displacement, SameMeshForAnyThreadCount) {
  Scene scene = two_triangles(false);
  const Camera cam = ortho_camera({0, 0, 10}, {0, 0, 0}, {0, 1, 0}, 6);
  const EdgeMetric metric(cam, 300, 300, 0.15f);
  Mesh many = displace_mesh(scene.meshes[0], scene.materials[0], scene.textures[0], metric, 1, 1024);
  Mesh one;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = displace_mesh(scene.meshes[0], scene.materials[0], scene.textures[0], metric, 1, 1024);
  }
  EXPECT_EQ(one.indices, many.indices);
  ASSERT_EQ(one.positions.size(), many.positions.size());
  for (size_t i = 0; i < one.positions.size(); ++i) ASSERT_EQ(one.positions[i], many.positions[i]);
}

TEST(Displacement, EdgesOutsideTheFrustumAreCoarser) {
  const Camera cam = ortho_camera({0, 0, 10}, {0, 0, 0}, {0, 1, 0}, 1);
  const EdgeMetric metric(cam, 100, 100, 0);
  const float inside = metric.pixels({-0.5f, 0, 0}, {0.5f, 0, 0});
  EXPECT_NEAR(inside, 50.f, 1e-3f);
  EXPECT_NEAR(metric.pixels({5.5f, 0, 0}, {4.5f, 0, 0}), inside / kOutsideFrustumFactor, 1e-3f);
  EXPECT_EQ(metric.pixels({0.5f, 0, 0}, {-0.5f, 0, 0}), inside);  // symmetric
}

TEST(Displacement, MicroEdgesAreAboutTheRateLongOnScreen) {
  // A 2×2 plane 4 units in front of a 40° camera, 8×8 quads, 256² image, rate 2 px. By the edge
  // rule's own measure a grid micro-edge is at most the rate; next to an edge whose points were
  // snapped, an endpoint moved by at most half that edge's segment (<= rate/2), so by the triangle
  // inequality no micro-edge exceeds 1.5 × rate (1% slack for the measure's distance varying along
  // the plane). On the image (projected through the camera) the micro-edges' median length lies
  // between half the rate and the rate.
  Scene scene;
  scene.meshes.push_back(make_parametric_mesh([](float u, float v) { return Vec3f(2 * u - 1, 1 - 2 * v, 0.f); }, 8, 8));
  scene.materials.push_back(displacing(add_height(scene, 4, 4, [](float, float) { return 0.5f; }), 0.1f, 0.5f));
  Camera cam;
  cam.yfov = deg(40);
  cam.camera_to_world = Mat4::look_at({0, 0, 4}, {0, 0, 0}, {0, 1, 0});
  constexpr int kSize = 256;
  constexpr float kRate = 2;
  DisplacementSettings ds;
  ds.width = ds.height = kSize;
  ds.rate = kRate;
  displace_scene(scene, cam, ds);
  const EdgeMetric metric(cam, kSize, kSize, 0);
  const Mat4 to_cam = cam.camera_to_world.inverse();
  const float focal = 0.5f * kSize / std::tan(0.5f * cam.yfov);
  auto project = [&](Vec3f p) {
    const Vec3f c = to_cam.point(p);
    return Vec2f(focal * c.x / -c.z, focal * c.y / -c.z);
  };
  const Mesh& m = scene.meshes[0];
  std::vector<float> lengths;
  float worst = 0;
  for (size_t t = 0; t < m.triangle_count(); ++t)
    for (int e = 0; e < 3; ++e) {
      const Vec3f a = m.vertex(uint32_t(t), e), b = m.vertex(uint32_t(t), (e + 1) % 3);
      worst = std::max(worst, metric.pixels(a, b));
      const Vec2f d = project(b) - project(a);
      lengths.push_back(std::sqrt(d.x * d.x + d.y * d.y));
    }
  EXPECT_LE(worst, 1.5f * kRate * 1.01f);
  std::nth_element(lengths.begin(), lengths.begin() + lengths.size() / 2, lengths.end());
  const float median = lengths[lengths.size() / 2];
  EXPECT_GT(median, 0.5f * kRate);
  EXPECT_LE(median, kRate);
}

TEST_P(DisplacementMethods, BadHeightMapsGetTheSameErrors) {
  // Non-finite texels and a scale that displaces by a non-finite distance are errors (one line,
  // naming the texture or material) in both methods; an empty map displaces nothing and a one-texel
  // map moves the whole surface by one distance, in both.
  auto plane_with = [](const Image& img, float scale) {
    Scene scene;
    scene.meshes.push_back(make_parametric_mesh([](float u, float v) { return Vec3f(u, -v, 0.f); }, 2, 2));
    scene.textures.push_back(make_texture(img, TextureRole::Data, "bad.png"));
    Material m = displacing(0, scale, 0.5f);
    m.name = "stone";
    scene.materials.push_back(m);
    return scene;
  };
  const Camera cam = ortho_camera({0.5f, -0.5f, 5}, {0.5f, -0.5f, 0}, {0, 1, 0}, 0.6f);
  DisplacementSettings ds;
  ds.method = GetParam();
  ds.width = ds.height = 64;
  Image nan_map(4, 4, 1);
  for (float& v : nan_map.pixels) v = 0.5f;
  nan_map.at(2, 1, 0) = NAN;
  Scene s1 = plane_with(nan_map, 0.1f);
  EXPECT_EQ(error_of([&] { displace_scene(s1, cam, ds); }),
            "displacement: height texture 'bad.png' has a non-finite texel at (2, 1)");
  Image ones(4, 4, 1);
  for (float& v : ones.pixels) v = 1;
  for (float& v : ones.pixels) v = 1e30f;
  Scene s2 = plane_with(ones, 1e10f);
  EXPECT_EQ(error_of([&] { displace_scene(s2, cam, ds); }),
            "displacement: material 'stone': displacement scale 1e+10 moves the surface by a non-finite distance");
  Scene s3 = plane_with(Image(0, 0, 1), 0.1f);
  EXPECT_EQ(displace_scene(s3, cam, ds).meshes, 0u);
  Image one(1, 1, 1);
  one.at(0, 0, 0) = 0.9f;
  Scene s4 = plane_with(one, 0.5f);
  EXPECT_EQ(displace_scene(s4, cam, ds).meshes, 1u);
  Accel accel(s4);
  const RayHit rh = accel.intersect({{0.3f, -0.6f, 3}, {0, 0, -1}});
  ASSERT_TRUE(rh.hit);
  EXPECT_NEAR(rh.t, 3 - 0.4f * 0.5f, 1e-5f);
}
