// The path skeleton: relief's path loop with everything but the rays taken out, to show how far the
// ray-rate ratio of relief_bench's render part could go if shading cost nothing.
#pragma once

#include <cstdint>

#include "relief/render/accel.h"
#include "relief/scene/scene.h"

namespace relief_bench {

struct SkeletonCounts {
  uint64_t samples = 0, rays = 0;
};

// For every pixel sample: a jittered camera ray, then up to max_depth bounces. At each hit: the
// hit's SurfaceHit (make_surface_hit, as the renderer), one shadow ray (rtcOccluded) to the
// centroid of the scene's emissive triangles (or straight up when there are none), and a
// cosine-distributed bounce about the geometric normal. No textures, BSDF, light choice, MIS or
// Russian roulette: what remains is the renderer's per-ray structure (ray generation, hit
// reconstruction, offsets, a 2D random point per decision) at the renderer's kind of ray mix.
SkeletonCounts trace_path_skeleton(const relief::Scene& scene, const relief::Accel& accel, const relief::Camera& camera,
                                   int width, int height, int spp, int max_depth, uint64_t seed);

}  // namespace relief_bench
