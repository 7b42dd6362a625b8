#include "relief/mesh/uv_derivative_tangent.h"

#include <cmath>

namespace relief {

Vec4f uv_derivative_tangent(const Mesh& m, uint32_t triangle, int uv_set, Vec3f n) {
  const auto& uv = uv_set == 1 ? m.uv1 : m.uv0;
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
