// `relief texture`: height map -> normal map (either convention), flip green, BC5 DDS output,
// --stats and the convention guess (curl of the implied slope field).
#include <gtest/gtest.h>

#include <cmath>

#include "relief/image/image.h"
#include "relief/shading/shading_frame.h"
#include "relief/texture/texture.h"
#include "relief/tools/texture_tool.h"
#include "test_support.h"

using namespace relief;
using relief::test::run_cli;
using relief::test::TempDir;

namespace {

constexpr float kTau = 6.2831853f;

// A tileable height field in [0, 1] with mixed derivatives (∂²h/∂x∂y != 0), or a separable one.
Image height_field(int size, bool separable = false) {
  Image h(size, size, 1);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const float u = (x + 0.5f) / size, v = (y + 0.5f) / size;
      const float bumps = separable ? 0.5f * (std::sin(kTau * 2 * u) + std::sin(kTau * 3 * v))
                                    : std::sin(kTau * 2 * u) * std::sin(kTau * 3 * v) + 0.5f * std::sin(kTau * (u + 2 * v));
      h.at(x, y, 0) = 0.5f + 0.2f * bumps;
    }
  return h;
}

}  // namespace

TEST(TextureTool, HeightToNormalMatchesTheSlopesInEitherConvention) {
  const int n = 64;
  const Image h = height_field(n);
  const float strength = 8;
  const Image gl = normal_map_from_height_image(h, strength, false);
  const Image dx = normal_map_from_height_image(h, strength, true);
  for (int y = 1; y < n - 1; y += 7)
    for (int x = 1; x < n - 1; x += 5) {
      const float dhdx = 0.5f * (h.at(x + 1, y, 0) - h.at(x - 1, y, 0)), dhdy = 0.5f * (h.at(x, y + 1, 0) - h.at(x, y - 1, 0));
      // OpenGL: +Y is up the image, so a height rising down the image tilts the normal up (+Y).
      const Vec3f want = normalize(Vec3f(-strength * dhdx, strength * dhdy, 1));
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(gl.at(x, y, c), 0.5f * want[c] + 0.5f, 1e-6f);
      EXPECT_NEAR(dx.at(x, y, 1), 1 - gl.at(x, y, 1), 1e-6f);
      EXPECT_NEAR(dx.at(x, y, 0), gl.at(x, y, 0), 1e-6f);
    }
}

TEST(TextureTool, GuessesTheConventionFromTheCurl) {
  const Image gl = normal_map_from_height_image(height_field(64), 8, false);
  const Image dx = normal_map_from_height_image(height_field(64), 8, true);
  const ConventionGuess a = guess_normal_map_convention(gl), b = guess_normal_map_convention(dx);
  EXPECT_TRUE(a.decided());
  EXPECT_FALSE(a.directx);
  EXPECT_GT(a.confidence, 0.8);
  EXPECT_TRUE(b.decided());
  EXPECT_TRUE(b.directx);
  EXPECT_GT(b.confidence, 0.8);
  // A separable height field h = f(x) + g(y) has no mixed derivative: both readings are curl-free.
  const ConventionGuess c = guess_normal_map_convention(normal_map_from_height_image(height_field(64, true), 8, false));
  EXPECT_FALSE(c.decided()) << c.confidence;
}

