// Displacement: meshes whose material has a height texture in mode Displacement or Both are
// replaced, before the render, by plain triangle meshes of micro-triangles moved along the
// interpolated vertex normal by (h - midlevel) · displacement_scale.
//
// Why an own tessellator into plain triangle meshes rather than Embree's subdivision geometry
// (RTC_GEOMETRY_TYPE_SUBDIVISION + RTC_BUFFER_TYPE_LEVEL + a displacement callback): the output
// is an ordinary relief Mesh, so SurfaceHit, the UV/tangent/normal interpolation, the shading
// frame, the light set (displaced emitters) and the AOVs work unchanged, with UVs, tangents and
// the displaced surface's normals carried to every micro-vertex; its memory can be counted exactly
// before it is allocated (the budget rule below); and Embree's lazy subdivision builds would put
// tessellation inside the ray queries, which makes memory and build time hard to bound.
//
// Tessellation (per input triangle, no state shared between triangles, so it runs in parallel and
// its result does not depend on the thread count):
//  - Every edge gets a level n_e = clamp(ceil(L_px / rate), 1, max_level), where L_px is the edge's
//    world length times the camera's pixels per world unit at the edge's midpoint (its distance to
//    a perspective camera), divided by kOutsideFrustumFactor when the edge's bounding sphere, grown
//    by the largest displacement, lies outside the view frustum. L_px depends only on the edge's two
//    endpoints (taken in a canonical order), so both triangles of a shared edge give it the same level.
//  - The triangle is cut into the regular barycentric grid of N = max(n_e) segments per side; the
//    grid points on edge e are snapped to the nearest of the edge's n_e + 1 points (k / n_e), and
//    triangles that collapse are dropped. Because N >= n_e, consecutive grid points along the edge
//    snap to the same or the next point, so the boundary of the tessellation along e is exactly
//    the polyline of e's n_e + 1 points, whatever N the neighbour has: no T-junctions, no cracks.
//    A snapped point moves by at most half its edge's segment, so the micro-edges next to it are at
//    most 1.5 × rate long (grid edges: at most the rate); the interior is uniform at the triangle's
//    finest edge level (input triangles that span a large depth range get one density: split them).
//    (The snapping of a finer grid to a coarser edge is the stitching idea of Moreton, "Watertight
//    tessellation using forward differencing", HWWS 2001, in its simplest form.)
//  - An edge point's attributes are interpolated between the edge's endpoints in the canonical
//    order, so both sides compute bit-identical positions, normals, UVs and heights, hence
//    identical displaced positions (where the two triangles share position, normal and UV: a UV or
//    normal seam of the input is a seam of the displaced surface too).
//  - Micro-vertices are shared: an input vertex and the inner points of an input edge (the same two
//    vertex indices) exist once, written by the lowest-numbered triangle that uses them, so the
//    output is as compact as a plain mesh's (and still independent of the thread count). Per-triangle
//    data at shared vertices (a UV-derivative tangent when the input has none, the lengths for the
//    displaced normal) are the owner's.
//
// Shading normals: mode Displacement gives each micro-vertex the normal of the displaced surface,
// N' = normalize(N - (s·hu/Lu)·T - (s·hv/Lv)·B) from the height gradient at the texture's resolution
// (shading/bump_map.h, the same formula as the bump), interpolated over the micro-triangles. Mode Both
// keeps the undisplaced normal N at the micro-vertices and gives the mesh a copy of the material in
// mode Bump with bump_scale = displacement_scale: the shading point then computes N' per pixel, which
// keeps the detail finer than the tessellation as bump on the displaced geometry.
//
// Budget: the bytes of the output (relief's vertex and index arrays, plus Embree's copy of them and
// its BVH at kEmbreeBytesPerTriangle) are predicted from the edge levels before anything is
// allocated; over the budget the rate is coarsened (a warning says so) until it fits.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "relief/scene/scene.h"

