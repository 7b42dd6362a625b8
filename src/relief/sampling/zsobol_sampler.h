// ZSobolSampler: Owen-scrambled Sobol' points, one global sequence shared out to the pixels in
// Morton (Z) order, after the idea of
//   A. G. M. Ahmed, P. Wonka 2020, "Screen-Space Blue-Noise Diffusion of Monte Carlo Sampling Error
//     via Hierarchical Ordering of Pixels", ACM TOG 39(6) (Morton order + random digit permutations),
// with the hash-based scrambling and shuffling of
//   B. Burley 2020, "Practical Hash-based Owen Scrambling", JCGT 9(4), 1-20,
// and the first two Sobol' dimensions (I. M. Sobol' 1967): van der Corput, and the primitive
// polynomial x + 1 (T. Kollig, A. Keller 2002, "Efficient Multidimensional Sampling", give the
// well-known bit recurrence for it). pbrt-v4's ZSobolSampler is the same idea; this is an
// independent implementation.
//
// THE SAMPLE INDEX. With a per-pixel budget of 2^k samples (k = sample_budget_log2, at most 16),
// pixel (x, y), sample i, gets the 32-bit sequence index
//     index = morton(x mod 256, y mod 256) · 2^k + (i mod 2^k)
// i.e. the pixel's position in a 256 × 256 block in Z order above k bits of sample number.
// Everything else that tells samples apart goes into the hash seed instead: the render seed, the
// 256 × 256 block (x div 256, y div 256) and the epoch i div 2^k.
//   * The budget is the render's planned spp rounded up to a power of two (sample_budget_log2_for),
//     fixed when the first pass starts and carried by the checkpoint (Accumulation), so an
//     interrupted render resumes bit for bit. Then a pixel's samples are one aligned block of the
//     sequence (a (0, k, 2)-net in every 2D request after scrambling: this lowers each pixel's
//     error), and a Z-order quad of pixels together are the next larger aligned block, and so on up
//     the hierarchy: neighbouring pixels' point sets are jointly stratified, which is what spreads
//     the error as blue noise (Ahmed & Wonka 2020, §4).
//   * Any i is valid: past the budget (a render continued to more samples than first planned) a
//     new epoch starts, with its own scramble seeds, i.e. an independent Owen-scrambled sequence:
//     still unbiased, converging at the Monte Carlo rate between epochs and the QMC rate within one.
//
// THE PERMUTATIONS. Each request (dimension number d) hashes (stream, d) into seeds for
//   1. an index shuffle: Burley's nested uniform scramble applied to the index (§4 of the paper),
//      which flips each index bit by a hash of the bits above it. On base-4 digits that is a
//      permutation of each digit chosen by the digits above it (the pixel's Morton prefix, then
//      its higher sample digits): Ahmed & Wonka's hierarchical permutation, restricted to the 8 of
//      the 24 digit permutations that keep aligned binary blocks aligned, so that every power-of-
//      two prefix of a pixel's samples (not only powers of four) is still an aligned block. A
//      different shuffle per dimension decorrelates the padded 1D/2D requests from one another;
//   2. an Owen scramble of each output coordinate (Burley's hash-based nested uniform scramble),
//      which keeps every (0, m, 2)-net a net and makes each point uniform on [0, 1)².
// A 1D request uses dimension 0 of the shuffled index; a 2D request dimensions 0 and 1 of the
// same shuffled index (so the pair is stratified jointly), each with its own scramble seed.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>

#include "relief/math/rng.h"
#include "relief/math/vec.h"
#include "relief/sampling/sampler.h"

