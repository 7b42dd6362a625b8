#include "relief/render/zsobol_sampler.h"

namespace relief {

void ZSobolSampler::start_pixel_sample(int x, int y, uint64_t sample) {
  constexpr uint32_t kBlockMask = (1u << kLog2BlockSize) - 1;
  static_assert(2 * kLog2BlockSize + kMaxLog2SampleBudget <= 32, "the index is at most 8 + 8 base-4 digits in 32 bits");
  const uint32_t sample_mask = (1u << log2_budget_) - 1;
  const uint32_t ux = uint32_t(x), uy = uint32_t(y);
  index_ = (sobol::morton2_8bit_by_table(ux & kBlockMask, uy & kBlockMask) << log2_budget_) | (uint32_t(sample) & sample_mask);
  reversed_index_ = sobol::reverse_bits(index_);
  // What the 32-bit index does not hold: the block of 256 × 256 pixels and the epoch of 2^16 samples.
  const uint64_t block = (uint64_t(uy >> kLog2BlockSize) << 32) | uint64_t(ux >> kLog2BlockSize);
  const uint64_t epoch = sample >> log2_budget_;
  if (stream_valid_ && block == stream_block_ && epoch == stream_epoch_) return;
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
