// PathTracer: unidirectional path tracing with next-event estimation and multiple importance
// sampling (Veach 1997, ch. 9: one light sample + one BSDF sample per vertex, power heuristic β=2),
// Russian roulette after three bounces.
#pragma once

#include <cstdint>

#include "relief/render/accel.h"
#include "relief/render/alpha_coverage.h"
#include "relief/lights/light_set.h"
#include "relief/sampling/sampler.h"
#include "relief/render/shading_point.h"

namespace relief {

struct PathTracerSettings {
  int max_depth = 8;  // maximum number of scattering events (bounces) on a path
  ShadingOptions shading;
  // --terminator-offset: shadow rays of smooth-normal meshes leave from the point lifted toward the
  // vertex tangent planes (shading/terminator_offset.h), and a light above the smooth normal's
  // horizon but below the flat triangle's is traced rather than dropped.
  bool terminator_offset = true;
  // The camera's ray cone (texture/ray_footprint.h): footprint width at the camera and its growth
  // per unit distance; set by the renderer from CameraRays. Zero: no mip filtering.
  float camera_footprint_width = 0, camera_footprint_spread = 0;
};

// What the first hit of a camera path looked like, for AOVs. Zero where the ray escaped.
struct FirstHit {
  bool hit = false;
  Vec3f normal, geometric_normal, tangent, bitangent, albedo;
  Vec2f uv;
  float depth = 0;
};

class PathTracer {
 public:
  PathTracer(const Scene& scene, const Accel& accel, const LightSet& lights, const PathTracerSettings& settings)
      : scene_(scene), accel_(accel), lights_(lights), settings_(settings) {}

  // Radiance along the camera ray. `rays` is incremented by every ray traced (closest-hit and shadow).
  // Every random number comes from `sampler` (already started on this pixel sample) through the
  // fixed dimension layout of sampling/sampler.h. Instantiated for IndependentSampler and ZSobolSampler.
  template <PixelSampler S>
  Vec3f radiance(const Ray& camera_ray, S& sampler, FirstHit* first, uint64_t* rays) const {
    return radiance(camera_ray, accel_.intersect(camera_ray, draw_coverage_key(accel_, sampler, sample_dim::coverage(0))),
                    sampler, first, rays);
  }
  // The same, with the camera ray's closest hit already found (the renderer traces camera rays in
  // packets, Accel::intersect_packet): the path goes on from `camera_hit` exactly as it would from
  // Accel::intersect(camera_ray), and the camera ray still counts in `rays`. (In a scene with BLEND
  // surfaces the caller draws the camera ray's coverage key, sample_dim::coverage(0), right after
  // the pixel position, as the overload above does.)
  template <PixelSampler S>
  Vec3f radiance(const Ray& camera_ray, const RayHit& camera_hit, S& sampler, FirstHit* first, uint64_t* rays) const;

 private:
  const Scene& scene_;
  const Accel& accel_;
  const LightSet& lights_;
  PathTracerSettings settings_;
};

}  // namespace relief
