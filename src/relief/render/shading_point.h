// ShadingPoint: a SurfaceHit plus its material, evaluated — BSDF parameters, emission and the
// shading frame (normal map applied, side chosen, repair rule applied). This is the seam
// SurfaceHit → ShadingFrame → BSDF of docs/architecture.md.
#pragma once

#include <algorithm>
#include <cmath>

#include "relief/math/frame.h"
#include "relief/render/surface_hit.h"
#include "relief/shading/bsdf.h"
#include "relief/shading/shading_frame.h"
#include "relief/shading/surface_bsdf.h"
#include "relief/texture/ray_footprint.h"

namespace relief {

struct ShadingOptions {
  bool normal_maps = true;    // --normal-maps off ignores every normalTexture
  bool normal_map_aa = true;  // --normal-map-aa: widen GGX roughness by the filtered normal's shortening (Toksvig)
  bool mipmaps = true;        // trilinear lookups from the ray footprint (off: level 0, bilinear)
  ShadingNormalMode shading_normals = kDefaultShadingNormalMode;  // --shading-normals
};

struct ShadingPoint {
  Vec3f p;
  Vec3f p_error;     // bound on the error of p, for ray offsets
  Vec3f ng;          // geometric normal turned to the side the ray came from
  Frame frame;       // z = shading normal (after normal map and repair), on the ng side; in microfacet
                     // mode the unperturbed normal, the perturbed one being in `normals.micro`
  Vec3f emission;    // radiance emitted toward the viewer (0 from the back of single-sided emitters)
  BsdfParams bsdf;
  ShadingNormalModel normals;  // how the shading normal acts on bsdf (surface_bsdf.h)
  // For AOVs: the shading normal before the viewer-facing repair, the tangent frame used.
  Vec3f normal_aov, tangent_aov, bitangent_aov;
  Vec2f uv0;
};

// What make_shading_point did at one hit, step by step, for `relief view`'s pixel inspector
// (tools/view/pixel_inspector.h): filled only when a trace is passed, so the renderer's own calls
// pay one null test and compute exactly what they computed before.
struct ShadingTrace {
  TangentFrame tbn;            // the tangent frame on the front side: T (Gram-Schmidt), B = sign·cross(N, T), N
  float sign = 1;              // the tangent's w
  bool tangent_from_uv = false;  // the hit had no vertex tangent: the UV-derivative tangent of the triangle
  int uv_set = 0;              // the UV set of the frame (the normal map's, else the height map's, else 0)
  UvFootprint footprint;       // the ray footprint in that UV set (invalid without one)
  bool normal_map = false;     // a normal map was applied
  Vec4f normal_texel;          // its filtered lookup, as the decode saw it
  Vec3f normal_decoded;        // decode_normal_texel of it: tangent space, convention and scale applied
  bool normal_y_down = false;  // the convention it was decoded with (DirectX)
  float normal_scale = 1;
  // The shading normal, on the viewer's side: after the repair rules for flip, chiang and estevez
  // (the frame's z); for microfacet the perturbed normal (the rules act on the unperturbed one).
  Vec3f shading_normal;
  bool repaired = false;       // the repair or valid-reflection rule changed the normal it acts on
};

// wo: unit direction toward the viewer (-ray.dir). footprint: the ray's footprint width at the hit
// (texture/ray_footprint.h), which picks the mip levels; 0 = level 0 (bilinear). Primary (camera)
// hits filter trilinearly and anisotropically; secondary hits, whose footprint is a rough
// estimate, take one bilinear lookup in the nearest level.
ShadingPoint make_shading_point(const Scene& scene, const SurfaceHit& hit, Vec3f wo, const ShadingOptions& options,
                                float footprint = 0, bool primary = true, ShadingTrace* trace = nullptr);

// Toksvig (2005): a filtered normal of length len < 1 comes from normals spread with variance
// sigma² = (1 - len) / len (his Gaussian fit); GGX's mean squared slope is alpha² / 2 per axis, so
// alpha'² = alpha² + 2 · sigma² · scale² (scale: the glTF normalTexture.scale, which scales the
// slopes). Lengths within kToksvigLengthSlack of 1 (8-bit quantisation of level 0, about two code
// values) are not counted. Returns the perceptual roughness (alpha = roughness²).
// (Inline: every normal-mapped hit calls it.)
constexpr float kToksvigLengthSlack = 1.f / 128.f;
inline float toksvig_roughness(float roughness, float filtered_length, float normal_scale) {
  if (!(filtered_length > 0)) return roughness;
  const float sigma2 = std::max(0.f, (1 - filtered_length) / filtered_length - kToksvigLengthSlack) * normal_scale * normal_scale;
  if (sigma2 <= 0) return roughness;
  const float alpha = roughness * roughness;
  const float alpha2 = std::min(1.f, alpha * alpha + 2 * sigma2);
  return std::min(1.f, std::sqrt(std::sqrt(alpha2)));
}

}  // namespace relief
