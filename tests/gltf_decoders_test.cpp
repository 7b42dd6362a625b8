// Compressed and quantized glTF: KHR_mesh_quantization, EXT_meshopt_compression,
// KHR_draco_mesh_compression, EXT_texture_webp and KHR_texture_basisu.
//
// Two kinds of input. Files built here, value by value (every attribute type KHR_mesh_quantization
// allows and the ones it does not; meshopt streams and filters from meshoptimizer's encoders;
// Draco meshes from libdraco's encoder), whose decoded values are known exactly. And variants of
// the Khronos models in tests/data/gltf made by Debian's tools while the test runs
// (tests/gltf_variants.*), compared with the uncompressed model within the quantization step of
// each: the bounds are derived next to kBounds below and printed with what was measured.
#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/mesh/triangle_soup_mesh_builder.h>
#include <draco/point_cloud/point_cloud_builder.h>
#include <gtest/gtest.h>
#include <meshoptimizer.h>
#include <webp/encode.h>
#include <stb_image_write.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <unordered_map>
#include <vector>

#include "gltf_variants.h"
#include "relief/error.h"
#include "relief/image/image.h"
#include "relief/image/webp_decode.h"
#include "relief/mesh/mesh_tangents.h"
#include "relief/render/camera_rays.h"
#include "relief/render/renderer.h"
#include "relief/scene/load_scene.h"
#include "test_support.h"

namespace relief {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test::TempDir;
using Bytes = std::vector<uint8_t>;

constexpr int kByte = 5120, kUByte = 5121, kShort = 5122, kUShort = 5123, kUInt = 5125, kFloat = 5126;

// ---------------------------------------------------------------------------------------------
// A glTF document with one binary buffer, written as .gltf (data: URI) or .glb.

struct Gltf {
  json doc = {{"asset", {{"version", "2.0"}}}};
  Bytes bin;

  int view(const void* data, size_t size, size_t stride = 0) {
    while (bin.size() % 4) bin.push_back(0);
    const size_t offset = bin.size();
    bin.insert(bin.end(), static_cast<const uint8_t*>(data), static_cast<const uint8_t*>(data) + size);
    json v = {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", size}};
    if (stride) v["byteStride"] = stride;
    doc["bufferViews"].push_back(v);
    return int(doc["bufferViews"].size()) - 1;
  }
  int accessor(int view, int type, size_t count, const char* kind, bool normalized = false) {
    json a = {{"componentType", type}, {"count", count}, {"type", kind}};
    if (view >= 0) a["bufferView"] = view;
    if (normalized) a["normalized"] = true;
    doc["accessors"].push_back(a);
    return int(doc["accessors"].size()) - 1;
  }
  template <typename T>
  int values(const std::vector<T>& v, int type, const char* kind, int components, bool normalized = false,
             size_t stride = 0) {
    // Elements padded to `stride` bytes (vertex attributes start on 4-byte boundaries, §3.6.2.4).
    const size_t element = sizeof(T) * size_t(components), count = v.size() / size_t(components);
    if (stride == 0 || stride == element) return accessor(view(v.data(), v.size() * sizeof(T)), type, count, kind, normalized);
    Bytes padded(count * stride, 0);
    for (size_t e = 0; e < count; ++e) std::memcpy(&padded[e * stride], &v[e * size_t(components)], element);
    return accessor(view(padded.data(), padded.size(), stride), type, count, kind, normalized);
  }
  void add_primitive(json primitive, json node = json::object()) {
    doc["meshes"].push_back({{"primitives", json::array({primitive})}});
    node["mesh"] = doc["meshes"].size() - 1;
    doc["nodes"].push_back(node);
    doc["scenes"] = json::array({{{"nodes", json::array()}}});
    for (size_t i = 0; i < doc["nodes"].size(); ++i) doc["scenes"][0]["nodes"].push_back(i);
    doc["scene"] = 0;
  }
  void use(const char* extension, bool required) {
    doc["extensionsUsed"].push_back(extension);
    if (required) doc["extensionsRequired"].push_back(extension);
  }
  std::string write(const TempDir& dir, const std::string& name) const {
    json d = doc;
    if (!bin.empty()) d["buffers"].push_back({{"byteLength", bin.size()}, {"uri", "data:application/octet-stream;base64," + test::base64(bin)}});
    for (const json& extra : extra_buffers) d["buffers"].push_back(extra);
    const std::string path = dir.file(name);
    test::write_text_file(path, d.dump(1));
    return path;
  }
  std::string write_glb(const TempDir& dir, const std::string& name) const {
    json d = doc;
    d["buffers"].push_back({{"byteLength", bin.size()}});
    for (const json& extra : extra_buffers) d["buffers"].push_back(extra);
    const std::string path = dir.file(name);
    test::write_glb(path, d, bin);
    return path;
  }
  std::vector<json> extra_buffers;  // buffers 1, 2, ... (e.g. a meshopt fallback)
};

std::vector<uint32_t> triangle_indices() { return {0, 1, 2}; }

// ---------------------------------------------------------------------------------------------
// KHR_mesh_quantization: every attribute type it allows, decoded with glTF 2.0 §3.11's formulas.

// The §3.11 decoding of one integer code: f = c / (2^n - 1) unsigned, max(c / (2^(n-1) - 1), -1) signed.
double dequantized(int type, int64_t c, bool normalized) {
  if (!normalized) return double(c);
  switch (type) {
    case kByte: return std::max(double(c) / 127.0, -1.0);
    case kUByte: return double(c) / 255.0;
    case kShort: return std::max(double(c) / 32767.0, -1.0);
    case kUShort: return double(c) / 65535.0;
    default: return 0;
  }
}

// Three vertices' components as codes of `type`: (lo, 0, hi), (hi, lo, mid), (mid, hi, lo).
std::vector<int64_t> codes(int type) {
  int64_t lo = 0, hi = 0;
  switch (type) {
    case kByte: lo = -128, hi = 127; break;
    case kUByte: lo = 0, hi = 255; break;
    case kShort: lo = -32768, hi = 32767; break;
    case kUShort: lo = 0, hi = 65535; break;
  }
  const int64_t mid = (lo + hi) / 3;
  return {lo, 0, hi, hi, lo, mid, mid, hi, lo};
}

// The codes as the component type's bytes, `components` per element, padded to `stride`.
Bytes encode(int type, const std::vector<int64_t>& c, int components, size_t stride) {
  const size_t size = type == kByte || type == kUByte ? 1 : 2, count = c.size() / size_t(components);
  Bytes out(count * stride, 0);
  for (size_t e = 0; e < count; ++e)
    for (int k = 0; k < components; ++k) {
      const int64_t v = c[e * size_t(components) + size_t(k)];
      uint8_t* p = &out[e * stride + size_t(k) * size];
      if (size == 1) p[0] = uint8_t(v & 0xff);
      else {
        const uint16_t u = uint16_t(v & 0xffff);
        std::memcpy(p, &u, 2);
      }
    }
  return out;
}

size_t padded_stride(int type, int components) {
  const size_t size = type == kByte || type == kUByte ? 1 : 2;
  return (size * size_t(components) + 3) / 4 * 4;
}

const char* type_text(int type) {
  switch (type) {
    case kByte: return "byte";
    case kUByte: return "unsigned byte";
    case kShort: return "short";
    case kUShort: return "unsigned short";
    case kUInt: return "unsigned int";
    default: return "float";
  }
}

TEST(GltfQuantization, EveryPositionAndTexcoordTypeDecodesWithTheSpecFormulasThroughTheNodeTransform) {
  // One primitive per (type, normalized): POSITION and TEXCOORD_0 of that type, under a node whose
  // scale and translation dequantize it, as quantizing exporters write (gltfpack: the transform is
  // the quantization grid).
  TempDir dir;
  Gltf g;
  g.use("KHR_mesh_quantization", true);
  struct Case {
    int type;
    bool normalized;
  };
  std::vector<Case> cases;
  for (int type : {kByte, kUByte, kShort, kUShort})
    for (bool normalized : {false, true}) cases.push_back({type, normalized});
  const Vec3f scale{0.5f, 2.f, 0.25f}, translation{1.f, -2.f, 3.f};
  for (const Case& c : cases) {
    const std::vector<int64_t> pos = codes(c.type);
    std::vector<int64_t> uv;
    for (size_t v = 0; v < 3; ++v) uv.insert(uv.end(), {pos[3 * v], pos[3 * v + 2]});
    json prim;
    prim["attributes"]["POSITION"] =
        g.accessor(g.view(encode(c.type, pos, 3, padded_stride(c.type, 3)).data(), 3 * padded_stride(c.type, 3),
                          padded_stride(c.type, 3)),
                   c.type, 3, "VEC3", c.normalized);
    prim["attributes"]["TEXCOORD_0"] =
        g.accessor(g.view(encode(c.type, uv, 2, padded_stride(c.type, 2)).data(), 3 * padded_stride(c.type, 2),
                          padded_stride(c.type, 2)),
                   c.type, 3, "VEC2", c.normalized);
    prim["indices"] = g.values(triangle_indices(), kUInt, "SCALAR", 1);
    g.add_primitive(prim, {{"scale", {scale.x, scale.y, scale.z}}, {"translation", {translation.x, translation.y, translation.z}}});
  }
  for (const std::string& path : {g.write(dir, "quantized.gltf"), g.write_glb(dir, "quantized.glb")}) {
    const Scene scene = load_scene(path);
    ASSERT_EQ(scene.meshes.size(), cases.size()) << path;
    for (size_t m = 0; m < cases.size(); ++m) {
      const Case& c = cases[m];
      const std::vector<int64_t> pos = codes(c.type);
      const Mesh& mesh = scene.meshes[m];
      ASSERT_EQ(mesh.positions.size(), 3u);
      for (size_t v = 0; v < 3; ++v) {
        const std::string what = std::string(type_text(c.type)) + (c.normalized ? " normalized" : "") + " vertex " +
                                 std::to_string(v);
        for (int k = 0; k < 3; ++k) {
          const double expected = translation[k] + scale[k] * dequantized(c.type, pos[3 * v + size_t(k)], c.normalized);
          EXPECT_NEAR(mesh.positions[v][k], expected, 1e-6 * std::max(1.0, std::fabs(expected))) << what;
        }
        EXPECT_NEAR(mesh.uv0[v].x, dequantized(c.type, pos[3 * v], c.normalized), 1e-6 * std::max(1.0, std::fabs(double(pos[3 * v])))) << what;
        EXPECT_NEAR(mesh.uv0[v].y, dequantized(c.type, pos[3 * v + 2], c.normalized),
                    1e-6 * std::max(1.0, std::fabs(double(pos[3 * v + 2])))) << what;
      }
    }
  }
}

TEST(GltfQuantization, NormalsAndTangentsAsNormalizedByteAndShort) {
  TempDir dir;
  Gltf g;
  g.use("KHR_mesh_quantization", false);
  for (int type : {kByte, kShort}) {
    const int64_t m = type == kByte ? 127 : 32767;
    json prim;
    prim["attributes"]["POSITION"] = g.values(std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0}, kFloat, "VEC3", 3);
    // (1, 0, 0); (-1, 0, 0) from the code -2^(n-1), clamped to -1 (§3.11); (1, 1, 0) / √2.
    const std::vector<int64_t> n = {m, 0, 0, -m - 1, 0, 0, m / 2, m / 2, 0};
    prim["attributes"]["NORMAL"] =
        g.accessor(g.view(encode(type, n, 3, padded_stride(type, 3)).data(), 3 * padded_stride(type, 3), padded_stride(type, 3)),
                   type, 3, "VEC3", true);
    // Tangents along +Z (sign +1), -Y (sign -1 from the code -2^(n-1)), and (0, 1, 1)/√2 (sign +1).
    const std::vector<int64_t> t = {0, 0, m, m, 0, -m - 1, 0, -m - 1, 0, m / 3, m / 3, m};
    prim["attributes"]["TANGENT"] = g.accessor(g.view(encode(type, t, 4, padded_stride(type, 4)).data(),
                                                      3 * padded_stride(type, 4), padded_stride(type, 4)),
                                               type, 3, "VEC4", true);
    prim["indices"] = g.values(triangle_indices(), kUShort, "SCALAR", 1);
    g.add_primitive(prim);
  }
  const Scene scene = load_scene(g.write(dir, "normals.gltf"));
  ASSERT_EQ(scene.meshes.size(), 2u);
  for (const Mesh& mesh : scene.meshes) {
    const float r = 1 / std::sqrt(2.f);
    EXPECT_NEAR(mesh.normals[0].x, 1, 1e-6);
    EXPECT_NEAR(mesh.normals[1].x, -1, 1e-6);
    EXPECT_NEAR(mesh.normals[2].x, r, 1e-6);
    EXPECT_NEAR(mesh.normals[2].y, r, 1e-6);
    EXPECT_NEAR(mesh.tangents[0].z, 1, 1e-6);
    EXPECT_EQ(mesh.tangents[0].w, 1.f);
    EXPECT_NEAR(mesh.tangents[1].y, -1, 1e-6);
    EXPECT_EQ(mesh.tangents[1].w, -1.f);
    EXPECT_NEAR(mesh.tangents[2].y, r, 1e-6);
    EXPECT_NEAR(mesh.tangents[2].z, r, 1e-6);
    EXPECT_EQ(mesh.tangents[2].w, 1.f);
  }
}

// A one-triangle file whose `attribute` has component type `type` (normalized or not).
std::string file_with_attribute(const TempDir& dir, const std::string& attribute, int type, bool normalized,
                                bool quantization = true) {
  Gltf g;
  if (quantization) g.use("KHR_mesh_quantization", true);
  json prim;
  const int components = attribute == "TANGENT" ? 4 : attribute.rfind("TEXCOORD", 0) == 0 ? 2 : 3;
  const char* kind = components == 4 ? "VEC4" : components == 2 ? "VEC2" : "VEC3";
  prim["attributes"]["POSITION"] = g.values(std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0}, kFloat, "VEC3", 3);
  if (attribute == "TANGENT")  // (TANGENT is read with NORMAL only)
    prim["attributes"]["NORMAL"] = g.values(std::vector<float>{0, 0, 1, 0, 0, 1, 0, 0, 1}, kFloat, "VEC3", 3);
  const size_t size = type == kUInt ? 4 : type == kByte || type == kUByte ? 1 : 2;
  Bytes raw(3 * size_t(components) * size, 1);
  prim["attributes"][attribute] = g.accessor(g.view(raw.data(), raw.size()), type, 3, kind, normalized);
  g.add_primitive(prim);
  return g.write(dir, attribute + "_" + std::to_string(type) + (normalized ? "n" : "") + ".gltf");
}

