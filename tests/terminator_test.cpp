// The shadow-terminator offset (src/relief/shading/terminator_offset.*, Hanika 2021) and its effect
// on a coarse sphere with smooth normals.
#include "relief/shading/terminator_offset.h"

#include <gtest/gtest.h>

#include <bit>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "relief/render/renderer.h"
#include "relief/scene/mesh_shapes.h"
#include "test_support.h"

using namespace relief;

TEST(TerminatorOffset, FlatTrianglesAndVerticesStay) {
  const Vec3f pos[3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  const Vec3f flat[3] = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
  const Vec3f p{0.25f, 0.25f, 0};
  const Vec3f q = terminator_offset_point(p, pos, flat, 0.5f, 0.25f, 0.25f);
  EXPECT_FLOAT_EQ(q.x, p.x);
  EXPECT_FLOAT_EQ(q.y, p.y);
  EXPECT_FLOAT_EQ(q.z, p.z);
  // Normals spread outward (a convex patch): at a vertex nothing moves, inside the point rises.
  const Vec3f spread[3] = {normalize(Vec3f(-1, -1, 2)), normalize(Vec3f(1, -0.3f, 2)), normalize(Vec3f(-0.3f, 1, 2))};
  const Vec3f at_vertex = terminator_offset_point(pos[1], pos, spread, 0, 1, 0);
  EXPECT_NEAR(length(at_vertex - pos[1]), 0.f, 1e-7f);
  const Vec3f lifted = terminator_offset_point(p, pos, spread, 0.5f, 0.25f, 0.25f);
  EXPECT_GT(lifted.z, 0.02f);
  // Normals that lean inward (a concave patch, p above every tangent plane): nothing moves.
  const Vec3f inward[3] = {normalize(Vec3f(1, 1, 2)), normalize(Vec3f(-1, 0.3f, 2)), normalize(Vec3f(0.3f, -1, 2))};
  const Vec3f same = terminator_offset_point(p, pos, inward, 0.5f, 0.25f, 0.25f);
  EXPECT_FLOAT_EQ(same.z, 0.f);
}

// The mesh version reads a triangle's vertices and normals (negated for the back face) and must be
// the three-vertex version on those values, bit for bit, on either side: it applies the back
// face's flip to scalars rather than to the normals (terminator_offset.cpp).
TEST(TerminatorOffset, MeshVersionIsTheVertexVersionOnEitherSide) {
  Mesh m = make_uv_sphere({0.3f, -0.2f, 0.1f}, 1.7f, 7, 5);
  ASSERT_FALSE(m.normals.empty());
  uint32_t state = 12345;
  auto next = [&] {
    state = state * 1664525u + 1013904223u;
    return float(state >> 8) * 0x1p-24f;
  };
  int moved = 0;
  for (uint32_t t = 0; t < uint32_t(m.triangle_count()); ++t)
    for (int k = 0; k < 20; ++k) {
      float b1 = next(), b2 = next();
      if (b1 + b2 > 1) b1 = 1 - b1, b2 = 1 - b2;
      const uint32_t* idx = &m.indices[3 * size_t(t)];
      const Vec3f pos[3] = {m.positions[idx[0]], m.positions[idx[1]], m.positions[idx[2]]};
      const Vec3f p = pos[0] * (1 - b1 - b2) + pos[1] * b1 + pos[2] * b2;
      for (bool front : {true, false}) {
        const float side = front ? 1.f : -1.f;
        const Vec3f nrm[3] = {m.normals[idx[0]] * side, m.normals[idx[1]] * side, m.normals[idx[2]] * side};
        const Vec3f want = terminator_offset_point(p, pos, nrm, 1.f - b1 - b2, b1, b2);
        const Vec3f got = terminator_offset_point(m.positions.data(), m.normals.data(), idx, b1, b2, p, front);
        // Bit for bit (the mesh version computes in SSE lanes; the vertex version is the definition).
        ASSERT_EQ(std::bit_cast<uint32_t>(got.x), std::bit_cast<uint32_t>(want.x)) << t;
        ASSERT_EQ(std::bit_cast<uint32_t>(got.y), std::bit_cast<uint32_t>(want.y)) << t;
        ASSERT_EQ(std::bit_cast<uint32_t>(got.z), std::bit_cast<uint32_t>(want.z)) << t;
        moved += !(got == p);
      }
    }
  EXPECT_GT(moved, 200);  // the front face of a convex mesh lifts its interior points
}

// A 40-triangle sphere with smooth normals under a grazing directional light, against a
// 40 000-triangle sphere. The two surfaces differ under a given pixel, so pixels are compared by
// shading normal: the fine sphere is Lambertian with no visible faceting, its radiance is k <n, l>
// (l toward the light; k fitted over its pixels with <n,l> > 0.3, the fit's relative residual is
// printed and bounded). Measure: the relative L1 error of the coarse render against k <n_s, l> at
// each pixel's interpolated shading normal n_s, Σ|L - k<n_s,l>| / Σ k<n_s,l>, over the terminator
// band <n_s, l> in (0, kBand = 0.2] of pixels wholly on the sphere. Without the offset the coarse facets
// shadow themselves and drop light below their flat plane well before the smooth terminator; with
// it the band follows the smooth shading. Direct light only, a delta light: the only noise is the
// pixel footprint (64 spp), far below the effect.
namespace {

constexpr float kBand = 0.2f;

struct BandError {
  double relative_l1 = 0;
  int pixels = 0;
};

Scene sphere(int nu, int nv) {
  Scene s;
  Mesh m = make_uv_sphere({0, 0, 0}, 1.f, nu, nv);
  m.material = 0;
  s.meshes.push_back(std::move(m));
  s.materials.push_back(test::diffuse_material(Vec3f(0.8f)));
  PunctualLight sun;
  sun.type = PunctualLight::Type::Directional;
  sun.direction = normalize(Vec3f(-1.f, -0.25f, 0.35f));  // from +x, slightly above and behind
  sun.intensity = 3;
  s.lights.push_back(sun);
  return s;
}

Film render_sphere(const Scene& s, bool offset) {
  RenderSettings rs;
  rs.width = rs.height = 128;
  rs.spp = 64;
  rs.seed = 3;
  rs.progress = false;
  rs.path.terminator_offset = offset;
  rs.path.max_depth = 1;
  rs.aovs = {Aov::Normal, Aov::Albedo};
  Camera c;
  c.yfov = 45.f * kPi / 180.f;
  c.camera_to_world = Mat4::look_at({0, 0, 3}, {0, 0, 0}, {0, 1, 0});
  return render(s, c, rs);
}

template <class F>
void for_sphere_pixels(const Film& f, Vec3f to_light, F fn) {
  for (int y = 0; y < f.height; ++y)
    for (int x = 0; x < f.width; ++x) {
      if (f.aovs[1].at(x, y, 0) < 0.79f) continue;  // not wholly on the sphere
      const Vec3f n = normalize(Vec3f(f.aovs[0].at(x, y, 0), f.aovs[0].at(x, y, 1), f.aovs[0].at(x, y, 2)));
      fn(dot(n, to_light), (f.radiance.at(x, y, 0) + f.radiance.at(x, y, 1) + f.radiance.at(x, y, 2)) / 3.f);
    }
}

// k in L = k <n,l>, fitted on the fine render; `residual` gets the relative L1 misfit.
double fit_lambert(const Film& fine, Vec3f to_light, double* residual) {
  double sl = 0, sc = 0;
  for_sphere_pixels(fine, to_light, [&](float c, float l) {
    if (c > 0.3f) sl += l, sc += c;
  });
  const double k = sl / sc;
  double d = 0, s = 0;
  for_sphere_pixels(fine, to_light, [&](float c, float l) {
    if (c > 0.3f) d += std::fabs(l - k * c), s += k * c;
  });
  *residual = d / s;
  return k;
}

BandError band_error(const Film& f, double k, Vec3f to_light) {
  BandError e;
  double diff = 0, sum = 0;
  for_sphere_pixels(f, to_light, [&](float c, float l) {
    if (!(c > 0 && c <= kBand)) return;
    diff += std::fabs(l - k * c);
    sum += k * c;
    ++e.pixels;
  });
  e.relative_l1 = sum > 0 ? diff / sum : 0;
  return e;
}

}  // namespace

TEST(TerminatorOffset, CoarseSphereTerminatorApproachesTheFineOne) {
  const Scene coarse = sphere(8, 3), fine = sphere(320, 63);  // make_uv_sphere collapses one pole row
  ASSERT_EQ(coarse.meshes[0].triangle_count(), 40u);
  ASSERT_NEAR(double(fine.meshes[0].triangle_count()), 40000, 100);  // 39 946: slivers at the other pole dropped too
  const Vec3f to_light = -coarse.lights[0].direction;
  double residual = 0;
  const double k = fit_lambert(render_sphere(fine, true), to_light, &residual);
  const BandError off = band_error(render_sphere(coarse, false), k, to_light);
  const BandError on = band_error(render_sphere(coarse, true), k, to_light);
  const BandError fine_off = band_error(render_sphere(fine, false), k, to_light);
  std::printf("terminator band (%d pixels): relative L1 error to the 40k sphere's k<n,l>: offset off %.3f, on %.3f; "
              "40k sphere %.3f (fit residual %.4f)\n", on.pixels, off.relative_l1, on.relative_l1, fine_off.relative_l1,
              residual);
  ASSERT_LT(residual, 0.02);
  ASSERT_GT(on.pixels, 300);
  EXPECT_LT(on.relative_l1, 0.6 * off.relative_l1);
  EXPECT_LT(fine_off.relative_l1, 0.05);  // the 40k sphere is smooth enough without the offset
}

TEST(TerminatorOffset, SettingIsHashedAndTheFlagIsChecked) {
  Scene s = sphere(8, 3);
  Camera c;
  RenderSettings on, off;
  off.path.terminator_offset = false;
  EXPECT_TRUE(on.path.terminator_offset);  // the default
  EXPECT_NE(render_settings_hash(s, c, on), render_settings_hash(s, c, off));
  test::CommandResult bad = test::run_cli("render --width 8 --height 8 --spp 1 -q --terminator-offset sometimes -o /dev/null");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.output.find("--terminator-offset"), std::string::npos) << bad.output;
  EXPECT_EQ(std::count(bad.output.begin(), bad.output.end(), '\n'), 1) << bad.output;
  test::TempDir dir;
  EXPECT_EQ(test::run_cli("render --width 8 --height 8 --spp 1 -q --terminator-offset off -o " + dir.file("a.png")).exit_code, 0);
}

