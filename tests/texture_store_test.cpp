// Compact texture storage: 8-bit stays 8-bit (sRGB decoded through a table), 16-bit PNG keeps 16
// bits, float EXR keeps 32-bit floats, normal maps without a meaningful blue channel are stored as
// X, Y with Z reconstructed, and the memory figure is the sum of the stored bytes.
#include <gtest/gtest.h>
#include <png.h>

#include <cmath>
#include <random>

#include "relief/image/image.h"
#include "relief/scene/demo_scene.h"
#include "relief/shading/shading_frame.h"
#include "relief/texture/texture.h"
#include "test_support.h"

using namespace relief;
using relief::test::TempDir;

namespace {

// A smooth normal map (all normals within ~45° of +Z), 8-bit quantised, as an 8-bit RGB RawImage.
RawImage smooth_rgb8(int size) {
  Image f = normal_map_from_height(size, [](float x, float y) { return 0.04f * std::sin(6.2832f * x) * std::sin(6.2832f * 2 * y); }, 1.f);
  RawImage r;
  r.width = r.height = size;
  r.channels = 3;
  r.format = PixelFormat::U8;
  r.data.resize(size_t(size) * size * 3);
  for (size_t i = 0; i < r.data.size(); ++i) r.data[i] = uint8_t(std::lround(std::clamp(f.pixels[i], 0.f, 1.f) * 255));
  return r;
}

// Sum of w·h·c·bytes over the mip chain 0..last of a w x h texture (levels halve, at least 1).
size_t chain_bytes(const Texture& t) {
  size_t b = 0;
  for (const TexelLevel& L : t.levels) b += pixel_bytes(L.format, L.width, L.height, L.channels);
  return b;
}

float angle_between(Vec3f a, Vec3f b) { return std::acos(std::clamp(dot(normalize(a), normalize(b)), -1.f, 1.f)); }

}  // namespace

TEST(TextureStore, EightBitStaysEightBitAndSrgbDecodesThroughTheTable) {
  RawImage r;
  r.width = 256;
  r.height = 1;
  r.channels = 4;
  r.format = PixelFormat::U8;
  for (int k = 0; k < 256; ++k) r.data.insert(r.data.end(), {uint8_t(k), uint8_t(255 - k), uint8_t(k), uint8_t(k)});
  Texture colour = make_texture(r, TextureRole::Color, "c");
  Texture data = make_texture(r, TextureRole::Data, "d");
  ASSERT_EQ(colour.levels[0].format, PixelFormat::U8);
  EXPECT_EQ(colour.levels[0].bytes(), 256u * 4);
  EXPECT_TRUE(colour.srgb_source);
  for (int k = 0; k < 256; ++k) {
    const Vec4f c = colour.texel(k, 0), d = data.texel(k, 0);
    EXPECT_FLOAT_EQ(c.x, srgb_to_linear(k / 255.f));
    EXPECT_FLOAT_EQ(c.y, srgb_to_linear((255 - k) / 255.f));
    EXPECT_FLOAT_EQ(c.w, k / 255.f);  // alpha stays linear
    EXPECT_FLOAT_EQ(d.x, k / 255.f);
  }
}

TEST(TextureStore, TwoChannelNormalMapMatchesThreeChannelWithinQuantisation) {
  const RawImage rgb = smooth_rgb8(64);
  Texture two = make_texture(rgb, TextureRole::Normal, "n");
  Texture three = make_texture(rgb, TextureRole::Data, "n3");  // data role: blue kept as stored
  ASSERT_TRUE(two.reconstruct_z);
  EXPECT_EQ(two.levels[0].channels, 2);
  EXPECT_EQ(two.levels[0].bytes(), 64u * 64 * 2);
  EXPECT_EQ(two.channels(), 3);
  EXPECT_EQ(three.levels[0].channels, 3);
  // Per texel the two decodings differ only in z: the stored z is off by <= 0.5/255·2 in n space,
  // the reconstructed one by <= (|x| + |y|)·(1/255) / z (x and y each off by <= 1/255). Their
  // angle is at most |Δz| (unit vectors, z change only).
  float worst_ratio = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      const Vec3f a = decode_normal_texel(two.texel(x, y), 3, 1.f, false);
      const Vec3f b = decode_normal_texel(three.texel(x, y), 3, 1.f, false);
      const float bound = 1.f / 255 + (std::fabs(b.x) + std::fabs(b.y)) * (1.f / 255) / std::max(b.z, 0.1f) + 1e-5f;
      worst_ratio = std::max(worst_ratio, angle_between(a, b) / bound);
    }
  EXPECT_LE(worst_ratio, 1.f);
  EXPECT_GT(worst_ratio, 0.01f);  // the test sees the quantisation, not identical data
}

