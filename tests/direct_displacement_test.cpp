// --displacement-method direct (displacement/direct_displacement.*, height_minmax_pyramid.*,
// render/accel_displaced.*, render/displaced_surface_hit.*): the pyramid's ranges, rays against a
// brute-force tessellation of the same micro-surface, and hit records against tessellate's.
#include "relief/displacement/direct_displacement.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "relief/displacement/displacement.h"
#include "relief/displacement/height_minmax_pyramid.h"
#include "relief/render/accel.h"
#include "relief/render/surface_hit.h"
#include "relief/scene/mesh_shapes.h"
#include "test_support.h"

using namespace relief;

namespace {

Texture noise_texture(int w, int h, uint32_t seed, Wrap wrap = Wrap::Repeat) {
  std::mt19937 rng(seed);  // fixed seed
  std::uniform_real_distribution<float> d(0, 1);
  Image img(w, h, 1);
  for (float& v : img.pixels) v = d(rng);
  Texture t = make_texture(img, TextureRole::Data, "noise");
  t.wrap_s = t.wrap_t = wrap;
  return t;
}

Material displacing(float scale, float midlevel) {
  Material m = test::diffuse_material({0.8f, 0.8f, 0.8f});
  m.height_texture.texture = 0;
  m.displacement_scale = scale;
  m.height_midlevel = midlevel;
  m.height_mode = HeightMode::Displacement;
  return m;
}

using test::ortho_camera;

float angle_deg(Vec3f a, Vec3f b) {
  return std::acos(std::clamp(dot(normalize(a), normalize(b)), -1.f, 1.f)) * 180.f / kPi;
}

}  // namespace

TEST(HeightMinMaxPyramid, RangesHoldEveryTexelOfTheRectangleUnderEachWrapMode) {
  for (Wrap wrap : {Wrap::Repeat, Wrap::ClampToEdge, Wrap::MirroredRepeat}) {
    const Texture tex = noise_texture(37, 23, 7, wrap);  // sizes that are not powers of two
    const HeightMinMaxPyramid pyr(tex);
    std::mt19937 rng(3);  // fixed seed
    std::uniform_int_distribution<int> start(-80, 80), size(0, 40);
    int exact = 0;
    for (int k = 0; k < 3000; ++k) {
      const int x0 = start(rng), y0 = start(rng), x1 = x0 + size(rng), y1 = y0 + size(rng);
      HeightRange truth;
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x)
          truth.add(tex.texel(HeightMinMaxPyramid::wrap(x, 37, wrap), HeightMinMaxPyramid::wrap(y, 23, wrap)).x);
      const HeightRange r = pyr.range(x0, x1, y0, y1);
      ASSERT_LE(r.lo, truth.lo) << x0 << " " << x1 << " " << y0 << " " << y1;
      ASSERT_GE(r.hi, truth.hi) << x0 << " " << x1 << " " << y0 << " " << y1;
      exact += r.lo == truth.lo && r.hi == truth.hi;
    }
    EXPECT_GT(exact, 100);  // small and aligned rectangles are exact (texels, or whole nodes)
  }
  // The whole image: the texture's own extremes.
  const Texture tex = noise_texture(37, 23, 7);
  HeightRange all;
  for (int y = 0; y < 23; ++y)
    for (int x = 0; x < 37; ++x) all.add(tex.texel(x, y).x);
  const HeightRange r = HeightMinMaxPyramid(tex).range(0, 36, 0, 22);
  EXPECT_EQ(r.lo, all.lo);
  EXPECT_EQ(r.hi, all.hi);
}

TEST(HeightMinMaxPyramid, CostsLessThanAnEightBitTextureOfTheSameSize) {
  for (int size : {1, 5, 64, 1000, 4096}) {
    const uint64_t b = HeightMinMaxPyramid::bytes_for(size, size);
    EXPECT_LE(b, uint64_t(size) * uint64_t(size) * 7 / 10 + 64) << size;  // 0.67 bytes per texel (+ rounding up, the coarsest nodes)
  }
  const Texture tex = noise_texture(100, 60, 1);
  EXPECT_EQ(HeightMinMaxPyramid(tex).bytes(), HeightMinMaxPyramid::bytes_for(100, 60));
}

