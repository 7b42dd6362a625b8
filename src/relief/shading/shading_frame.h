// ShadingFrame: the one place where tangent space, normal maps and the rules for inconsistent
// shading normals act. It turns interpolated vertex data plus a material into an orthonormal frame
// whose z is the shading normal; BSDFs only ever see directions in that frame.
#pragma once

#include <algorithm>
#include <cmath>

#include "relief/math/frame.h"
#include "relief/math/vec.h"
#include "relief/texture/texture.h"

namespace relief {

// (The per-hit rules are inline: make_shading_point calls them once or twice per hit, and as calls
// their argument packing cost more than their arithmetic; the rare repair paths stay in the .cpp.)

// The tangent frame at a point: tangent, bitangent, normal as the columns of TBN.
struct TangentFrame {
  Vec3f t, b, n;
};

// glTF 2.0 §3.7.2.1 (TANGENT) and the normalTexture description: Gram-Schmidt the interpolated
// tangent against the normal, T' = normalize(T - N (N·T)), then B = sign · cross(N, T').
// `n` must be unit. A tangent parallel to n (or zero) is replaced by an arbitrary perpendicular one.
inline TangentFrame make_tangent_frame(Vec3f n, Vec3f t, float sign) {
  Vec3f t_orth = t - n * dot(n, t);
  const float len = length(t_orth);
  t_orth = (len > 1e-8f && std::isfinite(len)) ? t_orth / len : Frame::from_normal(n).t;
  const float s = sign < 0 ? -1.f : 1.f;
  return {t_orth, cross(n, t_orth) * s, n};
}

// Tangent-space normal from a texel (values in [0,1]): n = 2·texel - 1; two-channel textures get
// z = sqrt(1 - x² - y²); DirectX maps (y_down) negate y; then the glTF normalTexture.scale rule
// n = normalize(n · (scale, scale, 1)) (glTF 2.0 §5.20 material.normalTextureInfo.scale).
inline Vec3f decode_normal_texel(Vec4f texel, int channels, float scale, bool y_down) {
  Vec3f n{2 * texel.x - 1, 2 * texel.y - 1, 2 * texel.z - 1};
  if (channels == 2) n.z = std::sqrt(std::max(0.f, 1.f - n.x * n.x - n.y * n.y));
  if (y_down) n.y = -n.y;
  n.x *= scale;
  n.y *= scale;
  const Vec3f r = normalize(n);
  return is_black(r) ? Vec3f(0, 0, 1) : r;
}

// World normal = normalize(TBN · n_tangent_space).
inline Vec3f apply_tangent_space_normal(const TangentFrame& f, Vec3f n_ts) {
  const Vec3f w = normalize(f.t * n_ts.x + f.b * n_ts.y + f.n * n_ts.z);
  return is_black(w) ? f.n : w;
}

// Rotates a tangent frame by the UV transform of the normal texture (KHR_texture_transform), so
// that T and B follow the texture's own u and up axes. The frame stays orthonormal around n.
namespace shading_frame_detail {
TangentFrame rotate_tangent_frame(const TangentFrame& f, float rotation);
Vec3f repair_facing_away(Vec3f ns, Vec3f ng, Vec3f wo);
Vec3f tilt_to_valid_reflection(Vec3f ns, Vec3f ng, Vec3f wo, float margin);
}  // namespace shading_frame_detail
inline TangentFrame transform_tangent_frame(const TangentFrame& f, const TextureTransform& xf) {
  if (xf.rotation == 0) return f;  // offset and scale do not turn the axes (scale > 0)
  return shading_frame_detail::rotate_tangent_frame(f, xf.rotation);
}

// The repair rule for shading normals that face away from the viewer. Inputs are unit vectors:
// ns the shading normal, ng the geometric normal on the viewer's side (dot(ng, wo) > 0),
// wo the direction toward the viewer (-ray.dir).
//  1. If dot(ns, wo) >= kShadingNormalMargin, ns is kept.
//  2. Otherwise ns is mirrored about the ng axis: ns' = 2 (ns·ng) ng - ns. This keeps its height
//     (ng component) and turns its tilt toward the viewer; it stays in the plane of ns and ng.
//     (GLSL's reflect(ns, ng) = ns - 2 (ns·ng) ng is the negation of this and would push ns
//     further away: it is not what is meant.)
//  3. If ns' still has dot(ns', wo) < margin (grazing views), it is tilted toward ng, along the
//     great circle from ns' to ng, until dot(ns', wo) reaches the margin (bisection; ng itself
//     satisfies it whenever dot(ng, wo) >= margin, otherwise ng is returned).
constexpr float kShadingNormalMargin = 1e-3f;
inline Vec3f repair_shading_normal(Vec3f ns, Vec3f ng, Vec3f wo) {
  if (dot(ns, wo) >= kShadingNormalMargin) return ns;
  return shading_frame_detail::repair_facing_away(ns, ng, wo);
}

// The valid-reflection rule, applied after repair_shading_normal: the mirror reflection of wo about
// ns, r = 2 (ns·wo) ns - wo, must leave on the viewer's side of the geometric surface, at least
// kReflectionMargin above it (dot(r, ng) >= margin). Otherwise a glossy lobe around r lies below the
// surface, where the no-leak rule gives it no light, and strongly tilted normal-map texels render
// as black fringes that the real geometry does not have. ns is tilted toward ng along the great
// circle from ns to ng (so it stays in their plane) just far enough; ng itself always passes since
// dot(reflect(wo, ng), ng) = dot(wo, ng) > 0. (The same idea as Cycles' ensure_valid_reflection.)
constexpr float kReflectionMargin = 0.01f;
inline float reflection_height(Vec3f n, Vec3f ng, Vec3f wo) { return dot(n * (2 * dot(n, wo)) - wo, ng); }
inline Vec3f ensure_valid_reflection(Vec3f ns, Vec3f ng, Vec3f wo) {
  const float margin = std::min(kReflectionMargin, dot(wo, ng));  // ng passes with this margin
  if (reflection_height(ns, ng, wo) >= margin) return ns;
  return shading_frame_detail::tilt_to_valid_reflection(ns, ng, wo, margin);
}

// Frame around a shading normal that keeps the tangent direction as close as possible to `t`
// (so anisotropic-ready and AOV-stable), falling back to an arbitrary basis.
inline Frame shading_frame_from(Vec3f ns, Vec3f t) {
  const Vec3f t_orth = t - ns * dot(ns, t);
  const float len = length(t_orth);
  if (!(len > 1e-6f)) return Frame::from_normal(ns);
  Frame f;
  f.n = ns;
  f.t = t_orth / len;
  f.b = cross(ns, f.t);
  return f;
}

}  // namespace relief
