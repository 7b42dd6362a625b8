#include "relief/texture/texture.h"

#include <algorithm>
#include <cmath>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "relief/texture/texel_fetch.h"
#include "relief/texture/texel_quad.h"

namespace relief {

Vec2f TextureTransform::apply(Vec2f uv) const {
  // KHR_texture_transform ("Overview"): matrix = translation * rotation * scale, where the GLSL
  // rotation is mat3(cos, sin, 0, -sin, cos, 0, 0, 0, 1), column-major, i.e. rows [cos -sin; sin cos].
  Vec2f d = apply_vector(uv);
  return {d.x + offset.x, d.y + offset.y};
}

Vec2f TextureTransform::apply_vector(Vec2f d) const {
  float c = std::cos(rotation), s = std::sin(rotation);
  Vec2f scaled{d.x * scale.x, d.y * scale.y};
  return {c * scaled.x - s * scaled.y, s * scaled.x + c * scaled.y};
}

namespace {

// (One remainder per wrap: i % p lies in (-p, p), so adding p once when it is negative gives the
// floored remainder ((i % p) + p) % p without a second division.)
[[gnu::always_inline]] inline int wrap_coordinate(int i, int n, Wrap mode) {
  if (i >= 0 && i < n) return i;  // the common case: no division
  switch (mode) {
    case Wrap::ClampToEdge:
      return std::clamp(i, 0, n - 1);
    case Wrap::MirroredRepeat: {
      const int period = 2 * n;
      int m = i % period;
      if (m < 0) m += period;
      return m < n ? m : period - 1 - m;
    }
    case Wrap::Repeat:
    default: {
      int m = i % n;
      if (m < 0) m += n;
      return m;
    }
  }
}

// floor(f) as an int for f within int range: a truncation corrected downward for negative
// non-integers, cheaper than std::floor followed by a conversion where SSE4.1's roundss is not
// available (the build targets baseline x86-64), and the same value.
[[gnu::always_inline]] inline int floor_to_int(float f) {
  const int i = int(f);
  return float(i) > f ? i - 1 : i;
}

// std::floor(q) for every float q, by floor_to_int below 2^23 in magnitude (exact there as a
// float); from 2^23 on every float is an integer (NaN passes through). (q = -0 would give +0 where
// floor gives -0; reduce_coordinate never divides a -0.)
[[gnu::always_inline]] inline float floor_of(float q) {
  if (!(std::fabs(q) < 8388608.f)) return q;
  return float(floor_to_int(q));
}

// Reduces a texel coordinate to a range whose int conversion is safe without changing the result:
// periodic wraps move by whole periods, ClampToEdge clamps (everything beyond an edge reads it).
float reduce_coordinate(float f, int n, Wrap mode) {
  if (f >= -1.f && f < float(n)) [[likely]] return f;
  if (mode == Wrap::ClampToEdge) return std::clamp(f, -1.f, float(n));
  const float period = 2.f * float(n);
  const float r = f - floor_of(f / period) * period;
  // Beyond about 2^24 periods a float has no fractional texels left and the quotient's rounding
  // can leave a remainder too large for an int: any texel of the period is then as good as any.
  return std::fabs(r) < 2.f * period ? r : 0.f;
}

#if defined(__SSE2__)
using texture_detail::m128_of;
[[gnu::always_inline]] inline Vec4f vec4_of(__m128 r) {
  Vec4f out;
  _mm_storeu_ps(&out.x, r);
  return out;
}
#endif

// a·wa + b·wb + c·wc + e·wd per channel, summed left to right as the scalar expression would be
// (so bit-identical to it); four channels in one SSE register where the target has SSE2.
#if defined(__SSE2__)
[[gnu::always_inline]] inline __m128 blend4(__m128 a, float wa, __m128 b, float wb, __m128 c, float wc, __m128 e, float wd) {
  return _mm_add_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(a, _mm_set1_ps(wa)), _mm_mul_ps(b, _mm_set1_ps(wb))),
                               _mm_mul_ps(c, _mm_set1_ps(wc))),
                    _mm_mul_ps(e, _mm_set1_ps(wd)));
}
#else
[[gnu::always_inline]] inline Vec4f blend4(Vec4f a, float wa, Vec4f b, float wb, Vec4f c, float wc, Vec4f e, float wd) {
  return {a.x * wa + b.x * wb + c.x * wc + e.x * wd, a.y * wa + b.y * wb + c.y * wc + e.y * wd,
          a.z * wa + b.z * wb + c.z * wc + e.z * wd, a.w * wa + b.w * wb + c.w * wc + e.w * wd};
}
#endif

