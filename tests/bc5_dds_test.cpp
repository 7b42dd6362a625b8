// BC4/BC5 block decoding (hand-built blocks, both endpoint orderings, every palette entry), BC5
// encode (stb_dxt) -> decode accuracy, the DDS reader (DX10 and legacy FourCC headers, and every
// kind of corrupt file), and DDS reached from glTF (MSFT_texture_dds) and OBJ/MTL.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>

#include "relief/error.h"
#include "relief/image/image.h"
#include "relief/render/renderer.h"
#include "relief/scene/demo_scene.h"
#include "relief/scene/load_scene.h"
#include "relief/shading/shading_frame.h"
#include "relief/image/bc5.h"
#include "relief/image/bc5_encode.h"
#include "relief/image/dds.h"
#include "relief/texture/texture.h"
#include "test_support.h"

using namespace relief;
using relief::test::TempDir;

namespace {

// A BC4 block from two endpoints and sixteen 3-bit indices (texel i's index at bits 3i of bytes 2..7).
std::array<uint8_t, 8> bc4_block(uint8_t r0, uint8_t r1, const int (&idx)[16]) {
  std::array<uint8_t, 8> b{};
  b[0] = r0;
  b[1] = r1;
  uint64_t bits = 0;
  for (int i = 0; i < 16; ++i) bits |= uint64_t(idx[i] & 7) << (3 * i);
  for (int k = 0; k < 6; ++k) b[2 + k] = uint8_t(bits >> (8 * k));
  return b;
}

constexpr int kRamp[16] = {0, 1, 2, 3, 4, 5, 6, 7, 7, 6, 5, 4, 3, 2, 1, 0};

void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary);
  f.write(bytes.data(), std::streamsize(bytes.size()));
}

// A smooth OpenGL-convention normal map (slopes up to ~40°), 8-bit RGB.
Image smooth_map(int size) {
  return normal_map_from_height(size, [](float x, float y) { return 0.03f * std::sin(6.2832f * x) * std::cos(6.2832f * y) + 0.02f * x; }, 1.f);
}

std::vector<uint8_t> rg8(const Image& img, bool flip_green) {
  std::vector<uint8_t> rg(size_t(img.width) * img.height * 2);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const float r = img.at(x, y, 0), g = flip_green ? 1.f - img.at(x, y, 1) : img.at(x, y, 1);
      rg[(size_t(y) * img.width + x) * 2] = uint8_t(std::lround(std::clamp(r, 0.f, 1.f) * 255));
      rg[(size_t(y) * img.width + x) * 2 + 1] = uint8_t(std::lround(std::clamp(g, 0.f, 1.f) * 255));
    }
  return rg;
}

std::string bc5_dds(const Image& img, bool flip_green) {
  const std::vector<uint8_t> blocks = bc::encode_bc_image(rg8(img, flip_green).data(), img.width, img.height, 2);
  return encode_dds(img.width, img.height, 2, blocks.data(), blocks.size());
}

std::string dds_error(const std::string& bytes, const ImageLimits& limits = {}) {
  try {
    decode_image_raw(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size(), "bad.dds", limits);
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    EXPECT_EQ(m.rfind("bad.dds: ", 0), 0u) << m;
    return m;
  }
  ADD_FAILURE() << "decoded a corrupt DDS";
  return "";
}

void set32(std::string& s, size_t at, uint32_t v) {
  for (int i = 0; i < 4; ++i) s[at + i] = char((v >> (8 * i)) & 0xff);
}

// A legacy (no DX10 header) DDS with the given FourCC and a 4x4 image's block(s).
std::string legacy_dds(const char* fourcc, size_t block_bytes) {
  std::vector<uint8_t> blocks(block_bytes, 0);
  std::string s = encode_dds(4, 4, 2, blocks.data(), 0);
  s.erase(128, 20);  // drop the DX10 header
  std::memcpy(&s[4 + 80], fourcc, 4);
  s.append(block_bytes, '\0');
  return s;
}

}  // namespace

TEST(Bc4, EightValuePaletteWhenRed0IsGreater) {
  const auto b = bc4_block(200, 10, kRamp);
  // p0 = 200, p1 = 10, p_i = ((8 - i)·200 + (i - 1)·10) / 7 for i = 2..7.
  const float want[8] = {200, 10, 1210.f / 7, 1020.f / 7, 830.f / 7, 640.f / 7, 450.f / 7, 260.f / 7};
  float out[16];
  bc::bc4_decode_block(b.data(), out);
  for (int i = 0; i < 16; ++i) EXPECT_NEAR(out[i] * 255, want[kRamp[i]], 1e-3f) << i;
}

