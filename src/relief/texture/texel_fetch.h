// Texel fetch for every storage format (private to src/relief/texture/): one templated decoder
// per (format, channels), chosen once per lookup by a switch, so the per-texel code has no
// virtual call and no format test. 8-bit and 16-bit values go through tables (sRGB or linear).
#pragma once

#include <cmath>
#include <cstring>

#include "relief/image/bc5.h"
#include "relief/texture/texture.h"

namespace relief::texture_detail {

// code -> value tables: linear (k / 255, k / 65535) and sRGB-decoded (IEC 61966-2-1), filled at
// program start (namespace-scope, so a fetch reads them without a guard).
extern float kLinear8[256], kSrgb8[256], kLinear16[65536], kSrgb16[65536];
// reconstruct_z_encoded(kLinear8[x], kLinear8[y]) at [x << 8 | y]: the Z of a linear 8-bit
// two-channel normal map's texel is a function of its two codes, so its fetch reads it instead of
// computing a square root per texel (a third of an anisotropic lookup's instructions on nmsphere).
extern float kReconstructZ8[65536];
inline const float* linear8_table() { return kLinear8; }
inline const float* srgb8_table() { return kSrgb8; }
inline const float* linear16_table() { return kLinear16; }
inline const float* srgb16_table() { return kSrgb16; }

struct DecodeInfo {
  bool srgb = false;           // colour channels (0..2, or 0 for 1-2 channel images) are sRGB
  bool reconstruct_z = false;  // two channels are a normal's X, Y: add Z
  bool green_blue = false;     // two channels are G and B (metallic-roughness): R = 0, A = 1
};

// Z of a unit normal from its [0,1]-encoded X, Y, re-encoded to [0,1].
inline float reconstruct_z_encoded(float ex, float ey) {
  const float x = 2 * ex - 1, y = 2 * ey - 1;
  return 0.5f * std::sqrt(std::max(0.f, 1.f - x * x - y * y)) + 0.5f;
}

// Bytes per texel of the per-texel (non-block) formats.
template <PixelFormat F, int C>
constexpr size_t texel_bytes() {
  return size_t(C) * (F == PixelFormat::U8 ? 1 : F == PixelFormat::U16 ? 2 : 4);
}
constexpr bool is_block_format(PixelFormat F) { return F == PixelFormat::BC4 || F == PixelFormat::BC5; }

// The channels as stored, widened to the four that lookups return (missing: grey repeats, alpha 1).
template <int C>
[[gnu::always_inline]] inline Vec4f expand_channels(const float* v, DecodeInfo d) {
  if constexpr (C == 1) return {v[0], v[0], v[0], 1};
  else if constexpr (C == 2) {
    if (d.reconstruct_z) return {v[0], v[1], reconstruct_z_encoded(v[0], v[1]), 1};
    if (d.green_blue) return {0, v[0], v[1], 1};
    return {v[0], v[0], v[0], v[1]};  // grey + alpha
  } else if constexpr (C == 3) return {v[0], v[1], v[2], 1};
  else return {v[0], v[1], v[2], v[3]};
}

// The value of the texel whose bytes start at p (a per-texel format).
template <PixelFormat F, int C>
[[gnu::always_inline]] inline Vec4f decode_texel(const uint8_t* p, DecodeInfo d) {
  float v[4] = {0, 0, 0, 1};
  const int colour = C >= 3 ? 3 : 1;
  if constexpr (F == PixelFormat::U8) {
    const float* lin = linear8_table();
    const float* srgb = d.srgb ? srgb8_table() : lin;
    for (int c = 0; c < C; ++c) v[c] = (c < colour ? srgb : lin)[p[c]];
    if constexpr (C == 2)
      if (d.reconstruct_z && !d.srgb) return {v[0], v[1], kReconstructZ8[size_t(p[0]) << 8 | p[1]], 1};
  } else if constexpr (F == PixelFormat::U16) {
    uint16_t q[C];
    std::memcpy(q, p, sizeof(q));
    const float* lin = linear16_table();
    const float* srgb = d.srgb ? srgb16_table() : lin;
    for (int c = 0; c < C; ++c) v[c] = (c < colour ? srgb : lin)[q[c]];
  } else {
    static_assert(F == PixelFormat::F32);
    std::memcpy(v, p, sizeof(float) * C);
  }
  return expand_channels<C>(v, d);
}

template <PixelFormat F, int C>
[[gnu::always_inline]] inline Vec4f fetch(const TexelLevel& L, int x, int y, DecodeInfo d) {
  if constexpr (!is_block_format(F)) {
    const size_t i = size_t(y) * size_t(L.width) + size_t(x);
    return decode_texel<F, C>(L.data.data() + i * texel_bytes<F, C>(), d);
  } else {
    float v[4] = {0, 0, 0, 1};
    const int bx = (L.width + 3) / 4;
    const uint8_t* b = L.data.data() + (size_t(y / 4) * size_t(bx) + size_t(x / 4)) * (C == 1 ? 8 : 16);
    const int k = (y & 3) * 4 + (x & 3);
    for (int c = 0; c < C; ++c) v[c] = bc::bc4_texel(b + 8 * c, k);
    return expand_channels<C>(v, d);
  }
}

// Calls f.template operator()<F, C>() for the level's format and channel count.
template <class Fn>
inline auto dispatch(const TexelLevel& L, Fn&& f) {
  switch (L.format) {
    case PixelFormat::U8:
      switch (L.channels) {
        case 1: return f.template operator()<PixelFormat::U8, 1>();
        case 2: return f.template operator()<PixelFormat::U8, 2>();
        case 3: return f.template operator()<PixelFormat::U8, 3>();
        default: return f.template operator()<PixelFormat::U8, 4>();
      }
    case PixelFormat::U16:
      switch (L.channels) {
        case 1: return f.template operator()<PixelFormat::U16, 1>();
        case 2: return f.template operator()<PixelFormat::U16, 2>();
        case 3: return f.template operator()<PixelFormat::U16, 3>();
        default: return f.template operator()<PixelFormat::U16, 4>();
      }
    case PixelFormat::F32:
      switch (L.channels) {
        case 1: return f.template operator()<PixelFormat::F32, 1>();
        case 2: return f.template operator()<PixelFormat::F32, 2>();
        case 3: return f.template operator()<PixelFormat::F32, 3>();
        default: return f.template operator()<PixelFormat::F32, 4>();
      }
    case PixelFormat::BC4: return f.template operator()<PixelFormat::BC4, 1>();
    case PixelFormat::BC5:
    default: return f.template operator()<PixelFormat::BC5, 2>();
  }
}

inline DecodeInfo decode_info(const Texture& t) { return {t.srgb_source, t.reconstruct_z, t.green_blue}; }

}  // namespace relief::texture_detail