namespace relief {

// --displacement-method: tessellate (the micro-meshes above), direct (the base mesh ray traced with
// its height field, displacement/direct_displacement.h: memory of the order of the texture, slower
// rays), or auto: tessellate every mesh, except that when the micro-meshes would exceed the budget
// the meshes with the largest tessellations go direct (largest first) until the rest fits — so a
// scene that fits renders exactly as with tessellate, and one that does not keeps its detail
// instead of being coarsened. auto is the default for that reason.
enum class DisplacementMethod { Tessellate, Direct, Auto };
DisplacementMethod parse_displacement_method(const std::string& text);  // throws Error naming the flag
const char* displacement_method_name(DisplacementMethod m);

struct DisplacementSettings {
  DisplacementMethod method = DisplacementMethod::Auto;  // --displacement-method
  float rate = 1;                       // target micro-edge length on screen, pixels (--displacement-rate)
  uint64_t budget_bytes = 2ull << 30;   // --displacement-budget
  int width = 640, height = 480;        // image size
  int max_level = 1024;                 // segments per input edge at most
};

// Embree's own memory per micro-triangle (vertex + index buffer copies and BVH at build quality
// medium, as relief::Accel builds it), the estimate the budget uses; bench/displacement_bench.cpp
// measures the real figure.
constexpr uint64_t kEmbreeBytesPerTriangle = 100;  // measured 80-88 (relief_bench --part displacement)
constexpr float kOutsideFrustumFactor = 8;

struct DisplacementStats {
  size_t meshes = 0;                 // meshes displaced
  uint64_t base_triangles = 0;       // their input triangles
  uint64_t micro_triangles = 0, micro_vertices = 0;
  uint64_t mesh_bytes = 0;           // relief's arrays of the displaced meshes
  uint64_t bytes = 0;                // mesh_bytes + the Embree estimate
  float rate = 0;                    // the rate used, after any coarsening
  size_t direct_meshes = 0;          // of `meshes`, those displaced at ray time (direct)
  uint64_t direct_bytes = 0;         // their min-max pyramids and per-triangle data
  std::vector<std::string> warnings;
  std::string summary() const;       // one line for the render log
};

// The screen-space edge rule.
class EdgeMetric {
 public:
  // pad: the largest displacement distance (grows the frustum test).
  EdgeMetric(const Camera& camera, int width, int height, float pad);
  // The edge's length in pixels (see the file comment); symmetric in a and b.
  float pixels(Vec3f a, Vec3f b) const;
  int level(Vec3f a, Vec3f b, float rate, int max_level) const;

 private:
  Mat4 world_to_camera_;
  Vec3f origin_;
  bool ortho_;
  float tan_x_, tan_y_, xmag_, ymag_, pixels_per_unit_;  // ortho: per unit; perspective: per unit at distance 1
  float pad_;
};

// One mesh displaced by a height texture (mode Displacement or Both; see the file comment for the
// normals). Returns the micro-mesh; the material index is left to the caller.
Mesh displace_mesh(const Mesh& mesh, const Material& material, const Texture& height, const EdgeMetric& metric,
                   float rate, int max_level);

// The predicted micro-triangle and micro-vertex counts of displace_mesh (exact).
void count_displaced(const Mesh& mesh, const EdgeMetric& metric, float rate, int max_level, uint64_t& triangles,
                     uint64_t& vertices);

// The shading normal of the displaced surface at mesh UV `uv` (mode Displacement; see the file
// comment): n the unit interpolated normal, tangent and sign the tangent frame's, lengths those of
// uv_lengths. Tessellate's micro-vertices and direct hits (render/displaced_surface_hit.*) use it.
Vec3f displaced_surface_normal(const Texture& tex, const TextureRef& ref, Vec2f uv, Vec3f n, Vec3f tangent, float sign,
                               Vec2f lengths, float scale);

// Bytes of a Mesh's arrays.
uint64_t mesh_bytes(const Mesh& m);

// Bytes that `direct` needs for a mesh: its per-triangle data (the pyramid is counted per texture).
uint64_t direct_triangle_bytes(const Mesh& m);

// Replaces every mesh whose material displaces (height texture, mode Displacement or Both, nonzero
// displacement_scale, UVs for the height's texcoord set) by its micro-mesh, under the budget; or,
// method direct (or auto over the budget), gives it a material copy whose direct_displacement the
// render's Accel ray traces (render/accel_displaced.*). Both methods reject the same bad input: a
// height texture with non-finite texels, or a scale that displaces by a non-finite distance
// (relief::Error, one line naming the texture or material).
DisplacementStats displace_scene(Scene& scene, const Camera& camera, const DisplacementSettings& settings);

}  // namespace relief
