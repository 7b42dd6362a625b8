#include "relief/shading/shading_frame.h"

#include <cmath>

namespace relief::shading_frame_detail {

TangentFrame rotate_tangent_frame(const TangentFrame& f, float rotation) {
  // The texture's u axis, in the mesh's UV space, is the direction d with R d = (1, 0): d = R^-1 (1, 0).
  // UV space has v pointing down the image while B points up it, so a UV direction (du, dv)
  // is du·T - dv·B in world space.
  float c = std::cos(rotation), s = std::sin(rotation);
  Vec2f u_axis{c, -s};   // R^-1 (1, 0) with R = [c -s; s c]
  Vec3f t = normalize(f.t * u_axis.x - f.b * u_axis.y);
  // B keeps its handedness relative to T: rotate it the same way.
  Vec2f up_axis{-s, -c};  // R^-1 (0, -1): the texture's "up" in mesh UV space
  Vec3f b = normalize(f.t * up_axis.x - f.b * up_axis.y);
  return {t, b, f.n};
}

// repair_shading_normal for dot(ns, wo) < kShadingNormalMargin.
Vec3f repair_facing_away(Vec3f ns, Vec3f ng, Vec3f wo) {
  // Mirror about the ng axis: keep the ng component, negate the tangential part.
  Vec3f mirrored = normalize(ng * (2 * dot(ns, ng)) - ns);
  if (dot(ns, ng) <= 0) mirrored = ng;  // ns was below the surface: the only sane height is ng's
  if (dot(mirrored, wo) >= kShadingNormalMargin) return mirrored;
  if (dot(ng, wo) < kShadingNormalMargin) return ng;
  // Tilt toward ng along the great circle: find the smallest s in [0,1] with
  // dot(normalize(lerp(mirrored, ng, s)), wo) >= margin.
  float lo = 0, hi = 1;
  for (int i = 0; i < 32; ++i) {
    float mid = 0.5f * (lo + hi);
    if (dot(normalize(lerp(mirrored, ng, mid)), wo) >= kShadingNormalMargin) hi = mid;
    else lo = mid;
  }
  return normalize(lerp(mirrored, ng, hi));
}

// ensure_valid_reflection for a reflection below `margin`.
Vec3f tilt_to_valid_reflection(Vec3f ns, Vec3f ng, Vec3f wo, float margin) {
  float lo = 0, hi = 1;
  for (int i = 0; i < 24; ++i) {
    float mid = 0.5f * (lo + hi);
    if (reflection_height(normalize(lerp(ns, ng, mid)), ng, wo) >= margin) hi = mid;
    else lo = mid;
  }
  return normalize(lerp(ns, ng, hi));
}

}  // namespace relief::shading_frame_detail