TEST(Bc4, SixValuePaletteWithZeroAndOneWhenRed0IsNotGreater) {
  const auto b = bc4_block(10, 200, kRamp);
  // p0 = 10, p1 = 200, p_i = ((6 - i)·10 + (i - 1)·200) / 5 for i = 2..5, p6 = 0, p7 = 255.
  const float want[8] = {10, 200, 48, 86, 124, 162, 0, 255};
  float out[16];
  bc::bc4_decode_block(b.data(), out);
  for (int i = 0; i < 16; ++i) EXPECT_NEAR(out[i] * 255, want[kRamp[i]], 1e-3f) << i;
  // Equal endpoints are the six-value mode too: every interpolated entry is the endpoint.
  const auto e = bc4_block(77, 77, kRamp);
  bc::bc4_decode_block(e.data(), out);
  for (int i = 0; i < 16; ++i) EXPECT_NEAR(out[i] * 255, kRamp[i] == 6 ? 0.f : kRamp[i] == 7 ? 255.f : 77.f, 1e-3f) << i;
}

TEST(Bc5, RedAndGreenBlocksDecodeIndependently) {
  const int other[16] = {7, 7, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6, 6};
  const auto r = bc4_block(255, 0, kRamp), g = bc4_block(0, 255, other);
  uint8_t block[16];
  std::memcpy(block, r.data(), 8);
  std::memcpy(block + 8, g.data(), 8);
  float red[16], green[16];
  bc::bc5_decode_block(block, red, green);
  const float want_r[8] = {255, 0, 1530.f / 7, 1275.f / 7, 1020.f / 7, 765.f / 7, 510.f / 7, 255.f / 7};
  const float want_g[8] = {0, 255, 51, 102, 153, 204, 0, 255};
  for (int i = 0; i < 16; ++i) {
    EXPECT_NEAR(red[i] * 255, want_r[kRamp[i]], 1e-3f) << i;
    EXPECT_NEAR(green[i] * 255, want_g[other[i]], 1e-3f) << i;
  }
  // The image decoder puts texel (x, y) of the block at row y, column x.
  float img[32];
  bc::bc_decode_image(block, 4, 4, 2, img);
  for (int i = 0; i < 16; ++i) EXPECT_EQ(img[2 * i], red[i]);
}

TEST(Bc5, EncodeDecodeOfASmoothMapIsWithinOneDegree) {
  const Image map = smooth_map(64);
  const std::string dds = bc5_dds(map, false);
  RawImage raw = decode_image_raw(reinterpret_cast<const unsigned char*>(dds.data()), dds.size(), "n.dds");
  ASSERT_EQ(raw.format, PixelFormat::BC5);
  Texture t = make_texture(std::move(raw), TextureRole::Normal, "n.dds");
  ASSERT_TRUE(t.reconstruct_z);
  EXPECT_EQ(t.levels[0].bytes(), 64u * 64);  // one byte per texel
  double sum = 0, worst = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      const Vec3f want = normalize(Vec3f(2 * map.at(x, y, 0) - 1, 2 * map.at(x, y, 1) - 1, 2 * map.at(x, y, 2) - 1));
      const Vec3f got = decode_normal_texel(t.texel(x, y), 3, 1.f, false);
      const double a = std::acos(std::clamp(double(dot(want, got)), -1.0, 1.0)) * 180 / kPi;
      sum += a;
      worst = std::max(worst, a);
    }
  EXPECT_LT(sum / (64 * 64), 1.0);
  EXPECT_LT(worst, 5.0);
  EXPECT_GT(sum, 0.0);  // really lossy, really compared
}

