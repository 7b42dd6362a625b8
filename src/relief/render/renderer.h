// render(): the whole per-image loop — tiles rendered in parallel with TBB, one path per sample,
// each sample's random numbers derived from (seed, pixel, sample) so the image is bit-identical
// for any thread count.
#pragma once

#include <cstdint>

#include "relief/render/film.h"
#include "relief/render/path_tracer.h"
#include "relief/scene/scene.h"

namespace relief {

struct RenderSettings {
  int width = 640, height = 480;
  int spp = 64;
  uint64_t seed = 0;
  int threads = 0;  // 0 = all cores
  PathTracerSettings path;
  std::vector<Aov> aovs;
  bool progress = true;
};

struct RenderStats {
  double seconds = 0;
  uint64_t samples = 0;
  uint64_t rays = 0;  // every ray traced: camera, bounce and shadow rays
};

Film render(const Scene& scene, const Camera& camera, const RenderSettings& settings, RenderStats* stats = nullptr);

}  // namespace relief
