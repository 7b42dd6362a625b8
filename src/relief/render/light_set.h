// LightSet: every source of light next-event estimation can aim at — emissive triangles (area
// lights), KHR_lights_punctual lights, and the environment — with one-sample selection among them.
// Selection is uniform over the sources (the emissive triangles count as one source, inside which
// a triangle is picked by area × emitted luminance).
#pragma once

#include <vector>

#include "relief/math/distribution.h"
#include "relief/render/environment_light.h"
#include "relief/scene/scene.h"

namespace relief {

struct LightSample {
  Vec3f wi;            // unit direction from the shading point toward the light
  float distance = 0;  // to the light point; INFINITY for directional lights and the environment
  Vec3f radiance;      // arriving radiance (punctual: the irradiance factor, see `delta`)
  float pdf = 0;       // solid-angle pdf including the selection probability; for delta lights the selection probability
  bool delta = false;  // punctual light: no MIS, `radiance` already includes the 1/d² falloff
};

class LightSet {
 public:
  explicit LightSet(const Scene& scene);

  bool empty() const { return source_count_ == 0; }
  // p: the shading point; u: three uniform numbers.
  bool sample(Vec3f p, float u_select, Vec2f u, LightSample* out) const;
  // Solid-angle pdf with which sample() would have produced the direction that hit emissive
  // triangle (mesh, triangle) at point `hit_p` from `p` (for MIS on BSDF-sampled hits).
  float pdf_emitter(uint32_t mesh, uint32_t triangle, Vec3f p, Vec3f hit_p) const;
  float pdf_environment(Vec3f dir) const;
  const EnvironmentLight& environment() const { return environment_; }
  size_t emissive_triangle_count() const { return emitters_.size(); }

 private:
  struct Emitter {
    uint32_t mesh, triangle;
    float area;
  };
  const Scene& scene_;
  EnvironmentLight environment_;
  std::vector<Emitter> emitters_;
  Distribution1D emitter_distribution_;
  std::vector<int> emitter_index_offset_;  // per mesh: index of its first triangle in emitters_, or -1
  int source_count_ = 0;                   // environment (0/1) + punctual lights + (emitters ? 1 : 0)
  float selection_pdf() const { return 1.f / float(source_count_); }
};

}  // namespace relief