TEST(GltfQuantization, TypesTheExtensionDoesNotAllowAreOneLineErrorsNamingTheAccessor) {
  TempDir dir;
  struct Bad {
    const char* attribute;
    int type;
    bool normalized;
  };
  // KHR_mesh_quantization's table: NORMAL/TANGENT only normalized byte/short (or float); POSITION and
  // TEXCOORD_n byte/short, signed or not (or float); unsigned int nowhere.
  const Bad bad[] = {{"NORMAL", kUByte, true}, {"NORMAL", kUShort, true}, {"NORMAL", kByte, false},
                     {"NORMAL", kShort, false}, {"TANGENT", kUByte, true}, {"TANGENT", kShort, false},
                     {"POSITION", kUInt, false}, {"TEXCOORD_0", kUInt, true}, {"TEXCOORD_0", kUInt, false}};
  for (const Bad& b : bad) {
    const std::string path = file_with_attribute(dir, b.attribute, b.type, b.normalized);
    const test::CommandResult r = test::run_cli("info '" + path + "'");
    const std::string accessor = b.attribute == std::string("TANGENT") ? "accessor 2 (" : "accessor 1 (";
    test::expect_one_line_error(r, {path + ": " + accessor + std::string(b.attribute) + " of mesh 0) has component type " +
                                        (b.normalized ? "normalized " : "") + type_text(b.type),
                                    std::string(b.attribute) + " must be float"});
  }
}

TEST(GltfQuantization, IntegerAttributesNeedTheExtensionInExtensionsUsed) {
  TempDir dir;
  // The same short POSITION loads with KHR_mesh_quantization and is refused without it, the error
  // saying which extension would allow it.
  EXPECT_NO_THROW(load_scene(file_with_attribute(dir, "NORMAL", kShort, true, true)));
  for (const char* attribute : {"POSITION", "NORMAL", "TEXCOORD_0"}) {
    const std::string path = file_with_attribute(dir, attribute, kShort, attribute != std::string("POSITION"), false);
    const std::string msg = test::load_error(path);
    EXPECT_CONTAINS(msg, path + ": accessor 1 (" + std::string(attribute) + " of mesh 0) has component type");
    EXPECT_CONTAINS(msg, "KHR_mesh_quantization, which the file does not list in extensionsUsed");
  }
}

// ---------------------------------------------------------------------------------------------
// EXT_meshopt_compression, from meshoptimizer's own encoders: every mode and filter.

// One compressed view: the bytes before the codec (`raw`, already filter-encoded), the bytes the
// view must decode to (`expected`: `raw` through the filter's decoder alone), and its extension.
struct MeshoptStream {
  Bytes raw, expected;
  size_t count = 0, stride = 0;
  std::string mode = "ATTRIBUTES", filter;
  Bytes encoded() const {
    Bytes out;
    if (mode == "ATTRIBUTES") {
      out.resize(meshopt_encodeVertexBufferBound(count, stride));
      out.resize(meshopt_encodeVertexBuffer(out.data(), out.size(), raw.data(), count, stride));
    } else {
      std::vector<unsigned> indices(count);
      for (size_t i = 0; i < count; ++i) {
        if (stride == 2) {
          uint16_t v;
          std::memcpy(&v, &raw[2 * i], 2);
          indices[i] = v;
        } else {
          std::memcpy(&indices[i], &raw[4 * i], 4);
        }
      }
      const bool triangles = mode == "TRIANGLES";
      out.resize(triangles ? meshopt_encodeIndexBufferBound(count, 64) : meshopt_encodeIndexSequenceBound(count, 64));
      out.resize(triangles ? meshopt_encodeIndexBuffer(out.data(), out.size(), indices.data(), count)
                           : meshopt_encodeIndexSequence(out.data(), out.size(), indices.data(), count));
    }
    return out;
  }
};

// Five vertices (not a multiple of 4: the filters' SIMD tails), a triangle strip over them (INDICES
// mode, unsigned int) and the same triangles as a list (TRIANGLES mode, unsigned short).
struct MeshoptCase {
  std::vector<float> positions = {0, 0, 0, 1, 0, 0.25f, 0, 1, -0.5f, 1, 1, 0.125f, 2, 0.5f, 3.75f};
  std::vector<float> normals;   // 4 per vertex (w unused)
  std::vector<float> quats;     // 4 per vertex: tangent xyz scaled, w the sign
  std::vector<uint16_t> uv = {0, 0, 65535, 0, 0, 65535, 65535, 65535, 32768, 16384};
  std::vector<uint32_t> strip = {0, 1, 2, 3, 4};
  std::vector<uint16_t> list = {0, 1, 2, 1, 3, 2, 2, 3, 4};  // the strip's triangles (§3.7.2.1 winding)
  std::map<std::string, MeshoptStream> streams;

  MeshoptCase() {
    for (int v = 0; v < 5; ++v) {
      const Vec3f n = normalize(Vec3f(std::sin(1.3f * v), std::cos(0.7f * v), 0.4f + 0.1f * v));
      normals.insert(normals.end(), {n.x, n.y, n.z, 0.f});
      // Unit quaternions whose largest component is positive (the encoding keeps that one's sign).
      const Vec3f t = normalize(Vec3f(0.3f + 0.1f * v, -0.2f, 0.1f)) * 0.6f;
      quats.insert(quats.end(), {t.x, t.y, t.z, v % 2 ? -0.8f : 0.8f});
      if (v % 2) for (int k = 0; k < 4; ++k) quats[size_t(4 * v + k)] = -quats[size_t(4 * v + k)];
    }
    // Each filtered stream: the filter's encoding of the values, and as expected bytes what the
    // library's own decoder gives back (the filters are lossy).
    const auto filtered = [&](const char* name, size_t stride, const char* filter, auto encode, auto decode) {
      MeshoptStream& st = streams[name];
      st.count = 5, st.stride = stride, st.filter = filter;
      st.raw.resize(5 * stride);
      encode(st.raw.data());
      st.expected = st.raw;
      decode(st.expected.data());
    };
    // POSITION: float VEC3, EXPONENTIAL (15-bit mantissas shared per vertex).
    filtered("POSITION", 12, "EXPONENTIAL", [&](void* d) { meshopt_encodeFilterExp(d, 5, 12, 15, positions.data()); },
             [](void* d) { meshopt_decodeFilterExp(d, 5, 12); });
    // NORMAL: normalized byte VEC3 in 4-byte elements, OCTAHEDRAL (8 bits).
    filtered("NORMAL", 4, "OCTAHEDRAL", [&](void* d) { meshopt_encodeFilterOct(d, 5, 4, 8, normals.data()); },
             [](void* d) { meshopt_decodeFilterOct(d, 5, 4); });
    // TANGENT: normalized short VEC4, QUATERNION (12 bits).
    filtered("TANGENT", 8, "QUATERNION", [&](void* d) { meshopt_encodeFilterQuat(d, 5, 8, 12, quats.data()); },
             [](void* d) { meshopt_decodeFilterQuat(d, 5, 8); });
    // TEXCOORD_0: normalized unsigned short VEC2, no filter.
    MeshoptStream& u = streams["TEXCOORD_0"];
    u.count = 5, u.stride = 4;
    u.raw.assign(reinterpret_cast<const uint8_t*>(uv.data()), reinterpret_cast<const uint8_t*>(uv.data()) + 20);
    u.expected = u.raw;
    MeshoptStream& s = streams["strip"];
    s.count = 5, s.stride = 4, s.mode = "INDICES";
    s.raw.assign(reinterpret_cast<const uint8_t*>(strip.data()), reinterpret_cast<const uint8_t*>(strip.data()) + 20);
    s.expected = s.raw;
    MeshoptStream& l = streams["list"];
    l.count = 9, l.stride = 2, l.mode = "TRIANGLES";
    l.raw.assign(reinterpret_cast<const uint8_t*>(list.data()), reinterpret_cast<const uint8_t*>(list.data()) + 18);
    // (The triangle codec keeps the triangles and their winding but may rotate their corners: the
    // bytes to expect are its decoder's.)
    l.expected.resize(18);
    const Bytes encoded = l.encoded();
    EXPECT_EQ(meshopt_decodeIndexBuffer(l.expected.data(), 9, 2, encoded.data(), encoded.size()), 0);
  }

