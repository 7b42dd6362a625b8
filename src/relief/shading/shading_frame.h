// ShadingFrame: the one place where tangent space, normal maps and the rules for inconsistent
// shading normals act. It turns interpolated vertex data plus a material into an orthonormal frame
// whose z is the shading normal; BSDFs only ever see directions in that frame.
#pragma once

#include "relief/math/frame.h"
#include "relief/math/vec.h"
#include "relief/texture/texture.h"

namespace relief {

// The tangent frame at a point: tangent, bitangent, normal as the columns of TBN.
struct TangentFrame {
  Vec3f t, b, n;
};

// glTF 2.0 §3.7.2.1 (TANGENT) and the normalTexture description: Gram-Schmidt the interpolated
// tangent against the normal, T' = normalize(T - N (N·T)), then B = sign · cross(N, T').
// `n` must be unit. A tangent parallel to n (or zero) is replaced by an arbitrary perpendicular one.
TangentFrame make_tangent_frame(Vec3f n, Vec3f t, float sign);

// Tangent-space normal from a texel (values in [0,1]): n = 2·texel - 1; two-channel textures get
// z = sqrt(1 - x² - y²); DirectX maps (y_down) negate y; then the glTF normalTexture.scale rule
// n = normalize(n · (scale, scale, 1)) (glTF 2.0 §5.20 material.normalTextureInfo.scale).
Vec3f decode_normal_texel(Vec4f texel, int channels, float scale, bool y_down);

// World normal = normalize(TBN · n_tangent_space).
Vec3f apply_tangent_space_normal(const TangentFrame& f, Vec3f n_ts);

// Rotates a tangent frame by the UV transform of the normal texture (KHR_texture_transform), so
// that T and B follow the texture's own u and up axes. The frame stays orthonormal around n.
TangentFrame transform_tangent_frame(const TangentFrame& f, const TextureTransform& xf);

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
Vec3f repair_shading_normal(Vec3f ns, Vec3f ng, Vec3f wo);

// The valid-reflection rule, applied after repair_shading_normal: the mirror reflection of wo about
// ns, r = 2 (ns·wo) ns - wo, must leave on the viewer's side of the geometric surface, at least
// kReflectionMargin above it (dot(r, ng) >= margin). Otherwise a glossy lobe around r lies below the
// surface, where the no-leak rule gives it no light, and strongly tilted normal-map texels render
// as black fringes that the real geometry does not have. ns is tilted toward ng along the great
// circle from ns to ng (so it stays in their plane) just far enough; ng itself always passes since
// dot(reflect(wo, ng), ng) = dot(wo, ng) > 0. (The same idea as Cycles' ensure_valid_reflection.)
constexpr float kReflectionMargin = 0.01f;
Vec3f ensure_valid_reflection(Vec3f ns, Vec3f ng, Vec3f wo);

// Frame around a shading normal that keeps the tangent direction as close as possible to `t`
// (so anisotropic-ready and AOV-stable), falling back to an arbitrary basis.
Frame shading_frame_from(Vec3f ns, Vec3f t);

}  // namespace relief