namespace relief {

namespace sobol {

// The bits of v in reverse order. The byte order is reversed by one bswap instruction (gcc's
// builtin, constexpr), then the bits inside each byte by three swap steps: two steps fewer than the
// five-step shift-and-mask network, and this runs several times per sampler request.
constexpr uint32_t reverse_bits(uint32_t v) {
  v = __builtin_bswap32(v);
  v = ((v >> 1) & 0x55555555u) | ((v & 0x55555555u) << 1);
  v = ((v >> 2) & 0x33333333u) | ((v & 0x33333333u) << 2);
  return ((v >> 4) & 0x0f0f0f0fu) | ((v & 0x0f0f0f0fu) << 4);
}

namespace detail {
// Generator matrix columns of Sobol' dimension 1, as 0.32 fractions (column k multiplies index bit
// k). Primitive polynomial x + 1 (degree 1, m_1 = 1) gives the recurrence m_k = 2·m_{k-1} XOR
// m_{k-1}; with v_k = m_k / 2^k that is v_k = v_{k-1} XOR (v_{k-1} / 2), v_1 = 1/2 (the binary
// Pascal matrix).
constexpr std::array<uint32_t, 32> dim1_columns() {
  std::array<uint32_t, 32> c{};
  uint32_t v = 1u << 31;
  for (int k = 0; k < 32; ++k, v ^= v >> 1) c[size_t(k)] = v;
  return c;
}
// The matrix-vector product byte by byte: table[b][v] = XOR of the columns 8b..8b+7 that byte value
// v selects (4 KiB, computed at compile time).
constexpr std::array<std::array<uint32_t, 256>, 4> dim1_byte_tables() {
  const std::array<uint32_t, 32> c = dim1_columns();
  std::array<std::array<uint32_t, 256>, 4> t{};
  for (int b = 0; b < 4; ++b)
    for (uint32_t v = 0; v < 256; ++v) {
      uint32_t r = 0;
      for (int k = 0; k < 8; ++k)
        if (v >> k & 1u) r ^= c[size_t(8 * b + k)];
      t[size_t(b)][v] = r;
    }
  return t;
}
inline constexpr std::array<std::array<uint32_t, 256>, 4> kDim1Tables = dim1_byte_tables();
// The same product with the result bit-reversed (reverse_bits(dim1(i)), also linear in i), for the
// Owen scramble that follows it, which works on the reversed value.
constexpr std::array<std::array<uint32_t, 256>, 4> dim1_reversed_byte_tables() {
  std::array<std::array<uint32_t, 256>, 4> t = dim1_byte_tables();
  for (auto& table : t)
    for (uint32_t& v : table) v = reverse_bits(v);
  return t;
}
inline constexpr std::array<std::array<uint32_t, 256>, 4> kDim1ReversedTables = dim1_reversed_byte_tables();
}  // namespace detail

// The unscrambled Sobol' point `index` in dimension 0 (van der Corput: the radical inverse in
// base 2) and dimension 1, as 0.32 fixed-point fractions.
constexpr uint32_t dim0(uint32_t index) { return reverse_bits(index); }
constexpr uint32_t dim1(uint32_t index) {
  const auto& t = detail::kDim1Tables;
  return t[0][index & 0xffu] ^ t[1][(index >> 8) & 0xffu] ^ t[2][(index >> 16) & 0xffu] ^ t[3][index >> 24];
}

// reverse_bits(dim1(index)).
constexpr uint32_t dim1_reversed(uint32_t index) {
  const auto& t = detail::kDim1ReversedTables;
  return t[0][index & 0xffu] ^ t[1][(index >> 8) & 0xffu] ^ t[2][(index >> 16) & 0xffu] ^ t[3][index >> 24];
}

// Burley 2020, §3: a Laine-Karras style hash that is a nested permutation from the low bits up:
// result bit j is input bit j XOR a function of input bits below j (and the seed), since an add
// and multiplications by even constants only carry upward.
constexpr uint32_t laine_karras_permutation(uint32_t x, uint32_t seed) {
  x += seed;
  x ^= x * 0x6c50b47cu;
  x ^= x * 0xb82f1e52u;
  x ^= x * 0xc7afe638u;
  x ^= x * 0x8d22f6e6u;
  return x;
}

// Nested uniform (Owen) scrambling of a 0.32 fraction, or shuffling of an index: each bit flipped
// by a hash of the more significant bits (the same permutation on the bit-reversed value).
constexpr uint32_t nested_uniform_scramble(uint32_t v, uint32_t seed) {
  return reverse_bits(laine_karras_permutation(reverse_bits(v), seed));
}

// A 0.32 fraction to a float in [0, 1): the top 24 bits, exactly representable, never 1.
constexpr float to_unit_float(uint32_t v) { return float(v >> 8) * 0x1p-24f; }

// Morton (Z) order of an 8-bit (x, y): bits interleaved, x in the even bits.
constexpr uint32_t morton2_8bit(uint32_t x, uint32_t y) {
  auto spread = [](uint32_t v) {
    v &= 0xffu;
    v = (v | (v << 4)) & 0x0f0fu;
    v = (v | (v << 2)) & 0x3333u;
    v = (v | (v << 1)) & 0x5555u;
    return v;
  };
  return spread(x) | (spread(y) << 1);
}

namespace detail {
// reverse_bits of the 12-bit values: kReverse12[v] = reverse_bits(v) >> 20 (8 KiB, compile time).
constexpr std::array<uint16_t, 4096> reverse12_table() {
  std::array<uint16_t, 4096> t{};
  for (uint32_t v = 0; v < 4096; ++v) t[v] = uint16_t(reverse_bits(v) >> 20);
  return t;
}
inline constexpr std::array<uint16_t, 4096> kReverse12 = reverse12_table();
// reverse_bits(morton2_8bit(v, 0)): the spread bits of v, reversed (1 KiB).
constexpr std::array<uint32_t, 256> morton_spread_reversed_table() {
  std::array<uint32_t, 256> t{};
  for (uint32_t v = 0; v < 256; ++v) t[v] = reverse_bits(morton2_8bit(v, 0));
  return t;
}
inline constexpr std::array<uint32_t, 256> kMortonSpreadReversed = morton_spread_reversed_table();
}  // namespace detail

// to_unit_float(reverse_bits(v)): the float keeps the top 24 bits of the reversed value, which are
// v's low 24 bits reversed, looked up 12 at a time (table-driven bit reversal, H. S. Warren,
// "Hacker's Delight", 2nd ed., §7-1): two lookups where the full reversal takes a dozen operations.
// The sampler's every output coordinate goes through this.
constexpr float reversed_to_unit_float(uint32_t v) {
  const uint32_t r24 = (uint32_t(detail::kReverse12[v & 0xfffu]) << 12) | detail::kReverse12[(v >> 12) & 0xfffu];
  return float(r24) * 0x1p-24f;
}

// reverse_bits((morton2_8bit(x, y) << k) | s) for k <= 16 and s < 2^k, without building the index:
// the reversal of an OR of disjoint bit fields is the OR of their reversals; the Morton part (16
// bits) reversed and moved down by k is reverse(x's spread) | reverse(y's spread) >> 1, from one
// table, and s (under 2^16) reversed is its two 12-bit halves' reversals put in place.
constexpr uint32_t reversed_morton_index(uint32_t x, uint32_t y, int k, uint32_t s) {
  const uint32_t morton = detail::kMortonSpreadReversed[x & 0xffu] | (detail::kMortonSpreadReversed[y & 0xffu] >> 1);
  const uint32_t sample = (uint32_t(detail::kReverse12[s & 0xfffu]) << 20) | (uint32_t(detail::kReverse12[(s >> 12) & 0xfffu]) << 8);
  return (morton >> k) | sample;
}

}  // namespace sobol

class ZSobolSampler {
 public:
  static constexpr int kMaxLog2SampleBudget = 16;  // 8 base-4 digits of pixel + up to 16 bits of sample
  static constexpr int kLog2BlockSize = 8;         // pixels are in Z order inside 256 × 256 blocks

