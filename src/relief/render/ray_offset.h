// Ray origin offsets that scale with the magnitude of the hit position: Wächter & Binder 2019,
// "A Fast and Robust Method for Avoiding Self-Intersection", Ray Tracing Gems ch. 6. The origin is
// moved along the geometric normal by a fixed number of float ULPs (so the step grows with |p|),
// with a small absolute step near the origin where ULPs become tiny.
#pragma once

#include <bit>
#include <cstdint>
#include <cmath>

#include "relief/math/vec.h"

namespace relief {

// `n` is the unit geometric normal on the side the new ray leaves toward.
inline Vec3f offset_ray_origin(Vec3f p, Vec3f n) {
  constexpr float kOrigin = 1.f / 32.f;        // below this |coordinate|, use the absolute step
  constexpr float kFloatScale = 1.f / 65536.f; // absolute step near the origin
  constexpr float kIntScale = 256.f;           // ULP step per unit of normal component
  Vec3f out;
  for (int i = 0; i < 3; ++i) {
    int32_t of = static_cast<int32_t>(kIntScale * n[i]);
    int32_t bits = std::bit_cast<int32_t>(p[i]);
    float moved = std::bit_cast<float>(bits + (p[i] < 0 ? -of : of));
    out[i] = std::fabs(p[i]) < kOrigin ? p[i] + kFloatScale * n[i] : moved;
  }
  return out;
}

}  // namespace relief
