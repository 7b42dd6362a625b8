// Hanika 2021 shadow-terminator offset; formula derived in the header (no code from elsewhere).
#include "relief/shading/terminator_offset.h"

#include <algorithm>

#include "relief/math/vec3_lanes.h"

namespace relief {

namespace {

// Vertex i's part of p' - p: -n_i b_i min(0, <p - p_i, n_i>), with n_i = side·n (side = ±1). The
// flip is applied to the two scalars instead of the normal: dot(v, -n) and (-n)·t are dot(v, n)
// and n·t with their sign flipped, exactly (float rounding is symmetric), so this is bit for bit
// the value with the flipped normal, without flipping three components per vertex.
inline Vec3f vertex_shift(Vec3f p, Vec3f pos, Vec3f n, float b, float side) {
  const float below = std::min(0.f, side * dot(p - pos, n));  // < 0: p is under vertex i's tangent plane
  return n * ((b * below) * side);
}

}  // namespace

Vec3f terminator_offset_point(Vec3f p, const Vec3f pos[3], const Vec3f nrm[3], float b0, float b1, float b2) {
  Vec3f shift(0.f);
  shift -= vertex_shift(p, pos[0], nrm[0], b0, 1.f);
  shift -= vertex_shift(p, pos[1], nrm[1], b1, 1.f);
  shift -= vertex_shift(p, pos[2], nrm[2], b2, 1.f);
  return p + shift;
}

// The vertex version's arithmetic with the flip `side` (see vertex_shift) and, with SSE2, each
// Vec3f in one register's lanes: the same IEEE operations per component and dot products in vec.h's
// order, so bit for bit the vertex version (tests/terminator_test.cpp) in fewer instructions, for
// the shadow ray of every smooth-mesh path vertex.
Vec3f terminator_offset_point(const Vec3f* pos, const Vec3f* nrm, const uint32_t idx[3], float b1, float b2, Vec3f p,
                              bool front_face) {
  const float side = front_face ? 1.f : -1.f;  // the normals are negated for the back
#if defined(__SSE2__)
  const __m128 pl = lanes::load3(p);
  auto shift_of = [&](uint32_t i, float b) {
    const __m128 n = lanes::load3(nrm[i]);
    const float below = std::min(0.f, side * lanes::dot3(_mm_sub_ps(pl, lanes::load3(pos[i])), n));
    return _mm_mul_ps(n, _mm_set1_ps((b * below) * side));
  };
  __m128 shift = _mm_setzero_ps();
  shift = _mm_sub_ps(shift, shift_of(idx[0], 1.f - b1 - b2));
  shift = _mm_sub_ps(shift, shift_of(idx[1], b1));
  shift = _mm_sub_ps(shift, shift_of(idx[2], b2));
  return lanes::vec3_of(_mm_add_ps(pl, shift));
#else
  Vec3f shift(0.f);
  shift -= vertex_shift(p, pos[idx[0]], nrm[idx[0]], 1.f - b1 - b2, side);
  shift -= vertex_shift(p, pos[idx[1]], nrm[idx[1]], b1, side);
  shift -= vertex_shift(p, pos[idx[2]], nrm[idx[2]], b2, side);
  return p + shift;
#endif
}

}  // namespace relief
