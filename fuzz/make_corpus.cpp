// Writes the fuzz seed corpus: small VALID inputs for every target, made by relief's own writers and
// this file's glTF builder. Usage: relief_make_corpus DIR  ->  DIR/<target>/seed_*.
// Every seed is checked to load before it is written (a seed that fails would teach nothing).
#include <draco/compression/encode.h>
#include <draco/mesh/triangle_soup_mesh_builder.h>
#include <meshoptimizer.h>
#include <stb_image_write.h>
#include <webp/encode.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "relief/error.h"
#include "relief/image/image.h"
#include "relief/film/render_parts.h"
#include "relief/options/numeric_flags.h"
#include "relief/scene/load_scene.h"
#include "relief/image/dds.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Bytes = std::vector<uint8_t>;

fs::path root;

void put(const std::string& target, const std::string& name, const void* data, size_t size) {
  fs::create_directories(root / target);
  std::ofstream f(root / target / name, std::ios::binary);
  f.write(static_cast<const char*>(data), std::streamsize(size));
  std::printf("  %s/%s (%zu bytes)\n", target.c_str(), name.c_str(), size);
}
void put(const std::string& target, const std::string& name, const Bytes& b) { put(target, name, b.data(), b.size()); }
void put(const std::string& target, const std::string& name, const std::string& s) { put(target, name, s.data(), s.size()); }

void append(void* ctx, void* data, int size) {
  auto* v = static_cast<Bytes*>(ctx);
  v->insert(v->end(), static_cast<uint8_t*>(data), static_cast<uint8_t*>(data) + size);
}

Bytes pixels(int w, int h, int c) {
  Bytes p(size_t(w) * h * c);
  for (size_t i = 0; i < p.size(); ++i) p[i] = uint8_t((i * 37) ^ (i >> 3));
  return p;
}

Bytes png(int w, int h, int c) {
  Bytes out, px = pixels(w, h, c);
  stbi_write_png_to_func(append, &out, w, h, c, px.data(), w * c);
  return out;
}

}  // namespace

// tinygltf's encoder (in its implementation, not declared by its header; outside the anonymous
// namespace, or the declaration names a function of this file that nothing defines).
namespace tinygltf {
std::string base64_encode(unsigned char const* bytes, unsigned int length);
}

namespace {

std::string base64(const Bytes& data) { return tinygltf::base64_encode(data.data(), unsigned(data.size())); }

struct Gltf {
  json doc = {{"asset", {{"version", "2.0"}}}};
  Bytes bin;
  std::vector<json> extra_buffers;  // buffers 1, 2, ... (a meshopt fallback)

