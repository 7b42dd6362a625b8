// Displacement without tessellation (--displacement-method direct): the displaced surface of a base
// triangle is intersected at ray time, following Thonat, Beaune, Sun, Carr, Boubekeur 2021,
// "Tessellation-Free Displacement Mapping for Ray Tracing" (ACM TOG 40(6)).
//
// The micro-surface (the paper's displaced surface, sampled at the height map's texels). In texel
// space (x = s·W - 0.5, y = t·H - 0.5, s, t the height map's coordinates after KHR_texture_transform,
// so texel centres are the integer lattice) every cell [i, i+1] × [j, j+1] is split by its diagonal
// x - y = i - j into two triangles, and the height H is linear on each (the texel values at the
// lattice points). The base triangle, mapped to texel space by its UVs, cuts this arrangement of
// lattice lines (x = k, y = k, x - y = k) into convex polygons; each is fanned into flat micro-
// triangles whose vertices are displaced like a tessellated micro-vertex (displacement.h):
//     P = p(b) + normalize(n(b)) · (H - midlevel) · scale,
// b the point's barycentrics in the base triangle, p and n interpolated. So `direct` ray traces two
// flat triangles per texel — the surface `tessellate` converges to as its rate falls below a texel.
//
// Watertight: a polygon's vertices are lattice points (inside the base triangle), base corners, or
// crossings of a base edge with a lattice line. A crossing is computed from the edge's two
// endpoints in the canonical order of displacement.cpp (by position, then index) — its parameter
// along the edge, its attributes by the same lerp as tessellate's edge points, its height along the
// lattice line — so the two triangles of a shared edge produce bit-identical boundary vertices and
// the same polyline. (UV seams: as with tessellate, the two sides meet where their UVs agree.)
// Inside/outside tests of a lattice point against a base edge use the canonical orientation too,
// so exactly one side (or both, on the edge) takes it.
//
// Bounds (the paper's bounding of the displaced shell over a part of the UV domain; the
// paper bounds it with affine arithmetic, this is a simpler conservative bound): a node of the
// traversal is a rectangle of cells. Its micro-vertices have barycentrics in the rectangle ∩ base
// triangle (a convex polygon: the box of p over it is the box of p at its vertices, p being affine),
// heights in the pyramid's range over the node's texels, and unit normals normalize(n) with n in the
// convex hull of n at the polygon's vertices: with n in the box [lo, hi], |n| in [m, M] (the box's
// nearest and farthest points to 0), each component of n/|n| lies in [lo/m or lo/M, hi/m or hi/M]
// (the sign picks) — conservative for the interpolated normal's curvature. The node's box is the
// box of p plus that box times the displacement interval; the flat micro-triangles lie in the convex
// hull of their vertices, hence in it. A small pad covers the rounding of the crossings.
//
// Traversal (the paper's descent of the min-max hierarchy): from the cell rectangle around the base triangle, halves at power-of-two
// boundaries (so that nodes are the pyramid's aligned blocks, each bounded by one node), nearer
// child first (by the entry distance of its box), pruned by the closest hit so far; a leaf of up
// to 2×2 cells intersects its micro-triangles exactly (double precision Möller–Trumbore, edges
// inclusive).
//
// Limits: a base triangle without UV area (or with texel coordinates beyond 2^24) is displaced at
// its three corners only, one flat micro-triangle (tessellate subdivides it; the two then differ,
// and its neighbours' edges are not matched). Near a base edge the shading normal uses this
// triangle's UV lengths where tessellate interpolates toward its owning neighbour's.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "relief/displacement/height_minmax_pyramid.h"
#include "relief/math/vec.h"
#include "relief/scene/scene.h"

namespace relief {

// A micro-triangle of the displaced surface: displaced corners, their base-triangle barycentrics
// (b1, b2) and texel coordinates, wound like the base triangle.
struct MicroTriangle {
  Vec3f p[3];
  Vec2f b[3];
  Vec2f xy[3];
};

struct DirectHit {
  float t = 0;
  float b1 = 0, b2 = 0;  // base-triangle barycentrics of the hit
  Vec3f ng;              // unit normal of the micro-triangle hit (front side as the base triangle)
};

// One mesh displaced at ray time by its material's direct_displacement.
class DirectDisplacedMesh {
 public:
  // pyramid: the height texture's (may be shared between meshes); needed by bounds/intersect only.
  DirectDisplacedMesh(const Mesh& mesh, const DirectDisplacement& params, const Texture& height,
                      const HeightMinMaxPyramid* pyramid);

  size_t triangle_count() const;  // (defined below, where Triangle is complete: clang needs it)
  Bounds3f bounds(uint32_t tri) const;
  // Closest hit with t in [tnear, tfar); true and `hit` set when one is found (then t < tfar).
  // any: stop at the first hit (shadow rays).
  bool intersect(uint32_t tri, Vec3f origin, Vec3f dir, float tnear, float tfar, DirectHit& hit, bool any = false) const;
  // Every micro-triangle of a base triangle (the brute-force reference; tests and the bench).
  void for_each_micro_triangle(uint32_t tri, const std::function<void(const MicroTriangle&)>& f) const;
  // The micro-triangle that holds base barycentrics (b1, b2) of triangle `tri`, and the point's
  // weights in it (the hit record of render/displaced_surface_hit.*; needs no pyramid).
  static bool locate(const Mesh& mesh, uint32_t tri, const DirectDisplacement& params, const Texture& height, float b1,
                     float b2, MicroTriangle& out, Vec3f& weights);

  const Mesh& mesh() const { return *mesh_; }
  const DirectDisplacement& params() const { return params_; }

  struct Triangle;
  static Triangle setup(const Mesh& mesh, uint32_t tri, const DirectDisplacement& params, const Texture& height);

 private:
  const Mesh* mesh_;
  DirectDisplacement params_;
  const Texture* tex_;
  const HeightMinMaxPyramid* pyramid_;
  std::vector<Triangle> tris_;
};

struct DirectDisplacedMesh::Triangle {
  Vec3f p[3], n[3];  // positions, raw vertex normals (ng where the mesh has none)
  Vec3f ng;
  Vec2f xy[3];       // texel coordinates of the corners
  uint32_t idx[3];
  bool forward[3];   // edge e (corner e to e + 1) is in canonical order
  float orient;      // +1 or -1: the sign of the corners' winding in texel space; 0: no UV area
  float inv[4];      // (b1, b2) = inv · (xy - xy[0])
  float line[3][3];  // edge e's line a·x + b·y + c, >= 0 inside, in texels (for the node bounds)
  int ci0, ci1, cj0, cj1;  // the cells around the triangle
};

inline size_t DirectDisplacedMesh::triangle_count() const { return tris_.size(); }

// Micro-triangles of a whole mesh as a plain Mesh (positions and indices; the brute-force
// tessellation of the same micro-surface that tests and the bench compare `direct` against).
Mesh micro_surface_mesh(const DirectDisplacedMesh& m);

// Ray / triangle (Möller & Trumbore 1997, in double precision, edges inclusive): t in [tnear, tfar).
bool intersect_micro_triangle(const MicroTriangle& tri, Vec3f origin, Vec3f dir, float tnear, float tfar, float& t,
                              Vec3f& weights);

}  // namespace relief
