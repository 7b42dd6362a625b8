// Float4: four float lanes, for evaluating one formula on four inputs at once (the light tree's
// node importance). Every operation is the IEEE single-precision operation a scalar expression
// would perform on each lane, with no reassociation and no contraction, and min/max/clamp keep
// std::min/std::max/std::clamp's operand order (which decides NaN and signed-zero results): a lane
// of a Float4 computation is bit for bit the scalar computation written the same way. SSE2 where
// the target has it (every x86-64), else a plain array.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace relief {

#if defined(__SSE2__)

struct Float4 {
  __m128 v;
};
// A lane mask: all bits set where true.
struct Mask4 {
  __m128 v;
};

inline Float4 splat4(float a) { return {_mm_set1_ps(a)}; }
inline Float4 load4(const float* p) { return {_mm_loadu_ps(p)}; }
// Lanes 0 and 1 from p, lanes 2 and 3 zero.
inline Float4 load2(const float* p) {
  double d;
  std::memcpy(&d, p, sizeof d);
  return {_mm_castpd_ps(_mm_set_sd(d))};
}
inline void store4(float* p, Float4 a) { _mm_storeu_ps(p, a.v); }
inline Float4 operator+(Float4 a, Float4 b) { return {_mm_add_ps(a.v, b.v)}; }
inline Float4 operator-(Float4 a, Float4 b) { return {_mm_sub_ps(a.v, b.v)}; }
inline Float4 operator*(Float4 a, Float4 b) { return {_mm_mul_ps(a.v, b.v)}; }
inline Float4 operator/(Float4 a, Float4 b) { return {_mm_div_ps(a.v, b.v)}; }
inline Float4 operator-(Float4 a) { return {_mm_xor_ps(a.v, _mm_set1_ps(-0.f))}; }
inline Float4 abs4(Float4 a) { return {_mm_andnot_ps(_mm_set1_ps(-0.f), a.v)}; }
inline Float4 sqrt4(Float4 a) { return {_mm_sqrt_ps(a.v)}; }
// std::min(a, b) = b < a ? b : a; _mm_min_ps(x, y) = x < y ? x : y.
inline Float4 min4(Float4 a, Float4 b) { return {_mm_min_ps(b.v, a.v)}; }
// std::max(a, b) = a < b ? b : a; _mm_max_ps(x, y) = x > y ? x : y.
inline Float4 max4(Float4 a, Float4 b) { return {_mm_max_ps(b.v, a.v)}; }
inline Mask4 operator<(Float4 a, Float4 b) { return {_mm_cmplt_ps(a.v, b.v)}; }
inline Mask4 operator<=(Float4 a, Float4 b) { return {_mm_cmple_ps(a.v, b.v)}; }
inline Mask4 operator>(Float4 a, Float4 b) { return {_mm_cmpgt_ps(a.v, b.v)}; }
inline Mask4 operator==(Float4 a, Float4 b) { return {_mm_cmpeq_ps(a.v, b.v)}; }
inline Mask4 operator&(Mask4 a, Mask4 b) { return {_mm_and_ps(a.v, b.v)}; }
inline Mask4 operator|(Mask4 a, Mask4 b) { return {_mm_or_ps(a.v, b.v)}; }
inline Mask4 mask_not(Mask4 a) { return {_mm_xor_ps(a.v, _mm_castsi128_ps(_mm_set1_epi32(-1)))}; }
inline Mask4 mask_all(bool b) { return {_mm_castsi128_ps(_mm_set1_epi32(b ? -1 : 0))}; }
// m ? a : b, lane by lane.
inline Float4 select4(Mask4 m, Float4 a, Float4 b) { return {_mm_or_ps(_mm_and_ps(m.v, a.v), _mm_andnot_ps(m.v, b.v))}; }

#else

struct Float4 {
  float v[4];
};
struct Mask4 {
  bool v[4];
};

namespace float4_detail {
template <typename F>
inline Float4 map(F f) {
  Float4 r;
  for (int i = 0; i < 4; ++i) r.v[i] = f(i);
  return r;
}
template <typename F>
inline Mask4 map_mask(F f) {
  Mask4 r;
  for (int i = 0; i < 4; ++i) r.v[i] = f(i);
  return r;
}
}  // namespace float4_detail

inline Float4 splat4(float a) { return {{a, a, a, a}}; }
inline Float4 load4(const float* p) { return {{p[0], p[1], p[2], p[3]}}; }
inline Float4 load2(const float* p) { return {{p[0], p[1], 0.f, 0.f}}; }
inline void store4(float* p, Float4 a) { std::memcpy(p, a.v, sizeof a.v); }
inline Float4 operator+(Float4 a, Float4 b) { return float4_detail::map([&](int i) { return a.v[i] + b.v[i]; }); }
inline Float4 operator-(Float4 a, Float4 b) { return float4_detail::map([&](int i) { return a.v[i] - b.v[i]; }); }
inline Float4 operator*(Float4 a, Float4 b) { return float4_detail::map([&](int i) { return a.v[i] * b.v[i]; }); }
inline Float4 operator/(Float4 a, Float4 b) { return float4_detail::map([&](int i) { return a.v[i] / b.v[i]; }); }
inline Float4 operator-(Float4 a) { return float4_detail::map([&](int i) { return -a.v[i]; }); }
inline Float4 abs4(Float4 a) { return float4_detail::map([&](int i) { return std::fabs(a.v[i]); }); }
inline Float4 sqrt4(Float4 a) { return float4_detail::map([&](int i) { return std::sqrt(a.v[i]); }); }
inline Float4 min4(Float4 a, Float4 b) { return float4_detail::map([&](int i) { return b.v[i] < a.v[i] ? b.v[i] : a.v[i]; }); }
inline Float4 max4(Float4 a, Float4 b) { return float4_detail::map([&](int i) { return a.v[i] < b.v[i] ? b.v[i] : a.v[i]; }); }
inline Mask4 operator<(Float4 a, Float4 b) { return float4_detail::map_mask([&](int i) { return a.v[i] < b.v[i]; }); }
inline Mask4 operator<=(Float4 a, Float4 b) { return float4_detail::map_mask([&](int i) { return a.v[i] <= b.v[i]; }); }
inline Mask4 operator>(Float4 a, Float4 b) { return float4_detail::map_mask([&](int i) { return a.v[i] > b.v[i]; }); }
inline Mask4 operator==(Float4 a, Float4 b) { return float4_detail::map_mask([&](int i) { return a.v[i] == b.v[i]; }); }
inline Mask4 operator&(Mask4 a, Mask4 b) { return float4_detail::map_mask([&](int i) { return a.v[i] && b.v[i]; }); }
inline Mask4 operator|(Mask4 a, Mask4 b) { return float4_detail::map_mask([&](int i) { return a.v[i] || b.v[i]; }); }
inline Mask4 mask_not(Mask4 a) { return float4_detail::map_mask([&](int i) { return !a.v[i]; }); }
inline Mask4 mask_all(bool b) { return {{b, b, b, b}}; }
inline Float4 select4(Mask4 m, Float4 a, Float4 b) { return float4_detail::map([&](int i) { return m.v[i] ? a.v[i] : b.v[i]; }); }

#endif

// std::clamp(a, lo, hi) = a < lo ? lo : (hi < a ? hi : a), lane by lane, for lo <= hi: std::max(a, lo)
// is a < lo ? lo : a, and std::min of that and hi is hi < it ? hi : it.
inline Float4 clamp4(Float4 a, Float4 lo, Float4 hi) { return min4(max4(a, lo), hi); }

}  // namespace relief