TEST(Dds, HeadersAndOddSizes) {
  // 10 x 6: 3 x 2 blocks.
  std::vector<uint8_t> blocks(6 * 16);
  for (size_t i = 0; i < blocks.size(); ++i) blocks[i] = uint8_t(i * 13);
  const std::string dds = encode_dds(10, 6, 2, blocks.data(), blocks.size());
  RawImage raw = decode_image_raw(reinterpret_cast<const unsigned char*>(dds.data()), dds.size(), "a.dds");
  EXPECT_EQ(raw.width, 10);
  EXPECT_EQ(raw.height, 6);
  EXPECT_EQ(raw.channels, 2);
  EXPECT_EQ(raw.data, blocks);
  // Legacy FourCCs.
  for (const char* cc : {"ATI2", "BC5U"}) {
    const std::string s = legacy_dds(cc, 16);
    RawImage r = decode_image_raw(reinterpret_cast<const unsigned char*>(s.data()), s.size(), "l.dds");
    EXPECT_EQ(r.format, PixelFormat::BC5) << cc;
  }
  for (const char* cc : {"ATI1", "BC4U"}) {
    const std::string s = legacy_dds(cc, 8);
    RawImage r = decode_image_raw(reinterpret_cast<const unsigned char*>(s.data()), s.size(), "l.dds");
    EXPECT_EQ(r.format, PixelFormat::BC4) << cc;
  }
  // The float form decodes the blocks.
  Image f = decode_image(reinterpret_cast<const unsigned char*>(dds.data()), dds.size(), "a.dds");
  EXPECT_EQ(f.channels, 2);
  EXPECT_EQ(f.pixels.size(), 10u * 6 * 2);
}

TEST(Dds, CorruptFilesGiveOneLineErrors) {
  std::vector<uint8_t> blocks(16);
  const std::string good = encode_dds(4, 4, 2, blocks.data(), blocks.size());
  // Bad magic, through the file reader (a .dds file is read as DDS whatever its first bytes).
  TempDir dir;
  std::string bad = good;
  bad[3] = 'X';
  write_bytes(dir.file("bad.dds"), bad);
  try {
    read_image_raw(dir.file("bad.dds"));
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_CONTAINS(e.what(), "bad.dds: not a DDS file (no 'DDS ' magic)");
  }
  EXPECT_CONTAINS(dds_error(good.substr(0, 60)), "DDS header is truncated");
  EXPECT_CONTAINS(dds_error(good.substr(0, 140)), "DDS DX10 header is truncated");
  EXPECT_CONTAINS(dds_error(good.substr(0, good.size() - 1)), "DDS data is truncated: 4x4 BC5 needs 16 bytes of blocks, the file has 15");
  std::string s = good;
  set32(s, 4, 100);
  EXPECT_CONTAINS(dds_error(s), "DDS header size is 100, not 124");
  s = good;
  set32(s, 4 + 72, 31);
  EXPECT_CONTAINS(dds_error(s), "DDS pixel format size is 31, not 32");
  s = good;
  set32(s, 128, 71);  // DXGI_FORMAT_BC1_UNORM
  EXPECT_CONTAINS(dds_error(s), "DDS DXGI format 71 is not supported");
  s = good;
  set32(s, 128, kDxgiFormatBc5Snorm);
  EXPECT_CONTAINS(dds_error(s), "(signed BC4/BC5) is not supported");
  EXPECT_CONTAINS(dds_error(legacy_dds("DXT1", 16)), "DDS format 'DXT1' is not supported");
  s = good;
  set32(s, 4 + 108, 0x200);
  EXPECT_CONTAINS(dds_error(s), "DDS cube maps are not supported");
  s = good;
  set32(s, 128 + 12, 6);
  EXPECT_CONTAINS(dds_error(s), "DDS texture arrays (arraySize 6) are not supported");
  // Dimensions are checked against the limits before anything is allocated.
  s = good;
  set32(s, 4 + 8, 1u << 20);
  set32(s, 4 + 12, 1u << 20);
  EXPECT_CONTAINS(dds_error(s), "larger than the limit");
  s = good;
  set32(s, 4 + 12, 0);
  EXPECT_CONTAINS(dds_error(s), "image has no pixels");
}

