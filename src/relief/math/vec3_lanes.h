// Vec3f arithmetic in SSE lanes (x, y, z, unused) for per-hit code that reads its vectors from
// memory (make_surface_hit). Each lane does the scalar operation of vec.h, and dot products sum in
// vec.h's order ((x + y) + z), so a function written with these gives the scalar code's results
// bit for bit in fewer instructions than the scalar code, which GCC moves between registers
// component by component. (Vectors that arrive in registers gain nothing: packing them into lanes
// costs what the lanes save; measured on uv_footprint.) Loads read exactly the floats of the value
// (no 16-byte read past a 12-byte Vec3f).
#pragma once

#if defined(__SSE2__)
#include <emmintrin.h>

#include <cmath>

#include "relief/math/vec.h"

namespace relief::lanes {

[[gnu::always_inline]] inline __m128 load3(const Vec3f& v) {  // (x, y, z, 0)
  const __m128 xy = _mm_castsi128_ps(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(&v.x)));
  return _mm_movelh_ps(xy, _mm_load_ss(&v.z));
}
[[gnu::always_inline]] inline __m128 load2(const Vec2f& v) {  // (x, y, 0, 0)
  return _mm_castsi128_ps(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(&v.x)));
}
[[gnu::always_inline]] inline Vec3f vec3_of(__m128 r) {
  alignas(16) float f[4];
  _mm_store_ps(f, r);
  return {f[0], f[1], f[2]};
}
[[gnu::always_inline]] inline float dot3(__m128 a, __m128 b) {
  const __m128 m = _mm_mul_ps(a, b);
  return _mm_cvtss_f32(_mm_add_ss(_mm_add_ss(m, _mm_shuffle_ps(m, m, 1)), _mm_movehl_ps(m, m)));
}
[[gnu::always_inline]] inline __m128 cross3(__m128 a, __m128 b) {
  const __m128 a_yzx = _mm_shuffle_ps(a, a, _MM_SHUFFLE(3, 0, 2, 1)), b_yzx = _mm_shuffle_ps(b, b, _MM_SHUFFLE(3, 0, 2, 1));
  const __m128 a_zxy = _mm_shuffle_ps(a, a, _MM_SHUFFLE(3, 1, 0, 2)), b_zxy = _mm_shuffle_ps(b, b, _MM_SHUFFLE(3, 1, 0, 2));
  return _mm_sub_ps(_mm_mul_ps(a_yzx, b_zxy), _mm_mul_ps(a_zxy, b_yzx));
}
// normalize(): a / |a|, or 0 for a zero vector.
[[gnu::always_inline]] inline __m128 normalize3(__m128 a) {
  const float l = std::sqrt(dot3(a, a));
  return l > 0 ? _mm_div_ps(a, _mm_set1_ps(l)) : _mm_setzero_ps();
}
// a·wa + b·wb + c·wc per lane.
[[gnu::always_inline]] inline __m128 interpolate(__m128 a, __m128 wa, __m128 b, __m128 wb, __m128 c, __m128 wc) {
  return _mm_add_ps(_mm_add_ps(_mm_mul_ps(a, wa), _mm_mul_ps(b, wb)), _mm_mul_ps(c, wc));
}
// is_black() of the first three lanes.
[[gnu::always_inline]] inline bool is_zero3(__m128 a) {
  return (_mm_movemask_ps(_mm_cmpeq_ps(a, _mm_setzero_ps())) & 7) == 7;
}

}  // namespace relief::lanes

#endif  // __SSE2__
