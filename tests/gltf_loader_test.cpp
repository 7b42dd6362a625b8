// glTF loader tests: every input is built in code (JSON with data: URIs or external files, GLB),
// plus the two Khronos sample models in tests/data/gltf.
#include <gtest/gtest.h>
#include <stb_image_write.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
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

constexpr int kFloat = 5126, kUByte = 5121, kUShort = 5123, kUInt = 5125;

using test::base64;

void write_bytes(const std::string& path, const std::vector<uint8_t>& bytes) {
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

// An RGB(A) PNG in memory.
std::vector<uint8_t> png_bytes(int w, int h, int channels, const std::vector<uint8_t>& pixels) {
  std::vector<uint8_t> out;
  stbi_write_png_to_func(
      [](void* ctx, void* data, int size) {
        auto* v = static_cast<std::vector<uint8_t>*>(ctx);
        v->insert(v->end(), static_cast<uint8_t*>(data), static_cast<uint8_t*>(data) + size);
      },
      &out, w, h, channels, pixels.data(), w * channels);
  return out;
}

// Builds a glTF document with one binary buffer.
struct Gltf {
  json doc = {{"asset", {{"version", "2.0"}}}};
  std::vector<uint8_t> bin;

  template <typename T>
  int view(const std::vector<T>& data, size_t stride = 0) {
    while (bin.size() % 4) bin.push_back(0);
    size_t offset = bin.size();
    const auto* p = reinterpret_cast<const uint8_t*>(data.data());
    bin.insert(bin.end(), p, p + data.size() * sizeof(T));
    json v = {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", data.size() * sizeof(T)}};
    if (stride) v["byteStride"] = stride;
    doc["bufferViews"].push_back(v);
    return int(doc["bufferViews"].size()) - 1;
  }
  int accessor(int view, int component_type, size_t count, const char* type, size_t byte_offset = 0,
               bool normalized = false) {
    json a = {{"bufferView", view}, {"componentType", component_type}, {"count", count}, {"type", type}};
    if (byte_offset) a["byteOffset"] = byte_offset;
    if (normalized) a["normalized"] = true;
    doc["accessors"].push_back(a);
    return int(doc["accessors"].size()) - 1;
  }
  int floats(const std::vector<float>& v, const char* type, int components) {
    return accessor(view(v), kFloat, v.size() / components, type);
  }
  // A mesh with one primitive; returns the mesh index.
  int mesh(json primitive) {
    doc["meshes"].push_back({{"primitives", json::array({primitive})}});
    return int(doc["meshes"].size()) - 1;
  }
  int node(json n) {
    doc["nodes"].push_back(n);
    return int(doc["nodes"].size()) - 1;
  }
  void scene(std::vector<int> roots) {
    doc["scenes"] = json::array({{{"nodes", roots}}});
    doc["scene"] = 0;
  }
  json buffer_json(const std::string& uri) const { return {{"byteLength", bin.size()}, {"uri", uri}}; }

  // .gltf with the buffer as a data: URI (or an external file when external_bin is given).
  std::string write(const TempDir& dir, const std::string& name, const std::string& external_bin = "") {
    json d = doc;
    if (!bin.empty()) {
      if (external_bin.empty()) {
        d["buffers"] = json::array({buffer_json("data:application/octet-stream;base64," + base64(bin))});
      } else {
        write_bytes(dir.file(external_bin), bin);
        d["buffers"] = json::array({buffer_json(external_bin)});
      }
    }
    std::string path = dir.file(name);
    test::write_text_file(path, d.dump(1));
    return path;
  }

  // GLB container (glTF 2.0 §4.4): 12-byte header, JSON chunk, BIN chunk.
  std::string write_glb(const TempDir& dir, const std::string& name) {
    json d = doc;
    std::vector<uint8_t> b = bin;
    while (b.size() % 4) b.push_back(0);
    if (!b.empty()) d["buffers"] = json::array({{{"byteLength", bin.size()}}});
    std::string text = d.dump();
    while (text.size() % 4) text += ' ';
    std::vector<uint8_t> out;
    auto u32 = [&](uint32_t v) {
      for (int i = 0; i < 4; ++i) out.push_back(uint8_t(v >> (8 * i)));
    };
    uint32_t total = 12 + 8 + uint32_t(text.size()) + (b.empty() ? 0 : 8 + uint32_t(b.size()));
    u32(0x46546C67);
    u32(2);
    u32(total);
    u32(uint32_t(text.size()));
    u32(0x4E4F534A);
    out.insert(out.end(), text.begin(), text.end());
    if (!b.empty()) {
      u32(uint32_t(b.size()));
      u32(0x004E4942);
      out.insert(out.end(), b.begin(), b.end());
    }
    std::string path = dir.file(name);
    write_bytes(path, out);
    return path;
  }
};

// One triangle in the XY plane, counter-clockwise seen from +Z, normal +Z, tangent +X.
json triangle(Gltf& g, bool with_normal = true, bool with_tangent = true) {
  json attrs;
  attrs["POSITION"] = g.floats({0, 0, 0, 1, 0, 0, 0, 1, 0}, "VEC3", 3);
  if (with_normal) attrs["NORMAL"] = g.floats({0, 0, 1, 0, 0, 1, 0, 0, 1}, "VEC3", 3);
  if (with_tangent) attrs["TANGENT"] = g.floats({1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1}, "VEC4", 4);
  return {{"attributes", attrs}};
}

void expect_near(Vec3f a, Vec3f b, float eps = 1e-5f) {
  EXPECT_NEAR(a.x, b.x, eps);
  EXPECT_NEAR(a.y, b.y, eps);
  EXPECT_NEAR(a.z, b.z, eps);
}

// Runs the loader, expecting an error; returns its message.
using test::load_error;

// ---------------------------------------------------------------------------------------------

TEST(GltfLoader, TrsHierarchyGivesWorldPositions) {
  TempDir dir;
  Gltf g;
  int mesh = g.mesh(triangle(g));
  // child: T(0,1,0) * S(2); parent: T(10,0,0) * R(90° about Z).
  int child = g.node({{"mesh", mesh}, {"translation", {0, 1, 0}}, {"scale", {2, 2, 2}}});
  const double s = std::sqrt(0.5);
  int parent = g.node({{"children", {child}}, {"translation", {10, 0, 0}}, {"rotation", {0, 0, s, s}}});
  g.scene({parent});
  Scene scene = load_scene(g.write(dir, "trs.gltf"));
  ASSERT_EQ(scene.meshes.size(), 1u);
  const Mesh& m = scene.meshes[0];
  // (1,0,0) -> S: (2,0,0) -> T: (2,1,0) -> R: (-1,2,0) -> T: (9,2,0)
  expect_near(m.positions[0], {9, 0, 0});
  expect_near(m.positions[1], {9, 2, 0});
  expect_near(m.positions[2], {7, 0, 0});
  expect_near(m.normals[0], {0, 0, 1});
  expect_near(m.tangents[0].xyz(), {0, 1, 0});  // +X rotated 90° about Z
  EXPECT_EQ(m.tangents[0].w, 1.f);
  EXPECT_EQ(m.indices, (std::vector<uint32_t>{0, 1, 2}));
  EXPECT_EQ(scene.source, dir.file("trs.gltf"));
}

TEST(GltfLoader, MatrixNodesComposeParentTimesChild) {
  TempDir dir;
  Gltf g;
  int mesh = g.mesh(triangle(g));
  // Column-major: parent scales X by 3 and translates by (1,2,3); child translates by (1,0,0).
  int child = g.node({{"mesh", mesh}, {"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 1, 0, 0, 1}}});
  int parent = g.node({{"children", {child}}, {"matrix", {3, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 1, 2, 3, 1}}});
  g.scene({parent});
  Scene scene = load_scene(g.write(dir, "matrix.gltf"));
  ASSERT_EQ(scene.meshes.size(), 1u);
  // parent * child * p: (0,0,0) -> (1,0,0) -> (3,0,0) + (1,2,3) = (4,2,3); (1,0,0) -> (7,2,3).
  expect_near(scene.meshes[0].positions[0], {4, 2, 3});
  expect_near(scene.meshes[0].positions[1], {7, 2, 3});
  expect_near(scene.meshes[0].positions[2], {4, 3, 3});
}

TEST(GltfLoader, MirroringTransformFlipsTangentSignAndWinding) {
  TempDir dir;
  Gltf g;
  int mesh = g.mesh(triangle(g));
  g.scene({g.node({{"mesh", mesh}, {"scale", {-1, 1, 1}}})});
  Scene scene = load_scene(g.write(dir, "mirror.gltf"));
  ASSERT_EQ(scene.meshes.size(), 1u);
  const Mesh& m = scene.meshes[0];
  EXPECT_EQ(m.tangents[0].w, -1.f);
  expect_near(m.tangents[0].xyz(), {-1, 0, 0});
  Vec3f p0 = m.positions[m.indices[0]], p1 = m.positions[m.indices[1]], p2 = m.positions[m.indices[2]];
  Vec3f geometric = cross(p1 - p0, p2 - p0);
  EXPECT_GT(dot(geometric, m.normals[0]), 0.f) << "counter-clockwise must stay front after mirroring";
  expect_near(m.normals[0], {0, 0, 1});
}

TEST(GltfLoader, NormalsUseInverseTransposeUnderNonUniformScale) {
  TempDir dir;
  Gltf g;
  const float r = std::sqrt(0.5f);
  json prim;
  prim["attributes"]["POSITION"] = g.floats({1, 0, 0, 0, 1, 0, 0, 0, 1}, "VEC3", 3);
  prim["attributes"]["NORMAL"] = g.floats({r, r, 0, r, r, 0, r, r, 0}, "VEC3", 3);
  g.scene({g.node({{"mesh", g.mesh(prim)}, {"scale", {2, 1, 1}}})});
  Scene scene = load_scene(g.write(dir, "scale.gltf"));
  // inverse transpose of diag(2,1,1) is diag(0.5,1,1): (0.5, 1, 0) normalised, not (2, 1, 0).
  Vec3f expected = normalize(Vec3f(0.5f, 1.f, 0.f));
  expect_near(scene.meshes[0].normals[0], expected);
  EXPECT_NEAR(length(scene.meshes[0].normals[1]), 1.f, 1e-6f);
}

TEST(GltfLoader, MissingNormalDropsTangents) {
  TempDir dir;
  Gltf g;
  g.scene({g.node({{"mesh", g.mesh(triangle(g, /*with_normal=*/false, /*with_tangent=*/true))}})});
  Scene scene = load_scene(g.write(dir, "nonormal.gltf"));
  ASSERT_EQ(scene.meshes.size(), 1u);
  EXPECT_TRUE(scene.meshes[0].normals.empty());
  EXPECT_TRUE(scene.meshes[0].tangents.empty());
  EXPECT_EQ(scene.meshes[0].positions.size(), 3u);
}

TEST(GltfLoader, TangentsAreNormalisedAndSignIsBinary) {
  TempDir dir;
  Gltf g;
  json prim = triangle(g, true, false);
  prim["attributes"]["TANGENT"] = g.floats({3, 0, 0, -0.5f, 0, 2, 0, 7, 1, 0, 0, 0}, "VEC4", 4);
  g.scene({g.node({{"mesh", g.mesh(prim)}})});
  Scene scene = load_scene(g.write(dir, "tangents.gltf"));
  const Mesh& m = scene.meshes[0];
  expect_near(m.tangents[0].xyz(), {1, 0, 0});
  EXPECT_EQ(m.tangents[0].w, -1.f);
  expect_near(m.tangents[1].xyz(), {0, 1, 0});
  EXPECT_EQ(m.tangents[1].w, 1.f);
  EXPECT_EQ(m.tangents[2].w, 1.f);
}

TEST(GltfLoader, ReadsByteShortAndIntIndices) {
  TempDir dir;
  Gltf g;
  int pos = g.floats({0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0}, "VEC3", 3);
  const std::vector<uint32_t> expected{0, 1, 2, 0, 2, 3};
  int i8 = g.accessor(g.view(std::vector<uint8_t>{0, 1, 2, 0, 2, 3}), kUByte, 6, "SCALAR");
  int i16 = g.accessor(g.view(std::vector<uint16_t>{0, 1, 2, 0, 2, 3}), kUShort, 6, "SCALAR");
  int i32 = g.accessor(g.view(std::vector<uint32_t>{0, 1, 2, 0, 2, 3}), kUInt, 6, "SCALAR");
  std::vector<int> nodes;
  for (int acc : {i8, i16, i32}) nodes.push_back(g.node({{"mesh", g.mesh({{"attributes", {{"POSITION", pos}}}, {"indices", acc}})}}));
  g.scene(nodes);
  Scene scene = load_scene(g.write(dir, "indices.gltf"));
  ASSERT_EQ(scene.meshes.size(), 3u);
  for (const Mesh& m : scene.meshes) {
    EXPECT_EQ(m.indices, expected);
    EXPECT_EQ(m.triangle_count(), 2u);
  }
}

TEST(GltfLoader, InterleavedBufferWithByteStride) {
  TempDir dir;
  Gltf g;
  // 3 vertices of {position xyz, normal xyz, uv}: 32-byte stride.
  std::vector<float> data = {
      0, 0, 0, 0, 0, 1, 0.1f, 0.2f,  //
      2, 0, 0, 0, 0, 1, 0.3f, 0.4f,  //
      0, 3, 0, 0, 0, 1, 0.5f, 0.6f,
  };
  int v = g.view(data, 32);
  json prim;
  prim["attributes"]["POSITION"] = g.accessor(v, kFloat, 3, "VEC3", 0);
  prim["attributes"]["NORMAL"] = g.accessor(v, kFloat, 3, "VEC3", 12);
  prim["attributes"]["TEXCOORD_0"] = g.accessor(v, kFloat, 3, "VEC2", 24);
  g.scene({g.node({{"mesh", g.mesh(prim)}})});
  Scene scene = load_scene(g.write(dir, "interleaved.gltf"));
  const Mesh& m = scene.meshes[0];
  expect_near(m.positions[1], {2, 0, 0});
  expect_near(m.positions[2], {0, 3, 0});
  expect_near(m.normals[2], {0, 0, 1});
  ASSERT_EQ(m.uv0.size(), 3u);
  EXPECT_FLOAT_EQ(m.uv0[1].x, 0.3f);
  EXPECT_FLOAT_EQ(m.uv0[2].y, 0.6f);
  EXPECT_TRUE(m.uv1.empty());
}

TEST(GltfLoader, NonIndexedPrimitive) {
  TempDir dir;
  Gltf g;
  json prim;
  prim["attributes"]["POSITION"] = g.floats({0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 0, 1, 1}, "VEC3", 3);
  g.scene({g.node({{"mesh", g.mesh(prim)}})});
  Scene scene = load_scene(g.write(dir, "nonindexed.gltf"));
  EXPECT_EQ(scene.meshes[0].indices, (std::vector<uint32_t>{0, 1, 2, 3, 4, 5}));
}

TEST(GltfLoader, NormalizedByteAndShortTexcoords) {
  TempDir dir;
  Gltf g;
  json prim = triangle(g);
  // ubyte VEC2 with a 4-byte stride (vertex attributes are 4-byte aligned, §3.6.2.4).
  int v8 = g.view(std::vector<uint8_t>{0, 255, 0, 0, 255, 0, 0, 0, 128, 51, 0, 0}, 4);
  prim["attributes"]["TEXCOORD_0"] = g.accessor(v8, kUByte, 3, "VEC2", 0, true);
  int v16 = g.view(std::vector<uint16_t>{0, 65535, 65535, 0, 32768, 13107});
  prim["attributes"]["TEXCOORD_1"] = g.accessor(v16, kUShort, 3, "VEC2", 0, true);
  g.scene({g.node({{"mesh", g.mesh(prim)}})});
  Scene scene = load_scene(g.write(dir, "normalized.gltf"));
  const Mesh& m = scene.meshes[0];
  ASSERT_EQ(m.uv0.size(), 3u);
  EXPECT_FLOAT_EQ(m.uv0[0].y, 1.f);
  EXPECT_FLOAT_EQ(m.uv0[1].x, 1.f);
  EXPECT_NEAR(m.uv0[2].x, 128 / 255.f, 1e-6f);
  EXPECT_NEAR(m.uv0[2].y, 0.2f, 1e-6f);
  ASSERT_EQ(m.uv1.size(), 3u);
  EXPECT_NEAR(m.uv1[2].x, 32768 / 65535.f, 1e-6f);
  EXPECT_NEAR(m.uv1[2].y, 0.2f, 1e-6f);
}

TEST(GltfLoader, UnnormalizedByteTexcoordsAreRejected) {
  TempDir dir;
  Gltf g;
  json prim = triangle(g);
  prim["attributes"]["TEXCOORD_0"] = g.accessor(g.view(std::vector<uint8_t>(12, 1), 4), kUByte, 3, "VEC2");
  g.scene({g.node({{"mesh", g.mesh(prim)}})});
  std::string path = g.write(dir, "unnormalized.gltf");
  std::string msg = load_error(path);
  EXPECT_CONTAINS(msg, path);
  EXPECT_CONTAINS(msg, "TEXCOORD_0 of mesh 0");
}

TEST(GltfLoader, SparseAccessorReplacesElements) {
  TempDir dir;
  Gltf g;
  json prim = triangle(g, false, false);
  int base = prim["attributes"]["POSITION"];
  int idx = g.view(std::vector<uint16_t>{2, 0});
  int val = g.view(std::vector<float>{5, 6, 7});
  g.doc["accessors"][base]["sparse"] = {{"count", 1},
                                        {"indices", {{"bufferView", idx}, {"componentType", kUShort}}},
                                        {"values", {{"bufferView", val}}}};
  g.scene({g.node({{"mesh", g.mesh(prim)}})});
  Scene scene = load_scene(g.write(dir, "sparse.gltf"));
  expect_near(scene.meshes[0].positions[2], {5, 6, 7});
  expect_near(scene.meshes[0].positions[1], {1, 0, 0});
}

TEST(GltfLoader, GlbAndExternalBufferLoad) {
  TempDir dir;
  Gltf g;
  g.scene({g.node({{"mesh", g.mesh(triangle(g))}, {"translation", {0, 0, 5}}})});
  Scene glb = load_scene(g.write_glb(dir, "tri.glb"));
  ASSERT_EQ(glb.meshes.size(), 1u);
  expect_near(glb.meshes[0].positions[1], {1, 0, 5});
  Scene ext = load_scene(g.write(dir, "tri.gltf", "tri.bin"));
  ASSERT_EQ(ext.meshes.size(), 1u);
  expect_near(ext.meshes[0].positions[2], {0, 1, 5});
  Bounds3f b = ext.bounds();
  expect_near(b.lo, {0, 0, 5});
  expect_near(b.hi, {1, 1, 5});
  EXPECT_FALSE(ext.has_emitters());
}

TEST(GltfLoader, NoScenesUsesAllRootNodes) {
  TempDir dir;
  Gltf g;
  int mesh = g.mesh(triangle(g));
  int child = g.node({{"mesh", mesh}, {"translation", {1, 0, 0}}});
  g.node({{"mesh", mesh}, {"children", {child}}});
  g.node({{"mesh", mesh}, {"translation", {0, 0, 7}}});
  Scene scene = load_scene(g.write(dir, "noscene.gltf"));
  ASSERT_EQ(scene.meshes.size(), 3u);  // two roots, one child reached through its parent
}

TEST(GltfLoader, SkipsPointsAndLinesAndConvertsStrips) {
  TempDir dir;
  Gltf g;
  int pos = g.floats({0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0}, "VEC3", 3);
  g.doc["meshes"].push_back({{"primitives",
                              {{{"attributes", {{"POSITION", pos}}}, {"mode", 0}},
                               {{"attributes", {{"POSITION", pos}}}, {"mode", 1}},
                               {{"attributes", {{"POSITION", pos}}}, {"mode", 5}}}}});
  g.scene({g.node({{"mesh", 0}})});
  Scene scene = load_scene(g.write(dir, "modes.gltf"));
  ASSERT_EQ(scene.meshes.size(), 1u);
  // Strip 0,1,2,3 -> (0,1,2), (1,3,2): both counter-clockwise seen from +Z.
  EXPECT_EQ(scene.meshes[0].indices, (std::vector<uint32_t>{0, 1, 2, 1, 3, 2}));
}

TEST(GltfLoader, MaterialsAndExtensions) {
  TempDir dir;
  // A 2x1 texture: left pixel (128, 64, 255), right (0, 255, 10). Used as colour and as data.
  write_bytes(dir.file("tex.png"), png_bytes(2, 1, 3, {128, 64, 255, 0, 255, 10}));
  write_bytes(dir.file("unused.png"), png_bytes(1, 1, 3, {1, 2, 3}));
  Gltf g;
  g.doc["extensionsUsed"] = {"KHR_materials_emissive_strength", "KHR_materials_specular", "KHR_texture_transform",
                             "EXT_something_unknown"};
  g.doc["extensionsRequired"] = {"KHR_texture_transform"};
  g.doc["images"] = {{{"uri", "tex.png"}}, {{"uri", "unused.png"}}};
  g.doc["samplers"] = {{{"wrapS", 33071}, {"wrapT", 33648}, {"magFilter", 9728}}};
  g.doc["textures"] = {{{"source", 0}, {"sampler", 0}}, {{"source", 0}}, {{"source", 1}}};
  json mat;
  mat["name"] = "fancy";
  mat["pbrMetallicRoughness"] = {
      {"baseColorFactor", {0.5, 0.25, 1.0, 0.75}},
      {"metallicFactor", 0.25},
      {"roughnessFactor", 0.5},
      {"baseColorTexture",
       {{"index", 0},
        {"extensions",
         {{"KHR_texture_transform", {{"offset", {0.5, 0.25}}, {"rotation", 0.3}, {"scale", {2, 3}}, {"texCoord", 1}}}}}}}};
  mat["normalTexture"] = {{"index", 1}, {"scale", 0.7}};
  mat["emissiveFactor"] = {1.0, 0.5, 0.25};
  mat["doubleSided"] = true;
  mat["extensions"] = {{"KHR_materials_emissive_strength", {{"emissiveStrength", 4.0}}},
                       {"KHR_materials_specular", {{"specularFactor", 0.3}, {"specularColorFactor", {0.5, 0.6, 0.7}}}}};
  g.doc["materials"] = {mat};
  json textured = triangle(g);
  textured["material"] = 0;
  textured["attributes"]["TEXCOORD_0"] = g.floats({0, 0, 1, 0, 0, 1}, "VEC2", 2);
  textured["attributes"]["TEXCOORD_1"] = g.floats({0, 0, 1, 0, 0, 1}, "VEC2", 2);
  int m0 = g.mesh(textured);
  int m1 = g.mesh(triangle(g));  // no material
  int m2 = g.mesh(triangle(g));  // no material either: shares the one default
  g.scene({g.node({{"mesh", m0}}), g.node({{"mesh", m1}}), g.node({{"mesh", m2}})});
  Scene scene = load_scene(g.write(dir, "materials.gltf"));

  ASSERT_EQ(scene.materials.size(), 2u);  // "fancy" + one default
  const Material& m = scene.materials[0];
  EXPECT_EQ(m.name, "fancy");
  expect_near(m.base_color, {0.5f, 0.25f, 1.f});
  EXPECT_FLOAT_EQ(m.alpha, 0.75f);
  EXPECT_FLOAT_EQ(m.metallic, 0.25f);
  EXPECT_FLOAT_EQ(m.roughness, 0.5f);
  expect_near(m.emissive, {4, 2, 1});
  EXPECT_TRUE(m.emits());
  EXPECT_FLOAT_EQ(m.specular, 0.3f);
  expect_near(m.specular_color, {0.5f, 0.6f, 0.7f});
  EXPECT_TRUE(m.double_sided);
  EXPECT_FLOAT_EQ(m.normal_scale, 0.7f);
  ASSERT_TRUE(m.base_color_texture.valid());
  EXPECT_EQ(m.base_color_texture.texcoord, 1);
  EXPECT_FLOAT_EQ(m.base_color_texture.transform.offset.x, 0.5f);
  EXPECT_FLOAT_EQ(m.base_color_texture.transform.offset.y, 0.25f);
  EXPECT_FLOAT_EQ(m.base_color_texture.transform.rotation, 0.3f);
  EXPECT_FLOAT_EQ(m.base_color_texture.transform.scale.y, 3.f);
  ASSERT_TRUE(m.normal_texture.valid());
  EXPECT_EQ(m.normal_texture.texcoord, 0);
  EXPECT_TRUE(m.normal_texture.transform.identity());
  EXPECT_FALSE(m.metallic_roughness_texture.valid());
  EXPECT_FALSE(m.emissive_texture.valid());

  // One image, used as colour and as data: two textures, and nothing for the unused image.
  ASSERT_EQ(scene.textures.size(), 2u);
  const Texture& colour = scene.textures[m.base_color_texture.texture];
  const Texture& data = scene.textures[m.normal_texture.texture];
  EXPECT_NE(m.base_color_texture.texture, m.normal_texture.texture);
  EXPECT_TRUE(colour.srgb_source);
  EXPECT_FALSE(data.srgb_source);
  ASSERT_EQ(colour.width(), 2);
  EXPECT_NEAR(colour.texel(0, 0).x, srgb_to_linear(128 / 255.f), 1e-5f);
  EXPECT_NEAR(data.texel(0, 0).x, 128 / 255.f, 1e-5f);
  EXPECT_NEAR(data.texel(1, 0).z, 10 / 255.f, 1e-5f);
  EXPECT_EQ(colour.wrap_s, Wrap::ClampToEdge);
  EXPECT_EQ(colour.wrap_t, Wrap::MirroredRepeat);
  EXPECT_EQ(colour.filter, Filter::Nearest);
  EXPECT_EQ(data.wrap_s, Wrap::Repeat);
  EXPECT_EQ(data.filter, Filter::Bilinear);

  // Default material (glTF 2.0 §3.9.6) for both material-less primitives.
  const Material& d = scene.materials[1];
  expect_near(d.base_color, {1, 1, 1});
  EXPECT_FLOAT_EQ(d.metallic, 1.f);
  EXPECT_FLOAT_EQ(d.roughness, 1.f);
  EXPECT_FALSE(d.double_sided);
  ASSERT_EQ(scene.meshes.size(), 3u);
  EXPECT_EQ(scene.meshes[0].material, 0);
  EXPECT_EQ(scene.meshes[1].material, 1);
  EXPECT_EQ(scene.meshes[2].material, 1);
  EXPECT_TRUE(scene.has_emitters());
}

TEST(GltfLoader, EmbeddedImageInGlb) {
  TempDir dir;
  Gltf g;
  std::vector<uint8_t> png = png_bytes(1, 1, 4, {255, 0, 0, 128});
  int v = g.view(png);
  g.doc["images"] = {{{"bufferView", v}, {"mimeType", "image/png"}}};
  g.doc["textures"] = {{{"source", 0}}};
  g.doc["materials"] = {{{"emissiveTexture", {{"index", 0}}}, {"emissiveFactor", {1, 1, 1}}}};
  json prim = triangle(g);
  prim["material"] = 0;
  prim["attributes"]["TEXCOORD_0"] = g.floats({0, 0, 1, 0, 0, 1}, "VEC2", 2);
  g.scene({g.node({{"mesh", g.mesh(prim)}})});
  Scene scene = load_scene(g.write_glb(dir, "img.glb"));
  ASSERT_EQ(scene.textures.size(), 1u);
  const Texture& t = scene.textures[0];
  EXPECT_EQ(t.channels(), 4);
  EXPECT_FLOAT_EQ(t.texel(0, 0).x, 1.f);
  EXPECT_NEAR(t.texel(0, 0).w, 128 / 255.f, 1e-5f);  // alpha stays linear
  EXPECT_EQ(scene.materials[0].emissive_texture.texture, 0);
}

TEST(GltfLoader, PunctualLightsAndCameras) {
  TempDir dir;
  Gltf g;
  g.doc["extensionsUsed"] = {"KHR_lights_punctual"};
  g.doc["extensions"]["KHR_lights_punctual"]["lights"] = {
      {{"type", "spot"}, {"name", "spotty"}, {"color", {1, 0.5, 0.25}}, {"intensity", 20}, {"range", 9},
       {"spot", {{"innerConeAngle", 0.1}, {"outerConeAngle", 0.5}}}},
      {{"type", "directional"}}};
  g.doc["cameras"] = {{{"type", "perspective"}, {"perspective", {{"yfov", 0.6}, {"aspectRatio", 1.5}, {"znear", 0.1}}}},
                      {{"type", "orthographic"},
                       {"name", "ortho"},
                       {"orthographic", {{"xmag", 2}, {"ymag", 3}, {"znear", 0.1}, {"zfar", 10}}}}};
  const double s = std::sqrt(0.5);
  int spot = g.node({{"translation", {1, 2, 3}}, {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
  // Rotated -90° about X: -Z turns into -Y.
  int sun = g.node({{"rotation", {-s, 0, 0, s}}, {"extensions", {{"KHR_lights_punctual", {{"light", 1}}}}}});
  int cam = g.node({{"name", "camnode"}, {"camera", 0}, {"translation", {0, 0, 10}}, {"scale", {2, 2, 2}}});
  int ortho = g.node({{"camera", 1}});
  int mesh = g.node({{"mesh", g.mesh(triangle(g))}});
  int root = g.node({{"translation", {0, 1, 0}}, {"children", {spot, sun, cam, ortho}}});
  g.scene({root, mesh});
  Scene scene = load_scene(g.write(dir, "lights.gltf"));
  ASSERT_EQ(scene.lights.size(), 2u);
  const PunctualLight& l = scene.lights[0];
  EXPECT_EQ(l.type, PunctualLight::Type::Spot);
  EXPECT_EQ(l.name, "spotty");
  expect_near(l.position, {1, 3, 3});
  expect_near(l.direction, {0, 0, -1});
  expect_near(l.color, {1, 0.5f, 0.25f});
  EXPECT_FLOAT_EQ(l.intensity, 20.f);
  EXPECT_FLOAT_EQ(l.range, 9.f);
  EXPECT_FLOAT_EQ(l.inner_cone, 0.1f);
  EXPECT_FLOAT_EQ(l.outer_cone, 0.5f);
  EXPECT_EQ(scene.lights[1].type, PunctualLight::Type::Directional);
  expect_near(scene.lights[1].direction, {0, -1, 0});
  EXPECT_TRUE(scene.has_emitters());

  ASSERT_EQ(scene.cameras.size(), 2u);
  const Camera& c = scene.cameras[0];
  EXPECT_EQ(c.type, Camera::Type::Perspective);
  EXPECT_EQ(c.name, "camnode");
  EXPECT_FLOAT_EQ(c.yfov, 0.6f);
  EXPECT_FLOAT_EQ(c.aspect, 1.5f);
  expect_near(c.camera_to_world.point({0, 0, 0}), {0, 1, 10});
  expect_near(c.camera_to_world.vector({0, 0, -1}), {0, 0, -1});  // scale removed
  EXPECT_NEAR(c.camera_to_world.determinant3(), 1.f, 1e-5f);
  EXPECT_EQ(scene.cameras[1].type, Camera::Type::Orthographic);
  EXPECT_EQ(scene.cameras[1].name, "ortho");
  EXPECT_FLOAT_EQ(scene.cameras[1].xmag, 2.f);
  EXPECT_FLOAT_EQ(scene.cameras[1].ymag, 3.f);
}

// --- Bad input ---------------------------------------------------------------------------------

TEST(GltfLoaderErrors, MissingFile) {
  TempDir dir;
  std::string path = dir.file("nothing.gltf");
  std::string msg = load_error(path);
  EXPECT_CONTAINS(msg, path);
  EXPECT_CONTAINS(msg, "no such file");
  EXPECT_CONTAINS(load_error(dir.file("nothing.glb")), "nothing.glb: no such file");
}

TEST(GltfLoaderErrors, NotGltf) {
  TempDir dir;
  std::vector<uint8_t> junk;
  for (int i = 0; i < 200; ++i) junk.push_back(uint8_t(i * 37 + 11));
  write_bytes(dir.file("junk.glb"), junk);
  write_bytes(dir.file("junk.gltf"), junk);
  std::string msg = load_error(dir.file("junk.glb"));
  EXPECT_CONTAINS(msg, dir.file("junk.glb") + ": cannot load glTF file");
  msg = load_error(dir.file("junk.gltf"));
  EXPECT_CONTAINS(msg, dir.file("junk.gltf") + ": cannot load glTF file");
  // A GLB whose magic is wrong.
  Gltf g;
  g.scene({g.node({{"mesh", g.mesh(triangle(g))}})});
  std::string glb = g.write_glb(dir, "badmagic.glb");
  std::fstream f(glb, std::ios::in | std::ios::out | std::ios::binary);
  f.write("gLTF", 4);
  f.close();
  msg = load_error(glb);
  EXPECT_CONTAINS(msg, glb + ": cannot load glTF file");
  EXPECT_CONTAINS(msg, "magic");
}

TEST(GltfLoaderErrors, AssetVersionOtherThan2IsRejected) {
  // glTF 2.0 §3.2: a loader must not load a major version it does not support; minVersion is the
  // least version needed. 2.0 and 2.1 (a newer minor of the same major) load.
  TempDir dir;
  auto with_asset = [&](json asset, const std::string& name) {
    Gltf g;
    g.doc["asset"] = asset;
    g.scene({g.node({{"mesh", g.mesh(triangle(g))}})});
    return g.write(dir, name);
  };
  EXPECT_NO_THROW(load_scene(with_asset({{"version", "2.0"}}, "v20.gltf")));
  EXPECT_NO_THROW(load_scene(with_asset({{"version", "2.1"}}, "v21.gltf")));
  EXPECT_NO_THROW(load_scene(with_asset({{"version", "2.1"}, {"minVersion", "2.0"}}, "min20.gltf")));
  std::string path = with_asset({{"version", "3.0"}}, "v30.gltf");
  EXPECT_CONTAINS(load_error(path), path + ": glTF version 3.0 is not supported");
  path = with_asset({{"version", "1.0"}}, "v10.gltf");
  EXPECT_CONTAINS(load_error(path), path + ": glTF version 1.0 is not supported");
  path = with_asset({{"version", "2.2"}, {"minVersion", "2.1"}}, "min21.gltf");
  EXPECT_CONTAINS(load_error(path), path + ": asset.minVersion 2.1 is above 2.0");
  path = with_asset({{"version", "two"}}, "words.gltf");
  EXPECT_CONTAINS(load_error(path), path + ": asset.version 'two' is not of the form MAJOR.MINOR");
  // The same rule holds for GLB.
  Gltf g;
  g.doc["asset"] = {{"version", "3.0"}};
  g.scene({g.node({{"mesh", g.mesh(triangle(g))}})});
  const std::string glb = g.write_glb(dir, "v30.glb");
  EXPECT_CONTAINS(load_error(glb), glb + ": glTF version 3.0 is not supported");
}

TEST(GltfLoaderErrors, MalformedJson) {
  TempDir dir;
  std::string path = dir.file("broken.gltf");
  test::write_text_file(path, "{\n  \"asset\": {\"version\": \"2.0\"},\n  \"nodes\": [ {\"mesh\": 0 ]\n}\n");
  std::string msg = load_error(path);
  EXPECT_CONTAINS(msg, path + ": cannot load glTF file");
}

TEST(GltfLoaderErrors, BufferShorterThanAccessor) {
  TempDir dir;
  Gltf g;
  json prim = triangle(g, false, false);
  g.doc["accessors"][0]["count"] = 10;  // 120 bytes from a 36-byte view
  g.scene({g.node({{"mesh", g.mesh(prim)}})});
  std::string path = g.write(dir, "short.gltf");
  std::string msg = load_error(path);
  EXPECT_CONTAINS(msg, path + ": accessor 0 (POSITION of mesh 0) needs 120 bytes but buffer view 0 has 36");
}

TEST(GltfLoaderErrors, MissingBufferFile) {
  TempDir dir;
  Gltf g;
  g.scene({g.node({{"mesh", g.mesh(triangle(g))}})});
  std::string path = g.write(dir, "nobin.gltf", "nobin.bin");
  std::filesystem::remove(dir.file("nobin.bin"));
  std::string msg = load_error(path);
  EXPECT_CONTAINS(msg, path + ": cannot load glTF file");
  EXPECT_CONTAINS(msg, "nobin.bin");
}

TEST(GltfLoaderErrors, BufferViewOutsideBuffer) {
  TempDir dir;
  Gltf g;
  json prim = triangle(g, false, false);
  g.doc["bufferViews"][0]["byteOffset"] = 24;  // 24 + 36 > 36
  g.scene({g.node({{"mesh", g.mesh(prim)}})});
  std::string path = g.write(dir, "view.gltf");
  std::string msg = load_error(path);
  EXPECT_CONTAINS(msg, path);
  EXPECT_CONTAINS(msg, "buffer view 0");
}

TEST(GltfLoaderErrors, IndexOutOfRange) {
  TempDir dir;
  Gltf g;
  json prim = triangle(g);
  prim["indices"] = g.accessor(g.view(std::vector<uint16_t>{0, 1, 5, 0}), kUShort, 3, "SCALAR");
  g.scene({g.node({{"mesh", g.mesh(prim)}})});
  std::string path = g.write(dir, "index.gltf");
  std::string msg = load_error(path);
  EXPECT_CONTAINS(msg, path + ": accessor 3 (indices of mesh 0) has index 5");
  EXPECT_CONTAINS(msg, "only 3 vertices");
}

TEST(GltfLoaderErrors, NonFinitePositions) {
  for (float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    TempDir dir;
    Gltf g;
    json prim;
    prim["attributes"]["POSITION"] = g.floats({0, 0, 0, 1, bad, 0, 0, 1, 0}, "VEC3", 3);
    g.scene({g.node({{"mesh", g.mesh(prim)}})});
    std::string path = g.write(dir, "nan.gltf");
    std::string msg = load_error(path);
    EXPECT_CONTAINS(msg, path + ": accessor 0 (POSITION of mesh 0) has a non-finite value");
    EXPECT_CONTAINS(msg, "element 1");
  }
}

TEST(GltfLoaderErrors, MissingTextureFile) {
  TempDir dir;
  Gltf g;
  g.doc["images"] = {{{"uri", "missing.png"}}};
  g.doc["textures"] = {{{"source", 0}}};
  g.doc["materials"] = {{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}};
  json prim = triangle(g);
  prim["material"] = 0;
  g.scene({g.node({{"mesh", g.mesh(prim)}})});
  std::string path = g.write(dir, "missingtex.gltf");
  std::string msg = load_error(path);
  EXPECT_CONTAINS(msg, path + ": image 0 (missing.png)");
  EXPECT_CONTAINS(msg, "cannot read");
}

TEST(GltfLoaderErrors, UndecodableImage) {
  TempDir dir;
  test::write_text_file(dir.file("bad.png"), "this is not a PNG at all, just some text that goes on");
  Gltf g;
  g.doc["images"] = {{{"uri", "bad.png"}}};
  g.doc["textures"] = {{{"source", 0}}};
  g.doc["materials"] = {{{"normalTexture", {{"index", 0}}}}};
  json prim = triangle(g);
  prim["material"] = 0;
  g.scene({g.node({{"mesh", g.mesh(prim)}})});
  std::string path = g.write(dir, "badimage.gltf");
  std::string msg = load_error(path);
  EXPECT_CONTAINS(msg, path + ": image 0 (bad.png): ");
  EXPECT_GT(msg.size(), (path + ": image 0 (bad.png): ").size());
}

TEST(GltfLoaderErrors, UnsupportedRequiredExtension) {
  TempDir dir;
  Gltf g;
  g.doc["extensionsUsed"] = {"EXT_lights_image_based"};
  g.doc["extensionsRequired"] = {"EXT_lights_image_based"};
  g.scene({g.node({{"mesh", g.mesh(triangle(g))}})});
  std::string path = g.write(dir, "ibl.gltf");
  EXPECT_CONTAINS(load_error(path), path + ": unsupported required extension EXT_lights_image_based");
  EXPECT_TRUE(gltf_extension_supported("KHR_lights_punctual"));
  EXPECT_TRUE(gltf_extension_supported("KHR_texture_transform"));
  EXPECT_FALSE(gltf_extension_supported("EXT_lights_image_based"));
  // The compressed and quantized data relief decodes (tests/gltf_decoders_test.cpp); KTX2 it does not.
  for (const char* name : {"KHR_mesh_quantization", "KHR_draco_mesh_compression", "EXT_meshopt_compression", "EXT_texture_webp"})
    EXPECT_TRUE(gltf_extension_supported(name)) << name;
  EXPECT_FALSE(gltf_extension_supported("KHR_texture_basisu"));
}

TEST(GltfLoaderErrors, NoTriangleMeshes) {
  TempDir dir;
  Gltf g;
  json prim = triangle(g, false, false);
  prim["mode"] = 0;  // points
  g.scene({g.node({{"mesh", g.mesh(prim)}})});
  std::string path = g.write(dir, "points.gltf");
  EXPECT_CONTAINS(load_error(path), path + ": no triangle meshes");
}

TEST(GltfLoaderErrors, UnknownSceneExtension) {
  TempDir dir;
  std::string path = dir.file("scene.fbx");
  test::write_text_file(path, "x");
  EXPECT_CONTAINS(load_error(path), path + ": unknown scene format");
}

// --- Untrusted paths: uris stay inside the asset's folder ------------------------------------------

std::string load_error_with(const std::string& path, const LoadOptions& options) {
  try {
    load_scene(path, options);
  } catch (const Error& e) {
    std::string m = e.what();
    EXPECT_EQ(m.find('\n'), std::string::npos) << "message is not one line: " << m;
    return m;
  }
  ADD_FAILURE() << "no error for " << path;
  return {};
}

// A glTF in DIR/asset/ whose buffer uri is `uri`; the buffer bytes are written to `bin_path`.
std::string gltf_with_buffer_uri(const TempDir& dir, const std::string& uri, const std::string& bin_path) {
  std::filesystem::create_directories(dir.path / "asset");
  Gltf g;
  g.scene({g.node({{"mesh", g.mesh(triangle(g))}})});
  write_bytes(bin_path, g.bin);
  json d = g.doc;
  d["buffers"] = json::array({g.buffer_json(uri)});
  std::string path = (dir.path / "asset" / "scene.gltf").string();
  test::write_text_file(path, d.dump(1));
  return path;
}

TEST(GltfLoaderPaths, ParentFolderBufferIsRefused) {
  TempDir dir;
  std::string path = gltf_with_buffer_uri(dir, "../secret.bin", dir.file("secret.bin"));
  EXPECT_CONTAINS(load_error(path), path + ": buffer 0 uri '../secret.bin' points outside the asset folder "
                                           "(use --allow-external-paths)");
  LoadOptions allow;
  allow.allow_external_paths = true;
  EXPECT_EQ(load_scene(path, allow).meshes.size(), 1u);
}

TEST(GltfLoaderPaths, EscapedParentFolderIsRefused) {
  TempDir dir;
  // tinygltf url-decodes uris: %2e%2e is "..".
  std::string path = gltf_with_buffer_uri(dir, "%2e%2e/secret.bin", dir.file("secret.bin"));
  EXPECT_CONTAINS(load_error(path), "points outside the asset folder");
  path = gltf_with_buffer_uri(dir, "../../../../../../etc/passwd", dir.file("unused.bin"));
  EXPECT_CONTAINS(load_error(path), path + ": buffer 0 uri '../../../../../../etc/passwd' points outside the asset folder");
}

TEST(GltfLoaderPaths, AbsoluteBufferPathIsRefused) {
  TempDir dir;
  std::string secret = dir.file("secret.bin");
  std::string path = gltf_with_buffer_uri(dir, secret, secret);
  EXPECT_CONTAINS(load_error(path), path + ": buffer 0 uri '" + secret + "' points outside the asset folder");
  LoadOptions allow;
  allow.allow_external_paths = true;
  EXPECT_EQ(load_scene(path, allow).meshes.size(), 1u);
}

TEST(GltfLoaderPaths, SymlinkOutOfTheFolderIsRefused) {
  TempDir dir;
  std::string path = gltf_with_buffer_uri(dir, "link.bin", dir.file("secret.bin"));
  std::filesystem::create_symlink(dir.path / "secret.bin", dir.path / "asset" / "link.bin");
  EXPECT_CONTAINS(load_error(path), path + ": buffer 0 uri 'link.bin' points outside the asset folder");
  LoadOptions allow;
  allow.allow_external_paths = true;
  EXPECT_EQ(load_scene(path, allow).meshes.size(), 1u);
  // A symlink that stays inside the folder is fine.
  std::filesystem::rename(dir.path / "secret.bin", dir.path / "asset" / "real.bin");
  std::filesystem::remove(dir.path / "asset" / "link.bin");
  std::filesystem::create_symlink("real.bin", dir.path / "asset" / "link.bin");
  EXPECT_EQ(load_scene(path).meshes.size(), 1u);
}

TEST(GltfLoaderPaths, ImageOutsideTheFolderIsRefused) {
  TempDir dir;
  std::filesystem::create_directories(dir.path / "asset");
  std::vector<uint8_t> png = png_bytes(1, 1, 3, {255, 0, 0});
  write_bytes(dir.file("x.png"), png);
  Gltf g;
  g.doc["images"] = {{{"uri", "../x.png"}}};
  g.doc["textures"] = {{{"source", 0}}};
  g.doc["materials"] = {{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}};
  json prim = triangle(g);
  prim["material"] = 0;
  prim["attributes"]["TEXCOORD_0"] = g.floats({0, 0, 1, 0, 0, 1}, "VEC2", 2);
  g.scene({g.node({{"mesh", g.mesh(prim)}})});
  TempDir unused;
  json d = g.doc;
  d["buffers"] = json::array({g.buffer_json("data:application/octet-stream;base64," + base64(g.bin))});
  std::string path = (dir.path / "asset" / "tex.gltf").string();
  test::write_text_file(path, d.dump());
  EXPECT_CONTAINS(load_error(path), path + ": image 0 uri '../x.png' points outside the asset folder");
  LoadOptions allow;
  allow.allow_external_paths = true;
  Scene scene = load_scene(path, allow);
  ASSERT_EQ(scene.textures.size(), 1u);
  EXPECT_EQ(scene.textures[0].width(), 1);
}

TEST(GltfLoaderLimits, OversizedBufferAndImageAreRefused) {
  TempDir dir;
  Gltf g;
  g.scene({g.node({{"mesh", g.mesh(triangle(g))}})});
  std::string path = g.write(dir, "tri.gltf", "tri.bin");
  LoadOptions small;
  small.max_buffer_bytes = 16;
  std::string msg = load_error_with(path, small);
  EXPECT_CONTAINS(msg, path + ": ");
  EXPECT_CONTAINS(msg, "larger than the limit of 16 bytes");
  LoadOptions few;
  few.max_accessor_count = 2;
  EXPECT_CONTAINS(load_error_with(path, few), path + ": accessor 0 (POSITION of mesh 0) has 3 elements, more than the limit of 2");
  LoadOptions tris;
  tris.max_triangles = 0;
  EXPECT_CONTAINS(load_error_with(path, tris), path + ": the scene has more than 0 triangles");
}

// --- Khronos sample models ------------------------------------------------------------------------

std::string khronos_model(const std::string& relative) { return test::test_data("gltf/" + relative); }

TEST(GltfKhronos, NormalTangentMirrorTestHasSuppliedTangents) {
  std::string path = khronos_model("NormalTangentMirrorTest/NormalTangentMirrorTest.gltf");
  ASSERT_TEST_DATA(path);
  Scene scene = load_scene(path);
  ASSERT_FALSE(scene.meshes.empty());
  size_t vertices = 0, triangles = 0, negative = 0;
  for (const Mesh& m : scene.meshes) {
    ASSERT_EQ(m.tangents.size(), m.positions.size()) << m.name;
    ASSERT_EQ(m.normals.size(), m.positions.size()) << m.name;
    vertices += m.positions.size();
    triangles += m.triangle_count();
    for (const Vec4f& t : m.tangents) {
      EXPECT_TRUE(t.w == 1.f || t.w == -1.f);
      if (t.w < 0) ++negative;
    }
  }
  EXPECT_EQ(vertices, 2770u);
  EXPECT_EQ(triangles, 5240u);
  EXPECT_EQ(negative, 80u);  // SOURCES.md: w = -1 on 80 vertices
  ASSERT_FALSE(scene.materials.empty());
  EXPECT_TRUE(scene.materials[scene.meshes[0].material].double_sided);
  EXPECT_TRUE(scene.materials[scene.meshes[0].material].normal_texture.valid());
}

TEST(GltfKhronos, NormalTangentTestHasNoTangents) {
  std::string path = khronos_model("NormalTangentTest/NormalTangentTest.glb");
  ASSERT_TEST_DATA(path);
  Scene scene = load_scene(path);
  size_t triangles = 0;
  for (const Mesh& m : scene.meshes) {
    triangles += m.triangle_count();
    EXPECT_TRUE(m.tangents.empty());
    EXPECT_EQ(m.normals.size(), m.positions.size());
    EXPECT_EQ(m.uv0.size(), m.positions.size());
  }
  EXPECT_EQ(triangles, 7774u);
  ASSERT_FALSE(scene.meshes.empty());
  const Material& mat = scene.materials[scene.meshes[0].material];
  ASSERT_TRUE(mat.normal_texture.valid());
  const Texture& normal = scene.textures[mat.normal_texture.texture];
  EXPECT_EQ(normal.width(), 2048);
  EXPECT_EQ(normal.height(), 2048);
  EXPECT_FALSE(normal.srgb_source);
  ASSERT_TRUE(mat.base_color_texture.valid());
  EXPECT_TRUE(scene.textures[mat.base_color_texture.texture].srgb_source);
}

// --- RELIEF_materials_height -------------------------------------------------------------------------

// A textured triangle whose material 0 has the given RELIEF_materials_height object.
std::string height_gltf(TempDir& dir, Gltf& g, const json& ext, bool required, const std::string& image = "h.png") {
  g.doc["extensionsUsed"] = {"RELIEF_materials_height"};
  if (required) g.doc["extensionsRequired"] = {"RELIEF_materials_height"};
  g.doc["images"] = {{{"uri", image}}};
  g.doc["textures"] = {{{"source", 0}}};
  g.doc["materials"] = {{{"extensions", {{"RELIEF_materials_height", ext}}}}};
  json prim = triangle(g);
  prim["material"] = 0;
  prim["attributes"]["TEXCOORD_0"] = g.floats({0, 0, 1, 0, 0, 1}, "VEC2", 2);
  g.scene({g.node({{"mesh", g.mesh(prim)}})});
  return g.write(dir, "height.gltf");
}

TEST(GltfHeight, ExtensionGivesHeightTextureScaleMidlevelAndMode) {
  TempDir dir;
  write_bytes(dir.file("h.png"), png_bytes(2, 1, 3, {0, 0, 0, 255, 255, 255}));
  Gltf g;
  json ext = {{"heightTexture", {{"index", 0}, {"extensions", {{"KHR_texture_transform", {{"scale", {2, 2}}}}}}}},
              {"scale", 0.05},
              {"midlevel", 0.25},
              {"mode", "both"}};
  Scene scene = load_scene(height_gltf(dir, g, ext, /*required=*/true));
  const Material& m = scene.materials.at(0);
  ASSERT_TRUE(m.height_texture.valid());
  EXPECT_EQ(m.height_mode, HeightMode::Both);
  EXPECT_FLOAT_EQ(m.bump_scale, 0.05f);
  EXPECT_FLOAT_EQ(m.displacement_scale, 0.05f);
  EXPECT_FLOAT_EQ(m.height_midlevel, 0.25f);
  EXPECT_FLOAT_EQ(m.height_texture.transform.scale.x, 2.f);
  const Texture& t = scene.textures[m.height_texture.texture];
  EXPECT_FALSE(t.srgb_source);  // data, not colour
  EXPECT_NEAR(t.texel(1, 0).x, 1.f, 1e-6f);
  EXPECT_TRUE(gltf_extension_supported("RELIEF_materials_height"));
}

TEST(GltfHeight, DefaultsAreBumpScaleOneMidlevelHalf) {
  TempDir dir;
  write_bytes(dir.file("h.png"), png_bytes(1, 1, 3, {10, 10, 10}));
  Gltf g;
  Scene scene = load_scene(height_gltf(dir, g, {{"heightTexture", {{"index", 0}}}}, false));
  const Material& m = scene.materials.at(0);
  EXPECT_EQ(m.height_mode, HeightMode::Bump);
  EXPECT_FLOAT_EQ(m.bump_scale, 1.f);
  EXPECT_FLOAT_EQ(m.height_midlevel, 0.5f);
}

TEST(GltfHeight, BadExtensionObjectsAreErrors) {
  TempDir dir;
  write_bytes(dir.file("h.png"), png_bytes(1, 1, 3, {10, 10, 10}));
  // A missing member, an unknown mode and an index out of range are errors whether or not the
  // extension is required; a member of the wrong type only when it is (otherwise a warning, below).
  struct Case {
    json ext;
    bool required;
    std::string message;
  } cases[] = {
      {{{"scale", 1}}, false, "material 0 RELIEF_materials_height has no heightTexture object"},
      {{{"heightTexture", {{"index", 0}}}, {"mode", "sideways"}}, false, "mode 'sideways' is not bump, displacement or both"},
      {{{"heightTexture", {{"index", 0}}}, {"scale", "big"}}, true,
       "material 0 RELIEF_materials_height scale is \"big\", not a finite number (RELIEF_materials_height is in "
       "extensionsRequired)"},
      {{{"heightTexture", {{"index", 0}}}, {"mode", 2}}, true, "RELIEF_materials_height mode is 2, not a string"},
      {{{"heightTexture", {{"index", 0}, {"texCoord", "0"}}}}, true,
       "RELIEF_materials_height heightTexture texCoord is \"0\", not a non-negative integer"},
      {{{"heightTexture", {{"texCoord", 0}}}}, false, "heightTexture has no valid index"},
      {{{"heightTexture", {{"index", 3}}}}, false, "uses texture 3 but the file has only 1"},
      {{{"heightTexture", {{"index", 4294967296}}}}, false, "material 0 heightTexture index 4294967296 is out of range"},
  };
  for (const Case& c : cases) {
    Gltf g;
    std::string path = height_gltf(dir, g, c.ext, c.required);
    std::string msg = load_error(path);
    EXPECT_CONTAINS(msg, path + ": ");
    EXPECT_CONTAINS(msg, c.message);
  }
}

TEST(GltfHeight, MissingOrCorruptHeightMapIsAnError) {
  TempDir dir;
  test::write_text_file(dir.file("corrupt.png"), "\x89PNG\r\n\x1a\n not really a png");
  for (const char* image : {"missing.png", "corrupt.png"}) {
    Gltf g;
    std::string path = height_gltf(dir, g, {{"heightTexture", {{"index", 0}}}}, true, image);
    std::string msg = load_error(path);
    EXPECT_CONTAINS(msg, path + ": image 0 (" + image + ")");
  }
}

TEST(GltfHeight, UnknownRequiredExtensionStillFails) {
  TempDir dir;
  write_bytes(dir.file("h.png"), png_bytes(1, 1, 3, {10, 10, 10}));
  Gltf g;
  std::string path = height_gltf(dir, g, {{"heightTexture", {{"index", 0}}}}, true);
  g.doc["extensionsRequired"] = {"RELIEF_materials_height", "RELIEF_materials_unknown"};
  path = g.write(dir, "height2.gltf");
  EXPECT_CONTAINS(load_error(path), path + ": unsupported required extension RELIEF_materials_unknown");
}


// --- Texture coordinate sets (textureInfo.texCoord, glTF 2.0 §5.33) --------------------------------

// What the loaders printed on std::cerr (their warnings) while `f` ran.
template <typename F>
std::string warnings_of(F f) {
  return test::stderr_of(f);
}

size_t occurrences(const std::string& haystack, const std::string& needle) {
  size_t n = 0;
  for (size_t at = haystack.find(needle); at != std::string::npos; at = haystack.find(needle, at + 1)) ++n;
  return n;
}

// Material 0 "Brick" (texture 0: a 1x1 PNG) on the primitives of mesh 2 "Wall"; meshes 0 and 1 are
// plain triangles, so the message must name the right mesh.
struct TexturedWall {
  Gltf g;
  json material = {{"name", "Brick"}};
  json primitives = json::array();
  explicit TexturedWall(const TempDir& dir) {
    write_bytes(dir.file("t.png"), png_bytes(1, 1, 3, {10, 20, 30}));
    g.doc["images"] = {{{"uri", "t.png"}}};
    g.doc["textures"] = {{{"source", 0}}};
  }
  // A primitive of the wall with material 0 and the given TEXCOORD sets.
  void primitive(std::initializer_list<int> sets) {
    json p = triangle(g);
    p["material"] = 0;
    for (int set : sets) p["attributes"]["TEXCOORD_" + std::to_string(set)] = g.floats({0, 0, 1, 0, 0, 1}, "VEC2", 2);
    primitives.push_back(p);
  }
  std::string write(const TempDir& dir, const std::string& name) {
    g.doc["materials"] = {material};
    g.mesh(triangle(g));
    g.mesh(triangle(g));
    g.doc["meshes"].push_back({{"name", "Wall"}, {"primitives", primitives}});
    g.scene({g.node({{"mesh", 0}}), g.node({{"mesh", 1}}), g.node({{"mesh", 2}})});
    return g.write(dir, name);
  }
};

TEST(GltfTexcoords, TextureNamingAMissingSetIsAnErrorNamingMaterialAndTexture) {
  TempDir dir;
  {
    TexturedWall w(dir);
    w.material["normalTexture"] = {{"index", 0}, {"texCoord", 1}};
    w.primitive({0});
    const std::string path = w.write(dir, "missing.gltf");
    EXPECT_EQ(load_error(path), path + ": material 0 (Brick) normalTexture uses TEXCOORD_1, but primitive 0 of mesh 2 "
                                       "(Wall) has no TEXCOORD_1");
    // On the command line: one line, non-zero exit.
    test::expect_one_line_error(test::run_cli("info " + path),
                                {"relief: error: " + path + ": material 0 (Brick) normalTexture uses TEXCOORD_1"});
  }
  {
    // The same file with the set loads, and the texture reads it.
    TexturedWall w(dir);
    w.material["normalTexture"] = {{"index", 0}, {"texCoord", 1}};
    w.primitive({0, 1});
    Scene s = load_scene(w.write(dir, "present.gltf"));
    ASSERT_TRUE(s.materials.at(0).normal_texture.valid());
    EXPECT_EQ(s.materials.at(0).normal_texture.texcoord, 1);
  }
}

TEST(GltfTexcoords, EveryTextureReliefReadsIsChecked) {
  TempDir dir;
  const json on_set_1 = {{"index", 0}, {"texCoord", 1}};
  struct Case {
    std::function<void(json&)> set;
    std::string uses;
  } cases[] = {
      {[&](json& m) { m["pbrMetallicRoughness"]["baseColorTexture"] = on_set_1; }, "baseColorTexture uses TEXCOORD_1"},
      {[&](json& m) { m["pbrMetallicRoughness"]["metallicRoughnessTexture"] = on_set_1; },
       "metallicRoughnessTexture uses TEXCOORD_1"},
      {[&](json& m) { m["normalTexture"] = on_set_1; }, "normalTexture uses TEXCOORD_1"},
      {[&](json& m) { m["emissiveTexture"] = on_set_1; }, "emissiveTexture uses TEXCOORD_1"},
      {[&](json& m) { m["extensions"]["RELIEF_materials_height"] = {{"heightTexture", on_set_1}}; },
       "heightTexture uses TEXCOORD_1"},
      // KHR_texture_transform's texCoord replaces the textureInfo's.
      {[&](json& m) {
         m["emissiveTexture"] = {{"index", 0}, {"extensions", {{"KHR_texture_transform", {{"texCoord", 1}}}}}};
       },
       "emissiveTexture uses TEXCOORD_1 (its KHR_texture_transform texCoord)"},
      // The default set, 0, is a set like any other.
      {[&](json& m) { m["normalTexture"] = {{"index", 0}}; }, "normalTexture uses TEXCOORD_0"},
  };
  for (const Case& c : cases) {
    TexturedWall w(dir);
    w.g.doc["extensionsUsed"] = {"RELIEF_materials_height", "KHR_texture_transform"};
    c.set(w.material);
    const bool default_set = c.uses.find("TEXCOORD_0") != std::string::npos;
    if (default_set) w.primitive({1});
    else w.primitive({0});
    const std::string path = w.write(dir, "set.gltf");
    const std::string missing = default_set ? "TEXCOORD_0" : "TEXCOORD_1";
    EXPECT_EQ(load_error(path),
              path + ": material 0 (Brick) " + c.uses + ", but primitive 0 of mesh 2 (Wall) has no " + missing);
  }
  // The transform's set is the one read: TEXCOORD_1 absent does not matter when it names set 0.
  TexturedWall w(dir);
  w.material["emissiveTexture"] = {{"index", 0}, {"texCoord", 1}, {"extensions", {{"KHR_texture_transform", {{"texCoord", 0}}}}}};
  w.primitive({0});
  Scene s = load_scene(w.write(dir, "override.gltf"));
  EXPECT_EQ(s.materials.at(0).emissive_texture.texcoord, 0);
}

TEST(GltfTexcoords, EveryPrimitiveUsingTheMaterialIsChecked) {
  TempDir dir;
  TexturedWall w(dir);
  w.material["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", 0}, {"texCoord", 1}};
  w.primitive({0, 1});
  w.primitive({0});
  const std::string path = w.write(dir, "two.gltf");
  EXPECT_EQ(load_error(path), path + ": material 0 (Brick) baseColorTexture uses TEXCOORD_1, but primitive 1 of mesh 2 "
                                     "(Wall) has no TEXCOORD_1");
}

TEST(GltfTexcoords, SetAboveOneThatThePrimitiveHasWarnsOnceAndReadsSetZero) {
  TempDir dir;
  TexturedWall w(dir);
  w.material["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", 0}, {"texCoord", 2}};
  w.primitive({0, 2});
  w.primitive({0, 2});
  const std::string path = w.write(dir, "set2.gltf");
  Scene s;
  const std::string warnings = warnings_of([&] { s = load_scene(path); });
  EXPECT_EQ(warnings, "warning: " + path + ": material 0 (Brick) baseColorTexture uses TEXCOORD_2; relief reads "
                                           "TEXCOORD_0 and TEXCOORD_1 only, using TEXCOORD_0\n");
  EXPECT_EQ(s.materials.at(0).base_color_texture.texcoord, 0);
  // Without TEXCOORD_2 the file is wrong, not merely beyond relief.
  TexturedWall w2(dir);
  w2.material["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", 0}, {"texCoord", 2}};
  w2.primitive({0});
  const std::string path2 = w2.write(dir, "noset2.gltf");
  EXPECT_CONTAINS(load_error(path2), "baseColorTexture uses TEXCOORD_2, but primitive 0 of mesh 2 (Wall) has no TEXCOORD_2");
}

TEST(GltfTexcoords, TexCoordThatIsNotANonNegativeIntegerIsAnError) {
  TempDir dir;
  for (const json& value : {json(-1), json("1"), json(1.0)}) {
    TexturedWall w(dir);
    w.material["normalTexture"] = {{"index", 0}, {"texCoord", value}};
    w.primitive({0, 1});
    const std::string path = w.write(dir, "texcoord.gltf");
    EXPECT_EQ(load_error(path), path + ": material 0 (Brick) normalTexture texCoord is " + value.dump() +
                                    ", not a non-negative integer");
  }
}

// --- Extension values of the wrong type (§3.12) ----------------------------------------------------

// Material 0 "Brick" with a transformed base colour texture (texture 0, a 2x1 PNG), emissive
// strength 2 and specular factors on a textured triangle; a point light (root light 0) on node 1
// "Lamp". `change` then puts one wrong value in; `required` lists `extension` in extensionsRequired.
std::string extension_gltf(const TempDir& dir, const std::function<void(json&)>& change, const std::string& extension,
                           bool required) {
  write_bytes(dir.file("t.png"), png_bytes(2, 1, 3, {10, 20, 30, 40, 50, 60}));
  Gltf g;
  g.doc["extensionsUsed"] = {"KHR_texture_transform", "KHR_materials_emissive_strength", "KHR_materials_specular",
                             "KHR_lights_punctual", "MSFT_texture_dds"};
  if (required) g.doc["extensionsRequired"] = {extension};
  g.doc["images"] = {{{"uri", "t.png"}}};
  g.doc["textures"] = {{{"source", 0}}};
  g.doc["materials"] = {
      {{"name", "Brick"},
       {"pbrMetallicRoughness",
        {{"baseColorTexture",
          {{"index", 0}, {"extensions", {{"KHR_texture_transform", {{"offset", {0.5, 0}}, {"rotation", 0.3}}}}}}}}},
       {"emissiveFactor", {1, 1, 1}},
       {"extensions",
        {{"KHR_materials_emissive_strength", {{"emissiveStrength", 2}}},
         {"KHR_materials_specular", {{"specularFactor", 0.5}, {"specularColorFactor", {0.5, 0.5, 0.5}}}}}}}};
  g.doc["extensions"]["KHR_lights_punctual"]["lights"] = {{{"type", "point"}, {"intensity", 3}}};
  json prim = triangle(g);
  prim["material"] = 0;
  prim["attributes"]["TEXCOORD_0"] = g.floats({0, 0, 1, 0, 0, 1}, "VEC2", 2);
  g.scene({g.node({{"mesh", g.mesh(prim)}}),
           g.node({{"name", "Lamp"}, {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}})});
  change(g.doc);
  return g.write(dir, "ext.gltf");
}

TEST(GltfExtensionValues, TheBaseFileReadsEveryValue) {
  // The values the cases below make wrong, read as given when they are right.
  TempDir dir;
  Scene s;
  const std::string path = extension_gltf(dir, [](json&) {}, "", false);
  EXPECT_EQ(warnings_of([&] { s = load_scene(path); }), "");
  const Material& m = s.materials.at(0);
  expect_near(m.emissive, {2, 2, 2});
  EXPECT_FLOAT_EQ(m.specular, 0.5f);
  expect_near(m.specular_color, {0.5f, 0.5f, 0.5f});
  EXPECT_FLOAT_EQ(m.base_color_texture.transform.offset.x, 0.5f);
  EXPECT_FLOAT_EQ(m.base_color_texture.transform.rotation, 0.3f);
  ASSERT_EQ(s.lights.size(), 1u);
  EXPECT_FLOAT_EQ(s.lights[0].intensity, 3.f);
}

TEST(GltfExtensionValues, ArrayWhereTheExtensionIsAnObjectIsAnErrorWhenRequired) {
  TempDir dir;
  TexturedWall w(dir);
  w.g.doc["extensionsUsed"] = {"RELIEF_materials_height"};
  w.g.doc["extensionsRequired"] = {"RELIEF_materials_height"};
  w.material["extensions"]["RELIEF_materials_height"] = {1, 2};
  w.primitive({0});
  const std::string path = w.write(dir, "array.gltf");
  const std::string problem = "material 0 (Brick) RELIEF_materials_height is [1,2], not an object";
  EXPECT_EQ(load_error(path), path + ": " + problem + " (RELIEF_materials_height is in extensionsRequired)");
  test::expect_one_line_error(test::run_cli("info " + path), {"relief: error: " + path + ": " + problem});
}

TEST(GltfExtensionValues, ArrayWhereTheExtensionIsAnObjectIsAWarningWhenOnlyUsed) {
  TempDir dir;
  auto wall = [&](const std::string& name, bool with_extension) {
    TexturedWall w(dir);
    w.g.doc["extensionsUsed"] = {"RELIEF_materials_height"};
    w.material["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", 0}};
    if (with_extension) w.material["extensions"]["RELIEF_materials_height"] = {1, 2};
    w.primitive({0});
    return w.write(dir, name);
  };
  const std::string path = wall("array.gltf", true), plain = wall("plain.gltf", false);
  Scene s;
  EXPECT_EQ(warnings_of([&] { s = load_scene(path); }),
            "warning: " + path + ": material 0 (Brick) RELIEF_materials_height is [1,2], not an object; ignoring "
            "RELIEF_materials_height there\n");
  EXPECT_FALSE(s.materials.at(0).height_texture.valid());
  // It renders as the file without the extension does.
  auto render_png = [&](const std::string& file, const std::string& out) {
    const test::CommandResult r = test::run_cli("render " + file + " --width 24 --height 16 --spp 2 -o " + dir.file(out));
    EXPECT_EQ(r.exit_code, 0) << r.output;
    std::ifstream f(dir.file(out), std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  };
  const std::string with = render_png(path, "with.png"), without = render_png(plain, "without.png");
  EXPECT_FALSE(with.empty());
  EXPECT_EQ(with, without);
}

TEST(GltfExtensionValues, MemberOfTheWrongTypeIsAnErrorWhenRequiredElseAWarningAndIgnored) {
  TempDir dir;
  auto transform = [](json& d) -> json& {
    return d["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["extensions"]["KHR_texture_transform"];
  };
  auto no_transform = [](const Scene& s) { EXPECT_TRUE(s.materials.at(0).base_color_texture.transform.identity()); };
  auto no_lights = [](const Scene& s) { EXPECT_TRUE(s.lights.empty()); };
  struct Case {
    std::string extension;
    std::function<void(json&)> change;
    std::string problem;  // after "FILE: "
    std::string ignoring;
    std::function<void(const Scene&)> ignored;  // checks that the value was ignored
  } cases[] = {
      {"KHR_materials_emissive_strength",
       [](json& d) { d["materials"][0]["extensions"]["KHR_materials_emissive_strength"]["emissiveStrength"] = "bright"; },
       "material 0 (Brick) KHR_materials_emissive_strength emissiveStrength is \"bright\", not a finite number",
       "KHR_materials_emissive_strength there", [](const Scene& s) { expect_near(s.materials.at(0).emissive, {1, 1, 1}); }},
      {"KHR_materials_emissive_strength",
       [](json& d) { d["materials"][0]["extensions"]["KHR_materials_emissive_strength"]["emissiveStrength"] = nullptr; },
       "material 0 (Brick) KHR_materials_emissive_strength emissiveStrength is null, not a finite number",
       "KHR_materials_emissive_strength there", [](const Scene& s) { expect_near(s.materials.at(0).emissive, {1, 1, 1}); }},
      {"KHR_materials_specular",
       [](json& d) { d["materials"][0]["extensions"]["KHR_materials_specular"]["specularColorFactor"] = {1, 1}; },
       "material 0 (Brick) KHR_materials_specular specularColorFactor is [1,1], not three finite numbers",
       "KHR_materials_specular there", [](const Scene& s) { EXPECT_FLOAT_EQ(s.materials.at(0).specular, 1.f); }},
      {"KHR_texture_transform", [&](json& d) { transform(d)["offset"] = {1, "x"}; },
       "material 0 (Brick) baseColorTexture KHR_texture_transform offset is [1,\"x\"], not two finite numbers",
       "KHR_texture_transform there", no_transform},
      {"KHR_texture_transform", [&](json& d) { transform(d)["rotation"] = "a lot"; },
       "material 0 (Brick) baseColorTexture KHR_texture_transform rotation is \"a lot\", not a finite number",
       "KHR_texture_transform there", no_transform},
      {"KHR_texture_transform", [&](json& d) { transform(d)["scale"] = {2}; },
       "material 0 (Brick) baseColorTexture KHR_texture_transform scale is [2], not two finite numbers",
       "KHR_texture_transform there", no_transform},
      {"KHR_texture_transform", [&](json& d) { transform(d)["texCoord"] = 1.5; },
       "material 0 (Brick) baseColorTexture KHR_texture_transform texCoord is 1.5, not a non-negative integer",
       "KHR_texture_transform there", no_transform},
      {"KHR_lights_punctual", [](json& d) { d["nodes"][1]["extensions"]["KHR_lights_punctual"]["light"] = "0"; },
       "node 1 (Lamp) KHR_lights_punctual light is \"0\", not a non-negative integer", "KHR_lights_punctual there",
       no_lights},
      {"KHR_lights_punctual", [](json& d) { d["extensions"]["KHR_lights_punctual"]["lights"][0]["intensity"] = "x"; },
       "KHR_lights_punctual light 0 intensity is \"x\", not a finite number", "light 0", no_lights},
      {"KHR_lights_punctual", [](json& d) { d["extensions"]["KHR_lights_punctual"] = {1}; },
       "root KHR_lights_punctual is [1], not an object", "it and every node's light", no_lights},
      {"MSFT_texture_dds", [](json& d) { d["textures"][0]["extensions"]["MSFT_texture_dds"]["source"] = "1"; },
       "texture 0 MSFT_texture_dds source is \"1\", not a non-negative integer", "MSFT_texture_dds there",
       [](const Scene& s) { EXPECT_EQ(s.textures.at(0).width(), 2); }},  // the texture's own PNG
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.problem);
    const std::string required = extension_gltf(dir, c.change, c.extension, true);
    EXPECT_EQ(load_error(required), required + ": " + c.problem + " (" + c.extension + " is in extensionsRequired)");
    const std::string used = extension_gltf(dir, c.change, c.extension, false);
    Scene s;
    EXPECT_EQ(warnings_of([&] { s = load_scene(used); }),
              "warning: " + used + ": " + c.problem + "; ignoring " + c.ignoring + "\n");
    c.ignored(s);
  }
}

TEST(GltfExtensionValues, IdsBeyondThirtyTwoBitsAreOutOfRange) {
  // tinygltf would keep the low 32 bits (light 0 here): refused, required or not.
  TempDir dir;
  const std::string path = extension_gltf(
      dir, [](json& d) { d["nodes"][1]["extensions"]["KHR_lights_punctual"]["light"] = 4294967296; }, "", false);
  EXPECT_EQ(load_error(path), path + ": node 1 (Lamp) KHR_lights_punctual light 4294967296 is out of range");
}

// --- Extensions relief does not implement (§3.12 extensionsUsed) ---------------------------------

TEST(GltfExtensionWarnings, UnimplementedUsedExtensionGetsOneWarningLine) {
  TempDir dir;
  Gltf g;
  g.doc["extensionsUsed"] = {"EXT_lights_image_based", "KHR_lights_punctual", "EXT_lights_image_based"};
  g.scene({g.node({{"mesh", g.mesh(triangle(g))}})});
  const std::string path = g.write(dir, "ibl.gltf");
  const std::string line =
      "warning: " + path + ": ignoring EXT_lights_image_based: the image will differ from viewers that support it\n";
  EXPECT_EQ(warnings_of([&] { load_scene(path); }), line);
  const test::CommandResult r = test::run_cli("info " + path);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(occurrences(r.output, line), 1u) << r.output;
  EXPECT_EQ(occurrences(r.output, "warning:"), 1u) << r.output;
}

}  // namespace
}  // namespace relief