TEST(Dds, ReachableFromObjAndGltf) {
  TempDir dir;
  write_bytes(dir.file("n.dds"), bc5_dds(smooth_map(16), false));
  write_png(dir.file("n.png"), smooth_map(16));
  relief::test::write_text_file(dir.file("q.mtl"), "newmtl m\nKd 1 1 1\nnorm n.dds\n");
  relief::test::write_text_file(dir.file("q.obj"), "mtllib q.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nusemtl m\nf 1/1 2/2 3/3\n");
  Scene obj = load_scene(dir.file("q.obj"));
  ASSERT_EQ(obj.textures.size(), 1u);
  EXPECT_EQ(obj.textures[0].levels[0].format, PixelFormat::BC5);

  // Positions, then UVs (a textured material needs its TEXCOORD_0, glTF 2.0 §5.33).
  const float data[15] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 1};
  std::vector<unsigned char> bin(reinterpret_cast<const unsigned char*>(data), reinterpret_cast<const unsigned char*>(data) + 60);
  const std::string gltf = R"({"asset":{"version":"2.0"},"extensionsUsed":["MSFT_texture_dds"],
    "buffers":[{"byteLength":60,"uri":"data:application/octet-stream;base64,)" + relief::test::base64(bin) + R"("}],
    "bufferViews":[{"buffer":0,"byteLength":36},{"buffer":0,"byteOffset":36,"byteLength":24}],
    "accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},
                 {"bufferView":1,"componentType":5126,"count":3,"type":"VEC2"}],
    "images":[{"uri":"n.png"},{"uri":"n.dds","mimeType":"image/vnd-ms.dds"}],
    "textures":[{"source":0,"extensions":{"MSFT_texture_dds":{"source":1}}}],
    "materials":[{"normalTexture":{"index":0}}],
    "meshes":[{"primitives":[{"attributes":{"POSITION":0,"TEXCOORD_0":1},"material":0}]}],
    "nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}],"scene":0})";
  relief::test::write_text_file(dir.file("a.gltf"), gltf);
  Scene g = load_scene(dir.file("a.gltf"));
  ASSERT_EQ(g.textures.size(), 1u);
  EXPECT_EQ(g.textures[0].levels[0].format, PixelFormat::BC5);
  EXPECT_TRUE(gltf_extension_supported("MSFT_texture_dds"));
}

// The issue's "done when": a DirectX-convention BC5 DDS gives the picture of the OpenGL PNG it
// came from (up to BC5's error), and visibly not without the convention.
TEST(Dds, DirectXBc5DdsRendersLikeTheOpenGlPng) {
  TempDir dir;
  const Image map = smooth_map(64);
  write_png(dir.file("gl.png"), map);
  write_bytes(dir.file("dx.dds"), bc5_dds(map, true));
  auto scene_with = [&](const std::string& name, const std::string& norm) {
    relief::test::write_text_file(dir.file(name + ".mtl"), "newmtl m\nKd 0.6 0.6 0.6\nKs 1 1 1\nPr 0.35\n" + norm + "\n");
    relief::test::write_text_file(dir.file(name + ".obj"), "mtllib " + name + ".mtl\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\n"
                                  "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\nusemtl m\nf 1/1/1 2/2/1 3/3/1 4/4/1\n");
    Scene s = load_scene(dir.file(name + ".obj"));
    PunctualLight l;
    l.type = PunctualLight::Type::Directional;
    l.direction = normalize(Vec3f(0.6f, -0.3f, -1));
    l.intensity = 3;
    s.lights.push_back(l);
    return s;
  };
  Camera cam;
  cam.yfov = 0.9f;
  cam.camera_to_world = Mat4::look_at({0, 0, 2}, {0, 0, 0}, {0, 1, 0});
  RenderSettings rs;
  rs.width = rs.height = 32;
  rs.spp = 4;
  rs.seed = 5;
  rs.progress = false;
  rs.path.max_depth = 1;
  auto render_of = [&](const Scene& s) { return render(s, cam, rs); };
  const Film gl = render_of(scene_with("gl", "norm gl.png"));
  const Film dx = render_of(scene_with("dx", "norm -convention directx dx.dds"));
  const Film wrong = render_of(scene_with("dxw", "norm dx.dds"));
  auto mean_diff = [&](const Film& a, const Film& b) {
    double d = 0;
    for (size_t i = 0; i < a.radiance.pixels.size(); ++i) d += std::fabs(a.radiance.pixels[i] - b.radiance.pixels[i]);
    return d / double(a.radiance.pixels.size());
  };
  double mean = 0;
  for (float v : gl.radiance.pixels) mean += v;
  mean /= double(gl.radiance.pixels.size());
  const double same = mean_diff(gl, dx), flipped = mean_diff(gl, wrong);
  EXPECT_LT(same, 0.02 * mean) << "mean " << mean;
  EXPECT_GT(flipped, 5 * same);
}