  // Two primitives (strip and list) sharing the vertex streams. compressed: each view's bytes in
  // buffer 0 compressed, the views themselves in buffer 1 (the fallback); else plain views of the
  // expected bytes. `fallback` is buffer 1's JSON.
  Gltf file(bool compressed, json fallback = {{"extensions", {{"EXT_meshopt_compression", {{"fallback", true}}}}}}) const {
    Gltf g;
    std::map<std::string, int> view;
    size_t fallback_bytes = 0;
    for (const auto& [name, st] : streams) {
      if (!compressed) {
        view[name] = g.view(st.expected.data(), st.expected.size(), name == "strip" || name == "list" ? 0 : st.stride);
        continue;
      }
      const Bytes data = st.encoded();
      const int v = g.view(data.data(), data.size());
      json& jv = g.doc["bufferViews"][size_t(v)];
      json ext = {{"buffer", 0}, {"byteOffset", jv["byteOffset"]}, {"byteLength", data.size()}, {"byteStride", st.stride},
                  {"count", st.count}, {"mode", st.mode}};
      if (!st.filter.empty()) ext["filter"] = st.filter;
      jv = {{"buffer", 1}, {"byteOffset", fallback_bytes}, {"byteLength", st.expected.size()},
            {"extensions", {{"EXT_meshopt_compression", ext}}}};
      if (name != "strip" && name != "list") jv["byteStride"] = st.stride;
      fallback_bytes += (st.expected.size() + 3) / 4 * 4;
      view[name] = v;
    }
    if (compressed) {
      g.use("EXT_meshopt_compression", true);
      fallback["byteLength"] = fallback_bytes;
      g.extra_buffers.push_back(fallback);
    }
    json attributes = {{"POSITION", g.accessor(view["POSITION"], kFloat, 5, "VEC3")},
                       {"NORMAL", g.accessor(view["NORMAL"], kByte, 5, "VEC3", true)},
                       {"TANGENT", g.accessor(view["TANGENT"], kShort, 5, "VEC4", true)},
                       {"TEXCOORD_0", g.accessor(view["TEXCOORD_0"], kUShort, 5, "VEC2", true)}};
    g.use("KHR_mesh_quantization", true);
    g.add_primitive({{"attributes", attributes}, {"indices", g.accessor(view["strip"], kUInt, 5, "SCALAR")}, {"mode", 5}});
    g.add_primitive({{"attributes", attributes}, {"indices", g.accessor(view["list"], kUShort, 9, "SCALAR")}});
    return g;
  }
};

// The same triangle (a, b, c) as (a, b, c), (b, c, a) or (c, a, b): meshopt's triangle codec keeps
// the triangles and their winding, not always their first corner.
bool same_triangles(const std::vector<uint32_t>& a, const std::vector<uint32_t>& b) {
  if (a.size() != b.size()) return false;
  for (size_t t = 0; t + 2 < a.size(); t += 3) {
    bool rotated = false;
    for (int r = 0; r < 3; ++r) rotated = rotated || (a[t] == b[t + r] && a[t + 1] == b[t + (r + 1) % 3] && a[t + 2] == b[t + (r + 2) % 3]);
    if (!rotated) return false;
  }
  return true;
}

template <typename T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

void expect_same_meshes(const Scene& a, const Scene& b, const std::string& what, bool rotated_triangles = false) {
  ASSERT_EQ(a.meshes.size(), b.meshes.size()) << what;
  for (size_t m = 0; m < a.meshes.size(); ++m) {
    const Mesh &x = a.meshes[m], &y = b.meshes[m];
    if (rotated_triangles) EXPECT_TRUE(same_triangles(x.indices, y.indices)) << what << " mesh " << m;
    else EXPECT_EQ(x.indices, y.indices) << what << " mesh " << m;
    ASSERT_EQ(x.positions.size(), y.positions.size()) << what;
    ASSERT_EQ(x.normals.size(), y.normals.size()) << what;
    ASSERT_EQ(x.tangents.size(), y.tangents.size()) << what;
    ASSERT_EQ(x.uv0.size(), y.uv0.size()) << what;
    // Bit for bit: the same bytes read the same way.
    EXPECT_TRUE(same_bits(x.positions, y.positions)) << what;
    EXPECT_TRUE(same_bits(x.normals, y.normals)) << what;
    EXPECT_TRUE(same_bits(x.tangents, y.tangents)) << what;
    EXPECT_TRUE(same_bits(x.uv0, y.uv0)) << what;
  }
}

TEST(GltfMeshopt, EveryModeAndFilterDecodesToTheViewsBytes) {
  TempDir dir;
  const MeshoptCase c;
  const Scene plain = load_scene(c.file(false).write(dir, "plain.gltf"));
  // The same model, compressed: .gltf and .glb, the fallback buffer tagged (no uri), an untagged
  // placeholder without a uri, and a tagged one whose uri names a file that does not exist.
  const std::vector<std::pair<std::string, std::string>> files = {
      {"tagged .gltf", c.file(true).write(dir, "tagged.gltf")},
      {"tagged .glb", c.file(true).write_glb(dir, "tagged.glb")},
      {"placeholder .gltf", c.file(true, json::object()).write(dir, "placeholder.gltf")},
      {"placeholder .glb", c.file(true, json::object()).write_glb(dir, "placeholder.glb")},
      {"missing fallback file",
       c.file(true, {{"uri", "missing.bin"}, {"extensions", {{"EXT_meshopt_compression", {{"fallback", true}}}}}})
           .write(dir, "missing_fallback.gltf")}};
  for (const auto& [what, path] : files) expect_same_meshes(plain, load_scene(path), what);

  // And what those bytes mean: the strip's three triangles, the list's; vertices within each
  // filter's precision of the values encoded.
  ASSERT_EQ(plain.meshes.size(), 2u);
  const std::vector<uint32_t> strip_triangles = {0, 1, 2, 1, 3, 2, 2, 3, 4};
  EXPECT_EQ(plain.meshes[0].indices, strip_triangles);
  EXPECT_TRUE(same_triangles(strip_triangles, plain.meshes[1].indices));
  const Mesh& m = plain.meshes[1];
  for (size_t v = 0; v < 5; ++v) {
    // EXPONENTIAL: a 15-bit mantissa shared by the vertex's three components: error below 2^-14 of
    // the largest one.
    float largest = 0;
    for (int k = 0; k < 3; ++k) largest = std::max(largest, std::fabs(c.positions[3 * v + size_t(k)]));
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(m.positions[v][k], c.positions[3 * v + size_t(k)], largest * 0x1p-14f) << v;
    // OCTAHEDRAL (8 bits) then a normalized byte: within asin(√18 · 0.5/127) + asin(√3 · 0.5/127) ≈ 1.35°
    // (the bound derived for the gltfpack -cc variants below).
    const Vec3f n{c.normals[4 * v], c.normals[4 * v + 1], c.normals[4 * v + 2]};
    EXPECT_GT(dot(m.normals[v], n), std::cos(1.35 * test::kPiD / 180)) << v;
    // QUATERNION (12 bits): the tangent direction and its sign.
    const Vec3f q{c.quats[4 * v], c.quats[4 * v + 1], c.quats[4 * v + 2]};
    EXPECT_GT(dot(m.tangents[v].xyz(), normalize(q)), 0.999f) << v;
    EXPECT_EQ(m.tangents[v].w, c.quats[4 * v + 3] < 0 ? -1.f : 1.f) << v;
    EXPECT_NEAR(m.uv0[v].x, c.uv[2 * v] / 65535.f, 1e-7f);
    EXPECT_NEAR(m.uv0[v].y, c.uv[2 * v + 1] / 65535.f, 1e-7f);
  }
}

// The compressed file with one change to the JSON (applied to the .gltf's document).
std::string changed_meshopt_file(const TempDir& dir, const std::string& name, const std::function<void(json&)>& change) {
  const std::string path = MeshoptCase().file(true).write(dir, name);
  json doc = test::read_json(path);
  change(doc);
  test::write_json(path, doc);
  return path;
}

// The EXT_meshopt_compression object of the view holding `stream`'s data.
json& meshopt_ext(json& doc, int view) { return doc["bufferViews"][size_t(view)]["extensions"]["EXT_meshopt_compression"]; }

TEST(GltfMeshopt, BadStreamsAndObjectsAreOneLineErrorsThroughTheCli) {
  TempDir dir;
  // Views in MeshoptCase::streams' (map) order: NORMAL 0, POSITION 1, TANGENT 2, TEXCOORD_0 3, list 4, strip 5.
  struct Bad {
    const char* name;
    std::function<void(json&)> change;
    std::string message;
  };
  const std::vector<Bad> bad = {
      {"truncated", [](json& d) { meshopt_ext(d, 1)["byteLength"] = meshopt_ext(d, 1)["byteLength"].get<int>() - 9; },
       "buffer view 1: EXT_meshopt_compression: ATTRIBUTES stream does not decode"},
      {"truncated indices", [](json& d) { meshopt_ext(d, 4)["byteLength"] = 3; },
       "buffer view 4: EXT_meshopt_compression: TRIANGLES stream does not decode"},
      {"bad header", [](json& d) { meshopt_ext(d, 5)["byteOffset"] = meshopt_ext(d, 5)["byteOffset"].get<int>() + 1;
                                    meshopt_ext(d, 5)["byteLength"] = meshopt_ext(d, 5)["byteLength"].get<int>() - 1; },
       "buffer view 5: EXT_meshopt_compression: INDICES stream does not decode"},
      {"bad mode", [](json& d) { meshopt_ext(d, 3)["mode"] = "VERTICES"; },
       "buffer view 3: EXT_meshopt_compression mode is \"VERTICES\", not \"ATTRIBUTES\", \"TRIANGLES\" or \"INDICES\""},
      {"bad filter", [](json& d) { meshopt_ext(d, 3)["filter"] = "DELTA"; },
       "buffer view 3: EXT_meshopt_compression filter is \"DELTA\", not \"NONE\""},
      {"filter on indices", [](json& d) { meshopt_ext(d, 4)["filter"] = "OCTAHEDRAL"; },
       "buffer view 4: EXT_meshopt_compression: mode TRIANGLES takes no filter, not OCTAHEDRAL"},
      {"quaternion stride", [](json& d) { meshopt_ext(d, 3)["filter"] = "QUATERNION"; },
       "buffer view 3: EXT_meshopt_compression: filter QUATERNION needs byteStride 8, not 4"},
      {"wrong count", [](json& d) { meshopt_ext(d, 2)["count"] = 6; },
       "buffer view 2: EXT_meshopt_compression: count 6 × byteStride 8 is not the buffer view's byteLength 40"},
      {"stride mismatch", [](json& d) { d["bufferViews"][2]["byteStride"] = 12; },
       "buffer view 2: EXT_meshopt_compression: byteStride 8 differs from the buffer view's byteStride 12"},
      {"triangle count", [](json& d) { meshopt_ext(d, 4)["count"] = 8; d["bufferViews"][4]["byteLength"] = 16; },
       "buffer view 4: EXT_meshopt_compression: mode TRIANGLES needs a count divisible by 3, not 8"},
      {"count not an integer", [](json& d) { meshopt_ext(d, 0)["count"] = 5.0; },
       "buffer view 0: EXT_meshopt_compression count is 5.0, not a non-negative integer"},
      {"no mode", [](json& d) { meshopt_ext(d, 0).erase("mode"); }, "buffer view 0: EXT_meshopt_compression has no mode"},
      {"data outside its buffer", [](json& d) { meshopt_ext(d, 0)["byteOffset"] = 1 << 20; },
       "buffer view 0: EXT_meshopt_compression: bytes 1048576+"},
      {"data in the fallback", [](json& d) { meshopt_ext(d, 0)["buffer"] = 1; },
       "buffer view 0: EXT_meshopt_compression: its compressed data is in buffer 1, a fallback buffer without data"},
      {"fallback too small", [](json& d) { d["buffers"][1]["byteLength"] = 30; },
       "buffer view 1: EXT_meshopt_compression: the decoded view (bytes 20+60) does not fit in buffer 1 (byteLength 30, "
       "20 of them decoded by earlier views)"},
      {"fallback used by a plain view", [](json& d) { d["bufferViews"].push_back({{"buffer", 1}, {"byteLength", 4}}); },
       "buffer 1 is an EXT_meshopt_compression fallback buffer, but 1 buffer view(s) without EXT_meshopt_compression use it"},
  };
  for (const Bad& b : bad) {
    const std::string path = changed_meshopt_file(dir, std::string(b.name) + ".gltf", b.change);
    test::expect_one_line_error(test::run_cli("info '" + path + "'"), {path + ": " + b.message});
  }
}

