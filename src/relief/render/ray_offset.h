// Ray origin offsets that never let a ray re-hit the triangle it leaves, at any scale.
//
// Two parts, both along the geometric normal toward the side the ray leaves to:
//  1. An error-bound step: the hit point is interpolated from the triangle's vertices, so each of
//     its components is off by at most γ·Σ|b_i p_i| (pbrt-v4 §6.8.5, "Bounding intersection point
//     error"); Embree's own ray-triangle test rounds on the same scale (it subtracts the ray origin
//     from vertices of that magnitude, and its edge cross products mix all three components, so
//     a large y can spoil a plane whose normal is nearly horizontal). Moving by the largest
//     component of the bound clears both; it scales with the vertex coordinates, not with |p|,
//     which matters for big triangles hit near the origin.
//  2. Wächter & Binder 2019, "A Fast and Robust Method for Avoiding Self-Intersection" (Ray Tracing
//     Gems ch. 6): a fixed number of float ULPs per coordinate (so the step grows with |p|), with a
//     small absolute step near the origin where ULPs become tiny.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "relief/math/vec.h"

namespace relief {

// γ in the error bound: 32 units of 2^-24. pbrt needs γ(7) ≈ 7·2^-24 for its own intersector; the
// rest is margin for Embree's rounding, which we do not control (measured in ray_offset_test).
constexpr float kHitPointErrorGamma = 32.f * 0x1p-24f;

// Per-component error bound of p = b0 p0 + b1 p1 + b2 p2.
inline Vec3f hit_point_error(Vec3f p0, Vec3f p1, Vec3f p2, float b0, float b1, float b2) {
  return (vabs(p0) * std::fabs(b0) + vabs(p1) * std::fabs(b1) + vabs(p2) * std::fabs(b2)) * kHitPointErrorGamma;
}

// `n` is the unit geometric normal on the side the new ray leaves toward; `p_error` the bound above.
//
// Per component i, with q = p + n·max(p_error):
//   of = ceil(256 |n_i|) ULPs, negated where n_i < 0, negated again where q_i < 0 (integer steps
//        move a float's magnitude; this moves it along n_i);
//   out_i = |q_i| < 1/32 ? q_i + n_i / 65536 : the float whose bits are bits(q_i) + of.
// The ceiling is truncation plus one where it cut something off (a ∈ [0, 256]), the same integer as
// std::ceil without the general rounding sequence it becomes on baseline x86-64. With SSE2 the three
// components go through that in one register's lanes: the same IEEE operations per lane (mul, add,
// truncating conversion, compare), so the same bits as the scalar loop, in about a third of its
// instructions (it runs twice per path vertex). tests/ray_offset_test.cpp checks it against the
// definition above bit for bit.
inline Vec3f offset_ray_origin(Vec3f p, Vec3f p_error, Vec3f n) {
  constexpr float kOrigin = 1.f / 32.f;        // below this |coordinate|, use the absolute step
  constexpr float kFloatScale = 1.f / 65536.f; // absolute step near the origin
  constexpr float kIntScale = 256.f;           // ULP step per unit of normal component
  const float lift = max_component(p_error);
#if defined(__SSE2__)
  const __m128 nv = _mm_setr_ps(n.x, n.y, n.z, 0.f);
  const __m128 q = _mm_add_ps(_mm_setr_ps(p.x, p.y, p.z, 0.f), _mm_mul_ps(nv, _mm_set1_ps(lift)));
  const __m128 sign = _mm_set1_ps(-0.f), zero = _mm_setzero_ps();
  const __m128 a = _mm_mul_ps(_mm_set1_ps(kIntScale), _mm_andnot_ps(sign, nv));
  __m128i of = _mm_cvttps_epi32(a);
  of = _mm_sub_epi32(of, _mm_castps_si128(_mm_cmplt_ps(_mm_cvtepi32_ps(of), a)));  // + 1 where truncated
  // −of where exactly one of n_i < 0, q_i < 0: (of XOR −1) − (−1) = −of.
  const __m128i flip = _mm_castps_si128(_mm_xor_ps(_mm_cmplt_ps(nv, zero), _mm_cmplt_ps(q, zero)));
  of = _mm_sub_epi32(_mm_xor_si128(of, flip), flip);
  const __m128 moved = _mm_castsi128_ps(_mm_add_epi32(_mm_castps_si128(q), of));
  const __m128 near = _mm_add_ps(q, _mm_mul_ps(_mm_set1_ps(kFloatScale), nv));
  const __m128 use_near = _mm_cmplt_ps(_mm_andnot_ps(sign, q), _mm_set1_ps(kOrigin));
  alignas(16) float out[4];
  _mm_store_ps(out, _mm_or_ps(_mm_and_ps(use_near, near), _mm_andnot_ps(use_near, moved)));
  return {out[0], out[1], out[2]};
#else
  const Vec3f q = p + n * lift;
  Vec3f out;
  for (int i = 0; i < 3; ++i) {
    const float a = kIntScale * std::fabs(n[i]);
    int32_t of = static_cast<int32_t>(a);
    of += float(of) < a;
    if (n[i] < 0) of = -of;
    // Unsigned, so that q = -0 (whose moved point is not used) does not overflow a signed sum.
    const uint32_t bits = std::bit_cast<uint32_t>(q[i]);
    float moved = std::bit_cast<float>(bits + uint32_t(q[i] < 0 ? -of : of));
    out[i] = std::fabs(q[i]) < kOrigin ? q[i] + kFloatScale * n[i] : moved;
  }
  return out;
#endif
}

}  // namespace relief