  int view(const void* data, size_t size, size_t stride = 0) {
    while (bin.size() % 4) bin.push_back(0);
    size_t offset = bin.size();
    bin.insert(bin.end(), static_cast<const uint8_t*>(data), static_cast<const uint8_t*>(data) + size);
    json v = {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", size}};
    if (stride) v["byteStride"] = stride;
    doc["bufferViews"].push_back(v);
    return int(doc["bufferViews"].size()) - 1;
  }
  template <typename T>
  int accessor(const std::vector<T>& v, int type, const char* kind, int comps, bool normalized = false) {
    json a = {{"bufferView", view(v.data(), v.size() * sizeof(T))}, {"componentType", type},
              {"count", v.size() / comps}, {"type", kind}};
    if (normalized) a["normalized"] = true;
    doc["accessors"].push_back(a);
    return int(doc["accessors"].size()) - 1;
  }
  std::string gltf() const {
    json d = doc;
    d["buffers"] = {{{"byteLength", bin.size()}, {"uri", "data:application/octet-stream;base64," + base64(bin)}}};
    for (const json& b : extra_buffers) d["buffers"].push_back(b);
    return d.dump();
  }
  Bytes glb() const {
    json d = doc;
    Bytes b = bin;
    while (b.size() % 4) b.push_back(0);
    d["buffers"] = {{{"byteLength", bin.size()}}};
    for (const json& extra : extra_buffers) d["buffers"].push_back(extra);
    std::string text = d.dump();
    while (text.size() % 4) text += ' ';
    Bytes out;
    auto u32 = [&](uint32_t v) {
      for (int i = 0; i < 4; ++i) out.push_back(uint8_t(v >> (8 * i)));
    };
    u32(0x46546C67);
    u32(2);
    u32(uint32_t(28 + text.size() + b.size()));
    u32(uint32_t(text.size()));
    u32(0x4E4F534A);
    out.insert(out.end(), text.begin(), text.end());
    u32(uint32_t(b.size()));
    u32(0x004E4942);
    out.insert(out.end(), b.begin(), b.end());
    return out;
  }
};

constexpr int kFloat = 5126, kByte = 5120, kUByte = 5121, kShort = 5122, kUShort = 5123, kUInt = 5125;

// An indexed quad with normals, tangents, UVs and a textured material (image in a buffer view).
Gltf textured_quad() {
  Gltf g;
  int pos = g.accessor(std::vector<float>{0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0}, kFloat, "VEC3", 3);
  int nrm = g.accessor(std::vector<float>{0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1}, kFloat, "VEC3", 3);
  int tan = g.accessor(std::vector<float>{1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, -1, 1, 0, 0, 1}, kFloat, "VEC4", 4);
  int uv = g.accessor(std::vector<uint16_t>{0, 65535, 65535, 65535, 65535, 0, 0, 0}, kUShort, "VEC2", 2, true);
  int idx = g.accessor(std::vector<uint16_t>{0, 1, 2, 0, 2, 3}, kUShort, "SCALAR", 1);
  Bytes image = png(4, 4, 3);
  int iv = g.view(image.data(), image.size());
  g.doc["images"] = {{{"bufferView", iv}, {"mimeType", "image/png"}}};
  g.doc["samplers"] = {{{"wrapS", 33071}, {"wrapT", 33648}, {"magFilter", 9728}}};
  g.doc["textures"] = {{{"source", 0}, {"sampler", 0}}};
  g.doc["materials"] = {{{"pbrMetallicRoughness",
                          {{"baseColorTexture",
                            {{"index", 0},
                             {"extensions", {{"KHR_texture_transform", {{"offset", {0.5, 0}}, {"rotation", 0.3}, {"scale", {2, 2}}}}}}}},
                           {"metallicRoughnessTexture", {{"index", 0}}},
                           {"baseColorFactor", {1, 0.5, 0.5, 1}}}},
                         {"normalTexture", {{"index", 0}, {"scale", 0.5}}},
                         {"emissiveTexture", {{"index", 0}}},
                         {"emissiveFactor", {1, 1, 1}},
                         {"doubleSided", true},
                         {"extensions",
                          {{"KHR_materials_emissive_strength", {{"emissiveStrength", 2}}},
                           {"KHR_materials_specular", {{"specularFactor", 0.5}, {"specularColorFactor", {1, 0.9, 0.8}}}}}}}};
  g.doc["extensionsUsed"] = {"KHR_texture_transform", "KHR_materials_emissive_strength", "KHR_materials_specular"};
  g.doc["meshes"] = {{{"name", "quad"},
                      {"primitives",
                       {{{"attributes", {{"POSITION", pos}, {"NORMAL", nrm}, {"TANGENT", tan}, {"TEXCOORD_0", uv}}},
                         {"indices", idx},
                         {"material", 0}}}}}};
  const double s = 0.7071067811865476;
  g.doc["nodes"] = {{{"mesh", 0}, {"translation", {0, 0, -2}}, {"rotation", {0, 0, s, s}}, {"scale", {1, -1, 1}}}};
  g.doc["scenes"] = {{{"nodes", {0}}}};
  g.doc["scene"] = 0;
  return g;
}

// Strips and fans, a sparse accessor, a bufferView-less accessor, interleaved data, lights and
// cameras in a node hierarchy.
Gltf topologies() {
  Gltf g;
  std::vector<float> interleaved = {0, 0, 0, 0, 0, 1, 1, 0, 0, 0, 0, 1, 0, 1, 0, 0, 0, 1, 1, 1, 0, 0, 0, 1};
  int v = g.view(interleaved.data(), interleaved.size() * 4, 24);
  g.doc["accessors"].push_back({{"bufferView", v}, {"componentType", kFloat}, {"count", 4}, {"type", "VEC3"}});
  g.doc["accessors"].push_back(
      {{"bufferView", v}, {"byteOffset", 12}, {"componentType", kFloat}, {"count", 4}, {"type", "VEC3"}});
  std::vector<uint8_t> strip = {0, 1, 2, 3};
  int sv = g.view(strip.data(), strip.size());
  g.doc["accessors"].push_back({{"bufferView", sv}, {"componentType", kUByte}, {"count", 4}, {"type", "SCALAR"}});
  std::vector<uint32_t> sparse_idx = {1};
  std::vector<float> sparse_val = {2, 0, 0};
  int si = g.view(sparse_idx.data(), 4), sval = g.view(sparse_val.data(), 12);
  g.doc["accessors"].push_back({{"componentType", kFloat},
                                {"count", 3},
                                {"type", "VEC3"},
                                {"sparse",
                                 {{"count", 1},
                                  {"indices", {{"bufferView", si}, {"componentType", kUInt}}},
                                  {"values", {{"bufferView", sval}}}}}});
  g.doc["meshes"] = {{{"primitives",
                       {{{"attributes", {{"POSITION", 0}, {"NORMAL", 1}}}, {"indices", 2}, {"mode", 5}},
                        {{"attributes", {{"POSITION", 0}}}, {"mode", 6}},
                        {{"attributes", {{"POSITION", 3}}}},
                        {{"attributes", {{"POSITION", 0}}}, {"mode", 1}}}}}};
  g.doc["cameras"] = {{{"type", "perspective"}, {"perspective", {{"yfov", 0.8}, {"znear", 0.1}, {"aspectRatio", 1.5}}}},
                      {{"type", "orthographic"}, {"orthographic", {{"xmag", 2}, {"ymag", 1}, {"znear", 0}, {"zfar", 10}}}}};
  g.doc["extensions"] = {{"KHR_lights_punctual",
                          {{"lights",
                            {{{"type", "point"}, {"intensity", 5}, {"color", {1, 1, 1}}, {"range", 10}},
                             {{"type", "spot"}, {"spot", {{"innerConeAngle", 0.1}, {"outerConeAngle", 0.5}}}},
                             {{"type", "directional"}, {"intensity", 2}}}}}}};
  g.doc["extensionsUsed"] = {"KHR_lights_punctual"};
  g.doc["nodes"] = {{{"children", {1, 2, 3}}, {"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 1, 2, 3, 1}}},
                    {{"mesh", 0}},
                    {{"camera", 0}, {"translation", {0, 0, 5}}},
                    {{"camera", 1}, {"children", {4}}},
                    {{"extensions", {{"KHR_lights_punctual", {{"light", 1}}}}}}};
  return g;  // no "scenes": every root node is shown
}

// The textured quad with extension values of the wrong type where the extensions are only used
// (warnings, each value ignored), a second texture coordinate set read through a transform's
// texCoord, a third read with a warning, and extensions relief does not implement (each named once),
// so the fuzzer starts inside the loader's extension and texture coordinate checks.
Gltf extension_values() {
  Gltf g = textured_quad();
  json& prim = g.doc["meshes"][0]["primitives"][0];
  prim["attributes"]["TEXCOORD_1"] = prim["attributes"]["TEXCOORD_0"];
  prim["attributes"]["TEXCOORD_2"] = prim["attributes"]["TEXCOORD_0"];
  json& m = g.doc["materials"][0];
  m["name"] = "wrong types";
  m["pbrMetallicRoughness"]["baseColorTexture"]["extensions"]["KHR_texture_transform"] = {
      {"offset", {1, "x"}}, {"rotation", "a lot"}, {"texCoord", 1.5}};
  m["pbrMetallicRoughness"]["metallicRoughnessTexture"] = {{"index", 0}, {"texCoord", 2}};
  m["normalTexture"]["extensions"]["KHR_texture_transform"] = {{"scale", {2, 2}}, {"texCoord", 1}};
  m["extensions"]["KHR_materials_emissive_strength"] = {{"emissiveStrength", "bright"}};
  m["extensions"]["KHR_materials_specular"]["specularTexture"] = {{"index", 0}};
  m["extensions"]["RELIEF_materials_height"] = {1, 2};
  g.doc["textures"][0]["extensions"]["MSFT_texture_dds"] = {{"source", "0"}};
  g.doc["extensions"]["KHR_lights_punctual"]["lights"] = {{{"type", "point"}, {"intensity", "x"}},
                                                          {{"type", "directional"}, {"color", {1, 1, 1}}}};
  g.doc["nodes"].push_back({{"extensions", {{"KHR_lights_punctual", {{"light", 1}}}}}});
  g.doc["nodes"].push_back({{"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
  g.doc["nodes"].push_back({{"extensions", {{"KHR_lights_punctual", {{"light", "1"}}}}}});
  g.doc["scenes"][0]["nodes"] = {0, 1, 2, 3};
  g.doc["extensionsUsed"] = {"KHR_texture_transform", "KHR_materials_emissive_strength", "KHR_materials_specular",
                             "RELIEF_materials_height", "MSFT_texture_dds", "KHR_lights_punctual",
                             "KHR_materials_clearcoat", "KHR_materials_sheen", "KHR_materials_clearcoat"};
  return g;
}

// The KHR_materials_* extensions relief reads, every member set (textures on TEXCOORD_1, one with
// a transform, the coat's normal map with a scale; the unit tests cover every member), in two seeds of under 3 KB: the layers
// (clearcoat with a factor out of range, sheen, transmission, volume, ior 0, and
// KHR_materials_dispersion, reported as not rendered) and the rest (specular, anisotropy,
// iridescence, diffuse transmission) with a KHR_materials_variants variant mapping a second material.
Gltf material_extensions(bool layers) {
  Gltf g = textured_quad();
  json& prim = g.doc["meshes"][0]["primitives"][0];
  prim["attributes"]["TEXCOORD_1"] = prim["attributes"]["TEXCOORD_0"];
  const json t = {{"index", 0}, {"texCoord", 1}};
  json& m = g.doc["materials"][0];
  m["name"] = "layers";
  if (layers) {
    m["extensions"] = {
        {"KHR_materials_clearcoat",
         {{"clearcoatFactor", 1.5},
          {"clearcoatTexture", {{"index", 0}, {"extensions", {{"KHR_texture_transform", {{"rotation", 0.5}}}}}}},
          {"clearcoatRoughnessFactor", 0.2}, {"clearcoatRoughnessTexture", t},
          {"clearcoatNormalTexture", {{"index", 0}, {"scale", 0.5}}}}},
        {"KHR_materials_sheen",
         {{"sheenColorFactor", {1, 0.5, 0.2}}, {"sheenColorTexture", t}, {"sheenRoughnessFactor", 0.4}, {"sheenRoughnessTexture", t}}},
        {"KHR_materials_transmission", {{"transmissionFactor", 0.8}, {"transmissionTexture", t}}},
        {"KHR_materials_volume",
         {{"thicknessFactor", 0.5}, {"thicknessTexture", t}, {"attenuationDistance", 2}, {"attenuationColor", {0.9, 0.5, 0.3}}}},
        {"KHR_materials_ior", {{"ior", 0}}},
        {"KHR_materials_dispersion", {{"dispersion", 0.1}}}};
  } else {
    m["extensions"] = {
        {"KHR_materials_specular",
         {{"specularFactor", 0.7}, {"specularTexture", t}, {"specularColorTexture", t}}},
        {"KHR_materials_anisotropy", {{"anisotropyStrength", 0.6}, {"anisotropyTexture", t}}},
        {"KHR_materials_iridescence",
         {{"iridescenceFactor", 1}, {"iridescenceTexture", t}, {"iridescenceIor", 1.4},
          {"iridescenceThicknessMaximum", 500}, {"iridescenceThicknessTexture", t}}},
        {"KHR_materials_diffuse_transmission",
         {{"diffuseTransmissionFactor", 0.3}, {"diffuseTransmissionTexture", t},
          {"diffuseTransmissionColorTexture", t}}}};
    g.doc["extensions"]["KHR_materials_variants"]["variants"] = {{{"name", "a"}}, {{"name", "b"}}};
    prim["extensions"]["KHR_materials_variants"]["mappings"] = {{{"material", 1}, {"variants", {1}}}};
  }
  json used = {"KHR_texture_transform"};
  for (auto it = m["extensions"].begin(); it != m["extensions"].end(); ++it) used.push_back(it.key());
  g.doc["extensionsUsed"] = used;
  if (!layers) {  // (after the last use of m, which the push_back may move)
    g.doc["extensionsUsed"].push_back("KHR_materials_variants");
    g.doc["materials"].push_back({{"name", "b"}});
  }
  return g;
}

// Alpha coverage and vertex colours: the textured quad as MASK (alphaCutoff) with COLOR_0 as
// normalized unsigned short RGBA, and a second primitive as BLEND with COLOR_0 as normalized
// unsigned byte RGB, sharing the positions.
Gltf alpha_colors() {
  Gltf g = textured_quad();
  json& prim = g.doc["meshes"][0]["primitives"][0];
  prim["attributes"]["COLOR_0"] =
      g.accessor(std::vector<uint16_t>{65535, 0, 0, 65535, 0, 65535, 0, 32768, 0, 0, 65535, 0, 65535, 65535, 65535, 65535}, kUShort,
                 "VEC4", 4, true);
  json second = prim;
  second["attributes"]["COLOR_0"] =
      g.accessor(std::vector<uint8_t>{255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255}, kUByte, "VEC3", 3, true);
  second["material"] = 1;
  g.doc["meshes"][0]["primitives"].push_back(second);
  g.doc["materials"][0]["alphaMode"] = "MASK";
  g.doc["materials"][0]["alphaCutoff"] = 0.4;
  g.doc["materials"].push_back({{"name", "blend"},
                                {"alphaMode", "BLEND"},
                                {"pbrMetallicRoughness", {{"baseColorFactor", {1, 1, 1, 0.25}}, {"baseColorTexture", {{"index", 0}}}}}});
  return g;
}

// A quad whose attributes use KHR_mesh_quantization's types: normalized short positions under a
// dequantizing node, normalized byte normals and tangents, unnormalized unsigned byte and unsigned
// short texture coordinates; a second primitive with unsigned short positions and normalized byte
// texture coordinates.
Gltf quantized() {
  Gltf g;
  // (Elements padded to 4 bytes, as §3.6.2.4 has vertex attributes aligned: count and type fixed below.)
  auto padded = [&](int accessor, const char* type, size_t count, size_t stride) {
    json& a = g.doc["accessors"][size_t(accessor)];
    a["type"] = type;
    a["count"] = count;
    g.doc["bufferViews"][a["bufferView"].get<size_t>()]["byteStride"] = stride;
    return accessor;
  };
  json attributes = {
      {"POSITION", padded(g.accessor(std::vector<int16_t>{0, 0, 0, 0, 32767, 0, 0, 0, 32767, 32767, 0, 0, 0, 32767, 0, 0}, kShort,
                                     "VEC4", 4, true), "VEC3", 4, 8)},
      {"NORMAL", padded(g.accessor(std::vector<int8_t>{0, 0, 127, 0, 0, 0, 127, 0, 0, 0, 127, 0, 0, 0, 127, 0}, kByte, "VEC4", 4, true),
                        "VEC3", 4, 4)},
      {"TANGENT", g.accessor(std::vector<int8_t>{127, 0, 0, 127, 127, 0, 0, 127, 127, 0, 0, -128, 127, 0, 0, 127}, kByte, "VEC4", 4, true)},
      {"TEXCOORD_0", padded(g.accessor(std::vector<uint8_t>{0, 4, 0, 0, 4, 4, 0, 0, 4, 0, 0, 0, 0, 0, 0, 0}, kUByte, "VEC4", 4), "VEC2", 4, 4)},
      {"TEXCOORD_1", g.accessor(std::vector<uint16_t>{0, 0, 9, 0, 9, 9, 0, 9}, kUShort, "VEC2", 2)}};
  json second = {{"attributes",
                  {{"POSITION", padded(g.accessor(std::vector<uint16_t>{0, 0, 0, 0, 9, 0, 0, 0, 0, 9, 0, 0}, kUShort, "VEC4", 4), "VEC3", 3, 8)},
                   {"TEXCOORD_0", g.accessor(std::vector<int8_t>{0, 0, 127, -127, -128, 64, 0, 0}, kByte, "VEC2", 2, true)}}}};
  g.doc["accessors"][size_t(second["attributes"]["TEXCOORD_0"])]["count"] = 3;
  g.doc["meshes"] = {{{"primitives", {{{"attributes", attributes}, {"indices", g.accessor(std::vector<uint8_t>{0, 1, 2, 0, 2, 3}, kUByte, "SCALAR", 1)}},
                                      second}}}};
  g.doc["nodes"] = {{{"mesh", 0}, {"scale", {1.0 / 32767, 1.0 / 32767, 1.0 / 32767}}, {"translation", {-0.5, -0.5, 0}}}};
  g.doc["extensionsUsed"] = {"KHR_mesh_quantization"};
  g.doc["extensionsRequired"] = {"KHR_mesh_quantization"};
  return g;
}

// EXT_meshopt_compression: the quad's vertex streams and indices through every mode and filter
// (ATTRIBUTES with OCTAHEDRAL normals, QUATERNION tangents, EXPONENTIAL positions, no filter for
// the texture coordinates; TRIANGLES for a list, INDICES for a strip), the views in a tagged
// fallback buffer without data.
Gltf meshopt() {
  Gltf g;
  const size_t n = 4;
  std::vector<float> pos = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0}, nrm(16), quat(16);
  for (size_t v = 0; v < n; ++v) {
    nrm[4 * v + 2] = 1;
    quat[4 * v] = 0.6f, quat[4 * v + 3] = 0.8f;
  }
  std::vector<uint16_t> uv = {0, 65535, 65535, 65535, 65535, 0, 0, 0};
  std::vector<unsigned> list = {0, 1, 2, 0, 2, 3}, strip = {0, 1, 3, 2};
  size_t fallback = 0;
  // One compressed view: `raw` (count elements of `stride` bytes) encoded by `mode`.
  auto compressed = [&](const Bytes& raw, size_t count, size_t stride, const char* mode, const char* filter) {
    Bytes out;
    if (std::string(mode) == "ATTRIBUTES") {
      out.resize(meshopt_encodeVertexBufferBound(count, stride));
      out.resize(meshopt_encodeVertexBuffer(out.data(), out.size(), raw.data(), count, stride));
    } else {
      std::vector<unsigned> idx(count);
      for (size_t i = 0; i < count; ++i) idx[i] = stride == 2 ? uint16_t(raw[2 * i] | raw[2 * i + 1] << 8) : raw[4 * i];
      const bool triangles = std::string(mode) == "TRIANGLES";
      out.resize(triangles ? meshopt_encodeIndexBufferBound(count, n) : meshopt_encodeIndexSequenceBound(count, n));
      out.resize(triangles ? meshopt_encodeIndexBuffer(out.data(), out.size(), idx.data(), count)
                           : meshopt_encodeIndexSequence(out.data(), out.size(), idx.data(), count));
    }
    const int v = g.view(out.data(), out.size());
    json& jv = g.doc["bufferViews"][size_t(v)];
    json ext = {{"buffer", 0}, {"byteOffset", jv["byteOffset"]}, {"byteLength", out.size()}, {"byteStride", stride},
                {"count", count}, {"mode", mode}};
    if (filter) ext["filter"] = filter;
    jv = {{"buffer", 1}, {"byteOffset", fallback}, {"byteLength", count * stride}, {"extensions", {{"EXT_meshopt_compression", ext}}}};
    if (std::string(mode) == "ATTRIBUTES") jv["byteStride"] = stride;
    fallback += (count * stride + 3) / 4 * 4;
    return v;
  };
  Bytes p(n * 12), o(n * 4), q(n * 8), t(reinterpret_cast<uint8_t*>(uv.data()), reinterpret_cast<uint8_t*>(uv.data()) + 16);
  meshopt_encodeFilterExp(p.data(), n, 12, 15, pos.data());
  meshopt_encodeFilterOct(o.data(), n, 4, 8, nrm.data());
  meshopt_encodeFilterQuat(q.data(), n, 8, 12, quat.data());
  Bytes l(12), st(16);
  for (size_t i = 0; i < 6; ++i) l[2 * i] = uint8_t(list[i]);
  for (size_t i = 0; i < 4; ++i) st[4 * i] = uint8_t(strip[i]);
  auto accessor = [&](int view, int type, size_t count, const char* kind, bool normalized) {
    json a = {{"bufferView", view}, {"componentType", type}, {"count", count}, {"type", kind}};
    if (normalized) a["normalized"] = true;
    g.doc["accessors"].push_back(a);
    return int(g.doc["accessors"].size()) - 1;
  };
  json attributes = {{"POSITION", accessor(compressed(p, n, 12, "ATTRIBUTES", "EXPONENTIAL"), kFloat, n, "VEC3", false)},
                     {"NORMAL", accessor(compressed(o, n, 4, "ATTRIBUTES", "OCTAHEDRAL"), kByte, n, "VEC3", true)},
                     {"TANGENT", accessor(compressed(q, n, 8, "ATTRIBUTES", "QUATERNION"), kShort, n, "VEC4", true)},
                     {"TEXCOORD_0", accessor(compressed(t, n, 4, "ATTRIBUTES", nullptr), kUShort, n, "VEC2", true)}};
  g.doc["meshes"] = {{{"primitives",
                       {{{"attributes", attributes}, {"indices", accessor(compressed(l, 6, 2, "TRIANGLES", nullptr), kUShort, 6, "SCALAR", false)}},
                        {{"attributes", attributes},
                         {"indices", accessor(compressed(st, 4, 4, "INDICES", nullptr), kUInt, 4, "SCALAR", false)},
                         {"mode", 5}}}}}};
  g.doc["nodes"] = {{{"mesh", 0}}};
  g.extra_buffers.push_back({{"byteLength", fallback}, {"extensions", {{"EXT_meshopt_compression", {{"fallback", true}}}}}});
  g.doc["extensionsUsed"] = {"EXT_meshopt_compression", "KHR_mesh_quantization"};
  g.doc["extensionsRequired"] = {"EXT_meshopt_compression", "KHR_mesh_quantization"};
  return g;
}

// KHR_draco_mesh_compression: the quad as a Draco mesh (positions quantized to 11 bits, normals,
// unsigned short texture coordinates), its accessors without buffer views; a second primitive of
// the same stream whose accessors also have the uncompressed data (the fallback, the extension
// then only used would apply; here it is required, so only the Draco data is read).
Gltf draco() {
  draco::TriangleSoupMeshBuilder b;
  b.Start(2);
  const int pos = b.AddAttribute(draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32);
  const int nrm = b.AddAttribute(draco::GeometryAttribute::NORMAL, 3, draco::DT_FLOAT32);
  const int tex = b.AddAttribute(draco::GeometryAttribute::TEX_COORD, 2, draco::DT_UINT16, true);
  const float p[4][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, n[3] = {0, 0, 1};
  const uint16_t t[4][2] = {{0, 65535}, {65535, 65535}, {65535, 0}, {0, 0}};
  const int faces[2][3] = {{0, 1, 2}, {0, 2, 3}};
  for (int f = 0; f < 2; ++f) {
    b.SetAttributeValuesForFace(pos, draco::FaceIndex(f), p[faces[f][0]], p[faces[f][1]], p[faces[f][2]]);
    b.SetAttributeValuesForFace(nrm, draco::FaceIndex(f), n, n, n);
    b.SetAttributeValuesForFace(tex, draco::FaceIndex(f), t[faces[f][0]], t[faces[f][1]], t[faces[f][2]]);
  }
  std::unique_ptr<draco::Mesh> mesh = b.Finalize();
  draco::Encoder encoder;
  encoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION, 11);
  draco::EncoderBuffer out;
  if (!encoder.EncodeMeshToBuffer(*mesh, &out).ok()) throw std::runtime_error("Draco encoding failed");
  Gltf g;
  const int view = g.view(out.data(), out.size());
  const size_t points = mesh->num_points();
  auto accessor = [&](int type, size_t count, const char* kind, bool normalized) {
    json a = {{"componentType", type}, {"count", count}, {"type", kind}};
    if (normalized) a["normalized"] = true;
    g.doc["accessors"].push_back(a);
    return int(g.doc["accessors"].size()) - 1;
  };
  json ext = {{"bufferView", view},
              {"attributes", {{"POSITION", mesh->attribute(pos)->unique_id()}, {"NORMAL", mesh->attribute(nrm)->unique_id()},
                              {"TEXCOORD_0", mesh->attribute(tex)->unique_id()}}}};
  json prim = {{"attributes", {{"POSITION", accessor(kFloat, points, "VEC3", false)}, {"NORMAL", accessor(kFloat, points, "VEC3", false)},
                               {"TEXCOORD_0", accessor(kUShort, points, "VEC2", true)}}},
               {"indices", accessor(kUByte, 6, "SCALAR", false)},
               {"extensions", {{"KHR_draco_mesh_compression", ext}}}};
  json fallback = prim;
  fallback["attributes"]["POSITION"] = g.accessor(std::vector<float>(points * 3, 0.5f), kFloat, "VEC3", 3);
  fallback["indices"] = g.accessor(std::vector<uint8_t>{0, 1, 2, 0, 2, 3}, kUByte, "SCALAR", 1);
  g.doc["meshes"] = {{{"primitives", {prim, fallback}}}};
  g.doc["nodes"] = {{{"mesh", 0}}};
  g.doc["extensionsUsed"] = {"KHR_draco_mesh_compression"};
  g.doc["extensionsRequired"] = {"KHR_draco_mesh_compression"};
  return g;
}

Bytes webp(int w, int h, int channels, bool lossless) {
  Bytes px = pixels(w, h, channels);
  uint8_t* out = nullptr;
  size_t size = 0;
  if (lossless) size = channels == 4 ? WebPEncodeLosslessRGBA(px.data(), w, h, w * 4, &out) : WebPEncodeLosslessRGB(px.data(), w, h, w * 3, &out);
  else size = channels == 4 ? WebPEncodeRGBA(px.data(), w, h, w * 4, 60, &out) : WebPEncodeRGB(px.data(), w, h, w * 3, 60, &out);
  Bytes b(out, out + size);
  WebPFree(out);
  return b;
}

// EXT_texture_webp and KHR_texture_basisu: the textured quad's texture reads a WebP image (its PNG
// the fallback); a second texture's KHR_texture_basisu names a KTX2 image (only its identifier and
// a header's zeros: relief never decodes it) and falls back to the PNG.
Gltf webp_textures() {
  Gltf g = textured_quad();
  const Bytes w = webp(4, 4, 3, true);
  g.doc["images"].push_back({{"bufferView", g.view(w.data(), w.size())}, {"mimeType", "image/webp"}});
  Bytes ktx2(64, 0);
  const uint8_t id[12] = {0xAB, 'K', 'T', 'X', ' ', '2', '0', 0xBB, '\r', '\n', 0x1A, '\n'};
  std::memcpy(ktx2.data(), id, 12);
  g.doc["images"].push_back({{"bufferView", g.view(ktx2.data(), ktx2.size())}, {"mimeType", "image/ktx2"}});
  g.doc["textures"][0]["extensions"]["EXT_texture_webp"] = {{"source", 1}};
  g.doc["textures"].push_back({{"source", 0}, {"extensions", {{"KHR_texture_basisu", {{"source", 2}}}}}});
  g.doc["materials"][0]["normalTexture"]["index"] = 1;
  g.doc["extensionsUsed"].push_back("EXT_texture_webp");
  g.doc["extensionsUsed"].push_back("KHR_texture_basisu");
  return g;
}

// Instancing: the textured quad (without emission, which the loader flattens) placed by three
// nodes, one mirrored, one with EXT_mesh_gpu_instancing (float translations and scales, rotations
// as normalized shorts): the loader keeps one mesh with instances (LoadOptions::keep_instances).
Gltf instancing() {
  Gltf g = textured_quad();
  g.doc["materials"][0].erase("emissiveTexture");
  g.doc["materials"][0].erase("emissiveFactor");
  const int t = g.accessor(std::vector<float>{0, 0, 0, 2, 0, 0}, kFloat, "VEC3", 3);
  const int r = g.accessor(std::vector<int16_t>{0, 0, 0, 32767, 0, 23170, 0, 23170}, kShort, "VEC4", 4, true);
  const int sc = g.accessor(std::vector<float>{1, 1, 1, -1, 2, 1}, kFloat, "VEC3", 3);
  g.doc["nodes"].push_back({{"mesh", 0}, {"translation", {1, 0, -2}}});
  g.doc["nodes"].push_back({{"mesh", 0},
                            {"translation", {0, 1, -3}},
                            {"extensions",
                             {{"EXT_mesh_gpu_instancing", {{"attributes", {{"TRANSLATION", t}, {"ROTATION", r}, {"SCALE", sc}}}}}}}});
  g.doc["extensionsUsed"].push_back("EXT_mesh_gpu_instancing");
  g.doc["scenes"][0]["nodes"] = {0, 1, 2};
  return g;
}

void check_scene(const std::string& name, const void* data, size_t size) {
  relief::LoadOptions o;
  o.keep_instances = true;  // as relief render loads (and the fuzz targets: fuzz_common.h)
  const relief::Scene s =
      relief::load_gltf_from_memory(static_cast<const unsigned char*>(data), size, "/nonexistent-relief-fuzz/" + name, o);
  if (name.rfind("instancing", 0) == 0 && s.instances.size() != 4)
    throw std::runtime_error(name + ": expected 4 instances, got " + std::to_string(s.instances.size()));
}

void gltf_seeds() {
  for (auto& [name, g] : {std::pair{std::string("quad"), textured_quad()}, std::pair{std::string("topologies"), topologies()},
                          std::pair{std::string("extension_values"), extension_values()},
                          std::pair{std::string("quantized"), quantized()}, std::pair{std::string("meshopt"), meshopt()},
                          std::pair{std::string("draco"), draco()}, std::pair{std::string("webp"), webp_textures()},
                          std::pair{std::string("instancing"), instancing()},
                          std::pair{std::string("material_layers"), material_extensions(true)},
                          std::pair{std::string("material_variants"), material_extensions(false)},
                          std::pair{std::string("alpha_colors"), alpha_colors()}}) {
    std::string text = g.gltf();
    check_scene(name + ".gltf", text.data(), text.size());
    put("gltf", "seed_" + name + ".gltf", text);
    Bytes glb = g.glb();
    check_scene(name + ".glb", glb.data(), glb.size());
    put("glb", "seed_" + name + ".glb", glb);
  }
}

void obj_seeds() {
  // Every texture option with a value of its kind, on keywords relief does not read (so no texture
  // file is opened): the fuzzer starts inside the option checks.
  const std::string mtl =
      "newmtl red\nKd 0.8 0.1 0.1\nKs 0 0 0\nNs 98\nd 0.5\n"
      "map_Ka -o 0.1 0.2 0 -s 1 1 1 -t 0 0 0 -mm 0 1 -bm 0.5 -boost 1.5 -clamp on -blendu off -blendv on "
      "-texres 256 -imfchan r -type sphere -colorspace linear ambient.png\n"
      "newmtl shiny\nKd 0.2 0.2 0.2\nKs 0.5 0.5 0.5\nPr 0.2\nPm 1\nKe 1 1 1\r\nrefl -type cube_top -imfchan l sky.png\r";
  const std::string objs[] = {
      "mtllib scene.mtl\no first\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 0.5 1\n"
      "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\nvn 0 1 0\n"
      "usemtl red\nf 1/1/1 2/2/1 3/3/1 4/4/1\nusemtl shiny\nf 1/1/2 2/2/2 5/3/2\n"
      "o second\ng grp\nusemtl red\nf -5 -4 -3 -2 -1\nf 1//1 3//1 5//1\nl 1 2\n",
      "# no materials, relative indices, polygons\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 0.5 0.5\nv 2 2 2\n"
      "f -6 -5 -4\nf 1 2 3 4 5 6\nf 1 2\ns 1\nf 4 5 6\n"};
  int n = 0;
  for (const std::string& obj : objs) {
    relief::load_obj_from_memory(obj, "/nonexistent-relief-fuzz/seed.obj", {}, [&](const std::string&, std::string* t) {
      *t = mtl;
      return true;
    });
    std::string seed = obj;
    seed += '\0';
    seed += mtl;
    put("obj", "seed_" + std::to_string(n++) + ".obj", seed);
  }
}

void image_seeds() {
  put("image", "seed_rgb.png", png(8, 8, 3));
  put("image", "seed_gray_alpha.png", png(5, 3, 2));
  put("image", "seed_rgba.png", png(16, 4, 4));
  Bytes px = pixels(8, 8, 3), out;
  stbi_write_jpg_to_func(append, &out, 8, 8, 3, px.data(), 80);
  put("image", "seed.jpg", out);
  out.clear();
  stbi_write_bmp_to_func(append, &out, 4, 4, 3, px.data());
  put("image", "seed.bmp", out);
  out.clear();
  stbi_write_tga_to_func(append, &out, 4, 4, 4, pixels(4, 4, 4).data());
  put("image", "seed.tga", out);
  std::vector<float> f(16 * 4 * 3);
  for (size_t i = 0; i < f.size(); ++i) f[i] = float(i % 11) * 0.7f;
  out.clear();
  stbi_write_hdr_to_func(append, &out, 16, 4, 3, f.data());  // width >= 8: run-length encoded
  put("image", "seed_rle.hdr", out);
  out.clear();
  stbi_write_hdr_to_func(append, &out, 4, 2, 3, f.data());  // flat
  put("image", "seed_flat.hdr", out);
  relief::Image img(6, 4, 3);
  for (size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = float(i % 7) * 0.3f;
  fs::path tmp = fs::temp_directory_path() / "relief_make_corpus_seed.exr";
  relief::write_exr(tmp.string(), {{"", &img}});
  std::ifstream in(tmp, std::ios::binary);
  Bytes exr((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  fs::remove(tmp);
  put("image", "seed.exr", exr);
  // A render part (film/render_parts.h): sums with AOV layers and the part's header attributes,
  // so the fuzzer starts inside decode_render_part's checks.
  relief::Accumulation part = relief::start_render_part(3, 2, {relief::Aov::Normal, relief::Aov::Uv, relief::Aov::Depth},
                                                        0x0123456789abcdefull, {1, 2});
  part.samples_done = 3;
  part.sample_budget_log2 = 2;
  for (size_t i = 0; i < part.radiance.size(); ++i) part.radiance[i] = float(i % 5) * 0.25f;
  for (auto& a : part.aovs)
    for (size_t i = 0; i < a.size(); ++i) a[i] = float(i % 3) - 1.f;
  relief::write_render_part(tmp.string(), part, 4);
  std::ifstream part_in(tmp, std::ios::binary);
  Bytes part_exr((std::istreambuf_iterator<char>(part_in)), std::istreambuf_iterator<char>());
  part_in.close();
  (void)relief::decode_render_part(part_exr.data(), part_exr.size(), "seed_render_part.exr");
  fs::remove(tmp);
  put("image", "seed_render_part.exr", part_exr);
  // WebP: lossless RGB and RGBA (VP8L), lossy RGB (VP8) and RGBA (VP8X with an ALPH chunk).
  put("image", "seed_lossless_rgb.webp", webp(6, 5, 3, true));
  put("image", "seed_lossless_rgba.webp", webp(4, 4, 4, true));
  put("image", "seed_lossy_rgb.webp", webp(8, 8, 3, false));
  put("image", "seed_lossy_rgba.webp", webp(8, 4, 4, false));
  // DDS: BC5 with a DX10 header (odd size: 6x5, 2x2 blocks), BC4, and legacy FourCC headers.
  Bytes blocks = pixels(4, 4, 4);
  put("image", "seed_bc5.dds", relief::encode_dds(6, 5, 2, blocks.data(), 64));
  put("image", "seed_bc4.dds", relief::encode_dds(4, 4, 1, blocks.data(), 8));
  for (const char* cc : {"ATI2", "BC5U"}) {
    std::string legacy = relief::encode_dds(4, 4, 2, blocks.data(), 16);
    legacy.erase(128, 20);  // no DX10 header
    legacy.replace(4 + 80, 4, cc);
    put("image", std::string("seed_legacy_") + cc + ".dds", legacy);
  }
  for (const auto& e : fs::directory_iterator(root / "image")) {
    std::ifstream f2(e.path(), std::ios::binary);
    Bytes b((std::istreambuf_iterator<char>(f2)), std::istreambuf_iterator<char>());
    relief::decode_image(b.data(), b.size(), e.path().string());
  }
  // Corrupt DDS files (refused with an error; they start the fuzzer in the DDS reader's error
  // paths): bad magic, truncated header, truncated blocks, wrong header size, unsupported format.
  std::string good = relief::encode_dds(8, 8, 2, blocks.data(), 64);
  auto set32 = [](std::string s, size_t at, uint32_t v) {
    for (int i = 0; i < 4; ++i) s[at + i] = char((v >> (8 * i)) & 0xff);
    return s;
  };
  const std::pair<const char*, std::string> bad[] = {
      {"bad_magic.dds", "DDX" + good.substr(3)},
      {"bad_truncated_header.dds", good.substr(0, 70)},
      {"bad_truncated_blocks.dds", good.substr(0, good.size() - 9)},
      {"bad_header_size.dds", set32(good, 4, 120)},
      {"bad_format_bc1.dds", set32(good, 128, 71)},
  };
  for (const auto& [name, bytes] : bad) {
    bool refused = false;
    try {
      relief::decode_image(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size(), name);
    } catch (const relief::Error&) {
      refused = true;
    }
    if (!refused) throw std::runtime_error(std::string(name) + " was not refused");
    put("image", name, bytes);
  }
}

void cli_seeds() {
  const std::pair<char, const char*> seeds[] = {
      {0, "1,2.5,-3"}, {0, "0,0,1e-3"}, {1, "on"}, {1, "False"}, {2, "0.5,0.5,1"}, {2, "0,0,0"},
      {3, "normal,uv,depth"}, {3, "albedo,tangent,bitangent,geometric_normal"}, {4, "aces"}, {4, "reinhard"}};
  int n = 0;
  for (const auto& [which, text] : seeds) put("cli_values", "seed_" + std::to_string(n++), std::string(1, which) + text);
  // One valid value per numeric flag (fuzz_cli_values.cpp: byte 5 + k is the table's row k): its
  // lower edge, or a value inside for a real without one.
  const auto flags = relief::numeric_flags();
  for (size_t k = 0; k < flags.size(); ++k) {
    const relief::NumericFlag& f = flags[k];
    std::string text;
    if (f.kind == relief::NumberKind::ByteCount) text = "2G";
    else if (f.kind == relief::NumberKind::Integer) text = relief::numeric_text(f.min);
    else text = std::isfinite(f.low) ? relief::numeric_text(f.low + 0.5) : "-1.25e-3";
    // Every seed is checked to parse (a seed that fails would teach nothing).
    if (f.kind == relief::NumberKind::Real) relief::parse_real_flag(f.name, text, true);
    else relief::parse_integer_flag(f.name, text);
    put("cli_values", "seed_" + std::to_string(n++), std::string(1, char(5 + k)) + text);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s DIR  (writes DIR/<target>/seed_*)\n", argv[0]);
    return 2;
  }
  root = argv[1];
  try {
    gltf_seeds();
    obj_seeds();
    image_seeds();
    cli_seeds();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "make_corpus: a seed does not load: %s\n", e.what());
    return 1;
  }
  return 0;
}