// ---------------------------------------------------------------------------------------------
// KHR_draco_mesh_compression, from libdraco's own encoder.

// Four triangles over five corners (a pyramid without its base) with POSITION, NORMAL, TANGENT
// (float) and TEXCOORD_0 (unsigned short, normalized), Draco-encoded; and the stream decoded here
// by libdraco, whose point order and values the loader must reproduce.
struct DracoCase {
  Bytes stream;
  std::map<std::string, uint32_t> ids;  // attribute -> Draco unique id
  std::unique_ptr<draco::Mesh> decoded;
  size_t points = 0, faces = 0;

  explicit DracoCase(int position_bits = 0) {
    const Vec3f apex{0.5f, 0.5f, 1}, base[4] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    draco::TriangleSoupMeshBuilder b;
    b.Start(4);
    const int pos = b.AddAttribute(draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32);
    const int nrm = b.AddAttribute(draco::GeometryAttribute::NORMAL, 3, draco::DT_FLOAT32);
    const int tan = b.AddAttribute(draco::GeometryAttribute::GENERIC, 4, draco::DT_FLOAT32);
    const int uv = b.AddAttribute(draco::GeometryAttribute::TEX_COORD, 2, draco::DT_UINT16, true);
    for (int f = 0; f < 4; ++f) {
      const Vec3f p[3] = {base[f], base[(f + 1) % 4], apex};
      const Vec3f n = normalize(cross(p[1] - p[0], p[2] - p[0]));
      const float t[4] = {normalize(p[1] - p[0]).x, normalize(p[1] - p[0]).y, normalize(p[1] - p[0]).z, f % 2 ? -1.f : 1.f};
      uint16_t q[3][2];
      for (int k = 0; k < 3; ++k) q[k][0] = uint16_t(p[k].x * 65535), q[k][1] = uint16_t(p[k].y * 65535);
      b.SetAttributeValuesForFace(pos, draco::FaceIndex(f), &p[0], &p[1], &p[2]);
      b.SetAttributeValuesForFace(nrm, draco::FaceIndex(f), &n, &n, &n);
      b.SetAttributeValuesForFace(tan, draco::FaceIndex(f), t, t, t);
      b.SetAttributeValuesForFace(uv, draco::FaceIndex(f), q[0], q[1], q[2]);
    }
    std::unique_ptr<draco::Mesh> mesh = b.Finalize();
    draco::Encoder encoder;
    if (position_bits) encoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION, position_bits);
    draco::EncoderBuffer out;
    EXPECT_TRUE(encoder.EncodeMeshToBuffer(*mesh, &out).ok());
    stream.assign(out.data(), out.data() + out.size());
    draco::DecoderBuffer in;
    in.Init(out.data(), out.size());
    draco::Decoder decoder;
    auto result = decoder.DecodeMeshFromBuffer(&in);
    EXPECT_TRUE(result.ok());
    decoded = std::move(result).value();
    points = decoded->num_points();
    faces = decoded->num_faces();
    const char* names[] = {"POSITION", "NORMAL", "TANGENT", "TEXCOORD_0"};
    for (int a = 0; a < 4; ++a) ids[names[a]] = decoded->attribute(a)->unique_id();
  }

  // What libdraco decoded, per point: component k of attribute `name` as float.
  float value(const std::string& name, size_t point, int k) const {
    const draco::PointAttribute* a = decoded->GetAttributeByUniqueId(ids.at(name));
    float v[4] = {0, 0, 0, 0};
    a->ConvertValue<float>(a->mapped_index(draco::PointIndex(uint32_t(point))), int8_t(4), v);
    return v[k];
  }
  uint32_t index(size_t face, int corner) const { return decoded->face(draco::FaceIndex(uint32_t(face)))[corner].value(); }

  // The primitive: accessors without buffer views (the extension required), or with `fallback`
  // views of the decoded data (shifted by `fallback_offset` in x) and the extension only used.
  Gltf file(bool fallback = false, float fallback_offset = 0) const {
    Gltf g;
    g.use("KHR_draco_mesh_compression", !fallback);
    const int view = g.view(stream.data(), stream.size());
    auto data = [&](const std::string& name, int components) {
      std::vector<float> v;
      for (size_t i = 0; i < points; ++i)
        for (int k = 0; k < components; ++k) v.push_back(value(name, i, k) + (name == "POSITION" && k == 0 ? fallback_offset : 0));
      return g.view(v.data(), v.size() * 4);
    };
    std::vector<uint16_t> uv;
    for (size_t i = 0; i < points; ++i)
      for (int k = 0; k < 2; ++k) uv.push_back(uint16_t(std::lround(value("TEXCOORD_0", i, k) * 65535)));
    std::vector<uint8_t> indices;
    for (size_t f = 0; f < faces; ++f)
      for (int k = 0; k < 3; ++k) indices.push_back(uint8_t(index(f, k)));
    json attributes = {
        {"POSITION", g.accessor(fallback ? data("POSITION", 3) : -1, kFloat, points, "VEC3")},
        {"NORMAL", g.accessor(fallback ? data("NORMAL", 3) : -1, kFloat, points, "VEC3")},
        {"TANGENT", g.accessor(fallback ? data("TANGENT", 4) : -1, kFloat, points, "VEC4")},
        {"TEXCOORD_0", g.accessor(fallback ? g.view(uv.data(), uv.size() * 2) : -1, kUShort, points, "VEC2", true)}};
    json ext = {{"bufferView", view}, {"attributes", json::object()}};
    for (const auto& [name, id] : ids) ext["attributes"][name] = id;
    const int idx = g.accessor(fallback ? g.view(indices.data(), indices.size()) : -1, kUByte, 3 * faces, "SCALAR");
    g.add_primitive({{"attributes", attributes}, {"indices", idx}, {"extensions", {{"KHR_draco_mesh_compression", ext}}}});
    return g;
  }
};

// The loaded primitive is libdraco's decoded mesh, point for point.
void expect_draco_mesh(const Mesh& m, const DracoCase& c, const std::string& what, bool normal_bytes = false) {
  ASSERT_EQ(m.positions.size(), c.points) << what;
  ASSERT_EQ(m.indices.size(), 3 * c.faces) << what;
  for (size_t f = 0; f < c.faces; ++f)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(m.indices[3 * f + size_t(k)], c.index(f, k)) << what;
  for (size_t i = 0; i < c.points; ++i) {
    for (int k = 0; k < 3; ++k) EXPECT_EQ(m.positions[i][k], c.value("POSITION", i, k)) << what << " point " << i;
    Vec3f n{c.value("NORMAL", i, 0), c.value("NORMAL", i, 1), c.value("NORMAL", i, 2)};
    // A normalized byte accessor holds each float as its nearest code, round(f · 127).
    if (normal_bytes) n = Vec3f(std::round(n.x * 127) / 127, std::round(n.y * 127) / 127, std::round(n.z * 127) / 127);
    n = normalize(n);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(m.normals[i][k], n[k], 1e-6f) << what << " point " << i;
    EXPECT_EQ(m.tangents[i].w, c.value("TANGENT", i, 3) < 0 ? -1.f : 1.f) << what;
    EXPECT_NEAR(m.uv0[i].x, c.value("TEXCOORD_0", i, 0), 1e-7f) << what;
    EXPECT_NEAR(m.uv0[i].y, c.value("TEXCOORD_0", i, 1), 1e-7f) << what;
  }
}

TEST(GltfDraco, ThePrimitiveIsTheDecodedDracoMesh) {
  TempDir dir;
  for (int bits : {0, 11}) {  // float positions as stored, and quantized to 11 bits by the encoder
    const DracoCase c(bits);
    ASSERT_EQ(c.faces, 4u);
    const std::string what = bits ? "11-bit positions" : "float positions";
    expect_draco_mesh(load_scene(c.file().write(dir, "draco.gltf")).meshes.at(0), c, what);
    expect_draco_mesh(load_scene(c.file().write_glb(dir, "draco.glb")).meshes.at(0), c, what + " (GLB)");
    // The extension's accessors keep their own types: float normals into normalized bytes.
    Gltf g = c.file();
    g.use("KHR_mesh_quantization", true);
    g.doc["accessors"][1]["componentType"] = kByte;
    g.doc["accessors"][1]["normalized"] = true;
    expect_draco_mesh(load_scene(g.write(dir, "draco_bytes.gltf")).meshes.at(0), c, what + ", byte normals", true);
  }
}

TEST(GltfDraco, TheCompressedDataIsPreferredAndAFallbackServesWhenItIsBroken) {
  TempDir dir;
  const DracoCase c;
  // Uncompressed accessors that differ from the Draco data (x + 10): the Draco data is what loads.
  {
    const test::CommandResult r = test::run_cli("info '" + c.file(true, 10).write(dir, "both.gltf") + "'");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(r.output.find("warning"), std::string::npos) << r.output;
    expect_draco_mesh(load_scene(dir.file("both.gltf")).meshes.at(0), c, "with fallback");
  }
  // A broken stream with the fallback: one warning line, and the uncompressed accessors.
  Gltf g = c.file(true, 10);
  for (size_t i = 0; i < 8; ++i) g.bin[i] = 'X';  // (the Draco stream is view 0)
  const std::string path = g.write(dir, "broken.gltf");
  const test::CommandResult r = test::run_cli("info '" + path + "'");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_CONTAINS(r.output, "warning: " + path + ": mesh 0 primitive 0: KHR_draco_mesh_compression: the buffer view is not a "
                            "Draco stream");
  EXPECT_CONTAINS(r.output, "; reading the primitive's uncompressed accessors instead\n");
  const Mesh m = load_scene(path).meshes.at(0);
  for (size_t i = 0; i < c.points; ++i) EXPECT_EQ(m.positions[i].x, c.value("POSITION", i, 0) + 10);
  // The same broken stream without fallback data (the extension required) is an error.
  Gltf required = c.file();
  for (size_t i = 0; i < 8; ++i) required.bin[i] = 'X';
  const std::string required_path = required.write(dir, "broken_required.gltf");
  test::expect_one_line_error(test::run_cli("info '" + required_path + "'"),
                              {required_path + ": mesh 0 primitive 0: KHR_draco_mesh_compression: the buffer view is not a Draco stream"});
}

