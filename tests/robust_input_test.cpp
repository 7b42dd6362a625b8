// Robustness: the loaders and image decoders on damaged and hostile inputs must either load or
// throw relief::Error with a one-line message naming the input, never crash, hang or allocate
// what a header merely claims. Every input is built in code; regression inputs found by fuzzing
// live in tests/regressions/ (each must give an error, not a crash).
#include <gtest/gtest.h>
#include <stb_image_write.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "relief/error.h"
#include "relief/image/image.h"
#include "relief/scene/load_scene.h"
#include "test_support.h"

namespace relief {
namespace {

using nlohmann::json;
using test::TempDir;
using Bytes = std::vector<uint8_t>;

constexpr int kFloat = 5126, kUShort = 5123;

#define EXPECT_CONTAINS(haystack, needle) \
  EXPECT_NE(std::string(haystack).find(needle), std::string::npos) << "'" << (haystack) << "' lacks '" << (needle) << "'"

// Limits small enough that nothing a mutated input claims can allocate much.
LoadOptions test_options() {
  LoadOptions o;
  o.max_image_dimension = 4096;
  o.max_image_pixels = uint64_t(1) << 22;
  o.max_buffer_bytes = uint64_t(1) << 26;
  o.max_accessor_count = uint64_t(1) << 20;
  o.max_triangles = uint64_t(1) << 20;
  return o;
}

Bytes png_bytes(int w, int h, int channels) {
  Bytes pixels(size_t(w) * h * channels);
  for (size_t i = 0; i < pixels.size(); ++i) pixels[i] = uint8_t(i * 29 + 7);
  Bytes out;
  stbi_write_png_to_func(
      [](void* ctx, void* data, int size) {
        auto* v = static_cast<Bytes*>(ctx);
        v->insert(v->end(), static_cast<uint8_t*>(data), static_cast<uint8_t*>(data) + size);
      },
      &out, w, h, channels, pixels.data(), w * channels);
  return out;
}

Bytes hdr_bytes(int w, int h) {
  std::vector<float> pixels(size_t(w) * h * 3);
  for (size_t i = 0; i < pixels.size(); ++i) pixels[i] = float(i % 17) * 0.25f;
  Bytes out;
  stbi_write_hdr_to_func(
      [](void* ctx, void* data, int size) {
        auto* v = static_cast<Bytes*>(ctx);
        v->insert(v->end(), static_cast<uint8_t*>(data), static_cast<uint8_t*>(data) + size);
      },
      &out, w, h, 3, pixels.data());
  return out;
}

Bytes read_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return Bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

void write_bytes(const std::string& path, const Bytes& bytes) {
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

Bytes exr_bytes(const TempDir& dir, int w, int h) {
  Image img(w, h, 3);
  for (size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = float(i % 13) * 0.5f;
  std::string path = dir.file("img.exr");
  write_exr(path, {{"", &img}});
  return read_bytes(path);
}

// A PNG signature and IHDR claiming w x h (stb reads the header without checking the CRC).
Bytes png_header_claiming(uint32_t w, uint32_t h) {
  Bytes b = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n', 0, 0, 0, 13, 'I', 'H', 'D', 'R'};
  for (uint32_t v : {w, h})
    for (int s = 24; s >= 0; s -= 8) b.push_back(uint8_t(v >> s));
  b.insert(b.end(), {8, 2, 0, 0, 0, 0, 0, 0, 0});  // 8-bit RGB, CRC
  b.insert(b.end(), {0, 0, 0, 0, 'I', 'E', 'N', 'D', 0xae, 0x42, 0x60, 0x82});
  return b;
}

// A small glTF: an indexed quad (two triangles) with normals and UVs, a material whose base colour
// texture is a PNG stored in a buffer view.
struct Asset {
  json doc;
  Bytes bin;

  Asset() {
    const std::vector<float> positions = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
    const std::vector<float> normals = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
    const std::vector<float> uvs = {0, 1, 1, 1, 1, 0, 0, 0};
    const std::vector<uint16_t> indices = {0, 1, 2, 0, 2, 3};
    doc = {{"asset", {{"version", "2.0"}}}};
    auto view = [&](const void* data, size_t size) {
      while (bin.size() % 4) bin.push_back(0);
      size_t offset = bin.size();
      bin.insert(bin.end(), static_cast<const uint8_t*>(data), static_cast<const uint8_t*>(data) + size);
      doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", size}});
      return int(doc["bufferViews"].size()) - 1;
    };
    auto accessor = [&](int v, int type, size_t count, const char* kind) {
      doc["accessors"].push_back({{"bufferView", v}, {"componentType", type}, {"count", count}, {"type", kind}});
      return int(doc["accessors"].size()) - 1;
    };
    int pos = accessor(view(positions.data(), positions.size() * 4), kFloat, 4, "VEC3");
    doc["accessors"][pos]["min"] = {0, 0, 0};
    doc["accessors"][pos]["max"] = {1, 1, 0};
    int nrm = accessor(view(normals.data(), normals.size() * 4), kFloat, 4, "VEC3");
    int uv = accessor(view(uvs.data(), uvs.size() * 4), kFloat, 4, "VEC2");
    int idx = accessor(view(indices.data(), indices.size() * 2), kUShort, 6, "SCALAR");
    Bytes png = png_bytes(8, 8, 3);
    int image_view = view(png.data(), png.size());
    doc["images"] = {{{"bufferView", image_view}, {"mimeType", "image/png"}}};
    doc["samplers"] = {json::object()};
    doc["textures"] = {{{"source", 0}, {"sampler", 0}}};
    doc["materials"] = {{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}, {"roughnessFactor", 0.5}}}}};
    doc["meshes"] = {{{"primitives",
                       {{{"attributes", {{"POSITION", pos}, {"NORMAL", nrm}, {"TEXCOORD_0", uv}}},
                         {"indices", idx},
                         {"material", 0}}}}}};
    doc["nodes"] = {{{"mesh", 0}}};
    doc["scenes"] = {{{"nodes", {0}}}};
    doc["scene"] = 0;
  }