TEST(TextureTool, CommandLine) {
  TempDir dir;
  write_png(dir.file("h.png"), height_field(64));
  auto r = run_cli("texture " + dir.file("h.png") + " --from-height --strength 8 -o " + dir.file("gl.png"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run_cli("texture " + dir.file("h.png") + " --from-height --strength 8 --convention directx -o " + dir.file("dx.png"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run_cli("texture " + dir.file("dx.png") + " --flip-green -o " + dir.file("back.png"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Image gl = read_image(dir.file("gl.png")), dx = read_image(dir.file("dx.png")), back = read_image(dir.file("back.png"));
  for (size_t i = 0; i < gl.pixels.size(); i += 3) {
    EXPECT_NEAR(dx.pixels[i + 1], 1 - gl.pixels[i + 1], 1.5f / 255) << i;
    EXPECT_NEAR(back.pixels[i + 1], gl.pixels[i + 1], 1.5f / 255) << i;
  }
  // The guess reads the written maps back.
  r = run_cli("texture " + dir.file("gl.png") + " --guess-convention");
  EXPECT_CONTAINS(r.output, "likely convention: OpenGL (+Y up)");
  r = run_cli("texture " + dir.file("dx.png") + " --guess-convention");
  EXPECT_CONTAINS(r.output, "likely convention: DirectX (-Y)");
  r = run_cli("texture " + dir.file("gl.png") + " --stats");
  EXPECT_CONTAINS(r.output, "two-channel: yes");
  EXPECT_CONTAINS(r.output, "blue <= 0.5: 0.0000 of texels");
  EXPECT_CONTAINS(r.output, "mean length: 1.00");
  // BC5 DDS: loads as BC5 and decodes within a degree (mean) of the PNG.
  r = run_cli("texture " + dir.file("gl.png") + " -o " + dir.file("gl.dds"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  Texture bc5 = make_texture(read_image_raw(dir.file("gl.dds")), TextureRole::Normal, "gl.dds");
  ASSERT_EQ(bc5.levels[0].format, PixelFormat::BC5);
  double sum = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      const Vec3f a = decode_normal_texel(Vec4f(gl.at(x, y, 0), gl.at(x, y, 1), gl.at(x, y, 2), 1), 3, 1, false);
      const Vec3f b = decode_normal_texel(bc5.texel(x, y), 3, 1, false);
      sum += std::acos(std::clamp(double(dot(a, b)), -1.0, 1.0)) * 180 / 3.14159265;
    }
  EXPECT_LT(sum / (64 * 64), 1.0);
  // Errors.
  r = run_cli("texture " + dir.file("gl.png"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_CONTAINS(r.output, "nothing to do");
  r = run_cli("texture " + dir.file("h.png") + " -o " + dir.file("x.png"));
  EXPECT_CONTAINS(r.output, "a normal map needs at least two channels");
  r = run_cli("texture " + dir.file("gl.png") + " -o " + dir.file("x.tif"));
  EXPECT_CONTAINS(r.output, "output must be .png (8-bit RGB) or .dds (BC5)");
  r = run_cli("texture " + dir.file("h.png") + " --from-height --convention up -o " + dir.file("x.png"));
  EXPECT_CONTAINS(r.output, "--convention: expected opengl or directx, got 'up'");
}

// A real baked map: the Khronos NormalTangentMirrorTest normal map (glTF, so OpenGL) is told
// apart from its green-flipped twin.
TEST(TextureTool, GuessOnTheKhronosNormalMap) {
  const std::string path = relief::test::test_data("gltf/NormalTangentMirrorTest/NormalTangentMirrorTest_Normal.png");
  ASSERT_TEST_DATA(path);
  Image map = read_image(path);
  const ConventionGuess gl = guess_normal_map_convention(map);
  EXPECT_FALSE(gl.directx);
  EXPECT_GT(gl.confidence, 0.9);
  for (size_t i = 1; i < map.pixels.size(); i += size_t(map.channels)) map.pixels[i] = 1 - map.pixels[i];
  const ConventionGuess dx = guess_normal_map_convention(map);
  EXPECT_TRUE(dx.directx);
  EXPECT_GT(dx.confidence, 0.9);
}

// relief view measures normal maps as a scene holds them (normal_map_stats of a Texture): the same
// figures as --stats on the file, up to the rounding of the blue channel the store drops.
TEST(TextureTool, StatsOfASceneTextureAreTheFilesStats) {
  const std::string path = relief::test::test_data("gltf/NormalTangentMirrorTest/NormalTangentMirrorTest_Normal.png");
  ASSERT_TEST_DATA(path);
  const RawImage raw = read_image_raw(path);
  const NormalMapStats file = normal_map_stats(raw);
  const Texture tex = make_texture(raw, TextureRole::Normal, "normal");
  ASSERT_TRUE(tex.reconstruct_z);
  const NormalMapStats scene = normal_map_stats(tex);
  EXPECT_EQ(scene.two_channel, file.two_channel);
  EXPECT_NEAR(scene.mean_length, file.mean_length, 1e-3);
  EXPECT_EQ(scene.convention.directx, file.convention.directx);
  EXPECT_NEAR(scene.convention.confidence, file.convention.confidence, 0.01);
  EXPECT_TRUE(scene.convention.decided());
}
