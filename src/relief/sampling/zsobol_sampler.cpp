#include "relief/sampling/zsobol_sampler.h"

namespace relief {

void ZSobolSampler::start_stream(uint64_t block, uint64_t epoch) {
  stream_valid_ = true;
  stream_block_ = block;
  stream_epoch_ = epoch;
  set_stream(mix64(seed_ ^ mix64(block ^ mix64(epoch + 0x5a0b01d5eed5ull))));
}

void ZSobolSampler::set_stream(uint64_t stream) {
  stream_ = stream;
  for (uint32_t d = 0; d < kCachedDims; ++d) dims_[d] = hash_dimension(stream, d);
  for (uint32_t b = 0; b < kCachedWalkBounces; ++b)
    walk_dims_[b] = hash_dimension(stream, sample_dim::shading_walk(int(b)));
}

}  // namespace relief

namespace relief {

int sample_budget_log2_for(uint32_t spp) {
  int k = 0;
  while (k < ZSobolSampler::kMaxLog2SampleBudget && (uint64_t(1) << k) < spp) ++k;
  return k;
}

}  // namespace relief