  // GLB container (§4.4): 12-byte header, JSON chunk, BIN chunk.
  Bytes glb(const json& d) const {
    Bytes b = bin;
    while (b.size() % 4) b.push_back(0);
    json j = d;
    j["buffers"] = json::array({{{"byteLength", bin.size()}}});
    std::string text = j.dump();
    while (text.size() % 4) text += ' ';
    Bytes out;
    auto u32 = [&](uint32_t v) {
      for (int i = 0; i < 4; ++i) out.push_back(uint8_t(v >> (8 * i)));
    };
    u32(0x46546C67);
    u32(2);
    u32(uint32_t(12 + 8 + text.size() + 8 + b.size()));
    u32(uint32_t(text.size()));
    u32(0x4E4F534A);
    out.insert(out.end(), text.begin(), text.end());
    u32(uint32_t(b.size()));
    u32(0x004E4942);
    out.insert(out.end(), b.begin(), b.end());
    return out;
  }
  Bytes glb() const { return glb(doc); }
};

// Loads; returns "" on success or the relief::Error message. Any other exception fails the test.
std::string try_gltf(const Bytes& bytes, const std::string& name, const LoadOptions& o = test_options()) {
  try {
    load_gltf_from_memory(bytes.data(), bytes.size(), name, o);
    return {};
  } catch (const Error& e) {
    std::string m = e.what();
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    EXPECT_EQ(m.rfind(name, 0), 0u) << "message does not start with the file name: " << m;
    return m.empty() ? "(empty message)" : m;
  }
}

std::string try_obj(const std::string& text, const std::string& mtl, const LoadOptions& o = test_options()) {
  try {
    load_obj_from_memory(text, "mem.obj", o, [&](const std::string&, std::string* out) {
      *out = mtl;
      return true;
    });
    return {};
  } catch (const Error& e) {
    std::string m = e.what();
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    // The OBJ, or its material library where the problem is there (kObj's mtllib is m.mtl).
    EXPECT_TRUE(m.rfind("mem.obj", 0) == 0 || m.rfind("m.mtl: ", 0) == 0) << m;
    return m.empty() ? "(empty message)" : m;
  }
}

std::string try_image(const Bytes& bytes, const ImageLimits& limits = {64, 4096, 1 << 20}) {
  try {
    decode_image(bytes.data(), bytes.size(), "img", limits);
    return {};
  } catch (const Error& e) {
    std::string m = e.what();
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    EXPECT_EQ(m.rfind("img", 0), 0u) << m;
    return m.empty() ? "(empty message)" : m;
  }
}

// --- glTF ---------------------------------------------------------------------------------------

TEST(RobustGltf, TheAssetLoads) {
  Asset a;
  Bytes glb = a.glb();
  Scene s = load_gltf_from_memory(glb.data(), glb.size(), "asset.glb", test_options());
  ASSERT_EQ(s.meshes.size(), 1u);
  EXPECT_EQ(s.meshes[0].triangle_count(), 2u);
  ASSERT_EQ(s.textures.size(), 1u);
  EXPECT_EQ(s.textures[0].width(), 8);
  // And from a file.
  TempDir dir;
  write_bytes(dir.file("asset.glb"), glb);
  EXPECT_EQ(load_scene(dir.file("asset.glb")).meshes.size(), 1u);
}

TEST(RobustGltf, EveryTruncationIsAnError) {
  Asset a;
  Bytes glb = a.glb();
  for (size_t cut = 0; cut < glb.size(); cut += 64) {
    Bytes part(glb.begin(), glb.begin() + ptrdiff_t(cut));
    EXPECT_NE(try_gltf(part, "cut.glb"), "") << "truncated at " << cut << " of " << glb.size();
  }
  // The JSON text truncated too.
  json d = a.doc;
  d["buffers"] = json::array({{{"byteLength", a.bin.size()}, {"uri", "data:application/octet-stream;base64,AAAA"}}});
  std::string text = d.dump();
  for (size_t cut = 0; cut < text.size(); cut += 64) {
    Bytes part(text.begin(), text.begin() + ptrdiff_t(cut));
    EXPECT_NE(try_gltf(part, "cut.gltf"), "") << "truncated at " << cut;
  }
}

TEST(RobustGltf, FlippedBytesLoadOrFail) {
  Asset a;
  const Bytes glb = a.glb();
  std::mt19937 rng(12345);
  int loaded = 0, failed = 0;
  for (int trial = 0; trial < 1500; ++trial) {
    Bytes m = glb;
    const int flips = 1 + int(rng() % 4);
    for (int k = 0; k < flips; ++k) m[rng() % m.size()] ^= uint8_t(1u << (rng() % 8));
    (try_gltf(m, "flip.glb").empty() ? loaded : failed)++;
  }
  EXPECT_GT(loaded + failed, 0);
  // Whole bytes replaced by extremes inside the JSON chunk (numbers become huge, quotes vanish).
  for (size_t pos = 20; pos < glb.size(); pos += 7) {
    for (uint8_t v : {uint8_t(0), uint8_t('9'), uint8_t(0xff), uint8_t('-')}) {
      Bytes m = glb;
      m[pos] = v;
      try_gltf(m, "byte.glb");
    }
  }
}

std::string gltf_error(const json& doc, const LoadOptions& o = test_options()) {
  Asset a;
  std::string msg = try_gltf(a.glb(doc), "bad.glb", o);
  EXPECT_NE(msg, "") << "no error for " << doc.dump();
  return msg;
}

TEST(RobustGltf, HugeCountsAndOffsetsAreErrors) {
  Asset a;
  const uint64_t k2_40 = uint64_t(1) << 40;
  {
    json d = a.doc;
    d["accessors"][0]["count"] = k2_40;  // count * stride overflows nothing, but would be 12 TiB
    EXPECT_CONTAINS(gltf_error(d), "bad.glb: accessor 0 (POSITION of mesh 0) has 1099511627776 elements");
    d["accessors"][0].erase("bufferView");  // zeros of any length
    EXPECT_CONTAINS(gltf_error(d), "more than the limit");
    LoadOptions defaults;
    EXPECT_CONTAINS(gltf_error(d, defaults), "more than the limit of 268435456");
  }
  {
    // Under the accessor-count cap but without a buffer view: the zeros it stands for
    // (2^24 × 3 floats = 192 MiB) must still respect the buffer cap (64 MiB in test_options).
    json d = a.doc;
    d["accessors"][0]["count"] = uint64_t(1) << 24;
    d["accessors"][0].erase("bufferView");
    LoadOptions o = test_options();
    o.max_accessor_count = uint64_t(1) << 28;
    EXPECT_CONTAINS(gltf_error(d, o), "has no buffer view and 16777216 elements");
  }
  {
    json d = a.doc;
    d["accessors"][3]["count"] = uint64_t(1) << 62;  // indices: count * 2 overflows 63 bits
    d["bufferViews"][3]["byteStride"] = 4;
    EXPECT_CONTAINS(gltf_error(d), "bad.glb: accessor 3");
  }
  {
    json d = a.doc;
    d["bufferViews"][0]["byteLength"] = uint64_t(1) << 60;
    EXPECT_CONTAINS(gltf_error(d), "bad.glb: ");
    d["bufferViews"][0]["byteLength"] = UINT64_MAX;
    EXPECT_CONTAINS(gltf_error(d), "bad.glb: ");
  }
  for (json offset : {json(-4), json(UINT64_MAX), json(uint64_t(1) << 63), json(UINT64_MAX - 3)}) {
    json d = a.doc;
    d["bufferViews"][0]["byteOffset"] = offset;
    EXPECT_CONTAINS(gltf_error(d), "bad.glb: ");
    d = a.doc;
    d["accessors"][0]["byteOffset"] = offset;
    EXPECT_CONTAINS(gltf_error(d), "bad.glb: ");
    d = a.doc;
    d["bufferViews"][4]["byteOffset"] = offset;  // the image's view
    EXPECT_CONTAINS(gltf_error(d), "bad.glb: ");
  }
  {
    json e = a.doc;
    e["accessors"][0]["sparse"] = {{"count", 1 << 30},
                                   {"indices", {{"bufferView", 3}, {"componentType", 5123}}},
                                   {"values", {{"bufferView", 0}}}};
    EXPECT_CONTAINS(gltf_error(e), "bad.glb: accessor 0 (POSITION of mesh 0) sparse count");
  }
}

TEST(RobustGltf, HugeBufferByteLengthIsRefusedBeforeReading) {
  Asset a;
  json d = a.doc;
  d["buffers"] = json::array({{{"byteLength", uint64_t(1) << 50}, {"uri", "data:application/octet-stream;base64,AAAA"}}});
  std::string text = d.dump();
  std::string msg = try_gltf(Bytes(text.begin(), text.end()), "big.gltf");
  EXPECT_CONTAINS(msg, "big.gltf: buffer 0 byteLength 1125899906842624 is larger than the limit of");
}

TEST(RobustGltf, ImageHeaderClaimingHugeDimensionsIsAnError) {
  Asset a;
  Bytes png = png_header_claiming(100000, 100000);
  json d = a.doc;
  // The image now lives in a data: URI (a .gltf, the rest of the buffer as another data URI).
  auto b64 = [](const Bytes& data) { return test::base64(data); };
  d["images"] = {{{"uri", "data:image/png;base64," + b64(png)}}};
  d["buffers"] = json::array({{{"byteLength", a.bin.size()}, {"uri", "data:application/octet-stream;base64," + b64(a.bin)}}});
  std::string text = d.dump();
  LoadOptions defaults;
  std::string msg = try_gltf(Bytes(text.begin(), text.end()), "huge.gltf", defaults);
  EXPECT_CONTAINS(msg, "huge.gltf: image 0");
  EXPECT_CONTAINS(msg, "image is 100000x100000, larger than the limit of 32768 pixels per side");
  // The same header directly.
  EXPECT_CONTAINS(try_image(png, ImageLimits{}), "img: image is 100000x100000, larger than the limit of 32768");
  // Under the per-side limit but over the pixel limit.
  EXPECT_CONTAINS(try_image(png_header_claiming(30000, 30000), ImageLimits{}), "900000000 pixels), larger than the limit");
}

TEST(RobustGltf, HostileStructureIsAnError) {
  Asset a;
  {
    // JSON nested deeper than any asset needs (tinygltf's extras parser recurses).
    json d = a.doc;
    std::string text = d.dump();
    text.insert(text.size() - 1, ",\"extras\":" + std::string(100000, '[') + std::string(100000, ']'));
    EXPECT_CONTAINS(try_gltf(Bytes(text.begin(), text.end()), "deep.gltf"), "deep.gltf: JSON is nested deeper than");
  }
  {
    // A node DAG that doubles at every level: 2^60 instances.
    json d = a.doc;
    d["nodes"] = json::array();
    for (int i = 0; i < 60; ++i) d["nodes"].push_back({{"children", {i + 1, i + 1}}});
    d["nodes"].push_back({{"mesh", 0}});
    EXPECT_CONTAINS(gltf_error(d), "bad.glb: the ");
  }
  {
    // A chain deeper than the recursion allows.
    json d = a.doc;
    d["nodes"] = json::array();
    for (int i = 0; i < 5000; ++i) d["nodes"].push_back({{"children", {i + 1}}});
    d["nodes"].push_back({{"mesh", 0}});
    EXPECT_CONTAINS(gltf_error(d), "bad.glb: the node hierarchy is deeper than");
  }
  {
    // An image whose buffer view lies outside its buffer (tinygltf passes it through unchecked).
    json d = a.doc;
    d["bufferViews"][4]["byteLength"] = 1 << 20;
    EXPECT_CONTAINS(gltf_error(d), "bad.glb: image 0");
  }
  {
    // A BIN chunk whose length is 8 bytes more than the file holds (tinygltf 2.7 forgets the
    // chunk header in its check and would read past the end).
    Bytes glb = a.glb();
    uint32_t json_length;
    std::memcpy(&json_length, glb.data() + 12, 4);
    const size_t bin_header = 20 + json_length;
    uint32_t bin_length;
    std::memcpy(&bin_length, glb.data() + bin_header, 4);
    bin_length += 8;
    std::memcpy(glb.data() + bin_header, &bin_length, 4);
    EXPECT_CONTAINS(try_gltf(glb, "chunk.glb"), "chunk.glb: cannot load glTF file: not a valid GLB file: BIN chunk");
  }
}

// --- OBJ ----------------------------------------------------------------------------------------

const char* kObj =
    "# test\nmtllib m.mtl\no thing\n"
    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 0.5 1\n"
    "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
    "vn 0 0 1\nvn 0 1 0\n"
    "usemtl red\nf 1/1/1 2/2/1 3/3/1 4/4/1\n"
    "g second\nusemtl blue\nf -5/1/2 -4/2/2 -1/3/2\nf 1 2 5\nf 2 3 5 4 1\n";
const char* kMtl = "newmtl red\nKd 1 0 0\nNs 10\nnewmtl blue\nKd 0 0 1\nPr 0.3\nPm 1\nKe 0 0 0\n";

TEST(RobustObj, TheModelLoads) { EXPECT_EQ(try_obj(kObj, kMtl), ""); }

TEST(RobustObj, TruncationsLoadOrFail) {
  const std::string obj = kObj;
  for (size_t cut = 0; cut < obj.size(); cut += 8) try_obj(obj.substr(0, cut), kMtl);
  const std::string mtl = kMtl;
  for (size_t cut = 0; cut < mtl.size(); cut += 5) EXPECT_EQ(try_obj(obj, mtl.substr(0, cut)), "");
}

TEST(RobustObj, GarbageLoadsOrFails) {
  std::mt19937 rng(777);
  const std::string obj = kObj, mtl = kMtl;
  for (int trial = 0; trial < 1000; ++trial) {
    std::string o = obj, m = mtl;
    for (int k = 0; k < 4; ++k) o[rng() % o.size()] = char(rng() % 256);
    if (trial % 3 == 0) m[rng() % m.size()] = char(rng() % 256);
    try_obj(o, m);
  }
  std::string noise(4096, '\0');
  for (char& c : noise) c = char(rng() % 256);
  EXPECT_NE(try_obj(noise, noise), "");
}

TEST(RobustObj, TextureOptionValuesAreCheckedWhole) {
  // Every cut of a texture line with options, and every character of it replaced: loads (or fails
  // on the texture file, which does not exist) or names the MTL line; never a value taken for a
  // default. Options whose values lose a character mid-number stay numbers and load.
  const std::string head = std::string(kMtl) + "newmtl tex\nKd 1 1 1\n";  // the texture line is line 11
  const std::string line = "map_Kd -o 0.5 0.5 0 -s 2 2 1 -bm 0.3 -clamp on -texres 256 tex.png";
  for (size_t cut = 0; cut <= line.size(); ++cut) try_obj(kObj, head + line.substr(0, cut) + "\n");
  for (size_t i = 0; i < line.size(); ++i)
    for (char c : {'x', ' ', '-', '.'}) {
      std::string l = line;
      l[i] = c;
      try_obj(kObj, head + l + "\n");
    }
  EXPECT_EQ(try_obj(kObj, head + "map_Kd -o 0.5 0.5 zero tex.png\n"),
            "m.mtl: line 11: map_Kd option -o: expected a number, got 'zero'");
  EXPECT_EQ(try_obj(kObj, head + "map_Kd -clamp yes tex.png\n"),
            "m.mtl: line 11: map_Kd option -clamp: expected on or off, got 'yes'");
}

TEST(RobustObj, HugeIndicesAreErrors) {
  const std::string v = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  EXPECT_CONTAINS(try_obj(v + "f 1 2 99999999999\n", ""), "mem.obj: ");
  EXPECT_CONTAINS(try_obj(v + "f 1 2 2147483647\n", ""), "mem.obj: face 1");
  EXPECT_CONTAINS(try_obj(v + "f -99999999 1 2\n", ""), "mem.obj: ");
  EXPECT_CONTAINS(try_obj(v + "f 1/99999/1 2 3\n", ""), "mem.obj: ");
  EXPECT_CONTAINS(try_obj(v + "f 1//-2147483648 2 3\n", ""), "mem.obj: ");
  EXPECT_CONTAINS(try_obj("v 1e999 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", ""), "mem.obj: ");
}

// --- Images -------------------------------------------------------------------------------------

TEST(RobustImage, TruncatedImagesAreErrors) {
  TempDir dir;
  for (const Bytes& full : {png_bytes(16, 16, 4), hdr_bytes(16, 16), exr_bytes(dir, 16, 16)}) {
    ASSERT_EQ(try_image(full), "");
    for (size_t cut = 0; cut + 1 < full.size(); cut += std::max<size_t>(1, full.size() / 97)) {
      Bytes part(full.begin(), full.begin() + ptrdiff_t(cut));
      try_image(part);  // loads (stb tolerates some missing tails) or throws relief::Error
      if (cut < 24) EXPECT_NE(try_image(part), "") << "cut " << cut;
    }
  }
}

TEST(RobustImage, FlippedBytesLoadOrFail) {
  TempDir dir;
  std::mt19937 rng(99);
  for (const Bytes& full : {png_bytes(16, 16, 3), hdr_bytes(16, 16), exr_bytes(dir, 16, 16)}) {
    for (int trial = 0; trial < 300; ++trial) {
      Bytes m = full;
      for (int k = 0; k < 3; ++k) m[rng() % m.size()] ^= uint8_t(1u << (rng() % 8));
      try_image(m);
    }
  }
}

TEST(RobustImage, DimensionCaps) {
  TempDir dir;
  EXPECT_CONTAINS(try_image(png_bytes(100, 10, 3)), "img: image is 100x10, larger than the limit of 64 pixels per side");
  EXPECT_CONTAINS(try_image(png_bytes(64, 64, 3), ImageLimits{64, 1000, 1 << 20}), "(4096 pixels), larger than the limit of 1000");
  EXPECT_CONTAINS(try_image(hdr_bytes(100, 2)), "img: image is 100x2, larger than the limit of 64");
  EXPECT_CONTAINS(try_image(exr_bytes(dir, 100, 2)), "img: image is 100x2, larger than the limit of 64");
  // An EXR whose dataWindow claims 100000x100000: refused from the header.
  Bytes exr = exr_bytes(dir, 4, 4);
  const std::string key = std::string("dataWindow") + '\0' + "box2i" + '\0';
  auto it = std::search(exr.begin(), exr.end(), key.begin(), key.end());
  ASSERT_NE(it, exr.end());
  size_t box = size_t(it - exr.begin()) + key.size() + 4;
  int32_t window[4] = {0, 0, 99999, 99999};
  std::memcpy(exr.data() + box, window, 16);
  EXPECT_CONTAINS(try_image(exr, ImageLimits{}), "img: image is 100000x100000, larger than the limit of 32768");
  // A window whose corners overflow int arithmetic.
  int32_t wide[4] = {INT32_MIN, 0, INT32_MAX, 3};
  std::memcpy(exr.data() + box, wide, 16);
  EXPECT_CONTAINS(try_image(exr, ImageLimits{}), "img: image is 4294967296x4");
  // read_image refuses a file over the byte cap unread.
  write_bytes(dir.file("big.png"), png_bytes(32, 32, 3));
  try {
    read_image(dir.file("big.png"), ImageLimits{64, 4096, 16});
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_CONTAINS(e.what(), "larger than the limit of 16 bytes");
  }
}

// An EXR attribute whose length field disagrees with its type is refused from the header, before
// OpenEXR reads it by its type and then takes the next attribute from the wrong bytes (a fuzzer's
// render part with a 40-byte displayWindow made OpenEXR allocate gigabytes for a string).
TEST(RobustImage, ExrAttributeLengthsMustMatchTheirTypes) {
  TempDir dir;
  const Bytes good = exr_bytes(dir, 4, 4);
  ASSERT_EQ(try_image(good), "") << "the unmodified file loads";
  // The attribute's length field, after name\0 type\0.
  auto length_at = [&](const Bytes& b, const std::string& attr, const std::string& type) {
    const std::string key = attr + '\0' + type + '\0';
    auto it = std::search(b.begin(), b.end(), key.begin(), key.end());
    return it == b.end() ? size_t(0) : size_t(it - b.begin()) + key.size();
  };
  // A fixed-size type (box2i is 16 bytes) with a length of 24: the file is grown by 8 bytes there.
  const size_t display = length_at(good, "displayWindow", "box2i");
  ASSERT_NE(display, 0u);
  Bytes grown = good;
  const int32_t longer = 24;
  std::memcpy(grown.data() + display, &longer, 4);
  grown.insert(grown.begin() + ptrdiff_t(display + 4 + 16), 8, 0);
  EXPECT_CONTAINS(try_image(grown), "img: EXR attribute displayWindow (box2i) is 24 bytes, not 16");
  // A channel list whose declared length leaves bytes after its terminating empty name.
  const size_t channels = length_at(good, "channels", "chlist");
  ASSERT_NE(channels, 0u);
  int32_t chlist_length;
  std::memcpy(&chlist_length, good.data() + channels, 4);
  Bytes padded = good;
  const int32_t padded_length = chlist_length + 4;
  std::memcpy(padded.data() + channels, &padded_length, 4);
  padded.insert(padded.begin() + ptrdiff_t(channels + 4 + size_t(chlist_length)), 4, 0);
  EXPECT_CONTAINS(try_image(padded), "img: EXR attribute channels (chlist) does not fill its " +
                                         std::to_string(padded_length) + " bytes as its type says");
}

// --- Regression inputs (found by fuzzing) -------------------------------------------------------

TEST(RobustRegressions, CommittedInputsGiveErrorsNotCrashes) {
  std::filesystem::path folder = std::filesystem::path(__FILE__).parent_path() / "regressions";
  ASSERT_TEST_DATA(folder);
  int n = 0;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    const std::string path = entry.path().string(), ext = entry.path().extension().string();
    if (ext == ".md" || ext == ".txt") continue;
    ++n;
    Bytes bytes = read_bytes(path);
    try {
      if (ext == ".gltf" || ext == ".glb") load_gltf_from_memory(bytes.data(), bytes.size(), path, test_options());
      else if (ext == ".obj") load_obj_from_memory(std::string(bytes.begin(), bytes.end()), path, test_options());
      else decode_image(bytes.data(), bytes.size(), path, ImageLimits{4096, 1 << 22, 1 << 26});
      // Loading is allowed too (the input's problem was a crash, not a refusal).
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()).rfind(path, 0), 0u) << e.what();
    }
  }
  std::printf("  %d regression inputs\n", n);
}

}  // namespace
}  // namespace relief
