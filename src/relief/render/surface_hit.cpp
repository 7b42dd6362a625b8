#include "relief/render/surface_hit.h"

namespace relief {

namespace {

const std::vector<Vec2f>& uv_array(const Mesh& m, int set) { return set == 1 ? m.uv1 : m.uv0; }

}  // namespace

SurfaceHit make_surface_hit(const Scene& scene, const Ray& ray, const RayHit& hit) {
  SurfaceHit s;
  const Mesh& m = scene.meshes[hit.mesh];
  s.mesh = &m;
  s.triangle = hit.triangle;
  s.t = hit.t;
  const uint32_t i0 = m.indices[3 * hit.triangle], i1 = m.indices[3 * hit.triangle + 1],
                 i2 = m.indices[3 * hit.triangle + 2];
  const float b1 = hit.b1, b2 = hit.b2, b0 = 1 - b1 - b2;
  const Vec3f p0 = m.positions[i0], p1 = m.positions[i1], p2 = m.positions[i2];
  s.p = p0 * b0 + p1 * b1 + p2 * b2;
  s.p_error = hit_point_error(p0, p1, p2, b0, b1, b2);
  s.ng = m.geometric_normal(hit.triangle);
  s.front_face = dot(s.ng, ray.dir) < 0;
  if (!m.normals.empty()) {
    Vec3f n = normalize(m.normals[i0] * b0 + m.normals[i1] * b1 + m.normals[i2] * b2);
    s.n = is_black(n) ? s.ng : n;
  } else {
    s.n = s.ng;
  }
  if (!m.tangents.empty()) {
    const Vec4f t0 = m.tangents[i0], t1 = m.tangents[i1], t2 = m.tangents[i2];
    Vec3f t = t0.xyz() * b0 + t1.xyz() * b1 + t2.xyz() * b2;
    // The sign is constant over a triangle in well-formed data; take the majority if not.
    float sign = (t0.w + t1.w + t2.w) < 0 ? -1.f : 1.f;
    s.tangent = {t, sign};
  } else {
    s.tangent = {0, 0, 0, 1};
  }
  for (int set = 0; set < 2; ++set) {
    const auto& uv = uv_array(m, set);
    if (!uv.empty()) s.uv[set] = uv[i0] * b0 + uv[i1] * b1 + uv[i2] * b2;
  }
  return s;
}

Vec4f uv_derivative_tangent(const Mesh& m, uint32_t triangle, int uv_set, Vec3f n) {
  const auto& uv = uv_array(m, uv_set);
  if (uv.empty()) return {0, 0, 0, 1};
  const uint32_t i0 = m.indices[3 * triangle], i1 = m.indices[3 * triangle + 1], i2 = m.indices[3 * triangle + 2];
  const Vec3f dp1 = m.positions[i1] - m.positions[i0], dp2 = m.positions[i2] - m.positions[i0];
  // v_up = 1 - v, so its differences are the negated v differences.
  const float du1 = uv[i1].x - uv[i0].x, du2 = uv[i2].x - uv[i0].x;
  const float dv1 = -(uv[i1].y - uv[i0].y), dv2 = -(uv[i2].y - uv[i0].y);
  const float det = du1 * dv2 - du2 * dv1;
  if (!(std::fabs(det) > 1e-20f)) return {0, 0, 0, 1};
  // Solve [dp1 dp2] = [T B] [du1 du2; dv1 dv2] for T and B.
  const float inv = 1.f / det;
  const Vec3f t = (dp1 * dv2 - dp2 * dv1) * inv;
  const Vec3f b = (dp2 * du1 - dp1 * du2) * inv;
  const float sign = dot(cross(n, t), b) < 0 ? -1.f : 1.f;
  return {normalize(t), sign};
}

}  // namespace relief
