// Random numbers for rendering: a PCG32 generator (O'Neill 2014, "PCG: A Family of Simple Fast
// Space-Efficient Statistically Good Algorithms for Random Number Generation") whose stream is
// derived from (seed, pixel, sample) alone, so every sample is the same whatever thread renders it.
#pragma once

#include <cstdint>

namespace relief {

// SplitMix64 finaliser (Steele et al. 2014): a strong 64-bit mix used to derive independent states.
constexpr uint64_t mix64(uint64_t z) {
  z += 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

class Rng {
 public:
  Rng(uint64_t seed, uint64_t pixel, uint64_t sample) {
    uint64_t s = mix64(seed ^ mix64(pixel ^ mix64(sample + 0x632be59bd9b4e019ull)));
    inc_ = (mix64(s) << 1) | 1u;
    state_ = 0;
    next_u32();
    state_ += s;
    next_u32();
  }
  uint32_t next_u32() {
    uint64_t old = state_;
    state_ = old * 6364136223846793005ull + inc_;
    uint32_t xorshifted = static_cast<uint32_t>(((old >> 18u) ^ old) >> 27u);
    uint32_t rot = static_cast<uint32_t>(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((32 - rot) & 31));
  }
  // Uniform in [0, 1): the top 24 bits, so the result is exactly representable and never 1.
  float uniform() { return static_cast<float>(next_u32() >> 8) * 0x1p-24f; }

 private:
  uint64_t state_ = 0, inc_ = 1;
};

}  // namespace relief
