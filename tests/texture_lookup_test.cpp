// Texture lookups equal texture.h's formulas bit for bit for every storage path the fast code takes
// (texel_quad.h: float texels loaded from row addresses, two-channel float normal maps whose four Zs
// come from one vector square root, table-decoded 8-bit texels; texture.cpp: the wrap reduction's
// floor, the unwrapped-pair shortcut, and anisotropic probes that reuse the 2x2 texels of the
// point before). The expected values are built here from Texture::texel() (the scalar per-texel
// decoder) with std::floor, so a lookup that rounds differently anywhere fails.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "relief/texture/texture.h"

namespace relief {
namespace {

bool same(Vec4f p, Vec4f q) { return p.x == q.x && p.y == q.y && p.z == q.z && p.w == q.w; }

// wrap_s/t of texture.h: the texel index for an integer coordinate i of a level of size n.
int wrapped(int i, int n, Wrap mode) {
  if (mode == Wrap::ClampToEdge) return std::clamp(i, 0, n - 1);
  if (mode == Wrap::Repeat) return ((i % n) + n) % n;
  const int m = ((i % (2 * n)) + 2 * n) % (2 * n);
  return m < n ? m : 2 * n - 1 - m;
}

// The coordinate reduction of texture.cpp (periodic wraps move by whole periods of 2n texels,
// ClampToEdge clamps to [-1, n]), written with std::floor.
float reduced(float f, int n, Wrap mode) {
  if (f >= -1.f && f < float(n)) return f;
  if (mode == Wrap::ClampToEdge) return std::clamp(f, -1.f, float(n));
  const float period = 2.f * float(n);
  return f - std::floor(f / period) * period;
}

// texture.h's bilinear lookup of one level: texel centres at half-integers, weights (1-tx)(1-ty),
// tx(1-ty), (1-tx)ty, tx·ty, summed left to right.
Vec4f bilinear(const Texture& t, int level, Vec2f uv) {
  const TexelLevel& L = t.levels[size_t(level)];
  const float fx = reduced(uv.x * float(L.width) - 0.5f, L.width, t.wrap_s);
  const float fy = reduced(uv.y * float(L.height) - 0.5f, L.height, t.wrap_t);
  const float flx = std::floor(fx), fly = std::floor(fy);
  const float tx = fx - flx, ty = fy - fly;
  const int x0 = wrapped(int(flx), L.width, t.wrap_s), x1 = wrapped(int(flx) + 1, L.width, t.wrap_s);
  const int y0 = wrapped(int(fly), L.height, t.wrap_t), y1 = wrapped(int(fly) + 1, L.height, t.wrap_t);
  const Vec4f a = t.texel(x0, y0, level), b = t.texel(x1, y0, level), c = t.texel(x0, y1, level), e = t.texel(x1, y1, level);
  const float wa = (1 - tx) * (1 - ty), wb = tx * (1 - ty), wc = (1 - tx) * ty, wd = tx * ty;
  return {a.x * wa + b.x * wb + c.x * wc + e.x * wd, a.y * wa + b.y * wb + c.y * wc + e.y * wd,
          a.z * wa + b.z * wb + c.z * wc + e.z * wd, a.w * wa + b.w * wb + c.w * wc + e.w * wd};
}

// A float image with values in [0.05, 0.95] (a normal map's X and Y stay inside the unit disc).
Image random_image(int w, int h, int channels, uint32_t seed) {
  Image img(w, h, channels);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> value(0.05f, 0.95f);
  for (float& p : img.pixels) p = value(rng);
  return img;
}

RawImage random_u8(int w, int h, int channels, uint32_t seed) {
  RawImage r;
  r.width = w;
  r.height = h;
  r.channels = channels;
  r.format = PixelFormat::U8;
  r.data.resize(size_t(w) * size_t(h) * size_t(channels));
  std::mt19937 rng(seed);
  for (uint8_t& b : r.data) b = uint8_t(40 + rng() % 176);  // normal X, Y inside the unit disc
  return r;
}

// Counts the level-0 bilinear lookups at `points` uniform points of [lo, hi]² that differ from the
// formula, for each wrap mode.
int bilinear_mismatches(Texture& t, float lo, float hi, int points, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> coord(lo, hi);
  int mismatches = 0;
  for (Wrap mode : {Wrap::Repeat, Wrap::MirroredRepeat, Wrap::ClampToEdge}) {
    t.wrap_s = t.wrap_t = mode;
    for (int i = 0; i < points; ++i) {
      const Vec2f uv{coord(rng), coord(rng)};
      mismatches += !same(sample_texture(t, uv), bilinear(t, 0, uv));
    }
  }
  return mismatches;
}

// Far outside [0, 1] (tiled textures: the reduction by whole periods and its floor, then the wrap
// of the pair at the period's edge), on a non-power-of-two size too.
TEST(TextureLookup, WrappedLookupsFarOutsideTheImageEqualTheFormula) {
  Texture pow2 = make_texture(random_image(16, 16, 4, 1), TextureRole::Data, "pow2");
  Texture odd = make_texture(random_image(13, 7, 3, 2), TextureRole::Data, "odd");
  EXPECT_EQ(bilinear_mismatches(pow2, -9.f, 11.f, 400, 3), 0);
  EXPECT_EQ(bilinear_mismatches(odd, -9.f, 11.f, 400, 4), 0);
  // The same near the image, where the unwrapped pair is the common case.
  EXPECT_EQ(bilinear_mismatches(pow2, -0.1f, 1.1f, 400, 5), 0);
}

// The environment map's lookup (sample_texture(tex, uv), one out-of-line function per format): a
// single-level float RGB map 4 texels wide and 1024 high, Repeat across and ClampToEdge down, as
// EnvironmentLight builds its default sky, so most x pairs straddle the seam; and the same map with
// Filter::Nearest (the texel under uv, its index reduced and wrapped as the bilinear pair's is).
TEST(TextureLookup, EnvironmentShapedMapLookupsEqualTheFormula) {
  Texture env = make_texture(random_image(4, 1024, 3, 21), TextureRole::Data, "environment");
  env.levels.resize(1);
  env.wrap_s = Wrap::Repeat;
  env.wrap_t = Wrap::ClampToEdge;
  ASSERT_EQ(env.levels[0].format, PixelFormat::F32);
  ASSERT_EQ(env.levels[0].channels, 3);
  std::mt19937 rng(22);
  std::uniform_real_distribution<float> coord(-0.2f, 1.2f);
  int bilinear_misses = 0, nearest_misses = 0;
  for (int i = 0; i < 2000; ++i) {
    const Vec2f uv{coord(rng), coord(rng)};
    env.filter = Filter::Bilinear;
    bilinear_misses += !same(sample_texture(env, uv), bilinear(env, 0, uv));
    env.filter = Filter::Nearest;
    const float fx = reduced(uv.x * 4.f - 0.5f, 4, env.wrap_s), fy = reduced(uv.y * 1024.f - 0.5f, 1024, env.wrap_t);
    const int x = wrapped(int(std::floor(fx + 0.5f)), 4, env.wrap_s), y = wrapped(int(std::floor(fy + 0.5f)), 1024, env.wrap_t);
    nearest_misses += !same(sample_texture(env, uv), env.texel(x, y));
  }
  EXPECT_EQ(bilinear_misses, 0);
  EXPECT_EQ(nearest_misses, 0);
}

// Each storage path of the 2x2 fetch: a float normal map stored as X, Y (Z reconstructed per
// texel, four at a time in the fast path), its three-channel float mip levels, 8-bit X, Y normal
// maps (Z from the table), 8-bit sRGB colour and 8-bit grey + alpha.
TEST(TextureLookup, EveryStoragePathEqualsTheFormula) {
  Texture float_normal = make_texture(random_image(32, 32, 2, 6), TextureRole::Normal, "float normal");
  ASSERT_TRUE(float_normal.reconstruct_z);
  ASSERT_EQ(float_normal.levels[0].format, PixelFormat::F32);
  ASSERT_EQ(float_normal.levels[0].channels, 2);
  ASSERT_EQ(float_normal.levels[1].channels, 3);
  Texture u8_normal = make_texture(random_u8(32, 32, 2, 7), TextureRole::Normal, "u8 normal");
  ASSERT_TRUE(u8_normal.reconstruct_z);
  Texture srgb = make_texture(random_u8(32, 32, 3, 8), TextureRole::Color, "srgb");
  ASSERT_TRUE(srgb.srgb_source);
  Texture grey_alpha = make_texture(random_u8(32, 32, 2, 9), TextureRole::Data, "grey alpha");
  for (Texture* t : {&float_normal, &u8_normal, &srgb, &grey_alpha}) {
    EXPECT_EQ(bilinear_mismatches(*t, -1.5f, 2.5f, 300, 10), 0) << t->name;
    // Trilinear at lod 1.5: levels 1 and 2 (three-channel for the normal maps), blended a + (b - a)·f.
    std::mt19937 rng(12);
    std::uniform_real_distribution<float> coord(-1.5f, 2.5f);
    const float f = trilinear_weight(0.5f);
    int mismatches = 0;
    for (int i = 0; i < 300; ++i) {
      const Vec2f uv{coord(rng), coord(rng)};
      const Vec4f a = bilinear(*t, 1, uv), b = bilinear(*t, 2, uv);
      mismatches += !same(sample_texture(*t, uv, 1.5f),
                          {a.x + (b.x - a.x) * f, a.y + (b.y - a.y) * f, a.z + (b.z - a.z) * f, a.w + (b.w - a.w) * f});
    }
    EXPECT_EQ(mismatches, 0) << t->name;
  }
}

// An anisotropic probe whose footprint is magnified across its short axis reads level 0 at up to
// kMaxAnisotropy points less than a texel apart, so consecutive points often share their 2x2
// texels (the lookup then reuses them): the result is still the mean of the bilinear formula at
// the points (i + 1/2)/taps - 1/2 along the long axis.
TEST(TextureLookup, MagnifiedAnisotropicProbeIsTheMeanOfItsBilinearPoints) {
  Texture t = make_texture(random_image(64, 64, 3, 13), TextureRole::Data, "aniso");
  std::mt19937 rng(14);
  std::uniform_real_distribution<float> coord(0.f, 1.f), angle(0.f, 6.2831853f);
  int mismatches = 0, shared_quads = 0;
  for (int i = 0; i < 300; ++i) {
    const Vec2f uv{coord(rng), coord(rng)};
    const float a = angle(rng);
    // Long axis 3 texels, short axis 0.5 texel: taps = min(4, ceil(3 / 0.5)) = 4, 0.75 texel apart, and
    // lod = log2(max(0.5, 3 / 4, 1)) = 0.
    const Vec2f dx{3.f / 64 * std::cos(a), 3.f / 64 * std::sin(a)}, dy{-0.5f / 64 * std::sin(a), 0.5f / 64 * std::cos(a)};
    const int taps = 4;
    Vec4f sum{0, 0, 0, 0};
    int previous_x = 1 << 30, previous_y = 0;
    for (int k = 0; k < taps; ++k) {
      const float s = (float(k) + 0.5f) / float(taps) - 0.5f;
      const Vec2f p{uv.x + dx.x * s, uv.y + dx.y * s};
      const Vec4f v = bilinear(t, 0, p);
      sum = {sum.x + v.x, sum.y + v.y, sum.z + v.z, sum.w + v.w};
      const int x = int(std::floor(p.x * 64 - 0.5f)), y = int(std::floor(p.y * 64 - 0.5f));
      shared_quads += x == previous_x && y == previous_y;
      previous_x = x, previous_y = y;
    }
    const float inv = 1.f / float(taps);
    mismatches += !same(sample_texture(t, uv, dx, dy), {sum.x * inv, sum.y * inv, sum.z * inv, sum.w * inv});
  }
  EXPECT_EQ(mismatches, 0);
  EXPECT_GT(shared_quads, 30);  // the reuse of a shared 2x2 was exercised
}

// Coordinates far beyond float precision (a file's UVs of 1e30): the periodic reduction's
// remainder can then be as large as the coordinate's own rounding step, too large for an int, and
// the lookup reads a texel of the period instead: a finite value of the image, for sizes that are
// and are not powers of two.
TEST(TextureLookup, CoordinatesBeyondFloatPrecisionReadATexelOfTheImage) {
  for (int size : {64, 48, 13}) {
    Texture t = make_texture(random_image(size, size, 3, 15), TextureRole::Data, "far");
    for (Wrap mode : {Wrap::Repeat, Wrap::MirroredRepeat})
      for (float c : {1e30f, -3.3e33f, 7.7e25f, 1.234567e37f}) {
        t.wrap_s = t.wrap_t = mode;
        const Vec4f v = sample_texture(t, Vec2f{c, 0.5f});
        const Vec4f w = sample_texture(t, Vec2f{0.25f, -c});
        for (float x : {v.x, v.y, v.z, w.x, w.y, w.z}) {
          EXPECT_GE(x, 0.05f) << size << " " << c;
          EXPECT_LE(x, 0.95f) << size << " " << c;
        }
      }
  }
}

}  // namespace
}  // namespace relief