// A smooth sphere (24 × 12 facets) under a small emissive quad straight above it, direct light only.
// On the upper cap (shading normal within 60° of up) nothing is shadowed with or without the
// offset, so the two renders, made with the same seed and hence the same numbers, differ only by
// rounding in the shadow rays: their cap means must agree to 1 %. The shadow ray from the lifted
// point used to keep the unlifted point's direction and distance and overshot into the emitter,
// which occluded itself: the cap came out 20 times darker with the offset on.
TEST(TerminatorOffset, AreaLightIsNotItsOwnOccluder) {
  Scene s;
  Mesh ball = make_uv_sphere({0, 0, 0}, 1.f, 24, 12);
  ball.material = 0;
  s.meshes.push_back(std::move(ball));
  Mesh lamp = make_quad({0, 2.5f, 0}, {0, -1, 0}, 0.4f);
  lamp.material = 1;
  s.meshes.push_back(std::move(lamp));
  s.materials.push_back(test::diffuse_material(Vec3f(0.8f)));
  s.materials.push_back(test::emitter_material(Vec3f(40)));
  auto cap_mean = [&](bool offset) {
    RenderSettings rs;
    rs.width = rs.height = 48;
    rs.spp = 4;
    rs.seed = 5;
    rs.progress = false;
    rs.path.terminator_offset = offset;
    rs.path.max_depth = 1;
    rs.aovs = {Aov::Normal};
    Camera c;
    c.yfov = 45.f * kPi / 180.f;
    c.camera_to_world = Mat4::look_at({0, 1.5f, 3}, {0, 0, 0}, {0, 1, 0});
    const Film f = render(s, c, rs);
    double sum = 0;
    int n = 0;
    for (int y = 0; y < f.height; ++y)
      for (int x = 0; x < f.width; ++x)
        if (f.aovs[0].at(x, y, 1) > 0.5f) sum += f.radiance.at(x, y, 0), ++n;
    EXPECT_GT(n, 100);
    return sum / std::max(n, 1);
  };
  const double on = cap_mean(true), off = cap_mean(false);
  EXPECT_GT(off, 0.1);
  EXPECT_NEAR(on / off, 1.0, 0.01) << "cap mean radiance, offset on " << on << ", off " << off;
}
