// Hanika 2021 shadow-terminator offset; formula derived in the header (no code from elsewhere).
#include "relief/shading/terminator_offset.h"

#include <algorithm>

namespace relief {

Vec3f terminator_offset_point(Vec3f p, const Vec3f pos[3], const Vec3f nrm[3], float b0, float b1, float b2) {
  const float b[3] = {b0, b1, b2};
  Vec3f shift(0.f);
  for (int i = 0; i < 3; ++i) {
    const float below = std::min(0.f, dot(p - pos[i], nrm[i]));  // < 0: p is under vertex i's tangent plane
    shift -= nrm[i] * (b[i] * below);
  }
  return p + shift;
}

Vec3f terminator_offset_point(const Mesh& m, uint32_t triangle, float b1, float b2, Vec3f p, bool front_face) {
  if (m.normals.empty()) return p;
  const uint32_t* idx = &m.indices[3 * size_t(triangle)];
  const float side = front_face ? 1.f : -1.f;
  const Vec3f pos[3] = {m.positions[idx[0]], m.positions[idx[1]], m.positions[idx[2]]};
  const Vec3f nrm[3] = {m.normals[idx[0]] * side, m.normals[idx[1]] * side, m.normals[idx[2]] * side};
  return terminator_offset_point(p, pos, nrm, 1.f - b1 - b2, b1, b2);
}

}  // namespace relief