TEST(TextureStore, BlueThatCarriesInformationIsKept) {
  RawImage r = smooth_rgb8(32);
  std::mt19937 rng(7);
  for (size_t i = 2; i < r.data.size(); i += 3) r.data[i] = uint8_t(128 + rng() % 128);  // z unrelated to x, y
  Texture t = make_texture(r, TextureRole::Normal, "n");
  EXPECT_FALSE(t.reconstruct_z);
  EXPECT_EQ(t.levels[0].channels, 3);
  // An unused (all-zero) blue channel is dropped.
  for (size_t i = 2; i < r.data.size(); i += 3) r.data[i] = 0;
  Texture u = make_texture(r, TextureRole::Normal, "n");
  EXPECT_TRUE(u.reconstruct_z);
  EXPECT_GT(u.texel(3, 3).z, 0.5f);  // z reconstructed upward
  // RGBA: alpha dropped for normal maps.
  RawImage rgba = smooth_rgb8(8);
  std::vector<uint8_t> d;
  for (size_t i = 0; i < rgba.data.size(); i += 3) d.insert(d.end(), {rgba.data[i], rgba.data[i + 1], uint8_t(rng() % 256), 7});
  rgba.data = d;
  rgba.channels = 4;
  Texture v = make_texture(rgba, TextureRole::Normal, "n");
  EXPECT_EQ(v.levels[0].channels, 3);
}

TEST(TextureStore, SixteenBitPngKeepsSixteenBits) {
  TempDir dir;
  const int w = 64, h = 4;
  std::vector<png_uint_16> px(size_t(w) * h * 3);
  for (size_t i = 0; i < px.size(); ++i) px[i] = png_uint_16((i * 2731 + 17) % 65536);
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  image.width = w;
  image.height = h;
  image.format = PNG_FORMAT_LINEAR_RGB;  // 16-bit linear samples, written as they are
  ASSERT_TRUE(png_image_write_to_file(&image, dir.file("a.png").c_str(), 0, px.data(), 0, nullptr)) << image.message;
  RawImage raw = read_image_raw(dir.file("a.png"));
  ASSERT_EQ(raw.format, PixelFormat::U16);
  EXPECT_EQ(raw.source_bits, 16);
  Texture t = make_texture(raw, TextureRole::Data, "a.png");
  EXPECT_EQ(t.levels[0].bytes(), size_t(w) * h * 3 * 2);
  int off_8bit_grid = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) {
        const float want = px[(size_t(y) * w + x) * 3 + c] / 65535.f;
        const float got = t.texel(x, y).xyz()[c];
        EXPECT_NEAR(got, want, 1e-7f);
        // An 8-bit reduction could not hold it: at most 1/510 from the nearest 8-bit value.
        if (std::fabs(want - std::round(want * 255) / 255) > 2e-5f) ++off_8bit_grid;
      }
  EXPECT_GT(off_8bit_grid, w * h * 3 / 2);
  // Colour 16-bit decodes through the 16-bit sRGB table.
  Texture c = make_texture(raw, TextureRole::Color, "a.png");
  EXPECT_NEAR(c.texel(5, 1).y, srgb_to_linear(px[(64 + 5) * 3 + 1] / 65535.f), 1e-6f);
}

TEST(TextureStore, FloatExrKeepsFullPrecision) {
  TempDir dir;
  Image img(8, 2, 3);
  for (size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = 0.5f + float(i) * 1.2345e-6f;  // beyond half's 11 bits
  write_exr(dir.file("a.exr"), {{"", &img}});
  RawImage raw = read_image_raw(dir.file("a.exr"));
  ASSERT_EQ(raw.format, PixelFormat::F32);
  ASSERT_EQ(raw.channels, 3);
  Texture t = make_texture(raw, TextureRole::Data, "a.exr");
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 8; ++x)
      for (int c = 0; c < 3; ++c) EXPECT_EQ(t.texel(x, y).xyz()[c], img.at(x, y, c));
}

TEST(TextureStore, MemoryIsTheSumOfStoredBytes) {
  std::vector<Texture> ts;
  ts.push_back(make_texture(smooth_rgb8(64), TextureRole::Normal, "n"));  // RG8
  RawImage c = smooth_rgb8(32);
  ts.push_back(make_texture(c, TextureRole::Color, "c"));  // RGB8
  const size_t expected = chain_bytes(ts[0]) + chain_bytes(ts[1]);
  EXPECT_EQ(texture_memory_bytes(ts), expected);
  EXPECT_EQ(ts[0].levels[0].bytes(), 64u * 64 * 2);
  EXPECT_EQ(ts[1].levels[0].bytes(), 32u * 32 * 3);
}

