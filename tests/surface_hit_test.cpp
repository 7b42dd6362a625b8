// make_surface_hit interpolates in SSE lanes (math/vec3_lanes.h); every field must be the scalar
// vec.h formula's value bit for bit (the lanes do the same operations, and dot products sum in the
// same order), so that images do not depend on which form ran. The expected values are written
// here with vec.h's operators, on random triangles with random normals, tangents (signs of both
// kinds), two UV sets and random barycentrics, including points on the edges and corners.
#include <gtest/gtest.h>

#include <random>

#include "relief/render/ray_offset.h"
#include "relief/render/surface_hit.h"

namespace relief {
namespace {

bool same(Vec3f a, Vec3f b) { return a.x == b.x && a.y == b.y && a.z == b.z; }

TEST(SurfaceHit, FieldsEqualTheScalarFormulasBitForBit) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<float> coord(-50.f, 50.f), unit(-1.f, 1.f), bary(0.f, 1.f);
  auto vec3 = [&](auto& d) { return Vec3f(d(rng), d(rng), d(rng)); };
  Scene scene;
  Mesh m;
  constexpr int kTriangles = 200;
  for (int v = 0; v < 3 * kTriangles; ++v) {
    m.positions.push_back(vec3(coord));
    m.normals.push_back(normalize(vec3(unit)));
    m.tangents.push_back({normalize(vec3(unit)), rng() % 3 == 0 ? -1.f : 1.f});
    m.uv0.push_back({unit(rng) * 4, unit(rng) * 4});
    m.uv1.push_back({bary(rng), bary(rng)});
    m.indices.push_back(uint32_t(v));
  }
  scene.meshes.push_back(m);
  Mesh flat = m;  // no normals, no tangents, no second UV set: the fallbacks
  flat.normals.clear();
  flat.tangents.clear();
  flat.uv1.clear();
  scene.meshes.push_back(flat);

  int mismatches = 0, checked = 0;
  for (uint32_t mesh = 0; mesh < 2; ++mesh) {
    const Mesh& mm = scene.meshes[mesh];
    for (uint32_t tri = 0; tri < kTriangles; ++tri) {
      for (int k = 0; k < 4; ++k) {
        float b1 = bary(rng), b2 = bary(rng);
        if (b1 + b2 > 1) b1 = 1 - b1, b2 = 1 - b2;
        if (k == 1) b2 = 0;           // on the edge p0-p1
        if (k == 2) b1 = 1, b2 = 0;   // at corner p1
        RayHit h;
        h.hit = true;
        h.t = 3.5f;
        h.mesh = mesh;
        h.triangle = tri;
        h.b1 = b1;
        h.b2 = b2;
        Ray ray;
        ray.origin = {0, 0, 0};
        ray.dir = normalize(vec3(unit));
        const SurfaceHit s = make_surface_hit(scene, ray, h);

        const uint32_t i0 = mm.indices[3 * tri], i1 = mm.indices[3 * tri + 1], i2 = mm.indices[3 * tri + 2];
        const float b0 = 1 - b1 - b2;
        const Vec3f p0 = mm.positions[i0], p1 = mm.positions[i1], p2 = mm.positions[i2];
        const Vec3f ng = normalize(cross(p1 - p0, p2 - p0));
        bool ok = s.mesh == &mm && s.triangle == tri && s.t == h.t;
        ok = ok && same(s.p, p0 * b0 + p1 * b1 + p2 * b2);
        ok = ok && same(s.p_error, hit_point_error(p0, p1, p2, b0, b1, b2));
        ok = ok && same(s.ng, ng) && s.front_face == (dot(ng, ray.dir) < 0);
        if (mesh == 0) {
          const Vec3f n = normalize(mm.normals[i0] * b0 + mm.normals[i1] * b1 + mm.normals[i2] * b2);
          ok = ok && same(s.n, is_black(n) ? ng : n);
          const Vec4f t0 = mm.tangents[i0], t1 = mm.tangents[i1], t2 = mm.tangents[i2];
          ok = ok && same(s.tangent.xyz(), t0.xyz() * b0 + t1.xyz() * b1 + t2.xyz() * b2) &&
               s.tangent.w == ((t0.w + t1.w + t2.w) < 0 ? -1.f : 1.f);
          const Vec2f uv1 = mm.uv1[i0] * b0 + mm.uv1[i1] * b1 + mm.uv1[i2] * b2;
          ok = ok && s.uv[1].x == uv1.x && s.uv[1].y == uv1.y;
        } else {
          ok = ok && same(s.n, ng) && same(s.tangent.xyz(), Vec3f(0.f)) && s.tangent.w == 1 && s.uv[1].x == 0 &&
               s.uv[1].y == 0;
        }
        const Vec2f uv0 = mm.uv0[i0] * b0 + mm.uv0[i1] * b1 + mm.uv0[i2] * b2;
        ok = ok && s.uv[0].x == uv0.x && s.uv[0].y == uv0.y;
        mismatches += !ok;
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, 2 * kTriangles * 4);
  EXPECT_EQ(mismatches, 0);
}

}  // namespace
}  // namespace relief
