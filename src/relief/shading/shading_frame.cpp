#include "relief/shading/shading_frame.h"

#include <cmath>

namespace relief {

namespace {

Vec3f any_perpendicular(Vec3f n) { return Frame::from_normal(n).t; }

}  // namespace

TangentFrame make_tangent_frame(Vec3f n, Vec3f t, float sign) {
  // Gram-Schmidt: remove the normal component of the interpolated tangent.
  Vec3f t_orth = t - n * dot(n, t);
  float len = length(t_orth);
  t_orth = (len > 1e-8f && std::isfinite(len)) ? t_orth / len : any_perpendicular(n);
  float s = sign < 0 ? -1.f : 1.f;
  return {t_orth, cross(n, t_orth) * s, n};
}

Vec3f decode_normal_texel(Vec4f texel, int channels, float scale, bool y_down) {
  Vec3f n{2 * texel.x - 1, 2 * texel.y - 1, 2 * texel.z - 1};
  if (channels == 2) n.z = std::sqrt(std::max(0.f, 1.f - n.x * n.x - n.y * n.y));
  if (y_down) n.y = -n.y;
  n.x *= scale;
  n.y *= scale;
  Vec3f r = normalize(n);
  return is_black(r) ? Vec3f(0, 0, 1) : r;
}

Vec3f apply_tangent_space_normal(const TangentFrame& f, Vec3f n_ts) {
  Vec3f w = normalize(f.t * n_ts.x + f.b * n_ts.y + f.n * n_ts.z);
  return is_black(w) ? f.n : w;
}

TangentFrame transform_tangent_frame(const TangentFrame& f, const TextureTransform& xf) {
  if (xf.rotation == 0) return f;  // offset and scale do not turn the axes (scale > 0)
  // The texture's u axis, in the mesh's UV space, is the direction d with R d = (1, 0): d = R^-1 (1, 0).
  // UV space has v pointing down the image while B points up it, so a UV direction (du, dv)
  // is du·T - dv·B in world space.
  float c = std::cos(xf.rotation), s = std::sin(xf.rotation);
  Vec2f u_axis{c, -s};   // R^-1 (1, 0) with R = [c -s; s c]
  Vec3f t = normalize(f.t * u_axis.x - f.b * u_axis.y);
  // B keeps its handedness relative to T: rotate it the same way.
  Vec2f up_axis{-s, -c};  // R^-1 (0, -1): the texture's "up" in mesh UV space
  Vec3f b = normalize(f.t * up_axis.x - f.b * up_axis.y);
  return {t, b, f.n};
}

Vec3f repair_shading_normal(Vec3f ns, Vec3f ng, Vec3f wo) {
  if (dot(ns, wo) >= kShadingNormalMargin) return ns;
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

Vec3f ensure_valid_reflection(Vec3f ns, Vec3f ng, Vec3f wo) {
  auto reflection_height = [&](Vec3f n) { return dot(n * (2 * dot(n, wo)) - wo, ng); };
  const float margin = std::min(kReflectionMargin, dot(wo, ng));  // ng passes with this margin
  if (reflection_height(ns) >= margin) return ns;
  float lo = 0, hi = 1;
  for (int i = 0; i < 24; ++i) {
    float mid = 0.5f * (lo + hi);
    if (reflection_height(normalize(lerp(ns, ng, mid))) >= margin) hi = mid;
    else lo = mid;
  }
  return normalize(lerp(ns, ng, hi));
}

Frame shading_frame_from(Vec3f ns, Vec3f t) {
  Vec3f t_orth = t - ns * dot(ns, t);
  float len = length(t_orth);
  if (!(len > 1e-6f)) return Frame::from_normal(ns);
  Frame f;
  f.n = ns;
  f.t = t_orth / len;
  f.b = cross(ns, f.t);
  return f;
}

}  // namespace relief
