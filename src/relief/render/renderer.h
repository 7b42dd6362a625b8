// render(): the whole per-image loop — tiles rendered in parallel with TBB, one path per sample,
// each sample's random numbers derived from (seed, pixel, sample) so the image is bit-identical
// for any thread count.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>

#include "relief/film/accumulation.h"
#include "relief/film/adaptive_sampling.h"
#include "relief/film/film.h"
#include "relief/render/accel.h"
#include "relief/render/path_tracer.h"
#include "relief/scene/scene.h"

namespace relief {

struct RenderSettings {
  int width = 640, height = 480;
  int spp = 64;  // with adaptive sampling: the cap
  AdaptiveSettings adaptive;  // off by default (film/adaptive_sampling.h)
  uint64_t seed = 0;
  int threads = 0;  // 0 = all cores
  PathTracerSettings path;
  SamplerKind sampler = SamplerKind::Sobol;  // where the random numbers come from (sampling/sampler.h)
  std::vector<Aov> aovs;
  bool progress = true;
  BvhQuality bvh_quality = BvhQuality::Auto;  // --bvh-quality (not part of the image: the same hits)
};

struct RenderStats {
  double seconds = 0;
  uint64_t samples = 0;  // taken in this call (adaptive sampling: fewer than pixels × passes)
  uint64_t rays = 0;  // every ray traced: camera, bounce and shadow rays
  double bvh_seconds = 0;  // of `seconds`, the Embree scene build
};

// Renders the whole image in one go.
Film render(const Scene& scene, const Camera& camera, const RenderSettings& settings, RenderStats* stats = nullptr);

// Interruption and checkpoints for render_progressive.
struct RenderControl {
  const std::atomic<bool>* cancel = nullptr;  // when set (e.g. by SIGINT), stop after the pass in flight
  std::string checkpoint_path;                // non-empty: save the accumulation here...
  double checkpoint_every = 0;                // ...every this many seconds (0: only when stopping early)
  // Stop (as if interrupted) once this many samples per pixel are done; 0: run to settings.spp.
  // The samples are those of the full settings.spp render, e.g. for a render split into parts.
  uint32_t stop_at_samples = 0;
  // Called on the rendering thread after every finished pass with (samples done, samples planned),
  // e.g. for the Python module's progress callback. Must not throw.
  std::function<void(uint32_t, uint32_t)> on_pass;
};

// A hash of everything that decides the pixels (scene summary, camera, size, seed, depth, options,
// sampler, AOVs, the adaptive threshold and minimum when on; not spp, so a checkpoint can be
// continued to more samples).
uint64_t render_settings_hash(const Scene& scene, const Camera& camera, const RenderSettings& settings);

// Renders in passes of one sample per pixel, continuing `acc` (fresh, or loaded from a checkpoint
// made with the same settings hash) until it has settings.spp samples or control.cancel is set.
// With adaptive sampling (settings.adaptive) each pass samples only the pixels still active, and
// the render completes early once none is. Returns true when the render completed.
bool render_progressive(const Scene& scene, const Camera& camera, const RenderSettings& settings, Accumulation& acc,
                        const RenderControl& control, RenderStats* stats = nullptr);

}  // namespace relief