TEST(GltfDraco, BadStreamsCountsAndIdsAreOneLineErrorsThroughTheCli) {
  TempDir dir;
  const DracoCase c;
  // A point cloud where a mesh belongs.
  Bytes cloud;
  {
    draco::PointCloudBuilder b;
    b.Start(3);
    const int pos = b.AddAttribute(draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32);
    const float p[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    b.SetAttributeValuesForAllPoints(pos, p, 12);
    std::unique_ptr<draco::PointCloud> pc = b.Finalize(false);
    draco::Encoder encoder;
    draco::EncoderBuffer out;
    ASSERT_TRUE(encoder.EncodePointCloudToBuffer(*pc, &out).ok());
    cloud.assign(out.data(), out.data() + out.size());
  }
  struct Bad {
    const char* name;
    std::function<void(Gltf&)> change;
    std::string message;
  };
  const std::string points = std::to_string(c.points), faces = std::to_string(c.faces);
  const std::vector<Bad> bad = {
      {"truncated", [](Gltf& g) { g.doc["bufferViews"][0]["byteLength"] = g.doc["bufferViews"][0]["byteLength"].get<int>() / 2; },
       "the Draco stream does not decode"},
      {"point cloud", [&](Gltf& g) {
         std::copy(cloud.begin(), cloud.end(), g.bin.begin());
         g.doc["bufferViews"][0]["byteLength"] = cloud.size();
       }, "the Draco stream holds a point cloud, not a triangle mesh"},
      {"vertex count", [&](Gltf& g) { g.doc["accessors"][0]["count"] = c.points + 1; },
       "the Draco stream has " + points + " vertices but accessor 0 (POSITION) has count " + std::to_string(c.points + 1)},
      {"index count", [&](Gltf& g) { g.doc["accessors"][4]["count"] = 3 * c.faces + 3; },
       "the Draco stream has " + faces + " triangles (" + std::to_string(3 * c.faces) + " indices) but accessor 4 (indices) has count " +
           std::to_string(3 * c.faces + 3)},
      {"missing id", [](Gltf& g) { g.doc["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"]["attributes"]["NORMAL"] = 42; },
       "attribute NORMAL has id 42, which the Draco stream does not have (its ids: 0, 1, 2, 3)"},
      {"missing id of an attribute relief does not read",
       [](Gltf& g) { g.doc["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"]["attributes"]["COLOR_0"] = 7; },
       "attribute COLOR_0 has id 7, which the Draco stream does not have"},
      {"components", [](Gltf& g) { g.doc["accessors"][1]["type"] = "VEC2"; },
       "NORMAL (Draco id " + std::to_string(c.ids.at("NORMAL")) + ") has 3 components but accessor 1 has 2"},
      {"value range", [](Gltf& g) { g.doc["accessors"][3]["componentType"] = kUByte; g.use("KHR_mesh_quantization", true); },
       "TEXCOORD_0 (Draco id " + std::to_string(c.ids.at("TEXCOORD_0")) + ") value 32767 does not fit accessor 3's unsigned byte"},
      {"no such view", [](Gltf& g) { g.doc["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"]["bufferView"] = 9; },
       "bufferView 9 does not exist (the file has 1)"},
      {"fan", [](Gltf& g) { g.doc["meshes"][0]["primitives"][0]["mode"] = 6; },
       "mode 6; the extension allows TRIANGLES (4) or TRIANGLE_STRIP (5)"},
      {"no indices", [](Gltf& g) { g.doc["meshes"][0]["primitives"][0].erase("indices"); },
       "the primitive has no indices accessor for the Draco mesh's triangles"},
  };
  for (const Bad& b : bad) {
    Gltf g = c.file();
    b.change(g);
    const std::string path = g.write(dir, std::string(b.name) + ".gltf");
    test::expect_one_line_error(test::run_cli("info '" + path + "'"),
                                {path + ": mesh 0 primitive 0: KHR_draco_mesh_compression: " + b.message});
  }
  // Extension members of the wrong type: an error when required, else ignored with a warning.
  Gltf g = c.file();
  g.doc["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"]["bufferView"] = "0";
  const std::string path = g.write(dir, "string_view.gltf");
  test::expect_one_line_error(test::run_cli("info '" + path + "'"),
                              {path + ": mesh 0 primitive 0: KHR_draco_mesh_compression bufferView is \"0\", not a non-negative integer "
                                      "(KHR_draco_mesh_compression is in extensionsRequired)"});
}

// ---------------------------------------------------------------------------------------------
// The Khronos models through gltfpack, draco_transcoder and cwebp, against the uncompressed files.
//
// Bounds (per vertex, world space; each variant's numbers below):
// - An N-bit grid over an extent E (gltfpack -vp/-vt, Draco -qp/-qt: positions over the largest
//   side of the bounding box, texture coordinates over their range) rounds each component to the
//   nearest of 2^N - 1 steps: off by at most half a step, E / (2^N - 1) / 2.
// - A unit vector in N-bit signed normalized components (gltfpack -vn N; decoded by §3.11) has each
//   component off by at most e = 0.5 / (2^(N-1) - 1), the vector by √3·e: the direction by at most
//   asin(√3·e). (gltfpack stores tangents as bytes whatever -vn says: N is at most 8 for them.)
// - Octahedral encoding (meshopt's OCTAHEDRAL filter, gltfpack -cc; Draco's normals) with a half
//   step δ in the [-1, 1]² square: v = (x, y, 1 - |x| - |y|) (folded below the equator, also
//   1-Lipschitz) moves by at most √(δ² + δ² + (2δ)²) = √6·δ, and |v| >= 1/√3 on the octahedron, so
//   the direction moves by at most asin(√18·δ). meshopt's K-bit codes have δ = 0.5 / (2^(K-1) - 1)
//   and its decoder then stores the vector as 8-bit normalized bytes again (asin(√3·e) more);
//   Draco's q-bit codes span [0, 2^q - 2], δ = 1 / (2^q - 2).
// - Draco's tangents are quantized like a generic attribute over their range (2, from -1 to 1):
//   asin(√3 · 2 / (2^q - 1) / 2).
// Plus float rounding of the dequantization (a few ULPs: 2e-6 of the extent, 1e-5 rad).

double half_step(double extent, int bits) { return 0.5 * extent / (std::ldexp(1.0, bits) - 1); }
double snorm_angle(int bits) { return std::asin(std::sqrt(3.0) * 0.5 / (std::ldexp(1.0, bits - 1) - 1)); }
double octahedral_angle(double half) { return std::asin(std::sqrt(18.0) * half); }
double degrees(double radians) { return radians * 180 / test::kPiD; }

struct VertexBounds {
  double position = 0;  // per component, world units
  double normal = 0;    // radians
  double tangent = 0;   // radians
  double uv = 0;        // per component, after the variant's texture transform
};

struct Extents {
  double position = 0, uv = 0;  // the largest side of the bounds of the positions / of TEXCOORD_0
};
Extents extents(const Mesh& m) {
  Bounds3f b;
  for (const Vec3f& p : m.positions) b.extend(p);
  Vec2f lo{INFINITY, INFINITY}, hi{-INFINITY, -INFINITY};
  for (const Vec2f& t : m.uv0) lo = {std::min(lo.x, t.x), std::min(lo.y, t.y)}, hi = {std::max(hi.x, t.x), std::max(hi.y, t.y)};
  return {std::max({b.hi.x - b.lo.x, b.hi.y - b.lo.y, b.hi.z - b.lo.z}), std::max(hi.x - lo.x, hi.y - lo.y)};
}

// gltfpack -vp P -vt T -vn N (quantized positions, texture coordinates, normals and tangents).
VertexBounds gltfpack_bounds(const Extents& e, int p, int t, int n, bool octahedral = false) {
  VertexBounds b;
  b.position = half_step(e.position, p) + 2e-6 * e.position;
  b.uv = half_step(e.uv, t) + 2e-6;
  if (octahedral) {
    b.normal = b.tangent = octahedral_angle(0.5 / (std::ldexp(1.0, n - 1) - 1)) + snorm_angle(8) + 1e-5;
  } else {
    b.normal = snorm_angle(n) + 1e-5;
    b.tangent = snorm_angle(std::min(n, 8)) + 1e-5;
  }
  return b;
}

// draco_transcoder -qp P -qt T -qn N -qtg G.
VertexBounds draco_bounds(const Extents& e, int p, int t, int n, int g) {
  VertexBounds b;
  b.position = half_step(e.position, p) + 2e-6 * e.position;
  b.uv = half_step(e.uv, t) + 2e-6;
  b.normal = octahedral_angle(1 / (std::ldexp(1.0, n) - 2)) + 1e-5;
  b.tangent = std::asin(std::sqrt(3.0) * half_step(2, g)) + 1e-5;
  return b;
}

struct VertexDeviation {
  double position = 0, normal = 0, tangent = 0, uv = 0;  // the largest found
  size_t unmatched = 0;      // vertices of the original with no vertex of the variant within the bounds
  size_t extra = 0;          // vertices of the variant with no vertex of the original near them
  size_t sign_flips = 0;     // matched tangents of the other sign
  size_t missing_triangles = 0;
};

// The angle between two directions, in double and by atan2 (acos of a float dot product near 1
// cannot tell angles below ~0.03° apart).
double angle(Vec3f a, Vec3f b) {
  const double ax = a.x, ay = a.y, az = a.z, bx = b.x, by = b.y, bz = b.z;
  const double cx = ay * bz - az * by, cy = az * bx - ax * bz, cz = ax * by - ay * bx;
  return std::atan2(std::sqrt(cx * cx + cy * cy + cz * cz), ax * bx + ay * by + az * bz);
}

// Every vertex of `ref` is matched to the vertex of `var` that is nearest in all attributes among
// those within the position bound (a hash grid of cells twice that bound); every triangle of `ref`
// must be a triangle of `var` (same corners, same winding, any rotation).
VertexDeviation compare_meshes(const Mesh& ref, const Mesh& var, const TextureTransform& var_uv, const VertexBounds& b) {
  VertexDeviation d;
  const double cell = 2 * b.position;
  auto key = [&](Vec3f p, int dx, int dy, int dz) {
    const int64_t x = int64_t(std::floor(p.x / cell)) + dx, y = int64_t(std::floor(p.y / cell)) + dy,
                  z = int64_t(std::floor(p.z / cell)) + dz;
    return (x * 73856093) ^ (y * 19349663) ^ (z * 83492791);
  };
  std::unordered_map<int64_t, std::vector<uint32_t>> grid;
  for (uint32_t v = 0; v < var.positions.size(); ++v) grid[key(var.positions[v], 0, 0, 0)].push_back(v);
  auto near = [&](Vec3f p, auto visit) {
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          auto it = grid.find(key(p, dx, dy, dz));
          if (it == grid.end()) continue;
          for (uint32_t v : it->second) {
            const Vec3f q = var.positions[v];
            if (std::fabs(q.x - p.x) <= b.position && std::fabs(q.y - p.y) <= b.position && std::fabs(q.z - p.z) <= b.position)
              visit(v);
          }
        }
  };
  // Vertices of the variant that are the same in every attribute are one vertex (gltfpack and
  // Draco may keep duplicates the original has, or merge them).
  std::vector<uint32_t> same(var.positions.size());
  std::map<std::vector<float>, uint32_t> first;
  for (uint32_t v = 0; v < var.positions.size(); ++v) {
    std::vector<float> k = {var.positions[v].x, var.positions[v].y, var.positions[v].z};
    if (!var.normals.empty()) k.insert(k.end(), {var.normals[v].x, var.normals[v].y, var.normals[v].z});
    if (!var.tangents.empty()) k.insert(k.end(), {var.tangents[v].x, var.tangents[v].y, var.tangents[v].z, var.tangents[v].w});
    if (!var.uv0.empty()) k.insert(k.end(), {var.uv0[v].x, var.uv0[v].y});
    same[v] = first.emplace(k, v).first->second;
  }
  std::vector<uint32_t> match(ref.positions.size(), UINT32_MAX);
  for (uint32_t r = 0; r < ref.positions.size(); ++r) {
    double best = INFINITY;
    VertexDeviation best_d;
    near(ref.positions[r], [&](uint32_t v) {
      VertexDeviation e;
      for (int k = 0; k < 3; ++k) e.position = std::max(e.position, double(std::fabs(ref.positions[r][k] - var.positions[v][k])));
      if (!ref.normals.empty()) e.normal = angle(ref.normals[r], var.normals[v]);
      if (!ref.tangents.empty()) {
        e.tangent = angle(ref.tangents[r].xyz(), var.tangents[v].xyz());
        e.sign_flips = ref.tangents[r].w != var.tangents[v].w;
      }
      if (!ref.uv0.empty()) {
        const Vec2f t = var_uv.apply(var.uv0[v]);
        e.uv = std::max(std::fabs(t.x - ref.uv0[r].x), std::fabs(t.y - ref.uv0[r].y));
      }
      const double score = e.position / b.position + e.normal / b.normal + e.tangent / b.tangent + e.uv / b.uv + 10.0 * e.sign_flips;
      if (score < best) best = score, best_d = e, match[r] = same[v];
    });
    if (match[r] == UINT32_MAX) {
      ++d.unmatched;
      continue;
    }
    d.position = std::max(d.position, best_d.position);
    d.normal = std::max(d.normal, best_d.normal);
    d.tangent = std::max(d.tangent, best_d.tangent);
    d.uv = std::max(d.uv, best_d.uv);
    d.sign_flips += best_d.sign_flips;
  }
  // The variant's vertices are all the original's (Bounds3f-wide search the other way).
  std::unordered_map<int64_t, std::vector<uint32_t>> ref_grid;
  for (uint32_t r = 0; r < ref.positions.size(); ++r) ref_grid[key(ref.positions[r], 0, 0, 0)].push_back(r);
  for (uint32_t v = 0; v < var.positions.size(); ++v) {
    bool found = false;
    for (int dx = -1; dx <= 1 && !found; ++dx)
      for (int dy = -1; dy <= 1 && !found; ++dy)
        for (int dz = -1; dz <= 1 && !found; ++dz) {
          auto it = ref_grid.find(key(var.positions[v], dx, dy, dz));
          if (it == ref_grid.end()) continue;
          for (uint32_t r : it->second)
            found = found || (std::fabs(ref.positions[r].x - var.positions[v].x) <= b.position &&
                              std::fabs(ref.positions[r].y - var.positions[v].y) <= b.position &&
                              std::fabs(ref.positions[r].z - var.positions[v].z) <= b.position);
        }
    d.extra += !found;
  }
  // Triangles, as (smallest corner first) rotations of the matched corners.
  auto canonical = [](uint32_t a, uint32_t b2, uint32_t c) {
    if (b2 < a && b2 < c) return std::array<uint32_t, 3>{b2, c, a};
    if (c < a && c < b2) return std::array<uint32_t, 3>{c, a, b2};
    return std::array<uint32_t, 3>{a, b2, c};
  };
  std::set<std::array<uint32_t, 3>> triangles;
  for (size_t t = 0; t + 2 < var.indices.size(); t += 3)
    triangles.insert(canonical(same[var.indices[t]], same[var.indices[t + 1]], same[var.indices[t + 2]]));
  for (size_t t = 0; t + 2 < ref.indices.size(); t += 3) {
    const uint32_t a = match[ref.indices[t]], b2 = match[ref.indices[t + 1]], c = match[ref.indices[t + 2]];
    d.missing_triangles += a == UINT32_MAX || b2 == UINT32_MAX || c == UINT32_MAX || !triangles.count(canonical(a, b2, c));
  }
  return d;
}

