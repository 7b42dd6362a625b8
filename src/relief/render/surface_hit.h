// SurfaceHit: what a ray hit, with the mesh's vertex attributes interpolated at that point.
// Geometry only: no material, no normal map (that is ShadingPoint's job).
#pragma once

#include "relief/math/vec.h"
#include "relief/render/accel.h"
#include "relief/render/ray_offset.h"
#include "relief/scene/scene.h"

namespace relief {

struct SurfaceHit {
  const Mesh* mesh = nullptr;
  uint32_t triangle = 0;
  Vec3f p;             // from the barycentrics of the triangle's vertices (more exact than o + t·d)
  Vec3f p_error;       // per-component bound on the error of p (see ray_offset.h)
  Vec3f ng;            // unit geometric normal of the triangle as wound (front side)
  Vec3f n;             // unit interpolated vertex normal (= ng for meshes without normals)
  Vec4f tangent;       // interpolated vertex tangent (unnormalised) and sign; xyz zero if none
  Vec2f uv[2];         // TEXCOORD_0 and TEXCOORD_1 (zero if absent)
  float t = 0;         // ray distance
  bool front_face = true;  // the ray arrived from the side ng points to
};

SurfaceHit make_surface_hit(const Scene& scene, const Ray& ray, const RayHit& hit);

}  // namespace relief
