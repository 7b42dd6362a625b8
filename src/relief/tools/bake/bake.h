// relief bake: normal and height maps of a high-poly mesh (HIGH) in the UV layout and the tangent
// basis of a low-poly one (LOW), so that rendering LOW with the maps reproduces HIGH's normals.
//
// For every texel sample (uv_raster.h) the point of LOW it stands for is rebuilt exactly as the
// renderer rebuilds a hit (render/surface_hit: the same interpolation of position, vertex normal and
// tangent), and so is its tangent frame (shading/shading_frame: Gram-Schmidt T against N,
// B = w·cross(N, T); the UV-derivative tangent where LOW has none). A ray leaves that point along
// the smooth normal N, outward up to max_front and inward up to max_back, and the nearer HIGH hit
// wins; with a cage (a mesh of LOW's topology) the ray runs from the cage's point through LOW's
// point instead, and the first hit wins. HIGH's shading normal there (its own normal map and bump
// included, as the renderer's normal AOV shows it) is written in LOW's frame as n_ts = (n·T, n·B,
// n·N): the exact inverse of the renderer's normalize(T x + B y + N z), since the frame is
// orthonormal. The height is the signed distance from LOW's point to the hit along the ray
// (positive outward, toward the cage).
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "relief/math/vec.h"
#include "relief/scene/scene.h"
#include "relief/tools/bake/uv_raster.h"

namespace relief::bake {

struct BakeSettings {
  int size = 1024;              // the maps are size x size texels
  int uv_set = 0;               // LOW's TEXCOORD set that lays out the maps
  float max_front = NAN;        // ray reach outward / inward from LOW, world units; NaN: automatic
  float max_back = NAN;         //   (kAutoReach times the diagonal of LOW's bounds)
  int samples = 1;              // samples per texel (stratified, texel_sample_offsets)
  int padding = 16;             // texels of dilation around every island
  int threads = 0;              // 0: all cores
  bool progress = false;        // progress bar on a terminal
  bool want_object_normal = false;
};
constexpr float kAutoReach = 0.02f;

// The baked maps, row 0 at the top (v = 0), size x size texels each. Texels outside every island
// and beyond the padding hold the flat values ((0,0,1), height 0, object normal 0).
struct BakeMaps {
  int size = 0;
  std::vector<Vec3f> tangent_normal;  // unit, tangent space, +Y = bitangent (OpenGL convention)
  std::vector<Vec3f> object_normal;   // unit, LOW's world space (empty unless asked for)
  std::vector<float> height;          // signed distance along the ray, world units
  std::vector<uint8_t> miss;          // 1: inside LOW's layout, but no sample found HIGH in reach
  std::vector<uint8_t> covered;       // 1: inside LOW's layout (before padding)
  uint64_t texels_covered = 0, texels_missed = 0;
  uint64_t samples_overlapped = 0;  // texel samples that more than one LOW triangle covers (once per extra one)
  uint64_t rays = 0;
  float height_min = 0, height_max = 0;  // over the hit texels (0, 0 when none hit)
  float max_front = 0, max_back = 0;     // the reach used
  double seconds = 0;                    // the bake itself, after loading and BVH build
};

// The point of LOW a sample stands for, as the renderer rebuilds a hit seen from the front: the
// interpolated position and unit smooth normal, and the tangent frame the normal map is applied in.
struct LowPoint {
  Vec3f p, n;
  Vec3f t, b;  // with n: the orthonormal frame of shading/shading_frame's make_tangent_frame
};
LowPoint low_point_at(const Scene& low, const UvSample& sample, int uv_set);

// Checks the inputs (relief::Error "FILE: problem" or "--flag: problem") and bakes. `low` must
// have its tangents prepared (prepare_low_for_bake); `cage`, when given, LOW's topology.
BakeMaps bake_maps(const Scene& high, const Scene& low, const Scene* cage, const BakeSettings& settings,
                   const std::string& low_name = "LOW", const std::string& cage_name = "CAGE");

// The inputs' own checks, in one place for the CLI, Python and bake_maps: HIGH must have a
// triangle ("NAME: has no triangles to bake from"); LOW a mesh, each with UV set `uv_set`.
void check_high_for_bake(const Scene& high, const std::string& high_name);
void check_low_for_bake(const Scene& low, int uv_set, const std::string& low_name);

// LOW as the renderer will see it: every mesh must have UV set `uv_set` (else "NAME: mesh ... has
// no TEXCOORD_k"); meshes without tangents get MikkTSpace ones of that set (vertices split where
// corners differ, mesh/mesh_tangents.h), the basis `relief render` computes for a normal-mapped
// mesh without TANGENT. Returns notes for the user.
std::vector<std::string> prepare_low_for_bake(Scene& low, int uv_set, const std::string& low_name);

}  // namespace relief::bake