// The first mesh of each scene (both models have one), compared within `b`; prints what was found.
void expect_within(const Scene& ref, const Scene& var, const VertexBounds& b, const std::string& what) {
  ASSERT_EQ(ref.meshes.size(), 1u);
  ASSERT_EQ(var.meshes.size(), 1u) << what;
  const Mesh &r = ref.meshes[0], &v = var.meshes[0];
  const TextureTransform& t = var.materials[size_t(v.material)].base_color_texture.transform;
  const VertexDeviation d = compare_meshes(r, v, t, b);
  std::printf("%s: %zu/%zu vertices, %zu/%zu triangles; largest deviation: position %.3g (bound %.3g), normal %.3f° (%.3f°), "
              "tangent %.3f° (%.3f°), uv %.3g (%.3g)\n",
              what.c_str(), v.positions.size(), r.positions.size(), v.triangle_count(), r.triangle_count(), d.position, b.position,
              degrees(d.normal), degrees(b.normal), degrees(d.tangent), degrees(b.tangent), d.uv, b.uv);
  EXPECT_EQ(v.triangle_count(), r.triangle_count()) << what;
  EXPECT_EQ(d.unmatched, 0u) << what;
  EXPECT_EQ(d.extra, 0u) << what;
  EXPECT_EQ(d.missing_triangles, 0u) << what;
  EXPECT_EQ(d.sign_flips, 0u) << what;
  EXPECT_LE(d.position, b.position) << what;
  EXPECT_LE(d.normal, b.normal) << what;
  EXPECT_LE(d.tangent, b.tangent) << what;
  EXPECT_LE(d.uv, b.uv) << what;
  EXPECT_EQ(r.normals.empty(), v.normals.empty()) << what;
  EXPECT_EQ(r.tangents.empty(), v.tangents.empty()) << what;
}

// --- The rendered image: the texture coordinates seen through each pixel ---------------------
//
// The camera ray of a pixel hits the variant's triangle at q; the original triangle's point with
// the same barycentrics, s, is within √3·δ (δ the position bound per component) of q, and the
// original surface's hit r on the same ray lies within |q - s|·(1 + 1/cos θ) of s, θ the angle
// between the ray and the surface normal. So the pixel's texture coordinates differ by at most
// e_uv + J·(1 + 1/cos θ)·√3·δ, J the largest rate of change of the coordinates per unit length
// over the original's triangles (the largest singular value of each triangle's uv Jacobian). The
// comparison takes the pixels whose 3×3 neighbourhood is covered in both images (no silhouette
// in reach of the shift) and whose surface faces the ray with cos θ >= 0.5: bound e_uv + 3√3·J·δ.

double largest_uv_rate(const Mesh& m) {
  double j = 0;
  for (size_t t = 0; t + 2 < m.indices.size(); t += 3) {
    const Vec3f p0 = m.positions[m.indices[t]], e1 = m.positions[m.indices[t + 1]] - p0, e2 = m.positions[m.indices[t + 2]] - p0;
    const Vec2f u0 = m.uv0[m.indices[t]], d1 = m.uv0[m.indices[t + 1]] - u0, d2 = m.uv0[m.indices[t + 2]] - u0;
    // A = D (GᵀG)⁻¹ Gᵀ maps an in-plane displacement to uv; its largest singular value² is the
    // largest eigenvalue of D (GᵀG)⁻¹ Dᵀ (2×2).
    const double g11 = dot(e1, e1), g12 = dot(e1, e2), g22 = dot(e2, e2), det = g11 * g22 - g12 * g12;
    if (!(det > 1e-18 * g11 * g22)) continue;  // degenerate: never hit
    const double i11 = g22 / det, i12 = -g12 / det, i22 = g11 / det;
    const double D[2][2] = {{d1.x, d2.x}, {d1.y, d2.y}};
    double M[2][2];
    for (int a = 0; a < 2; ++a)
      for (int c = 0; c < 2; ++c)
        M[a][c] = D[a][0] * (i11 * D[c][0] + i12 * D[c][1]) + D[a][1] * (i12 * D[c][0] + i22 * D[c][1]);
    const double tr = M[0][0] + M[1][1], dt = M[0][0] * M[1][1] - M[0][1] * M[1][0];
    j = std::max(j, std::sqrt(0.5 * tr + std::sqrt(std::max(0.0, 0.25 * tr * tr - dt))));
  }
  return j;
}

struct UvImageDeviation {
  double largest = 0, bound = 0;
  size_t pixels = 0, over = 0;
};

UvImageDeviation compare_uv_images(const Scene& ref, const Scene& var, const VertexBounds& b) {
  RenderSettings rs;
  rs.width = 320;
  rs.height = 256;
  rs.spp = 1;
  rs.seed = 3;
  rs.progress = false;
  rs.path.max_depth = 0;
  rs.aovs = {Aov::Uv, Aov::Normal, Aov::GeometricNormal};
  // One camera (the original's default) for both.
  const Camera camera = default_camera(ref.bounds(), float(rs.width) / rs.height);
  const Film a = render(ref, camera, rs), c = render(var, camera, rs);
  const TextureTransform& t = var.materials[size_t(var.meshes[0].material)].base_color_texture.transform;
  UvImageDeviation d;
  d.bound = b.uv + 3 * std::sqrt(3.0) * largest_uv_rate(ref.meshes[0]) * b.position;
  const CameraRays rays(camera, rs.width, rs.height);
  auto covered = [&](const Film& f, int x, int y) {
    return length(Vec3f(f.aovs[1].at(x, y, 0), f.aovs[1].at(x, y, 1), f.aovs[1].at(x, y, 2))) > 0.5f;
  };
  for (int y = 1; y + 1 < rs.height; ++y)
    for (int x = 1; x + 1 < rs.width; ++x) {
      bool inside = true;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) inside = inside && covered(a, x + dx, y + dy) && covered(c, x + dx, y + dy);
      const Vec3f ng{a.aovs[2].at(x, y, 0), a.aovs[2].at(x, y, 1), a.aovs[2].at(x, y, 2)};
      if (!inside || std::fabs(dot(ng, rays.generate(x + 0.5f, y + 0.5f).dir)) < 0.5f) continue;
      const Vec2f uv = t.apply({c.aovs[0].at(x, y, 0), c.aovs[0].at(x, y, 1)});
      const double e = std::max(std::fabs(uv.x - a.aovs[0].at(x, y, 0)), std::fabs(uv.y - a.aovs[0].at(x, y, 1)));
      d.largest = std::max(d.largest, e);
      d.over += e > d.bound;
      ++d.pixels;
    }
  return d;
}

void expect_same_image_within(const Scene& ref, const Scene& var, const VertexBounds& b, const std::string& what) {
  const UvImageDeviation d = compare_uv_images(ref, var, b);
  std::printf("%s: texture coordinates of %zu pixels: largest difference %.3g (bound %.3g), %zu over\n", what.c_str(), d.pixels,
              d.largest, d.bound, d.over);
  EXPECT_GT(d.pixels, 8000u) << what;  // (the models cover about a sixth of the image)
  EXPECT_EQ(d.over, 0u) << what;
}

struct Model {
  const char* name;
  std::string (*copy)(const TempDir&);
  const char* extension;
};
const Model kModels[] = {{"NormalTangentMirrorTest", test::copy_mirror_test, ".gltf"},
                         {"NormalTangentTest", test::copy_normal_tangent_test, ".glb"}};