  // sample_budget_log2: log2 of the samples per pixel per epoch (see the header comment), 0..16.
  ZSobolSampler(uint64_t seed, int sample_budget_log2)
      : seed_(seed), log2_budget_(std::clamp(sample_budget_log2, 0, kMaxLog2SampleBudget)) {}

  // (Inline: once per pixel sample; only a change of 256 × 256 block or epoch calls out, to
  // refill the seed tables.)
  void start_pixel_sample(int x, int y, uint64_t sample) {
    constexpr uint32_t kBlockMask = (1u << kLog2BlockSize) - 1;
    static_assert(2 * kLog2BlockSize + kMaxLog2SampleBudget <= 32, "the index is at most 8 + 8 base-4 digits in 32 bits");
    const uint32_t sample_mask = (1u << log2_budget_) - 1;
    const uint32_t ux = uint32_t(x), uy = uint32_t(y);
    reversed_index_ = sobol::reversed_morton_index(ux & kBlockMask, uy & kBlockMask, log2_budget_, uint32_t(sample) & sample_mask);
    // What the 32-bit index does not hold: the block of 256 × 256 pixels and the epoch of 2^16 samples.
    const uint64_t block = (uint64_t(uy >> kLog2BlockSize) << 32) | uint64_t(ux >> kLog2BlockSize);
    const uint64_t epoch = sample >> log2_budget_;
    if (!stream_valid_ || block != stream_block_ || epoch != stream_epoch_) start_stream(block, epoch);
  }

