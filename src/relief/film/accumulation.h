// Accumulation: the running per-pixel sums of a render (radiance and AOVs) and how many samples
// each pixel has, so a render can stop between passes, be saved as a checkpoint and resumed.
// Samples are added to a pixel's sums in sample order, whatever the pass boundaries, so a resumed
// render performs exactly the same float additions as an uninterrupted one: bit-identical.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "relief/film/film.h"

namespace relief {

struct Accumulation {
  int width = 0, height = 0;
  std::vector<Aov> aov_kinds;
  uint32_t samples_done = 0;      // every pixel has this many samples
  // The sums hold samples [first_sample, samples_done) of the render: 0 for a whole render or a
  // checkpoint, FIRST for one part of a render split across machines (film/render_parts.h).
  uint32_t first_sample = 0;
  uint64_t settings_hash = 0;     // of everything that decides the image (see render_settings_hash)
  // log2 of the per-pixel sample budget the Sobol' sampler laid its sequence out for: set from the
  // planned spp when the first pass starts, kept by checkpoints (sampling/zsobol_sampler.h).
  uint32_t sample_budget_log2 = 0;
  std::vector<float> radiance;    // 3 floats per pixel: sums
  std::vector<std::vector<float>> aovs;  // per AOV: aov_channels floats per pixel: sums

  Accumulation() = default;
  Accumulation(int w, int h, const std::vector<Aov>& kinds, uint64_t hash);
  uint32_t sample_count() const { return samples_done - first_sample; }
  // The averages so far (sample_count() must be > 0).
  Film to_film() const;
};

// Writes atomically (temporary file, then rename). Throws relief::Error on failure, and for a part
// (first_sample > 0), which the checkpoint format does not hold.
void save_checkpoint(const std::string& path, const Accumulation& acc);
// Throws relief::Error("FILE: problem") if the file is missing, corrupt or truncated.
Accumulation load_checkpoint(const std::string& path);

}  // namespace relief