// Every model through one tool at each of its settings: the tool's file loads and matches the
// original within the bounds of that setting's grids, in its vertices and in its image.
// encode(original, out, args) runs the tool; bounds(extents, variant) gives the grids' bounds.
template <class Variant, class Encode, class Bounds>
void expect_tool_variants_match(const char* tool, const char* prefix, const std::vector<Variant>& variants,
                                Encode encode, Bounds bounds) {
  for (const Model& model : kModels) {
    TempDir dir;
    const std::string original = model.copy(dir);
    const Scene ref = load_scene(original);
    const Extents e = extents(ref.meshes.at(0));
    for (size_t i = 0; i < variants.size(); ++i) {
      const Variant& v = variants[i];
      const std::string what = std::string(model.name) + " " + tool + " " + v.args;
      const std::string out = encode(original, dir.file(prefix + std::to_string(i) + model.extension), v.args);
      ASSERT_FALSE(out.empty()) << what;
      const Scene var = load_scene(out);
      const VertexBounds b = bounds(e, v);
      expect_within(ref, var, b, what);
      expect_same_image_within(ref, var, b, what);
    }
  }
}

TEST(GltfVariants, QuantizedModelsMatchTheOriginalWithinTheirGrids) {
  struct Variant {
    const char* args;
    int p, t, n;
  };
  // gltfpack's defaults are -vp 14 -vt 12 -vn 8; -vpn stores positions as normalized integers.
  const std::vector<Variant> variants = {{"", 14, 12, 8}, {"-vpn", 14, 12, 8}, {"-vp 16 -vt 16 -vn 16", 16, 16, 16},
                                         {"-vp 10 -vt 10 -vn 6", 10, 10, 6}};
  expect_tool_variants_match(
      "gltfpack", "q", variants,
      [](const std::string& in, const std::string& out, const char* args) { return test::gltfpack(in, out, args); },
      [](const Extents& e, const Variant& v) { return gltfpack_bounds(e, v.p, v.t, v.n); });
}

TEST(GltfVariants, MeshoptModelsDecodeToTheQuantizedModelsBytes) {
  for (const Model& model : kModels) {
    TempDir dir;
    const std::string original = model.copy(dir);
    const Scene ref = load_scene(original);
    const Scene quantized = load_scene(test::gltfpack(original, dir.file(std::string("q") + model.extension), ""));
    // -c (ATTRIBUTES and TRIANGLES, the fallback buffer a placeholder without uri) and -cf (a
    // fallback buffer file, which relief does not read: removed here) hold exactly the quantized
    // model's bytes; -cc adds the OCTAHEDRAL filter to normals and tangents.
    for (const char* args : {"-c", "-cf"}) {
      const std::string out = test::gltfpack(original, dir.file(std::string("c") + (args + 1) + model.extension), args);
      ASSERT_FALSE(out.empty());
      const json doc = fs::path(out).extension() == ".glb" ? test::read_glb(out).doc : test::read_json(out);
      ASSERT_TRUE(doc.dump().find("\"EXT_meshopt_compression\":{\"buffer\"") != std::string::npos) << args;
      if (std::string(args) == "-cf") {
        const std::string fallback = (fs::path(out).parent_path() / doc["buffers"][1]["uri"].get<std::string>()).string();
        ASSERT_TRUE(fs::remove(fallback)) << fallback;
      }
      expect_same_meshes(quantized, load_scene(out), std::string(model.name) + " gltfpack " + args, true);
    }
    const std::string cc = test::gltfpack(original, dir.file(std::string("cc") + model.extension), "-cc");
    const json doc = fs::path(cc).extension() == ".glb" ? test::read_glb(cc).doc : test::read_json(cc);
    EXPECT_NE(doc.dump().find("\"filter\":\"OCTAHEDRAL\""), std::string::npos);
    const Scene var = load_scene(cc);
    const VertexBounds b = gltfpack_bounds(extents(ref.meshes.at(0)), 14, 12, 8, true);
    expect_within(ref, var, b, std::string(model.name) + " gltfpack -cc");
    expect_same_image_within(ref, var, b, std::string(model.name) + " gltfpack -cc");
  }
}

TEST(GltfVariants, DracoModelsMatchTheOriginalWithinTheirGrids) {
  struct Variant {
    const char* args;
    int p, t, n, g;
  };
  // draco_transcoder's defaults are -qp 11 -qt 10 -qn 8 -qtg 8.
  const std::vector<Variant> variants = {{"", 11, 10, 8, 8}, {"-qp 16 -qt 14 -qn 12 -qtg 12", 16, 14, 12, 12}};
  expect_tool_variants_match(
      "draco_transcoder", "d", variants,
      [](const std::string& in, const std::string& out, const char* args) { return test::draco_transcoder(in, out, args); },
      [](const Extents& e, const Variant& v) { return draco_bounds(e, v.p, v.t, v.n, v.g); });
}

TEST(GltfVariants, DamagedToolOutputsAreOneLineErrorsThroughTheCli) {
  // The real streams of gltfpack -c and draco_transcoder, cut short or described wrongly.
  TempDir dir;
  const std::string original = test::copy_mirror_test(dir);
  const std::string meshopt = test::gltfpack(original, dir.file("c.gltf"), "-c");
  const std::string draco = test::draco_transcoder(original, dir.file("d.gltf"), "");
  ASSERT_FALSE(meshopt.empty());
  ASSERT_FALSE(draco.empty());
  struct Damage {
    std::string source, name;
    std::function<void(json&)> change;
    std::string message;
  };
  auto draco_ext = [](json& d) -> json& { return d["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"]; };
  const std::vector<Damage> damage = {
      {meshopt, "meshopt_truncated", [](json& d) {
         json& e = d["bufferViews"][1]["extensions"]["EXT_meshopt_compression"];
         e["byteLength"] = e["byteLength"].get<int>() - 8;
       }, "buffer view 1: EXT_meshopt_compression: ATTRIBUTES stream does not decode"},
      {meshopt, "meshopt_mode", [](json& d) { d["bufferViews"][4]["extensions"]["EXT_meshopt_compression"]["mode"] = "INDICES"; },
       "buffer view 4: EXT_meshopt_compression: INDICES stream does not decode"},  // (a TRIANGLES stream read as another mode)
      {draco, "draco_truncated", [&](json& d) {
         json& v = d["bufferViews"][draco_ext(d)["bufferView"].get<size_t>()];
         v["byteLength"] = v["byteLength"].get<int>() / 2;
       }, "mesh 0 primitive 0: KHR_draco_mesh_compression: the Draco stream does not decode"},
      {draco, "draco_count", [&](json& d) { d["accessors"][d["meshes"][0]["primitives"][0]["attributes"]["POSITION"].get<size_t>()]["count"] = 2771; },
       "mesh 0 primitive 0: KHR_draco_mesh_compression: the Draco stream has 2770 vertices but accessor 1 (POSITION) has count 2771"},
      {draco, "draco_id", [&](json& d) { draco_ext(d)["attributes"]["NORMAL"] = 99; },
       "mesh 0 primitive 0: KHR_draco_mesh_compression: attribute NORMAL has id 99, which the Draco stream does not have"},
  };
  for (const Damage& d : damage) {
    json doc = test::read_json(d.source);
    d.change(doc);
    const std::string path = dir.file(d.name + ".gltf");
    test::write_json(path, doc);
    test::expect_one_line_error(test::run_cli("info '" + path + "'"), {path + ": " + d.message});
  }
}

TEST(GltfVariants, TheTangentToolRefusesCompressedFilesAndReadsQuantizedOnes) {
  // relief tangents rewrites the file's own accessors: compressed data it would have to write back
  // is refused with one line; quantized accessors it reads as they are.
  TempDir dir;
  const std::string original = test::copy_mirror_test(dir);
  const std::string meshopt = test::gltfpack(original, dir.file("c.gltf"), "-c");
  const std::string draco = test::draco_transcoder(original, dir.file("d.gltf"), "");
  const std::string quantized = test::gltfpack(original, dir.file("q.gltf"), "");
  test::expect_one_line_error(test::run_cli("tangents --check '" + meshopt + "'"),
                              {meshopt + ": buffer view 0 is EXT_meshopt_compression data, which relief's tools do not read"});
  test::expect_one_line_error(test::run_cli("tangents --check '" + draco + "'"),
                              {draco + ": mesh 0 primitive 0 is KHR_draco_mesh_compression data, which relief's tools do not read"});
  const test::CommandResult r = test::run_cli("tangents --check '" + quantized + "'");
  EXPECT_EQ(r.exit_code, 0) << r.output;
}

TEST(GltfVariants, TheComparisonsCatchAShiftOfOneAndAHalfSteps) {
  // The two checks above fail for a decoder that is off by more than the grid allows: the quantized
  // model with its node moved by 1.5 position steps, and its texture transform by 1.5 uv steps.
  TempDir dir;
  const std::string original = test::copy_mirror_test(dir);
  const Scene ref = load_scene(original);
  const std::string out = test::gltfpack(original, dir.file("q.gltf"), "");
  ASSERT_FALSE(out.empty());
  const VertexBounds b = gltfpack_bounds(extents(ref.meshes.at(0)), 14, 12, 8);
  json doc = test::read_json(out);
  doc["nodes"][0]["translation"][0] = doc["nodes"][0]["translation"][0].get<double>() + 3 * half_step(extents(ref.meshes[0]).position, 14);
  test::write_json(out, doc);
  const Scene moved = load_scene(out);
  const VertexDeviation d = compare_meshes(ref.meshes[0], moved.meshes[0], moved.materials[0].base_color_texture.transform, b);
  EXPECT_TRUE(d.unmatched > 0 || d.position > b.position);
  Scene shifted = load_scene(test::gltfpack(original, dir.file("q2.gltf"), ""));
  shifted.materials[0].base_color_texture.transform.offset.x += float(3 * half_step(extents(ref.meshes[0]).uv, 12));
  EXPECT_GT(compare_meshes(ref.meshes[0], shifted.meshes[0], shifted.materials[0].base_color_texture.transform, b).uv, b.uv);
  EXPECT_GT(compare_uv_images(ref, shifted, b).over, 1000u);
}

// ---------------------------------------------------------------------------------------------
// EXT_texture_webp

// Radiance under a white sky, a few bounces: what the textures do to the picture.
Film render_radiance(const Scene& scene_in) {
  Scene scene = scene_in;
  prepare_tangents(scene, TangentSource::File);
  scene.environment.kind = Environment::Kind::Constant;
  scene.environment.color = Vec3f(1.f);
  RenderSettings rs;
  rs.width = 200;
  rs.height = 160;
  rs.spp = 2;
  rs.seed = 11;
  rs.progress = false;
  rs.path.max_depth = 3;
  return render(scene, default_camera(scene.bounds(), float(rs.width) / rs.height), rs);
}

TEST(GltfWebp, LosslessWebpTexturesRenderBitIdenticallyToThePngs) {
  for (const Model& model : kModels) {
    TempDir dir;
    const std::string original = model.copy(dir);
    const Film ref = render_radiance(load_scene(original));
    // WebP preferred, PNG as the fallback; and WebP only (EXT_texture_webp required).
    for (bool required : {false, true}) {
      const std::string what = std::string(model.name) + (required ? " WebP only" : " WebP with PNG fallback");
      const std::string out = test::webp_variant(original, dir.file(std::string("webp") + (required ? "_only" : "") + model.extension),
                                                 true, required);
      ASSERT_FALSE(out.empty()) << what;
      const Scene scene = load_scene(out);
      // The textures come from the WebP images (the ones after the three PNGs).
      for (const Texture& t : scene.textures)
        EXPECT_TRUE(t.name.find(".webp") != std::string::npos || t.name == "image 3" || t.name == "image 4" || t.name == "image 5")
            << what << ": " << t.name;
      const Film f = render_radiance(scene);
      EXPECT_TRUE(same_bits(f.radiance.pixels, ref.radiance.pixels)) << what;
    }
  }
}