  // (The shuffled index i = nested_uniform_scramble(index, seed) is computed from the reversed
  // index kept by start_pixel_sample, and dimension 1 is read through the reversed tables: the same
  // numbers with fewer bit reversals.)
  float get_1d(uint32_t dim) const {
    const uint64_t h = dimension_hash(dim).first;
    const uint32_t i = sobol::reverse_bits(sobol::laine_karras_permutation(reversed_index_, uint32_t(h)));
    // Owen-scrambled dimension 0: reverse(LK(reverse(reverse(i)))) = reverse(LK(i)).
    return sobol::reversed_to_unit_float(sobol::laine_karras_permutation(i, uint32_t(h >> 32)));
  }

  Vec2f get_2d(uint32_t dim) const {
    const DimensionHash dh = dimension_hash(dim);
    const uint64_t h = dh.first, h2 = dh.second;
    const uint32_t i = sobol::reverse_bits(sobol::laine_karras_permutation(reversed_index_, uint32_t(h)));
    // Owen-scrambled dimension 0 as in get_1d; nested_uniform_scramble(dim1(i), h2) =
    // reverse(LK(reverse(dim1(i)), h2)); each to a float by reversed_to_unit_float.
    const float x = sobol::reversed_to_unit_float(sobol::laine_karras_permutation(i, uint32_t(h >> 32)));
    const float y = sobol::reversed_to_unit_float(sobol::laine_karras_permutation(sobol::dim1_reversed(i), uint32_t(h2)));
    return {x, y};
  }

  // The sequence index of the current (pixel, sample) before shuffling (for tests; the sampler
  // keeps it reversed).
  uint32_t index() const { return sobol::reverse_bits(reversed_index_); }

  // Whether this sampler and `other` hold the same seed tables: the same render seed and budget,
  // and both started in the same 256 × 256 block and epoch. Then they draw the same numbers after
  // the same start_pixel_sample, and a copy of one may stand in for the other without a refill
  // (the renderer keeps its per-thread samplers across tiles and passes this way).
  bool same_stream(const ZSobolSampler& other) const {
    return stream_valid_ && other.stream_valid_ && seed_ == other.seed_ && log2_budget_ == other.log2_budget_ &&
           stream_block_ == other.stream_block_ && stream_epoch_ == other.stream_epoch_;
  }

 private:
  // A request's seeds: h = mix64(stream ^ dim) and, for the second coordinate of a 2D request,
  // mix64(h). The stream changes only between 256 × 256 blocks and sample epochs, so for the
  // dimensions the path tracer asks for (the per-bounce blocks of sampler.h up to kCachedDims, and
  // the first kCachedWalkBounces microfacet-walk requests) both are kept in tables refilled when it
  // changes: two 64-bit hashes fewer per request. Any other dimension is hashed on the spot, to the
  // same values.
  struct DimensionHash {
    uint64_t first, second;
  };
  static constexpr uint32_t kCachedDims = 2 + 7 * 10;   // camera + bounces 0..9
  static constexpr uint32_t kCachedWalkBounces = 10;    // shading_walk(0..9)
  static DimensionHash hash_dimension(uint64_t stream, uint32_t dim) {
    const uint64_t h = mix64(stream ^ uint64_t(dim));
    return {h, mix64(h)};
  }
  DimensionHash dimension_hash(uint32_t dim) const {
    if (dim < kCachedDims) return dims_[dim];
    const uint32_t walk = dim - sample_dim::kShadingWalkBase;
    if (walk < 2 * kCachedWalkBounces && walk % 2 == 0) return walk_dims_[walk / 2];
    return hash_dimension(stream_, dim);
  }
  void start_stream(uint64_t block, uint64_t epoch);
  void set_stream(uint64_t stream);

  uint64_t seed_;
  int log2_budget_;
  uint64_t stream_ = 0;  // hash of (seed, 256 × 256 block, epoch)
  bool stream_valid_ = false;
  uint64_t stream_block_ = 0, stream_epoch_ = 0;  // what stream_ was made from
  uint32_t reversed_index_ = 0;  // reverse_bits of the sequence index (see THE SAMPLE INDEX)
  std::array<DimensionHash, kCachedDims> dims_{};
  std::array<DimensionHash, kCachedWalkBounces> walk_dims_{};
};

static_assert(PixelSampler<ZSobolSampler>);

// The budget for a render planned to `spp` samples per pixel: log2 of spp rounded up to a power of
// two, at most ZSobolSampler::kMaxLog2SampleBudget.
int sample_budget_log2_for(uint32_t spp);

}  // namespace relief
