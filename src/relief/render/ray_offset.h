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
inline Vec3f offset_ray_origin(Vec3f p, Vec3f p_error, Vec3f n) {
  constexpr float kOrigin = 1.f / 32.f;        // below this |coordinate|, use the absolute step
  constexpr float kFloatScale = 1.f / 65536.f; // absolute step near the origin
  constexpr float kIntScale = 256.f;           // ULP step per unit of normal component
  const Vec3f q = p + n * max_component(p_error);
  Vec3f out;
  for (int i = 0; i < 3; ++i) {
    // Round the ULP step away from zero so that small normal components still move the point:
    // ceil of a ∈ [0, 256] (|n[i]| ≤ 1) as truncation plus one where it cut something off, the
    // same integer as static_cast<int32_t>(std::ceil(a)) without the general rounding sequence
    // that std::ceil becomes on baseline x86-64.
    const float a = kIntScale * std::fabs(n[i]);
    int32_t of = static_cast<int32_t>(a);
    of += float(of) < a;
    if (n[i] < 0) of = -of;
    int32_t bits = std::bit_cast<int32_t>(q[i]);
    float moved = std::bit_cast<float>(bits + (q[i] < 0 ? -of : of));
    out[i] = std::fabs(q[i]) < kOrigin ? q[i] + kFloatScale * n[i] : moved;
  }
  return out;
}

}  // namespace relief