namespace {

// A displaced shape for the ray tests: `direct` as the render builds it (displace_scene, Accel
// with user geometry), and its micro-surface written out as plain triangles (Accel's triangles).
struct Pair {
  Scene direct, brute;
};

Pair make_pair(Mesh mesh, Texture tex, float scale) {
  Pair p;
  p.direct.meshes.push_back(std::move(mesh));
  p.direct.textures.push_back(std::move(tex));
  p.direct.materials.push_back(displacing(scale, 0.5f));
  DisplacementSettings ds;
  ds.method = DisplacementMethod::Direct;
  displace_scene(p.direct, ortho_camera({0, 0, 5}, {0, 0, 0}, {0, 1, 0}, 2), ds);
  p.brute = p.direct;
  const Material& mat = p.direct.materials[p.direct.meshes[0].material];
  const HeightMinMaxPyramid pyr(p.direct.textures[0]);
  const DirectDisplacedMesh dm(p.direct.meshes[0], mat.direct_displacement, p.direct.textures[0], &pyr);
  p.brute.meshes[0] = micro_surface_mesh(dm);
  p.brute.meshes[0].material = 0;
  return p;
}

// Random rays through a ball: origins on a sphere of radius 3, aimed at points within `radius`.
void compare_rays(const Pair& p, int count, uint32_t seed, float radius) {
  const Accel direct(p.direct), brute(p.brute);
  std::mt19937 rng(seed);  // fixed seed
  std::uniform_real_distribution<float> d(0, 1);
  int hits = 0, excused = 0, compared = 0;
  for (int k = 0; k < count; ++k) {
    const Vec3f from = test::spherical(std::acos(1 - 2 * d(rng)), 2 * kPi * d(rng)) * 3.f;
    const Vec3f to = test::spherical(std::acos(1 - 2 * d(rng)), 2 * kPi * d(rng)) * (radius * std::cbrt(d(rng)));
    const Ray ray{from, normalize(to - from)};
    const RayHit a = direct.intersect(ray), b = brute.intersect(ray);
    // Within 1e-3 of a micro-edge (barycentrics in the micro-triangle) the two may pick either side.
    bool near_edge = false;
    if (b.hit) near_edge = std::min({b.b1, b.b2, 1 - b.b1 - b.b2}) < 1e-3f;
    if (a.hit) {
      MicroTriangle m;
      Vec3f w;
      const Material& mat = p.direct.materials[p.direct.meshes[0].material];
      ASSERT_TRUE(DirectDisplacedMesh::locate(p.direct.meshes[0], a.triangle, mat.direct_displacement, p.direct.textures[0],
                                              a.b1, a.b2, m, w));
      near_edge = near_edge || std::min({w.x, w.y, w.z}) < 1e-3f;
    }
    if (near_edge) {
      ++excused;
      continue;
    }
    ++compared;
    ASSERT_EQ(a.hit, b.hit) << "ray " << k << " t " << a.t << " vs " << b.t;
    if (!a.hit) continue;
    ++hits;
    ASSERT_NEAR(a.t, b.t, 1e-4f * b.t) << "ray " << k;
  }
  EXPECT_GT(hits, count / 4);      // the rays do test the surface
  EXPECT_LT(excused, count / 20);  // and few are excused
}

}  // namespace

TEST(DirectDisplacement, RaysAgreeWithABruteForceTessellationOfTheSameMicroSurface) {
  // 50 k rays at a displaced UV sphere (seam, poles, curved normals, a repeating map) and 50 k at a
  // plane whose UVs go beyond [0, 1] with a mirrored map (several texels per base triangle edge).
  Pair sphere = make_pair(make_uv_sphere({0, 0, 0}, 1, 16, 8), noise_texture(32, 16, 5), 0.2f);
  compare_rays(sphere, 50000, 11, 1.2f);
  Mesh plane = make_parametric_mesh([](float u, float v) { return Vec3f(2 * u - 1, 1 - 2 * v, 0.f); }, 5, 3, {1.7f, 1.3f});
  Pair flat = make_pair(std::move(plane), noise_texture(24, 20, 9, Wrap::MirroredRepeat), 0.3f);
  compare_rays(flat, 50000, 13, 1.0f);
}

