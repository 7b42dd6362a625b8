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
  std::vector<std::vector<float>> aovs;  // per AOV: aov_channels floats per pixel: sums (zeros for Aov::Spp:
                                         // to_film writes the counts there)
  // Adaptive sampling (film/adaptive_sampling.h); both empty when it is off, and then every pixel
  // has sample_count() samples. pixel_samples[i]: the samples in pixel i's sums (its samples
  // 0..pixel_samples[i]-1; at most samples_done, less once the pixel has stopped);
  // odd_radiance: 3 floats per pixel, the sum of its odd-numbered samples only (1, 3, 5, ...), the
  // second of the two interleaved half buffers the error is estimated from (the first is the sum
  // minus it).
  std::vector<uint32_t> pixel_samples;
  std::vector<float> odd_radiance;

  Accumulation() = default;
  Accumulation(int w, int h, const std::vector<Aov>& kinds, uint64_t hash);
  uint32_t sample_count() const { return samples_done - first_sample; }
  bool adaptive() const { return !pixel_samples.empty(); }
  // Allocates pixel_samples (every pixel at samples_done) and odd_radiance (zero); a fresh
  // accumulation only (samples_done == 0), since the sums so far have no half buffer.
  void start_adaptive();
  // The samples in pixel `pixel`'s sums.
  uint32_t pixel_sample_count(size_t pixel) const {
    return adaptive() ? pixel_samples[pixel] - first_sample : sample_count();
  }
  // The averages so far: each pixel's sums divided by its own sample count (0 with none); the
  // Aov::Spp layer holds that count.
  Film to_film() const;
};

// Writes atomically (temporary file, then rename). Throws relief::Error on failure, and for a part
// (first_sample > 0), which the checkpoint format does not hold. Format version 3 holds the
// adaptive per-pixel counts and half buffer; version 2 files (without them) still load.
void save_checkpoint(const std::string& path, const Accumulation& acc);
// Throws relief::Error("FILE: problem") if the file is missing, corrupt or truncated.
Accumulation load_checkpoint(const std::string& path);

}  // namespace relief