// a + (b - a)·f, a + b and a·s per channel, as their scalar forms (the same operations in the
// same order, so the same values), in one register each where the target has SSE2.
[[gnu::always_inline]] inline Vec4f lerp4(Vec4f a, Vec4f b, float f) {
#if defined(__SSE2__)
  const __m128 va = m128_of(a);
  return vec4_of(_mm_add_ps(va, _mm_mul_ps(_mm_sub_ps(m128_of(b), va), _mm_set1_ps(f))));
#else
  return {a.x + (b.x - a.x) * f, a.y + (b.y - a.y) * f, a.z + (b.z - a.z) * f, a.w + (b.w - a.w) * f};
#endif
}
[[gnu::always_inline]] inline Vec4f add4(Vec4f a, Vec4f b) {
#if defined(__SSE2__)
  return vec4_of(_mm_add_ps(m128_of(a), m128_of(b)));
#else
  return {a.x + b.x, a.y + b.y, a.z + b.z, a.w + b.w};
#endif
}
[[gnu::always_inline]] inline Vec4f scale4(Vec4f a, float s) {
#if defined(__SSE2__)
  return vec4_of(_mm_mul_ps(m128_of(a), _mm_set1_ps(s)));
#else
  return {a.x * s, a.y * s, a.z * s, a.w * s};
#endif
}

// The two texel columns (or rows) a bilinear lookup reads around floor coordinate i0: i0 and i0 + 1,
// each wrapped. (Inside the level, the common case, neither needs wrapping: one unsigned compare.)
[[gnu::always_inline]] inline void wrap_pair(int i0, int n, Wrap mode, int* a, int* b) {
  if (unsigned(i0) < unsigned(n - 1)) [[likely]] {
    *a = i0;
    *b = i0 + 1;
  } else {
    *a = wrap_coordinate(i0, n, mode);
    *b = wrap_coordinate(i0 + 1, n, mode);
  }
}

// Where a bilinear lookup reads: the unwrapped corner (x0, y0), the wrapped columns xa, xb and rows
// ya, yb, and the four texels' weights.
struct BilinearTap {
  int x0, y0, xa, xb, ya, yb;
  float wa, wb, wc, wd;
};

// (fx, fy: the lookup's texel coordinates after reduce_coordinate.)
[[gnu::always_inline]] inline BilinearTap bilinear_tap(const Texture& tex, const TexelLevel& L, float fx, float fy) {
  BilinearTap t;
  t.x0 = floor_to_int(fx);
  t.y0 = floor_to_int(fy);
  const float tx = fx - float(t.x0), ty = fy - float(t.y0);
  wrap_pair(t.x0, L.width, tex.wrap_s, &t.xa, &t.xb);
  wrap_pair(t.y0, L.height, tex.wrap_t, &t.ya, &t.yb);
  t.wa = (1 - tx) * (1 - ty), t.wb = tx * (1 - ty), t.wc = (1 - tx) * ty, t.wd = tx * ty;
  return t;
}