TEST(GltfWebp, LossyWebpTexturesAreTheOnesRendered) {
  TempDir dir;
  const std::string original = test::copy_mirror_test(dir);
  const Scene png = load_scene(original);
  const Scene webp = load_scene(test::webp_variant(original, dir.file("lossy.gltf"), false, false));
  ASSERT_EQ(webp.textures.size(), png.textures.size());
  // Lossy texels differ from the PNG's somewhere, by little on average (cwebp -q 80).
  for (size_t i = 0; i < png.textures.size(); ++i) {
    const Texture &a = png.textures[i], &b = webp.textures[i];
    ASSERT_EQ(a.levels[0].width, b.levels[0].width);
    double sum = 0;
    int differ = 0, n = 0;
    for (int y = 0; y < a.levels[0].height; y += 7)
      for (int x = 0; x < a.levels[0].width; x += 7, ++n) {
        const Vec4f p = a.texel(x, y, 0), q = b.texel(x, y, 0);
        const double e = std::fabs(p.x - q.x) + std::fabs(p.y - q.y) + std::fabs(p.z - q.z);
        differ += e > 0;
        sum += e;
      }
    EXPECT_GT(differ, n / 100) << b.name;
    EXPECT_LT(sum / n, 0.05) << b.name;
  }
}

// A small WebP through libwebp's encoder: lossless, RGB or RGBA.
Bytes webp_bytes(int w, int h, int channels) {
  Bytes px(size_t(w) * h * channels);
  for (size_t i = 0; i < px.size(); ++i) px[i] = uint8_t(i * 37 + 11);
  uint8_t* out = nullptr;
  const size_t n = channels == 4 ? WebPEncodeLosslessRGBA(px.data(), w, h, w * 4, &out) : WebPEncodeLosslessRGB(px.data(), w, h, w * 3, &out);
  Bytes bytes(out, out + n);
  WebPFree(out);
  return bytes;
}

TEST(GltfWebp, DecodesRgbAndRgbaLosslesslyAndRefusesBadFiles) {
  for (int channels : {3, 4}) {
    const Bytes webp = webp_bytes(5, 3, channels);
    ASSERT_TRUE(has_webp_magic(webp.data(), webp.size()));
    const RawImage img = decode_image_raw(webp.data(), webp.size(), "t.webp");
    EXPECT_EQ(img.width, 5);
    EXPECT_EQ(img.height, 3);
    ASSERT_EQ(img.channels, channels);
    for (size_t i = 0; i < img.data.size(); ++i) EXPECT_EQ(img.data[i], uint8_t(i * 37 + 11)) << i;
  }
  const Bytes webp = webp_bytes(64, 48, 3);
  auto error = [](const Bytes& b, const ImageLimits& limits = {}) {
    try {
      decode_image_raw(b.data(), b.size(), "x.webp", limits);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_CONTAINS(error(Bytes(webp.begin(), webp.begin() + long(webp.size() / 2))), "x.webp: cannot decode WebP");
  Bytes corrupt = webp;
  for (size_t i = 30; i < corrupt.size(); ++i) corrupt[i] = uint8_t(corrupt[i] * 7 + 1);
  EXPECT_CONTAINS(error(corrupt), "x.webp: cannot decode WebP");
  ImageLimits small;
  small.max_dimension = 32;
  EXPECT_CONTAINS(error(webp, small), "x.webp: image is 64x48, larger than the limit of 32 pixels per side");
  EXPECT_CONTAINS(error(Bytes{'R', 'I', 'F', 'F', 0, 0, 0, 0, 'W', 'E', 'B', 'P'}), "x.webp: cannot decode WebP header");
}

TEST(GltfWebp, AnimatedWebpIsRefused) {
  TempDir dir;
  const std::string tool = test::program_path("img2webp", "webp");
  ASSERT_FALSE(tool.empty());
  Bytes px(16 * 16 * 3, 200);
  stbi_write_png(dir.file("a.png").c_str(), 16, 16, 3, px.data(), 48);
  px.assign(px.size(), 20);
  stbi_write_png(dir.file("b.png").c_str(), 16, 16, 3, px.data(), 48);
  ASSERT_TRUE(test::run_tool("'" + tool + "' -loop 0 '" + dir.file("a.png") + "' '" + dir.file("b.png") + "' -o '" + dir.file("anim.webp") + "'"));
  const Bytes anim = test::read_bytes(dir.file("anim.webp"));
  try {
    decode_image_raw(anim.data(), anim.size(), "anim.webp");
    ADD_FAILURE() << "animated WebP decoded";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "anim.webp: animated WebP images are not supported");
  }
}

// One textured triangle whose texture 0 has `texture` as its JSON (images: 0 a PNG, 1 `second`).
std::string textured_file(const TempDir& dir, const std::string& name, json texture, const Bytes& second,
                          const std::string& second_mime, std::vector<std::string> required = {}) {
  Gltf g;
  Bytes px(4 * 4 * 3, 128), png;
  stbi_write_png_to_func([](void* ctx, void* data, int size) {
    auto* v = static_cast<Bytes*>(ctx);
    v->insert(v->end(), static_cast<uint8_t*>(data), static_cast<uint8_t*>(data) + size);
  }, &png, 4, 4, 3, px.data(), 12);
  g.doc["images"].push_back({{"bufferView", g.view(png.data(), png.size())}, {"mimeType", "image/png"}});
  json image2 = {{"bufferView", g.view(second.data(), second.size())}};
  if (!second_mime.empty()) image2["mimeType"] = second_mime;
  g.doc["images"].push_back(image2);
  g.doc["textures"] = json::array({texture});
  g.doc["materials"] = {{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}};
  json prim;
  prim["attributes"]["POSITION"] = g.values(std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0}, kFloat, "VEC3", 3);
  prim["attributes"]["TEXCOORD_0"] = g.values(std::vector<float>{0, 0, 1, 0, 0, 1}, kFloat, "VEC2", 2);
  prim["material"] = 0;
  g.add_primitive(prim);
  for (const char* ext : {"EXT_texture_webp", "KHR_texture_basisu"})
    if (texture.dump().find(ext) != std::string::npos) g.use(ext, false);
  for (const std::string& r : required) g.doc["extensionsRequired"].push_back(r);
  return g.write(dir, name);
}

TEST(GltfWebp, BadWebpImagesAndReferencesAreOneLineErrorsThroughTheCli) {
  TempDir dir;
  const Bytes webp = webp_bytes(8, 8, 3);
  const json ext = {{"source", 0}, {"extensions", {{"EXT_texture_webp", {{"source", 1}}}}}};
  // The WebP is what the texture reads: a 8x8 RGB image (the PNG is 4x4).
  EXPECT_EQ(load_scene(textured_file(dir, "ok.gltf", ext, webp, "image/webp")).textures.at(0).levels[0].width, 8);
  struct Bad {
    const char* name;
    json texture;
    Bytes image;
    std::string mime, args, message;
  };
  const std::vector<Bad> bad = {
      {"truncated", ext, Bytes(webp.begin(), webp.begin() + 30), "image/webp", "", "image 1 (buffer view 1): cannot decode WebP"},
      {"not webp", ext, Bytes(64, 7), "image/webp", "", "image 1 (buffer view 1): mimeType is image/webp but the data is not WebP (no RIFF/WEBP header)"},
      {"too large", ext, webp_bytes(300, 20, 3), "image/webp", "--max-image-dimension 256",
       "image 1 (buffer view 1): image is 300x20, larger than the limit of 256 pixels per side"},
      {"no such image", {{"source", 0}, {"extensions", {{"EXT_texture_webp", {{"source", 5}}}}}}, webp, "image/webp", "",
       "texture 0 uses image 5 but the file has only 2"},
      {"no source", {{"source", 0}, {"extensions", {{"EXT_texture_webp", json::object()}}}}, webp, "image/webp", "",
       "texture 0 has an EXT_texture_webp extension without a source"},
  };
  for (const Bad& b : bad) {
    const std::string path = textured_file(dir, std::string(b.name) + ".gltf", b.texture, b.image, b.mime);
    test::expect_one_line_error(test::run_cli("info " + b.args + " '" + path + "'"), {path + ": " + b.message});
  }
}

// ---------------------------------------------------------------------------------------------
// KHR_texture_basisu: KTX2 images relief cannot decode.

Bytes ktx2_bytes() {
  // The KTX 2.0 file identifier, then a header's worth of zeros (relief never reads past the identifier).
  static const uint8_t identifier[12] = {0xAB, 'K', 'T', 'X', ' ', '2', '0', 0xBB, '\r', '\n', 0x1A, '\n'};
  Bytes b(80, 0);
  std::memcpy(b.data(), identifier, 12);
  return b;
}

TEST(GltfBasisu, ATextureWithItsOwnSourceUsesItWithOneWarning) {
  TempDir dir;
  const json texture = {{"source", 0}, {"extensions", {{"KHR_texture_basisu", {{"source", 1}}}}}};
  const std::string path = textured_file(dir, "fallback.gltf", texture, ktx2_bytes(), "image/ktx2");
  const test::CommandResult r = test::run_cli("info '" + path + "'");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_CONTAINS(r.output, "warning: " + path + ": texture 0: ignoring its KHR_texture_basisu (KTX2) image (image 1), which relief "
                            "cannot decode; using image 0\n");
  EXPECT_EQ(r.output.find("ignoring KHR_texture_basisu"), std::string::npos) << r.output;  // no second, generic warning
  EXPECT_EQ(load_scene(path).textures.at(0).levels[0].width, 4);
  // (A KTX2 file with no mimeType is known by its identifier, the same way.)
  EXPECT_EQ(test::run_cli("info '" + textured_file(dir, "no_mime.gltf", texture, ktx2_bytes(), "") + "'").exit_code, 0);
}

TEST(GltfBasisu, KtxOnlyTexturesAreOneLineErrorsSayingHowToConvert) {
  TempDir dir;
  const std::string how = "convert the file's KTX2 textures to PNG/JPEG/WebP, e.g. with gltfpack without -tc, or KTX-Software's ktx extract";
  const std::string only = textured_file(dir, "only.gltf", {{"extensions", {{"KHR_texture_basisu", {{"source", 1}}}}}}, ktx2_bytes(), "image/ktx2");
  test::expect_one_line_error(test::run_cli("info '" + only + "'"),
                              {only + ": texture 0 has only a KHR_texture_basisu (KTX2) image (image 1), which relief cannot decode: " + how});
  const std::string required = textured_file(dir, "required.gltf", {{"source", 0}, {"extensions", {{"KHR_texture_basisu", {{"source", 1}}}}}},
                                             ktx2_bytes(), "image/ktx2", {"KHR_texture_basisu"});
  test::expect_one_line_error(test::run_cli("info '" + required + "'"),
                              {required + ": unsupported required extension KHR_texture_basisu: its KTX2 (Basis Universal) textures "
                                          "cannot be decoded by relief; " + how});
  const std::string plain = textured_file(dir, "plain.gltf", {{"source", 1}}, ktx2_bytes(), "image/ktx2");
  test::expect_one_line_error(test::run_cli("info '" + plain + "'"),
                              {plain + ": image 1 (buffer view 1): a KTX2 image (KHR_texture_basisu), which relief cannot decode: " + how});
}

}  // namespace
}  // namespace relief