TEST(TextureStore, RenderLogReportsTextureMemory) {
  TempDir dir;
  RawImage r = smooth_rgb8(16);
  Image f = to_float_image(r);
  write_png(dir.file("n.png"), f);
  relief::test::write_text_file(dir.file("q.mtl"), "newmtl m\nKd 1 1 1\nnorm n.png\nmap_Kd n.png\n");
  relief::test::write_text_file(dir.file("q.obj"), "mtllib q.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nusemtl m\nf 1/1 2/2 3/3\n");
  // Expected: the normal map as RG8 and the colour map as RGB8, with their mip chains.
  std::vector<Texture> ts;
  ts.push_back(make_texture(r, TextureRole::Color, "c"));
  ts.push_back(make_texture(r, TextureRole::Normal, "n"));
  const size_t expected = texture_memory_bytes(ts);
  auto res = relief::test::run_cli("render " + dir.file("q.obj") + " --width 8 --height 8 --spp 1 -o " + dir.file("o.png"));
  ASSERT_EQ(res.exit_code, 0) << res.output;
  EXPECT_CONTAINS(res.output, "relief: 2 textures, " + std::to_string(expected) + " bytes of texels in memory");
  res = relief::test::run_cli("info " + dir.file("q.obj"));
  EXPECT_CONTAINS(res.output, "textures: 2, " + std::to_string(expected) + " bytes in memory");
  EXPECT_CONTAINS(res.output, "'n.png': 16x16, stored as 8-bit x2 (normal map, Z reconstructed), 5 mip levels, " +
                                  std::to_string(ts[1].bytes()) + " bytes");
  EXPECT_CONTAINS(res.output, "'n.png': 16x16, stored as 8-bit x3 sRGB, 5 mip levels");
}

// glTF reads only G (roughness) and B (metalness) of a metallicRoughnessTexture: an RGBA image is
// stored as those two channels, with every level's G and B exactly those of the full image.
TEST(TextureStore, MetallicRoughnessKeepsOnlyGreenAndBlue) {
  RawImage rgba;
  rgba.width = rgba.height = 32;
  rgba.channels = 4;
  std::mt19937 rng(11);
  rgba.data.resize(32 * 32 * 4);
  for (uint8_t& v : rgba.data) v = uint8_t(rng() % 256);
  Texture full = make_texture(rgba, TextureRole::Data, "mr4");
  Texture mr = make_texture(rgba, TextureRole::MetallicRoughness, "mr");
  ASSERT_TRUE(mr.green_blue);
  EXPECT_EQ(mr.levels[0].channels, 2);
  EXPECT_EQ(mr.levels[0].bytes(), 32u * 32 * 2);
  ASSERT_EQ(mr.levels.size(), full.levels.size());
  for (size_t level = 0; level < mr.levels.size(); ++level) {
    const int w = mr.levels[level].width, h = mr.levels[level].height;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const Vec4f a = mr.texel(x, y, int(level)), b = full.texel(x, y, int(level));
        ASSERT_EQ(a.y, b.y) << level;  // the same box averages, rounded to 8 bits the same way
        ASSERT_EQ(a.z, b.z) << level;
        ASSERT_EQ(a.x, 0.f);
        ASSERT_EQ(a.w, 1.f);
      }
  }
  // A grey (one-channel) image is left as it is: its G and B are its one value.
  RawImage grey = rgba;
  grey.channels = 1;
  grey.data.resize(32 * 32);
  Texture g = make_texture(grey, TextureRole::MetallicRoughness, "g");
  EXPECT_FALSE(g.green_blue);
  EXPECT_EQ(g.texel(5, 6).y, grey.data[6 * 32 + 5] / 255.f);
}

// The fetch of a linear 8-bit two-channel normal map reads Z from a table of the two codes
// (texel_fetch.h kReconstructZ8): every code pair must give bit for bit the square-root formula's
// value (z depends on x² + y², so a table indexed with the codes swapped would still pass; a wrong
// shift, a signed-code or off-by-one index would not).
TEST(TextureStore, ReconstructedZTableEqualsTheFormulaForEveryCodePair) {
  Texture t;
  t.role = TextureRole::Normal;
  t.reconstruct_z = true;
  TexelLevel L;
  L.width = L.height = 256;
  L.format = PixelFormat::U8;
  L.channels = 2;
  for (int y = 0; y < 256; ++y)
    for (int x = 0; x < 256; ++x) L.data.insert(L.data.end(), {uint8_t(x), uint8_t(255 - y)});
  t.levels.push_back(std::move(L));
  int mismatches = 0;
  for (int y = 0; y < 256; ++y)
    for (int x = 0; x < 256; ++x) {
      const float ex = float(x) / 255.f, ey = float(255 - y) / 255.f;
      const float nx = 2 * ex - 1, ny = 2 * ey - 1;
      const float z = 0.5f * std::sqrt(std::max(0.f, 1.f - nx * nx - ny * ny)) + 0.5f;
      const Vec4f v = t.texel(x, y);
      mismatches += v.x != ex || v.y != ey || v.z != z || v.w != 1.f;
    }
  EXPECT_EQ(mismatches, 0);
}