// Bilinear (or nearest) lookup in one level; uv as sample_texture takes it (finite).
template <PixelFormat F, int C>
[[gnu::always_inline]] inline Vec4f lookup_level(const Texture& tex, const TexelLevel& L, texture_detail::DecodeInfo d,
                                                 Vec2f uv) {
  using texture_detail::fetch;
  // Texel centres sit at half-integer coordinates.
  const float fx = reduce_coordinate(uv.x * L.width - 0.5f, L.width, tex.wrap_s);
  const float fy = reduce_coordinate(uv.y * L.height - 0.5f, L.height, tex.wrap_t);
  if (tex.filter == Filter::Nearest) {
    int x = wrap_coordinate(floor_to_int(fx + 0.5f), L.width, tex.wrap_s);
    int y = wrap_coordinate(floor_to_int(fy + 0.5f), L.height, tex.wrap_t);
    return fetch<F, C>(L, x, y, d);
  }
  const BilinearTap t = bilinear_tap(tex, L, fx, fy);
#if defined(__SSE2__)
  __m128 q[4];
  texture_detail::fetch_quad<F, C>(L, t.xa, t.xb, t.ya, t.yb, d, q);
  return vec4_of(blend4(q[0], t.wa, q[1], t.wb, q[2], t.wc, q[3], t.wd));
#else
  const Vec4f a = fetch<F, C>(L, t.xa, t.ya, d), b = fetch<F, C>(L, t.xb, t.ya, d), c = fetch<F, C>(L, t.xa, t.yb, d),
              e = fetch<F, C>(L, t.xb, t.yb, d);
  return blend4(a, t.wa, b, t.wb, c, t.wc, e, t.wd);
#endif
}

// One level's lookup for format F with C channels, out of line: each format's function is small
// (few registers to save), and sample_level's dispatch becomes a jump to it.
template <PixelFormat F, int C>
[[gnu::noinline]] Vec4f lookup_level_of(const Texture& tex, const TexelLevel& L, Vec2f uv) {
  return lookup_level<F, C>(tex, L, texture_detail::decode_info(tex), uv);
}

Vec4f sample_level(const Texture& tex, int level, Vec2f uv) {
  const TexelLevel& L = tex.levels[size_t(level)];
  return texture_detail::dispatch(L, [&]<PixelFormat F, int C>() { return lookup_level_of<F, C>(tex, L, uv); });
}

// Bilinear lookups at n points of level L, whose format is F with C channels (out[i] at uv[i]; a
// non-finite point reads (0, 0)). The points of an anisotropic probe lie along one axis, often
// less than a texel apart (magnified footprints read level 0): a point whose 2x2 texels are those
// of the point before reuses their decoded values (only the weights differ).
template <PixelFormat F, int C>
[[gnu::noinline]] void level_taps(const Texture& tex, const TexelLevel& L, const Vec2f* uv, int n, Vec4f* out) {
  const texture_detail::DecodeInfo d = texture_detail::decode_info(tex);
#if defined(__SSE2__)
  if (tex.filter == Filter::Bilinear) {
    // (q is always fetched at i = 0, which GCC cannot see; zeroing it would cost instructions per call.)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
    __m128 q[4];
    int x0 = 0, y0 = 0;
    for (int i = 0; i < n; ++i) {
      const Vec2f st = std::isfinite(uv[i].x) && std::isfinite(uv[i].y) ? uv[i] : Vec2f(0, 0);
      const float fx = reduce_coordinate(st.x * L.width - 0.5f, L.width, tex.wrap_s);
      const float fy = reduce_coordinate(st.y * L.height - 0.5f, L.height, tex.wrap_t);
      const BilinearTap t = bilinear_tap(tex, L, fx, fy);
      if (i == 0 || t.x0 != x0 || t.y0 != y0) {
        texture_detail::fetch_quad<F, C>(L, t.xa, t.xb, t.ya, t.yb, d, q);
        x0 = t.x0;
        y0 = t.y0;
      }
      out[i] = vec4_of(blend4(q[0], t.wa, q[1], t.wb, q[2], t.wc, q[3], t.wd));
    }
#pragma GCC diagnostic pop
    return;
  }
#endif
  for (int i = 0; i < n; ++i) {
    const Vec2f st = std::isfinite(uv[i].x) && std::isfinite(uv[i].y) ? uv[i] : Vec2f(0, 0);
    out[i] = lookup_level<F, C>(tex, L, d, st);
  }
}

// level_taps at one level, its format chosen by one dispatch. (Each format's loop is its own small
// function, so this one is a jump table that saves no registers; kept out of line itself so that
// sample_trilinear_n, with its four calls, stays small enough to be inlined into its callers.)
[[gnu::noinline]] void sample_level_n(const Texture& tex, int level, const Vec2f* uv, int n, Vec4f* out) {
  const TexelLevel& L = tex.levels[size_t(level)];
  texture_detail::dispatch(L, [&]<PixelFormat F, int C>() {
    level_taps<F, C>(tex, L, uv, n, out);
    return 0;
  });
}

