// The 2x2 texels of a bilinear lookup as SSE registers (private to src/relief/texture/): each
// register holds one texel's four channels as fetch() (texel_fetch.h) returns them, bit for bit.
// Float levels load their texels straight from two row addresses, and a two-channel float normal
// map reconstructs the four Zs with one vector square root instead of four scalar ones (the
// demo's level 0); 8/16-bit texels are table-decoded from the same addresses (decode_texel), BC
// blocks go through fetch().
#pragma once

#if defined(__SSE2__)
#include <emmintrin.h>

#include "relief/texture/texel_fetch.h"

namespace relief::texture_detail {

// (From the four floats, not a 16-byte load: a Vec4f just built in registers would otherwise be
// stored and reloaded, which stalls store forwarding.)
[[gnu::always_inline]] inline __m128 m128_of(Vec4f a) { return _mm_set_ps(a.w, a.z, a.y, a.x); }

// (x, y, 0, 0) and (z, 0, 0, 0) from a texel's bytes; the unaligned-load intrinsics read through
// may_alias types, so the uint8_t storage may be read as floats.
[[gnu::always_inline]] inline __m128 load_2_floats(const uint8_t* p) {
  return _mm_castsi128_ps(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p)));
}
[[gnu::always_inline]] inline __m128 load_1_float(const uint8_t* p) { return _mm_castsi128_ps(_mm_loadu_si32(p)); }

// q[0..3] = the texels (xa, ya), (xb, ya), (xa, yb), (xb, yb) of level L, as fetch<F, C> decodes them.
template <PixelFormat F, int C>
[[gnu::always_inline]] inline void fetch_quad(const TexelLevel& L, int xa, int xb, int ya, int yb, DecodeInfo d,
                                              __m128 q[4]) {
  if constexpr (is_block_format(F)) {
    q[0] = m128_of(fetch<F, C>(L, xa, ya, d));
    q[1] = m128_of(fetch<F, C>(L, xb, ya, d));
    q[2] = m128_of(fetch<F, C>(L, xa, yb, d));
    q[3] = m128_of(fetch<F, C>(L, xb, yb, d));
  } else {
    // Two row addresses, two offsets within a row.
    constexpr size_t texel = texel_bytes<F, C>();
    const size_t row = size_t(L.width) * texel;
    const uint8_t* ra = L.data.data() + size_t(ya) * row;
    const uint8_t* rb = L.data.data() + size_t(yb) * row;
    const size_t oa = size_t(xa) * texel, ob = size_t(xb) * texel;
    const uint8_t* p[4] = {ra + oa, ra + ob, rb + oa, rb + ob};
    if constexpr (F == PixelFormat::F32 && C == 4) {
      for (int k = 0; k < 4; ++k) q[k] = _mm_loadu_ps(reinterpret_cast<const float*>(p[k]));
      return;
    } else if constexpr (F == PixelFormat::F32 && C == 3) {
      // (x, y) in the low half, (z, 1) in the high half.
      const __m128 one = _mm_set1_ps(1.f);
      for (int k = 0; k < 4; ++k) q[k] = _mm_movelh_ps(load_2_floats(p[k]), _mm_unpacklo_ps(load_1_float(p[k] + 8), one));
      return;
    } else if constexpr (F == PixelFormat::F32 && C == 2) {
      if (d.reconstruct_z) {
        // reconstruct_z_encoded for the four texels at once, the same operations in the same order
        // (max(s, 0) keeps s only when s > 0, as std::max(0, s) does, NaN included).
        const __m128 one = _mm_set1_ps(1.f);
        const __m128 a = load_2_floats(p[0]), b = load_2_floats(p[1]), c = load_2_floats(p[2]), e = load_2_floats(p[3]);
        const __m128 ab = _mm_unpacklo_ps(a, b), ce = _mm_unpacklo_ps(c, e);  // (x0, x1, y0, y1), (x2, x3, y2, y3)
        const __m128 two = _mm_set1_ps(2.f), half = _mm_set1_ps(0.5f);
        const __m128 x = _mm_sub_ps(_mm_mul_ps(two, _mm_movelh_ps(ab, ce)), one);
        const __m128 y = _mm_sub_ps(_mm_mul_ps(two, _mm_movehl_ps(ce, ab)), one);
        const __m128 s = _mm_sub_ps(_mm_sub_ps(one, _mm_mul_ps(x, x)), _mm_mul_ps(y, y));
        const __m128 z = _mm_add_ps(_mm_mul_ps(half, _mm_sqrt_ps(_mm_max_ps(s, _mm_setzero_ps()))), half);
        const __m128 z01 = _mm_unpacklo_ps(z, one), z23 = _mm_unpackhi_ps(z, one);  // (z0, 1, z1, 1), (z2, 1, z3, 1)
        q[0] = _mm_movelh_ps(a, z01);
        q[1] = _mm_shuffle_ps(b, z01, _MM_SHUFFLE(3, 2, 1, 0));
        q[2] = _mm_movelh_ps(c, z23);
        q[3] = _mm_shuffle_ps(e, z23, _MM_SHUFFLE(3, 2, 1, 0));
        return;
      }
    }
    for (int k = 0; k < 4; ++k) q[k] = m128_of(decode_texel<F, C>(p[k], d));
  }
}

}  // namespace relief::texture_detail

#endif  // __SSE2__
