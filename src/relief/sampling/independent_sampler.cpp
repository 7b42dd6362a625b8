#include "relief/sampling/independent_sampler.h"

namespace relief {

void IndependentSampler::start_pixel_sample(int x, int y, uint64_t sample) {
  rng_ = Rng(seed_, uint64_t(y) * uint64_t(width_) + uint64_t(x), sample);
}

}  // namespace relief
