// SurfaceHit: what a ray hit, with the mesh's vertex attributes interpolated at that point.
// Geometry only: no material, no normal map (that is ShadingPoint's job).
#pragma once

#include "relief/math/vec.h"
#include "relief/render/accel.h"
#include "relief/render/ray_offset.h"
#include "relief/scene/scene.h"

namespace relief {

// Every vector is in world space: for a hit on an instanced mesh, the object-space values are
// carried through the instance's transform (place_in_world, surface_hit.cpp).
struct SurfaceHit {
  const Mesh* mesh = nullptr;
  const MeshInstance* instance = nullptr;  // the placement of an instanced mesh; null = mesh is in world space
  uint32_t triangle = 0;
  Vec3f p;             // from the barycentrics of the triangle's vertices (more exact than o + t·d)
  Vec3f p_error;       // per-component bound on the error of p (see ray_offset.h)
  Vec3f ng;            // unit geometric normal of the triangle as wound (front side)
  Vec3f n;             // unit interpolated vertex normal (= ng for meshes without normals)
  Vec4f tangent;       // interpolated vertex tangent (unnormalised) and sign; xyz zero if none
  Vec2f uv[2];         // TEXCOORD_0 and TEXCOORD_1 (zero if absent)
  Vec4f color{1, 1, 1, 1};  // COLOR_0 (linear RGBA), white if the mesh has none
  float t = 0;         // ray distance
  bool front_face = true;  // the ray arrived from the side ng points to
};

SurfaceHit make_surface_hit(const Scene& scene, const Ray& ray, const RayHit& hit);

// COLOR_0 of a triangle at barycentrics (b1, b2) of its vertices 1 and 2, interpolated linearly
// (glTF 2.0 §3.7.2.1: vertex attributes are interpolated across the primitive); white for a mesh
// without colours. The SurfaceHit's colour, and the alpha coverage test's (render/alpha_coverage.*).
Vec4f vertex_color_at(const Mesh& m, uint32_t triangle, float b1, float b2);

// The world-space positions of the hit triangle's corners, as wound in hit.mesh->indices. For a
// mirroring instance that winding is clockwise in world space (the flattened copy swaps two
// corners); lengths, areas and UV derivatives do not depend on the order.
void hit_corners(const SurfaceHit& hit, Vec3f out[3]);
// The world-space unit vertex normals of the hit triangle's corners (the mesh must have normals).
void hit_corner_normals(const SurfaceHit& hit, Vec3f out[3]);
// uv_derivative_tangent (mesh/) of an instanced hit, from its world-space corners: the tangent and
// sign the flattened copy of the mesh gives.
Vec4f instanced_uv_derivative_tangent(const SurfaceHit& hit, int uv_set);

}  // namespace relief