// Trilinear lookups (sample_texture(tex, uv[i], lod)) at n points with the same lod: the levels and
// their weight are chosen once, each level's texels read with one format dispatch.
void sample_trilinear_n(const Texture& tex, const Vec2f* uv, int n, float lod, Vec4f* out) {
  const int last = int(tex.levels.size()) - 1;
  if (!(lod > 0) || last == 0) return sample_level_n(tex, 0, uv, n, out);  // magnification (or NaN): level 0
  if (lod >= float(last)) return sample_level_n(tex, last, uv, n, out);
  const int l0 = int(lod);
  const float f = trilinear_weight(lod - float(l0));
  if (f <= 0) return sample_level_n(tex, l0, uv, n, out);
  if (f >= 1) return sample_level_n(tex, l0 + 1, uv, n, out);
  Vec4f b[kMaxAnisotropy];
  for (int k = 0; k < n; k += kMaxAnisotropy) {
    const int m = std::min(kMaxAnisotropy, n - k);
    sample_level_n(tex, l0, uv + k, m, out + k);
    sample_level_n(tex, l0 + 1, uv + k, m, b);
    for (int i = 0; i < m; ++i) out[k + i] = lerp4(out[k + i], b[i], f);
  }
}

}  // namespace

Vec4f sample_texture(const Texture& tex, Vec2f uv) {
  if (tex.empty()) return {1, 1, 1, 1};
  if (!std::isfinite(uv.x) || !std::isfinite(uv.y)) uv = {0, 0};
  return sample_level(tex, 0, uv);
}

Vec4f sample_texture(const Texture& tex, Vec2f uv, float lod) {
  if (tex.empty()) return {1, 1, 1, 1};
  Vec4f v;
  sample_trilinear_n(tex, &uv, 1, lod, &v);
  return v;
}

Vec4f sample_texture_nearest_level(const Texture& tex, Vec2f uv, float lod) {
  if (tex.empty()) return {1, 1, 1, 1};
  if (!std::isfinite(uv.x) || !std::isfinite(uv.y)) uv = {0, 0};
  const int last = int(tex.levels.size()) - 1;
  const int level = lod > 0 ? std::min(last, int(lod + 0.5f)) : 0;
  return sample_level(tex, level, uv);
}

Vec4f sample_texture(const Texture& tex, Vec2f uv, Vec2f duvdx, Vec2f duvdy) {
  if (tex.empty()) return {1, 1, 1, 1};
  const float w = float(tex.width()), h = float(tex.height());
  const Vec2f ax{duvdx.x * w, duvdx.y * h}, ay{duvdy.x * w, duvdy.y * h};  // in texels
  const float lx = std::sqrt(ax.x * ax.x + ax.y * ax.y), ly = std::sqrt(ay.x * ay.x + ay.y * ay.y);
  const float major = std::max(lx, ly), minor = std::min(lx, ly);
  if (!std::isfinite(major) || !(major > 1)) return sample_texture(tex, uv);  // magnified: level 0
  const bool anisotropic = major > 1.5f * minor && tex.levels.size() > 1;
  if (!anisotropic) return sample_texture(tex, uv, std::log2(major));
  const int taps = std::min(kMaxAnisotropy, int(std::ceil(major / std::max(minor, 1e-6f))));
  const float lod = std::log2(std::max({minor, major / float(taps), 1.f}));
  const Vec2f axis = lx >= ly ? duvdx : duvdy;  // the long axis in uv
  Vec2f at[kMaxAnisotropy];
  for (int i = 0; i < taps; ++i) {
    const float t = (float(i) + 0.5f) / float(taps) - 0.5f;
    at[i] = {uv.x + axis.x * t, uv.y + axis.y * t};
  }
  Vec4f v[kMaxAnisotropy];
  sample_trilinear_n(tex, at, taps, lod, v);
  Vec4f sum{0, 0, 0, 0};
  for (int i = 0; i < taps; ++i) sum = add4(sum, v[i]);
  return scale4(sum, 1.f / float(taps));
}

}  // namespace relief