TEST(DirectDisplacement, HitsCarryTheNormalsAndTangentsOfTessellate) {
  // A smooth height on a sphere; tessellate at 0.25 px (finer than the texels), direct, and the
  // same rays: the shading normal (the displaced surface's, mode Displacement), the tangent and the
  // uv agree; the geometric normals are those of two different tessellations, so only close.
  auto scene_with = [](DisplacementMethod method) {
    Scene s;
    s.meshes.push_back(make_uv_sphere({0, 0, 0}, 1, 24, 12));
    Image img(64, 32, 1);
    for (int y = 0; y < 32; ++y)
      for (int x = 0; x < 64; ++x)
        img.at(x, y, 0) = 0.5f + 0.5f * std::sin(2 * kPi * 3 * (x + 0.5f) / 64) * std::sin(kPi * 2 * (y + 0.5f) / 32);
    s.textures.push_back(make_texture(img, TextureRole::Data, "waves"));
    s.materials.push_back(displacing(0.08f, 0.5f));
    DisplacementSettings ds;
    ds.method = method;
    ds.width = ds.height = 128;
    ds.rate = 0.25f;
    displace_scene(s, ortho_camera({0, 0, 5}, {0, 0, 0}, {0, 1, 0}, 1.3f), ds);
    return s;
  };
  const Scene tess = scene_with(DisplacementMethod::Tessellate), direct = scene_with(DisplacementMethod::Direct);
  const Accel at(tess), ad(direct);
  float worst_n = 0, worst_t = 0, worst_uv = 0;
  int compared = 0, near_base_edge = 0;
  for (int y = 0; y < 60; ++y)
    for (int x = 0; x < 60; ++x) {
      const Ray ray{{-1.3f + 2.6f * (x + 0.5f) / 60, -1.3f + 2.6f * (y + 0.5f) / 60, 5}, {0, 0, -1}};
      const RayHit a = at.intersect(ray), b = ad.intersect(ray);
      if (!a.hit || !b.hit || std::abs(a.t - b.t) > 1e-3f) continue;  // silhouettes: the surfaces differ by a hair
      const SurfaceHit ha = make_surface_hit(tess, ray, a), hb = make_surface_hit(direct, ray, b);
      if (dot(ha.n, -ray.dir) < 0.2f) continue;  // grazing: a hair of difference in t is a large one in uv
      // Within about two micro-edges (0.03 of a base triangle here) of a base edge, tessellate
      // interpolates toward its edge points' normals, which carry the owning neighbour's UV lengths
      // (displacement.h: per-triangle data at shared vertices are the owner's); direct uses each
      // triangle's own up to the edge. The band narrows with the rate; outside it they agree.
      if (std::min({b.b1, b.b2, 1 - b.b1 - b.b2}) < 0.03f) {
        ++near_base_edge;
        continue;
      }      ++compared;
      worst_n = std::max(worst_n, angle_deg(ha.n, hb.n));
      worst_t = std::max(worst_t, angle_deg(ha.tangent.xyz(), hb.tangent.xyz()));
      worst_uv = std::max(worst_uv, std::abs(ha.uv[0].x - hb.uv[0].x) + std::abs(ha.uv[0].y - hb.uv[0].y));
      EXPECT_EQ(ha.tangent.w, hb.tangent.w);
      EXPECT_EQ(ha.front_face, hb.front_face);
      EXPECT_LT(angle_deg(ha.ng, hb.ng), 20.f);
    }
  EXPECT_GT(compared, 1000);
  EXPECT_LT(near_base_edge, compared);
  EXPECT_LT(worst_n, 0.5f);
  EXPECT_LT(worst_t, 0.5f);
  EXPECT_LT(worst_uv, 1e-3f);
}

namespace {

// A unit UV sphere displaced directly by noise of w × h texels (scale 0.3).
DisplacementStats direct_sphere(Scene& s, int w, int h, uint32_t seed) {
  s.meshes.push_back(make_uv_sphere({0, 0, 0}, 1, 16, 8));
  s.textures.push_back(noise_texture(w, h, seed));
  s.materials.push_back(displacing(0.3f, 0.5f));
  DisplacementSettings ds;
  ds.method = DisplacementMethod::Direct;
  return displace_scene(s, ortho_camera({0, 0, 5}, {0, 0, 0}, {0, 1, 0}, 2), ds);
}

}  // namespace

TEST(DirectDisplacement, ClosedAtPolesAndTheUvSeam) {
  // A closed displaced sphere: every ray aimed at its centre hits, from every direction (poles and
  // the u = 0 / 1 seam included); and its occlusion query agrees with the closest-hit query.
  Scene s;
  direct_sphere(s, 32, 16, 21);
  const Accel accel(s);
  std::mt19937 rng(17);  // fixed seed
  std::uniform_real_distribution<float> d(0, 1);
  int misses = 0;
  for (int k = 0; k < 20000; ++k) {
    // Half the rays near the poles and the seam (phi near 0).
    const float pole = 0.05f * d(rng);
    const float theta = k % 2 ? std::acos(1 - 2 * d(rng)) : d(rng) < 0.5f ? pole : kPi - pole;
    const float phi = k % 4 == 1 ? 0.02f * (d(rng) - 0.5f) : 2 * kPi * d(rng);
    const Vec3f from = test::spherical(theta, phi) * 3.f;
    const Ray ray{from, normalize(-from), 3.f};
    const bool hit = accel.intersect(ray).hit;
    misses += !hit;
    ASSERT_EQ(accel.occluded(ray), hit);
  }
  EXPECT_EQ(misses, 0);
}

TEST(DirectDisplacement, RenderLogGivesTheMemory) {
  Scene s;
  const DisplacementStats stats = direct_sphere(s, 512, 256, 2);
  EXPECT_EQ(stats.direct_bytes, HeightMinMaxPyramid::bytes_for(512, 256) + direct_triangle_bytes(s.meshes[0]));
  EXPECT_LE(HeightMinMaxPyramid::bytes_for(512, 256), s.textures[0].bytes());
  EXPECT_CONTAINS(stats.summary(), "displaced directly");
  EXPECT_CONTAINS(stats.summary(), "MiB (min-max pyramids + base triangles)");
}
