// IndependentSampler: every number an independent uniform variate from a PCG32 stream derived from
// (seed, pixel, sample) alone (math/rng.h). Numbers are drawn in call order; the dimension number is
// not used (see sampling/sampler.h), so the path tracer's fixed request order makes this exactly the
// random numbers relief used before samplers existed.
#pragma once

#include <cstdint>

#include "relief/math/rng.h"
#include "relief/math/vec.h"
#include "relief/sampling/sampler.h"

namespace relief {

class IndependentSampler {
 public:
  // `width` turns (x, y) into the pixel number y·width + x that seeds the stream.
  IndependentSampler(uint64_t seed, int width) : seed_(seed), width_(width), rng_(seed, 0, 0) {}

  void start_pixel_sample(int x, int y, uint64_t sample);
  float get_1d(uint32_t /*dim*/) { return rng_.uniform(); }
  Vec2f get_2d(uint32_t /*dim*/) {
    const float a = rng_.uniform();  // (two statements: x is drawn before y)
    const float b = rng_.uniform();
    return {a, b};
  }

 private:
  uint64_t seed_;
  int width_;
  Rng rng_;
};

static_assert(PixelSampler<IndependentSampler>);

}  // namespace relief
