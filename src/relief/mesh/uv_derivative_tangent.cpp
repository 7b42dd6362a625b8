#include "relief/mesh/uv_derivative_tangent.h"

#include <cmath>

namespace relief {

Vec4f uv_derivative_tangent(const Mesh& m, uint32_t triangle, int uv_set, Vec3f n) {
  const auto& uvs = uv_set == 1 ? m.uv1 : m.uv0;
  if (uvs.empty()) return {0, 0, 0, 1};
  const uint32_t i0 = m.indices[3 * triangle], i1 = m.indices[3 * triangle + 1], i2 = m.indices[3 * triangle + 2];
  const Vec3f p[3] = {m.positions[i0], m.positions[i1], m.positions[i2]};
  const Vec2f uv[3] = {uvs[i0], uvs[i1], uvs[i2]};
  return uv_derivative_tangent(p, uv, n);
}

Vec4f uv_derivative_tangent(const Vec3f p[3], const Vec2f uv[3], Vec3f n) {
  const Vec3f dp1 = p[1] - p[0], dp2 = p[2] - p[0];
  // v_up = 1 - v, so its differences are the negated v differences.
  const float du1 = uv[1].x - uv[0].x, du2 = uv[2].x - uv[0].x;
  const float dv1 = -(uv[1].y - uv[0].y), dv2 = -(uv[2].y - uv[0].y);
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
