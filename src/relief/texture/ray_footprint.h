// Texture footprints of rays (for mip-level selection), after pbrt-v4 §10.1 "Texture Sampling and
// Antialiasing": the screen-space differentials dp/dx, dp/dy at a hit are two offsets of the
// footprint's width, perpendicular to the ray, carried onto the surface's tangent plane along the
// ray (§10.1.1, the offset rays intersected with the plane); du/dx, dv/dx (and y) follow by least
// squares from dp/du, dp/dv (§10.1.1, the 2x2 normal equations). The renderer filters with both
// differentials (texture.h: trilinear, or up to 4 taps along the long axis when the footprint is
// elongated); texture_lod gives the isotropic level, log2 of the longer one in texels (§10.4.3).
//
// The footprint's width is carried along the path as a ray cone (pbrt-v4's camera approximation,
// Camera::Approximate_dp_dxy, grown by distance): width(t) = width0 + spread · t, where camera rays
// start at width0 = 0 (perspective; the pixel width for orthographic cameras) with spread = the
// pixel's angle, both scaled by kFootprintScale = 1/2: the samples of a pixel already integrate
// over it (pbrt-v4 scales by max(1/8, 1/sqrt(spp)); relief's scale is fixed so that a checkpoint
// continued to more samples renders exactly as an uninterrupted render). After a bounce the cone restarts at the hit's width and its spread
// grows by the GGX alpha of the surface (a rough lobe scatters the path over alpha radians; a
// mirror keeps the spread).
#pragma once

#include <cmath>

#include "relief/math/vec.h"
#include "relief/texture/texture.h"

namespace relief {

constexpr float kFootprintScale = 0.5f;

struct RayCone {
  float width = 0;   // footprint width at the ray's origin
  float spread = 0;  // growth of the width per unit distance (radians)
  float width_at(float t) const { return width + spread * t; }
};

// dp/du and dp/dv of a triangle from its corner positions and uvs; false when its UVs have no area.
// (Inline: every textured hit calls it, and as a call the packing of its arguments cost about as
// much as its arithmetic.)
inline bool triangle_uv_derivatives(Vec3f p0, Vec3f p1, Vec3f p2, Vec2f uv0, Vec2f uv1, Vec2f uv2, Vec3f* dpdu, Vec3f* dpdv) {
  const Vec2f d1 = uv1 - uv0, d2 = uv2 - uv0;
  const Vec3f e1 = p1 - p0, e2 = p2 - p0;
  const float det = d1.x * d2.y - d1.y * d2.x;
  if (!(std::fabs(det) > 1e-20f) || !std::isfinite(det)) return false;
  const float inv = 1.f / det;
  *dpdu = (e1 * d2.y - e2 * d1.y) * inv;
  *dpdv = (e2 * d1.x - e1 * d2.x) * inv;
  return is_finite(*dpdu) && is_finite(*dpdv);
}

// UV differentials of a footprint of `width` at a hit with unit geometric normal `n`, seen along
// unit direction `dir`, on a surface with derivatives dpdu, dpdv.
struct UvFootprint {
  Vec2f duvdx{0, 0}, duvdy{0, 0};
  bool valid = false;
};
UvFootprint uv_footprint(Vec3f dir, Vec3f n, float width, Vec3f dpdu, Vec3f dpdv);

// The mip level (log2 of the filter width in texels of level 0) for a texture seen through a
// footprint, after the texture's KHR_texture_transform (its linear part scales the differentials).
float texture_lod(const Texture& tex, const UvFootprint& fp, const TextureTransform& transform);

}  // namespace relief
