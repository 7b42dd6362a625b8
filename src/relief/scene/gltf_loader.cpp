// glTF 2.0 loader (.gltf with external or data: URIs, .glb). tinygltf parses the JSON/GLB container
// and resolves buffers; everything the renderer relies on is read and validated here: accessors are
// decoded by hand (offsets, strides, component types, normalisation, sparse substitution) and bounds
// checked, the node hierarchy of the default scene is flattened into world-space meshes, and images
// are decoded by relief::decode_image through tinygltf's image-loader callback.
//
// Compressed and quantized data as pipelines ship it: KHR_mesh_quantization (integer attribute
// types, read_accessor), EXT_meshopt_compression (buffer views decoded before any accessor is read,
// gltf_meshopt.*), KHR_draco_mesh_compression (a primitive's accessors filled from its Draco mesh,
// gltf_draco.*), EXT_texture_webp (image/webp_decode.*); KHR_texture_basisu's KTX2 images are not
// decoded (the texture's own source is used, or the file is refused with a way to convert it).
//
// Section numbers refer to the glTF 2.0 specification (Khronos, version 2.0.1).

#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <tuple>
#include <utility>

#include <nlohmann/json.hpp>
#include <regex>

#include "relief/error.h"
#include "relief/image/image.h"
#include "relief/image/webp_decode.h"
#include "relief/scene/gltf_draco.h"
#include "relief/scene/gltf_instancing.h"
#include "relief/scene/gltf_json_members.h"
#include "relief/scene/gltf_material_extensions.h"
#include "relief/scene/gltf_meshopt.h"
#include "relief/scene/gltf_textures.h"
#include "relief/scene/input_limits.h"
#include "relief/scene/load_scene.h"
#include "relief/scene/scene_instances.h"
#include "relief/scene/gltf_model.h"

namespace relief {

bool gltf_extension_supported(const std::string& name) {
  return name == "KHR_lights_punctual" || name == "KHR_materials_emissive_strength" ||
         name == "KHR_materials_specular" || name == "KHR_texture_transform" || name == "RELIEF_materials_height" ||
         name == "MSFT_texture_dds" || name == "KHR_mesh_quantization" || name == "KHR_draco_mesh_compression" ||
         name == "EXT_meshopt_compression" || name == "EXT_texture_webp" ||
         name == "EXT_mesh_gpu_instancing" || name == "KHR_materials_variants" ||
         std::any_of(scene_detail::material_extension_members().begin(), scene_detail::material_extension_members().end(),
                     [&](const scene_detail::MaterialExtensionMembers& e) { return name == e.name; });
}

namespace {

using scene_detail::one_line;
using scene_detail::warn;

constexpr int kModePoints = 0, kModeLineStrip = 3, kModeTriangles = 4, kModeTriangleStrip = 5, kModeTriangleFan = 6;

namespace fs = std::filesystem;

// LoadOptions::max_accessor_count limits accessor.count before anything is allocated (a
// bufferView-less accessor is all zeros of any length, §3.6.2.3, so the byte-size checks alone do
// not bound it). Fixed limits on the JSON and the node graph (no valid asset comes near them; past
// them the parsers' or the loader's recursion could exhaust the stack, or a node DAG could expand
// exponentially):
constexpr int kMaxJsonDepth = 128;
constexpr int kMaxNodeDepth = 1024;
constexpr size_t kMaxNodeInstances = size_t(1) << 22;

// How to turn KHR_texture_basisu's KTX2 textures into images relief reads.
constexpr const char* kConvertKtx2 =
    "convert the file's KTX2 textures to PNG/JPEG/WebP, e.g. with gltfpack without -tc, or KTX-Software's ktx extract";

// ---------------------------------------------------------------------------------------------
// Images: tinygltf hands every image's encoded bytes (external file, data: URI or buffer view,
// §3.8.2) to this callback; relief decodes them itself so that failures become relief errors.

struct ImageStore {
  std::string file;
  ImageLimits limits;
  const tinygltf::Model* model = nullptr;  // the model being parsed (buffers and views come first)
  std::map<int, RawImage> decoded;  // glTF image index -> decoded texels (as stored: 8/16-bit, float, BC)
  std::string error;             // first decoding failure, already "FILE: image N (uri): problem"
  std::set<int> ktx2;            // KTX2 images (KHR_texture_basisu): not decoded, refused where used
  // For tools that rewrite the file (relief tangents): the encoded bytes of data-URI images, which
  // tinygltf decodes without keeping the uri, so they can be embedded again.
  bool keep_data_uri_bytes = false;
  std::map<int, std::vector<unsigned char>> data_uri_bytes;
};

std::string describe_image(const tinygltf::Image& image) {
  if (!image.uri.empty()) return image.uri;
  if (image.bufferView >= 0) return "buffer view " + std::to_string(image.bufferView);
  if (!image.name.empty()) return image.name;
  return "data URI";
}

std::string image_label(const std::string& file, int index, const tinygltf::Image& image) {
  return file + ": image " + std::to_string(index) + " (" + describe_image(image) + ")";
}

bool decode_image_callback(tinygltf::Image* image, const int index, std::string* err, std::string* /*warn*/,
                           int /*req_width*/, int /*req_height*/, const unsigned char* bytes, int size,
                           void* user) {
  auto* store = static_cast<ImageStore*>(user);
  const std::string label = image_label(store->file, index, *image);
  try {
    // tinygltf hands over &buffer.data[view.byteOffset] and view.byteLength without checking that
    // the view lies inside its buffer: check here, before reading a byte.
    if (image->bufferView >= 0 && store->model) {
      const auto& views = store->model->bufferViews;
      const auto& buffers = store->model->buffers;
      if (size_t(image->bufferView) >= views.size()) throw Error(label + ": no such buffer view");
      const tinygltf::BufferView& v = views[image->bufferView];
      if (v.buffer < 0 || size_t(v.buffer) >= buffers.size()) throw Error(label + ": no such buffer");
      const size_t have = buffers[v.buffer].data.size();
      if (v.byteOffset > have || v.byteLength > have - v.byteOffset || v.byteLength > size_t(INT32_MAX))
        throw Error(label + ": buffer view " + std::to_string(image->bufferView) + " spans bytes " +
                    std::to_string(v.byteOffset) + "+" + std::to_string(v.byteLength) + " but buffer " +
                    std::to_string(v.buffer) + " has " + std::to_string(have) + " bytes");
    }
    if (bytes == nullptr || size <= 0) throw Error(label + ": image data is empty");
    // KHR_texture_basisu: a KTX2 image (mimeType image/ktx2; the KTX 2.0 file identifier «KTX 20»\r\n\x1A\n)
    // has no decoder in relief. It is kept undecoded; texture_for and build_textures say what to
    // do where a texture needs it.
    static const unsigned char kKtx2Identifier[12] = {0xAB, 'K', 'T', 'X', ' ', '2', '0', 0xBB, '\r', '\n', 0x1A, '\n'};
    if (image->mimeType == "image/ktx2" || (size >= 12 && std::memcmp(bytes, kKtx2Identifier, 12) == 0)) {
      store->ktx2.insert(index);
      return true;
    }
    // EXT_texture_webp: an image that says it is WebP must be one (others decode by their bytes).
    if (image->mimeType == "image/webp" && !has_webp_magic(bytes, size_t(size)))
      throw Error(label + ": mimeType is image/webp but the data is not WebP (no RIFF/WEBP header)");
    RawImage decoded = decode_image_raw(bytes, size_t(size), label, store->limits);
    // tinygltf's own pixel vector stays empty: relief keeps only its compact copy.
    image->width = decoded.width;
    image->height = decoded.height;
    image->component = decoded.channels;
    image->bits = decoded.source_bits;
    store->decoded[index] = std::move(decoded);
    if (store->keep_data_uri_bytes && image->bufferView < 0 && image->uri.empty())
      store->data_uri_bytes[index].assign(bytes, bytes + size);
    return true;
  } catch (const std::exception& e) {
    if (store->error.empty()) store->error = e.what();
    if (err) *err += std::string(e.what()) + "\n";
    return false;
  }
}

// ---------------------------------------------------------------------------------------------
// File access for tinygltf: only files inside the asset's folder (unless allowed), never larger
// than the cap, never written. tinygltf looks a uri up as "BASEDIR/uri" and then "./uri"; the first
// refusal is recorded and reported in place of tinygltf's "File not found".

struct FsGuard {
  std::string file;        // the scene file, for messages
  fs::path folder;         // asset folder (absolute, canonical)
  std::string base_dir;    // as passed to tinygltf
  bool allow_external = false;
  uint64_t max_bytes = 0;
  std::string error;       // first refusal, a complete "FILE: problem" line
};

bool fs_allowed(FsGuard* g, const std::string& path) {
  if (g->allow_external || scene_detail::path_inside(g->folder, path)) return true;
  if (g->error.empty()) g->error = g->file + ": file '" + path + "'" + scene_detail::outside_folder_text();
  return false;
}

bool fs_file_exists(const std::string& path, void* user) {
  auto* g = static_cast<FsGuard*>(user);
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return false;
  return fs_allowed(g, path);
}

// tinygltf joins an absolute uri onto the base folder ("BASE//abs"); give it back its own path
// (fs_allowed still decides whether it may be read). No ~ or variable expansion.
std::string fs_expand_file_path(const std::string& path, void* user) {
  auto* g = static_cast<FsGuard*>(user);
  for (const std::string& prefix : {g->base_dir + "/", std::string("./")})
    if (path.size() > prefix.size() + 1 && path.compare(0, prefix.size(), prefix) == 0 && path[prefix.size()] == '/')
      return path.substr(prefix.size());
  return path;
}

bool fs_read_whole_file(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
  auto* g = static_cast<FsGuard*>(user);
  if (!fs_allowed(g, path)) {
    if (err) *err += "refused";
    return false;
  }
  try {
    *out = scene_detail::read_file_capped(path, g->max_bytes, path);
    return true;
  } catch (const Error& e) {
    if (g->error.empty()) g->error = g->file + ": " + e.what();
    if (err) *err += e.what();
    return false;
  }
}

bool fs_write_whole_file(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err += "relief never writes through the glTF loader";
  return false;
}

// dlib::urldecode as tinygltf applies it to external uris.
std::string url_decode(const std::string& s) {
  auto hex = [](unsigned char c) -> unsigned {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return 0;
  };
  std::string out;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '+') out += ' ';
    else if (s[i] == '%' && s.size() > i + 2) {
      out += char((hex(s[i + 1]) << 4) | hex(s[i + 2]));
      i += 2;
    } else out += s[i];
  }
  return out;
}

// A non-negative integer JSON value (the only kind tinygltf accepts for sizes and offsets).
bool json_u64(const nlohmann::json& object, const char* key, uint64_t* out) {
  if (!object.is_object()) return false;
  auto it = object.find(key);
  if (it == object.end()) return false;
  if (it->is_number_unsigned()) {
    *out = it->get<uint64_t>();
    return true;
  }
  if (it->is_number_integer()) {
    int64_t v = it->get<int64_t>();
    if (v < 0) return false;
    *out = uint64_t(v);
    return true;
  }
  if (it->is_number_float()) {
    double v = it->get<double>();
    if (!(v >= 0 && v < 1.8e19) || v != std::floor(v)) return false;
    *out = uint64_t(v);
    return true;
  }
  return false;
}

// A GLB container (§4.4): header, JSON chunk, optional BIN chunk. tinygltf 2.7 checks the BIN
// chunk's length against the file without its 8-byte chunk header (and so reads past the end for a
// lying length): the whole layout is checked here first. Returns the JSON chunk.
std::string_view glb_json_chunk(const unsigned char* data, size_t size, const std::string& file) {
  auto bad = [&](const std::string& why) { return file_error(file, "cannot load glTF file: not a valid GLB file: " + why); };
  auto u32 = [&](size_t at) {
    uint32_t v;
    std::memcpy(&v, data + at, 4);
    return v;
  };
  if (size < 20) throw bad("shorter than the 20-byte header");
  if (std::memcmp(data, "glTF", 4) != 0) throw bad("no glTF magic");
  if (size > UINT32_MAX) throw bad("larger than 4 GiB");
  const uint64_t length = u32(8), json_length = u32(12);
  if (u32(4) != 2) throw bad("version " + std::to_string(u32(4)) + ", expected 2");
  if (length > size) throw bad("header says " + std::to_string(length) + " bytes but the file has " + std::to_string(size));
  if (u32(16) != 0x4E4F534A) throw bad("the first chunk is not JSON");
  if (json_length == 0 || 20 + json_length > length)
    throw bad("JSON chunk of " + std::to_string(json_length) + " bytes does not fit in " + std::to_string(length));
  const uint64_t bin_at = 20 + json_length;
  if (bin_at < length) {
    if (bin_at + 8 > length) throw bad("truncated BIN chunk header");
    const uint64_t bin_length = u32(size_t(bin_at));
    if (bin_at + 8 + bin_length > length)
      throw bad("BIN chunk of " + std::to_string(bin_length) + " bytes does not fit in " + std::to_string(length));
  }
  return {reinterpret_cast<const char*>(data + 20), size_t(json_length)};
}

// ---------------------------------------------------------------------------------------------
// Small accessors for tinygltf's generic JSON values (extensions).

const tinygltf::Value* find_extension(const tinygltf::ExtensionMap& extensions, const char* name) {
  auto it = extensions.find(name);
  return it != extensions.end() && it->second.IsObject() ? &it->second : nullptr;
}

double number_or(const tinygltf::Value& object, const char* key, double fallback) {
  if (!object.IsObject() || !object.Has(key)) return fallback;
  const tinygltf::Value& v = object.Get(key);
  return v.IsNumber() ? v.GetNumberAsDouble() : fallback;
}

// Reads a numeric array of exactly n entries; false (out untouched) if absent or malformed.
bool numbers(const tinygltf::Value& object, const char* key, int n, double* out) {
  if (!object.IsObject() || !object.Has(key)) return false;
  const tinygltf::Value& v = object.Get(key);
  if (!v.IsArray() || v.ArrayLen() != size_t(n)) return false;
  for (int i = 0; i < n; ++i)
    if (!v.Get(i).IsNumber()) return false;
  for (int i = 0; i < n; ++i) out[i] = v.Get(i).GetNumberAsDouble();
  return true;
}

Vec3f vec3_or(const std::vector<double>& v, Vec3f fallback) {
  return v.size() >= 3 ? Vec3f(float(v[0]), float(v[1]), float(v[2])) : fallback;
}

// Member types of the extensions relief implements: gltf_json_members.h.
using nlohmann::json;
using scene_detail::first_problem;
using scene_detail::json_shown;
using scene_detail::unsigned_integer;
using scene_detail::wrong_index;
using scene_detail::wrong_number;
using scene_detail::wrong_numbers;
using scene_detail::wrong_object;
using scene_detail::wrong_string;

// ---------------------------------------------------------------------------------------------
// Accessor decoding (§3.6.2).

size_t component_size(int component_type) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return 0;
  }
}

const char* component_name(int component_type) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: return "byte";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return "unsigned byte";
    case TINYGLTF_COMPONENT_TYPE_SHORT: return "short";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return "unsigned short";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return "unsigned int";
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return "float";
    default: return "unknown";
  }
}

int type_components(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    case TINYGLTF_TYPE_MAT2: return 4;
    case TINYGLTF_TYPE_MAT3: return 9;
    case TINYGLTF_TYPE_MAT4: return 16;
    default: return 0;
  }
}

const char* type_name(int components) {
  switch (components) {
    case 1: return "SCALAR";
    case 2: return "VEC2";
    case 3: return "VEC3";
    case 4: return "VEC4";
    default: return "?";
  }
}

// One component as a float. Normalised integers (accessor.normalized, §3.6.2.2; allowed for
// TEXCOORD_n by the attribute table of §3.7.2.1) decode with the formulas tabulated in §3.11:
// f = c / (2^n - 1) for unsigned types and f = max(c / (2^(n-1) - 1), -1) for signed ones.
float read_component(const unsigned char* p, int component_type, bool normalized) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      float f;
      std::memcpy(&f, p, 4);
      return f;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? p[0] / 255.f : float(p[0]);
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      int8_t c;
      std::memcpy(&c, p, 1);
      return normalized ? std::max(c / 127.f, -1.f) : float(c);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t c;
      std::memcpy(&c, p, 2);
      return normalized ? c / 65535.f : float(c);
    }
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      int16_t c;
      std::memcpy(&c, p, 2);
      return normalized ? std::max(c / 32767.f, -1.f) : float(c);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      uint32_t c;
      std::memcpy(&c, p, 4);
      return normalized ? float(double(c) / 4294967295.0) : float(c);
    }
    default: return 0;
  }
}

uint32_t read_index(const unsigned char* p, int component_type) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return p[0];
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t c;
      std::memcpy(&c, p, 2);
      return c;
    }
    default: {
      uint32_t c;
      std::memcpy(&c, p, 4);
      return c;
    }
  }
}

// The row of the attribute table an accessor is read by (§3.7.2.1 "Meshes"; KHR_mesh_quantization,
// "Extending Mesh Attributes").
enum class AccessorUse : uint8_t { Position, Normal, Tangent, Texcoord, Color, Indices, Tool };

struct AttributeFormat {
  int components;          // 1 (indices), 2, 3, 4; 0 = whatever the accessor has
  AccessorUse use;
  bool normalize = true;   // Tool: apply the accessor's normalized flag (else values as stored)
};

// Component types an attribute may have. glTF 2.0 §3.7.2.1: POSITION, NORMAL, TANGENT float;
// TEXCOORD_n float, normalized unsigned byte or normalized unsigned short. KHR_mesh_quantization
// adds: POSITION byte, unsigned byte, short, unsigned short, each normalized or not; NORMAL and
// TANGENT normalized byte or normalized short; TEXCOORD_n byte, unsigned byte, short, unsigned
// short, each normalized or not. COLOR_n float, normalized unsigned byte or normalized unsigned short
// (§3.7.2.1; KHR_mesh_quantization adds nothing). (Indices: unsigned byte, short or int.)
bool component_allowed(AccessorUse use, int type, bool normalized, bool quantization) {
  const bool small_int = type == TINYGLTF_COMPONENT_TYPE_BYTE || type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
                         type == TINYGLTF_COMPONENT_TYPE_SHORT || type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
  const bool is_float = type == TINYGLTF_COMPONENT_TYPE_FLOAT;
  switch (use) {
    case AccessorUse::Position: return is_float || (quantization && small_int);
    case AccessorUse::Normal:
    case AccessorUse::Tangent:
      return is_float || (quantization && normalized &&
                          (type == TINYGLTF_COMPONENT_TYPE_BYTE || type == TINYGLTF_COMPONENT_TYPE_SHORT));
    case AccessorUse::Texcoord:
      return is_float || (quantization && small_int) ||
             (normalized && (type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE || type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT));
    case AccessorUse::Color:
      return is_float ||
             (normalized && (type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE || type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT));
    case AccessorUse::Indices:
      return type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE || type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ||
             type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    case AccessorUse::Tool: return true;
  }
  return false;
}

// What component_allowed accepts, in words, for a message.
std::string allowed_components(AccessorUse use, bool quantization) {
  const std::string q = " (KHR_mesh_quantization, which the file does not list in extensionsUsed, allows ";
  switch (use) {
    case AccessorUse::Position:
      return quantization ? "float, or byte/unsigned byte/short/unsigned short, normalized or not"
                          : "float" + q + "byte/unsigned byte/short/unsigned short)";
    case AccessorUse::Normal:
    case AccessorUse::Tangent:
      return quantization ? "float, or normalized byte/short" : "float" + q + "normalized byte/short)";
    case AccessorUse::Texcoord:
      return quantization ? "float, or byte/unsigned byte/short/unsigned short, normalized or not"
                          : "float or normalized unsigned byte/short" + q + "byte/unsigned byte/short/unsigned short)";
    case AccessorUse::Color: return "float or normalized unsigned byte/short";
    case AccessorUse::Indices: return "unsigned byte/short/int";
    case AccessorUse::Tool: return "any";
  }
  return "?";
}

// Decoded accessor: `count` elements of `components` floats (attributes) or indices.
struct AccessorValues {
  size_t count = 0;
  int components = 0;
  std::vector<float> floats;
  std::vector<uint32_t> indices;
};

// A primitive in its mesh's local space, decoded once and instantiated for every node that uses it.
struct LocalPrimitive {
  bool usable = false;
  std::string name;
  std::vector<Vec3f> positions, normals;
  std::vector<Vec4f> tangents;
  std::vector<Vec2f> uv0, uv1;
  std::vector<Vec4f> colors;      // COLOR_0, linear RGBA
  std::vector<uint32_t> indices;  // triangle list
  int material = -1;              // index into Scene::materials (after the default one is resolved)
};

// A texture that a material needs: one relief Texture per (image, sampler, colour/data) triple.
struct TextureKey {
  int image;
  int sampler;
  TextureRole role;
  auto operator<=>(const TextureKey&) const = default;
};

class GltfLoader {
 public:
  GltfLoader(std::string path, const LoadOptions& options) : path_(std::move(path)), options_(options) {
    images_.file = path_;
    images_.limits = options_.image_limits();
    images_.model = &model_;
  }

  Scene load_file() {
    {
      // The file's bytes are not needed once tinygltf holds its own copy of the buffers.
      const std::vector<unsigned char> bytes = scene_detail::read_file_capped(path_, options_.max_buffer_bytes, path_);
      parse_scene(bytes.data(), bytes.size());
    }
    return build_scene();
  }

  const std::vector<unsigned char>* data_uri_image_bytes(int image) const {
    auto it = images_.data_uri_bytes.find(image);
    return it == images_.data_uri_bytes.end() ? nullptr : &it->second;
  }

  // The parsed model alone, for tools (relief tangents).
  tinygltf::Model& parse_only() {
    images_.keep_data_uri_bytes = true;
    const std::vector<unsigned char> bytes = scene_detail::read_file_capped(path_, options_.max_buffer_bytes, path_);
    parse(bytes.data(), bytes.size());
    check_asset_version();
    check_required_extensions();
    refuse_compressed_for_tools();
    return model_;
  }

  std::vector<float> accessor_floats(int index, bool normalize, const std::string& role) const {
    return read_accessor(index, {0, AccessorUse::Tool, normalize}, role, -1).floats;
  }

  std::vector<uint32_t> accessor_indices(int index, const std::string& role) const {
    return read_accessor(index, {1, AccessorUse::Indices}, role, -1).indices;
  }

  Scene load(const unsigned char* data, size_t size) {
    parse_scene(data, size);
    return build_scene();
  }

 private:
  void parse_scene(const unsigned char* data, size_t size) {
    check_extensions_ = true;
    parse(data, size);
  }

  Scene build_scene() {
    check_asset_version();
    check_required_extensions();
    decode_meshopt_views();
    for (const std::string& w : extension_warnings_) warn(w);
    warn_ignored_extensions();
    scene_.source = path_;
    load_materials();
    // KHR_materials_variants: the file's names, and the one asked for (primitive_material applies it).
    scene_.variants = scene_detail::read_variant_names(extension(model_.extensions, "KHR_materials_variants", ""));
    scene_.active_variant = scene_detail::choose_variant(scene_.variants, options_.variant, path_);
    build_textures();
    flatten_default_scene();
    free_parsed_buffers();
    place_primitives();
    // (place_primitives makes no mesh without triangles: nothing a renderer can hit is dropped.)
    for (Mesh& m : scene_.meshes) reserve_vertex_padding(m);
    if (scene_.meshes.empty()) throw file_error(path_, "no triangle meshes");
    return std::move(scene_);
  }

  const std::string path_;
  const LoadOptions options_;
  tinygltf::Model model_;
  ImageStore images_;
  Scene scene_;
  std::map<TextureKey, int> texture_index_;  // -> index into scene_.textures
  std::vector<TextureKey> texture_keys_;     // in scene_.textures order
  int default_material_ = -1;
  std::map<std::pair<int, int>, LocalPrimitive> primitives_;  // (mesh, primitive) -> decoded data
  // A texture coordinate set that one of a material's textures reads, as the file names it.
  struct TexcoordUse {
    std::string where;            // "material 0 (Brick) normalTexture"
    int set = 0;
    bool from_transform = false;  // named by KHR_texture_transform's texCoord
    bool warned = false;          // the warning for a set above 1 was given
  };
  std::vector<std::vector<TexcoordUse>> material_texcoords_;  // per glTF material
  // Extension values (check_extension_values; only when loading a scene, not for tools).
  bool check_extensions_ = false;
  std::set<std::string> required_;                // extensionsRequired
  std::set<std::string> ignored_;                 // JSON pointers of the extension values ignored
  std::vector<std::string> extension_warnings_;   // given once the file is known to be loadable
  uint64_t triangles_ = 0;       // in scene_.meshes so far
  size_t node_instances_ = 0;    // nodes visited so far
  // Compressed and quantized data.
  bool quantization_ = false;    // KHR_mesh_quantization is in extensionsUsed: its integer attribute types are read
  std::map<int, scene_detail::MeshoptView> meshopt_views_;  // buffer view -> its EXT_meshopt_compression
  std::map<int, uint64_t> meshopt_placeholders_;  // buffers never read (fallbacks, placeholders) -> declared byteLength
  struct DracoExtension {
    int buffer_view = -1;
    std::vector<std::pair<std::string, uint32_t>> attributes;  // attribute name -> Draco unique id
  };
  std::map<std::pair<int, int>, DracoExtension> draco_;  // (mesh, primitive) -> its KHR_draco_mesh_compression
  std::map<int, int> draco_index_views_;  // Draco indices accessors without a view -> the view tinygltf is shown
  std::set<int> basisu_warned_;  // textures whose KTX2 image was reported as ignored

  [[noreturn]] void fail(const std::string& problem) const { throw file_error(path_, problem); }

  // --- Parsing --------------------------------------------------------------------------------

  // The tools rewrite the file's own accessors and buffers (relief tangents): compressed geometry
  // would have to be decoded and written back uncompressed, which they do not do.
  void refuse_compressed_for_tools() const {
    const std::string why = ", which relief's tools do not read (they rewrite uncompressed glTF only)";
    if (!meshopt_views_.empty())
      fail("buffer view " + std::to_string(meshopt_views_.begin()->first) + " is EXT_meshopt_compression data" + why);
    for (size_t m = 0; m < model_.meshes.size(); ++m)
      for (size_t p = 0; p < model_.meshes[m].primitives.size(); ++p)
        if (model_.meshes[m].primitives[p].extensions.count("KHR_draco_mesh_compression"))
          fail("mesh " + std::to_string(m) + " primitive " + std::to_string(p) + " is KHR_draco_mesh_compression data" + why);
  }

  // Checks what tinygltf would allocate or open on the JSON's word alone: buffer byteLength
  // against the cap, buffer and image uris against the asset folder, image buffer views against
  // their buffers; when loading a scene, the values of the extensions relief reads
  // (check_extension_values); EXT_meshopt_compression's view objects and the buffers relief never
  // reads (prescan_meshopt). Malformed JSON is left to tinygltf to report. Returns the JSON text to
  // hand to tinygltf when it had to change (meshopt placeholders, Draco indices without a view:
  // prescan_draco_indices), else an empty string.
  std::string prescan(std::string_view text, const fs::path& folder, bool binary) {
    if (scene_detail::json_nesting_depth(text.data(), text.size(), kMaxJsonDepth) > kMaxJsonDepth)
      fail("JSON is nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
    const nlohmann::json doc = nlohmann::json::parse(text.begin(), text.end(), nullptr, false);
    if (doc.is_discarded() || !doc.is_object()) return {};
    if (check_extensions_) check_extension_values(doc);
    auto check_uri = [&](const nlohmann::json& item, const std::string& what) {
      if (options_.allow_external_paths || !item.is_object()) return;
      auto it = item.find("uri");
      if (it == item.end() || !it->is_string()) return;
      const std::string uri = it->get<std::string>();
      if (uri.compare(0, 5, "data:") == 0) return;
      const std::string decoded = url_decode(uri);
      // tinygltf looks in BASE/uri (an absolute uri included) and then ./uri (the current folder).
      const fs::path candidate = fs::path(decoded).is_absolute() ? fs::path(decoded) : folder / decoded;
      std::error_code ec;
      const bool outside_cwd = !fs::exists(candidate, ec) && fs::exists(fs::path(".") / decoded, ec) &&
                               !scene_detail::path_inside(folder, fs::path(".") / decoded);
      if (!scene_detail::path_inside(folder, candidate) || outside_cwd)
        fail(what + " uri '" + uri + "'" + scene_detail::outside_folder_text());
    };
    // tinygltf silently reads a negative or fractional size/offset as absent (0): refuse them.
    auto check_unsigned = [&](const char* array, const char* label, std::initializer_list<const char*> keys) {
      auto a = doc.find(array);
      if (a == doc.end() || !a->is_array()) return;
      for (size_t i = 0; i < a->size(); ++i) {
        const nlohmann::json& item = (*a)[i];
        if (!item.is_object()) continue;
        for (const char* key : keys) {
          auto it = item.find(key);
          uint64_t v;
          if (it != item.end() && !json_u64(item, key, &v))
            fail(std::string(label) + " " + std::to_string(i) + " " + key + " " + it->dump() +
                 " is not a non-negative integer");
        }
      }
    };
    check_unsigned("buffers", "buffer", {"byteLength"});
    check_unsigned("bufferViews", "buffer view", {"buffer", "byteOffset", "byteLength", "byteStride"});
    check_unsigned("accessors", "accessor", {"bufferView", "byteOffset", "count"});
    prescan_meshopt(doc, binary);
    std::vector<uint64_t> buffer_lengths;
    if (auto b = doc.find("buffers"); b != doc.end() && b->is_array()) {
      for (size_t i = 0; i < b->size(); ++i) {
        const nlohmann::json& buffer = (*b)[i];
        uint64_t length = 0;
        const bool known = json_u64(buffer, "byteLength", &length);
        if (known && length > options_.max_buffer_bytes)
          fail("buffer " + std::to_string(i) + " byteLength " + std::to_string(length) + " is larger than the limit of " +
               std::to_string(options_.max_buffer_bytes) + " bytes");
        buffer_lengths.push_back(known ? length : 0);
        if (!meshopt_placeholders_.count(int(i))) check_uri(buffer, "buffer " + std::to_string(i));
      }
    }
    const nlohmann::json* views = nullptr;
    if (auto v = doc.find("bufferViews"); v != doc.end() && v->is_array()) views = &*v;
    if (auto im = doc.find("images"); im != doc.end() && im->is_array()) {
      for (size_t i = 0; i < im->size(); ++i) {
        const nlohmann::json& image = (*im)[i];
        check_uri(image, "image " + std::to_string(i));
        uint64_t view = 0, buffer = 0, offset = 0, length = 0;
        if (!views || !json_u64(image, "bufferView", &view) || view >= views->size()) continue;
        const nlohmann::json& bv = (*views)[size_t(view)];
        if (!json_u64(bv, "buffer", &buffer) || buffer >= buffer_lengths.size()) continue;
        // Images are decoded while tinygltf parses, from the view's own buffer: never a meshopt one.
        if (meshopt_views_.count(int(view)) || meshopt_placeholders_.count(int(buffer)))
          fail("image " + std::to_string(i) + " uses buffer view " + std::to_string(view) +
               ", which holds EXT_meshopt_compression data (relief decodes it for geometry only)");
        json_u64(bv, "byteOffset", &offset);
        json_u64(bv, "byteLength", &length);
        if (offset > buffer_lengths[buffer] || length > buffer_lengths[buffer] - offset)
          fail("image " + std::to_string(i) + " uses buffer view " + std::to_string(view) + " (bytes " +
               std::to_string(offset) + "+" + std::to_string(length) + ") but buffer " + std::to_string(buffer) +
               " has " + std::to_string(buffer_lengths[buffer]) + " bytes");
      }
    }
    prescan_draco_indices(doc);
    if (meshopt_placeholders_.empty() && draco_index_views_.empty()) return {};
    // tinygltf would read every buffer, and refuses one without a uri in a .gltf: each buffer relief
    // never reads becomes one zero byte (tinygltf refuses empty data: URIs) before tinygltf sees it.
    json changed = doc;
    for (const auto& [b, length] : meshopt_placeholders_) {
      json& buffer = changed["buffers"][size_t(b)];
      buffer["uri"] = "data:application/octet-stream;base64,AA==";
      buffer["byteLength"] = 1;
    }
    for (const auto& [accessor, view] : draco_index_views_) changed["accessors"][size_t(accessor)]["bufferView"] = view;
    return changed.dump(-1, ' ', false, json::error_handler_t::replace);
  }

  // tinygltf 2.7 refuses a primitive whose indices accessor has no buffer view, which is how a
  // KHR_draco_mesh_compression primitive without fallback data comes ("the accessors ... must not
  // define the bufferView"): such an accessor is given the Draco view for tinygltf to accept, and
  // none again once parsed (restore_draco_indices).
  void prescan_draco_indices(const json& doc) {
    auto array = [&](const char* key) { return doc.contains(key) && doc[key].is_array() ? &doc[key] : nullptr; };
    const json* meshes = array("meshes");
    const json* accessors = array("accessors");
    const json* views = array("bufferViews");
    if (!meshes || !accessors || !views || views->empty()) return;
    for (const json& mesh : *meshes) {
      if (!mesh.is_object() || !mesh.contains("primitives") || !mesh["primitives"].is_array()) continue;
      for (const json& p : mesh["primitives"]) {
        if (!p.is_object() || !p.contains("extensions") || !p["extensions"].is_object()) continue;
        auto ext = p["extensions"].find("KHR_draco_mesh_compression");
        uint64_t index = 0, view = 0;
        if (ext == p["extensions"].end() || !json_u64(p, "indices", &index) || index >= accessors->size()) continue;
        const json& a = (*accessors)[size_t(index)];
        if (!a.is_object() || a.contains("bufferView")) continue;
        if (!json_u64(*ext, "bufferView", &view) || view >= views->size()) view = 0;
        draco_index_views_[int(index)] = int(view);
      }
    }
  }

  void restore_draco_indices() {
    for (const auto& [accessor, view] : draco_index_views_)
      if (size_t(accessor) < model_.accessors.size()) model_.accessors[size_t(accessor)].bufferView = -1;
  }

  // EXT_meshopt_compression in the JSON: every compressed view's extension object, parsed (its
  // member types and names checked here, on the JSON, where tinygltf would cut integers to 32
  // bits) and kept for decode_meshopt_views; and the buffers relief never reads: those tagged
  // {"fallback": true} (their uri, if any, is not even opened), and those without a uri that only
  // compressed views use (the extension's placeholder, "Fallback buffers"), except a GLB's first
  // buffer, which is its BIN chunk.
  void prescan_meshopt(const json& doc, bool binary) {
    const json* views = doc.contains("bufferViews") && doc["bufferViews"].is_array() ? &doc["bufferViews"] : nullptr;
    const json* buffers = doc.contains("buffers") && doc["buffers"].is_array() ? &doc["buffers"] : nullptr;
    const size_t buffer_count = buffers ? buffers->size() : 0;
    std::vector<int> compressed_uses(buffer_count, 0), plain_uses(buffer_count, 0);
    for (size_t i = 0; views && i < views->size(); ++i) {
      const json& view = (*views)[i];
      uint64_t buffer = 0;
      const bool known = json_u64(view, "buffer", &buffer) && buffer < buffer_count;
      const json* ext = nullptr;
      if (view.is_object() && view.contains("extensions") && view["extensions"].is_object() &&
          view["extensions"].contains("EXT_meshopt_compression"))
        ext = &view["extensions"]["EXT_meshopt_compression"];
      if (!ext) {
        if (known) ++plain_uses[size_t(buffer)];
        continue;
      }
      try {
        meshopt_views_[int(i)] = scene_detail::parse_meshopt_view(*ext);
      } catch (const Error& e) {
        fail("buffer view " + std::to_string(i) + ": EXT_meshopt_compression " + e.what());
      }
      if (known) ++compressed_uses[size_t(buffer)];
    }
    for (size_t b = 0; b < buffer_count; ++b) {
      const json& buffer = (*buffers)[b];
      const bool tagged = scene_detail::is_meshopt_fallback_buffer(buffer);
      const bool placeholder = buffer.is_object() && !buffer.contains("uri") && compressed_uses[b] > 0 &&
                               plain_uses[b] == 0 && (!binary || b > 0);
      if (!tagged && !placeholder) continue;
      // "All references to the buffer must come from bufferViews that have a EXT_meshopt_compression extension".
      if (plain_uses[b] > 0)
        fail("buffer " + std::to_string(b) + " is an EXT_meshopt_compression fallback buffer, but " +
             std::to_string(plain_uses[b]) + " buffer view(s) without EXT_meshopt_compression use it");
      uint64_t length = 0;
      json_u64(buffer, "byteLength", &length);
      meshopt_placeholders_[int(b)] = length;
    }
  }

  // EXT_meshopt_compression: every compressed view's bytes are decoded (gltf_meshopt.*) into a
  // buffer of their own, and the view points there, before any accessor is read.
  void decode_meshopt_views() {
    std::map<int, uint64_t> decoded_bytes;  // parent buffer -> bytes of its views decoded so far
    for (const auto& [index, mv] : meshopt_views_) {
      if (size_t(index) >= model_.bufferViews.size()) continue;
      const std::string where = "buffer view " + std::to_string(index) + ": EXT_meshopt_compression: ";
      tinygltf::BufferView& view = model_.bufferViews[size_t(index)];
      try {
        scene_detail::check_meshopt_view(mv, view.byteLength, view.byteStride);
      } catch (const Error& e) {
        fail(where + e.what());
      }
      // "No references to the buffer may come from EXT_meshopt_compression extension JSON."
      if (mv.buffer >= model_.buffers.size())
        fail(where + "buffer " + std::to_string(mv.buffer) + " does not exist (the file has " +
             std::to_string(model_.buffers.size()) + ")");
      if (meshopt_placeholders_.count(int(mv.buffer)))
        fail(where + "its compressed data is in buffer " + std::to_string(mv.buffer) + ", a fallback buffer without data");
      const std::vector<unsigned char>& source = model_.buffers[size_t(mv.buffer)].data;
      if (mv.byte_offset > source.size() || mv.byte_length > source.size() - mv.byte_offset)
        fail(where + "bytes " + std::to_string(mv.byte_offset) + "+" + std::to_string(mv.byte_length) + " are outside buffer " +
             std::to_string(mv.buffer) + " (" + std::to_string(source.size()) + " bytes)");
      // The decoded view must fit in its own buffer as declared ("The byteLength property of such a
      // placeholder buffer MUST be sufficiently large to contain all uncompressed buffer views").
      if (view.buffer < 0 || size_t(view.buffer) >= model_.buffers.size())
        fail("buffer view " + std::to_string(index) + " uses buffer " + std::to_string(view.buffer) +
             " but the file has only " + std::to_string(model_.buffers.size()));
      auto placeholder = meshopt_placeholders_.find(view.buffer);
      const uint64_t declared = placeholder != meshopt_placeholders_.end() ? placeholder->second
                                                                          : model_.buffers[size_t(view.buffer)].data.size();
      uint64_t& used = decoded_bytes[view.buffer];
      if (view.byteOffset > declared || view.byteLength > declared - view.byteOffset || view.byteLength > declared - used)
        fail(where + "the decoded view (bytes " + std::to_string(view.byteOffset) + "+" + std::to_string(view.byteLength) +
             ") does not fit in buffer " + std::to_string(view.buffer) + " (byteLength " + std::to_string(declared) +
             (used ? ", " + std::to_string(used) + " of them decoded by earlier views" : std::string()) + ")");
      used += view.byteLength;
      std::vector<unsigned char> bytes;
      try {
        bytes = scene_detail::decode_meshopt_view(source.data() + mv.byte_offset, size_t(mv.byte_length), mv);
      } catch (const Error& e) {
        fail(where + e.what());
      }
      tinygltf::Buffer decoded;
      decoded.data = std::move(bytes);
      model_.buffers.push_back(std::move(decoded));  // (`source` is not used past here)
      view.buffer = int(model_.buffers.size()) - 1;
      view.byteOffset = 0;
    }
  }

  void parse(const unsigned char* data, size_t size) {
    // A .glb is binary by definition; any input that starts with the GLB magic is accepted as
    // binary too (GLB header, §4.4.2: magic 0x46546C67 "glTF").
    std::string ext = fs::path(path_).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    const bool binary = ext == ".glb" || (size >= 4 && std::memcmp(data, "glTF", 4) == 0);
    if (size == 0) fail("file is empty");
    if (size > UINT32_MAX) fail("file is larger than 4 GiB");

    FsGuard guard;
    guard.file = path_;
    guard.folder = scene_detail::asset_folder(path_);
    guard.base_dir = guard.folder.string();
    guard.allow_external = options_.allow_external_paths;
    guard.max_bytes = options_.max_buffer_bytes;

    const std::string_view json_text =
        binary ? glb_json_chunk(data, size, path_) : std::string_view(reinterpret_cast<const char*>(data), size);
    const std::string changed_json = prescan(json_text, guard.folder, binary);
    // The changed JSON replaces the file's: a .gltf is the JSON; a GLB is rebuilt around it (§4.4:
    // header, JSON chunk padded with spaces to 4 bytes, then the file's BIN chunk as it was).
    std::vector<unsigned char> rebuilt;
    if (!changed_json.empty()) {
      if (binary) {
        std::string chunk = changed_json;
        while (chunk.size() % 4) chunk += ' ';
        // (glb_json_chunk checked the header: its length is at most the file's, the JSON chunk inside it.)
        uint32_t length = 0;
        std::memcpy(&length, data + 8, 4);
        const size_t rest_at = 20 + json_text.size(), end = length;
        const uint64_t total = 20 + chunk.size() + (end - rest_at);
        if (total > UINT32_MAX) fail("file is larger than 4 GiB");
        auto u32 = [&](uint32_t v) {
          for (int k = 0; k < 4; ++k) rebuilt.push_back(uint8_t(v >> (8 * k)));
        };
        rebuilt.reserve(size_t(total));
        rebuilt.insert(rebuilt.end(), data, data + 8);  // magic, version
        u32(uint32_t(total));
        u32(uint32_t(chunk.size()));
        u32(0x4E4F534A);  // "JSON"
        rebuilt.insert(rebuilt.end(), chunk.begin(), chunk.end());
        rebuilt.insert(rebuilt.end(), data + rest_at, data + end);
      } else {
        rebuilt.assign(changed_json.begin(), changed_json.end());
      }
      data = rebuilt.data();
      size = rebuilt.size();
    }

    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(&decode_image_callback, &images_);
    loader.SetFsCallbacks({&fs_file_exists, &fs_expand_file_path, &fs_read_whole_file, &fs_write_whole_file, &guard});
    std::string err, warnings;
    bool ok = binary ? loader.LoadBinaryFromMemory(&model_, &err, &warnings, data, unsigned(size), guard.base_dir)
                     : loader.LoadASCIIFromString(&model_, &err, &warnings, reinterpret_cast<const char*>(data),
                                                  unsigned(size), guard.base_dir);
    if (!guard.error.empty()) throw Error(guard.error);      // a refused file: "FILE: problem"
    if (!images_.error.empty()) throw Error(images_.error);  // already "FILE: image N (uri): problem"
    if (!ok) {
      std::string message = one_line(err.empty() ? warnings : err);
      fail(message.empty() ? "cannot load glTF file" : "cannot load glTF file: " + message);
    }
    for (size_t i = 0; i < model_.buffers.size(); ++i)
      if (model_.buffers[i].data.size() > options_.max_buffer_bytes)
        fail("buffer " + std::to_string(i) + " has " + std::to_string(model_.buffers[i].data.size()) +
             " bytes, more than the limit of " + std::to_string(options_.max_buffer_bytes));
    // Warnings that matter (a missing image file) are turned into errors where the image is used.
    (void)warnings;
    restore_draco_indices();
    // KHR_mesh_quantization: the integer attribute types it adds are read when the file uses it.
    for (const auto* list : {&model_.extensionsUsed, &model_.extensionsRequired})
      if (std::find(list->begin(), list->end(), "KHR_mesh_quantization") != list->end()) quantization_ = true;
  }

  // §3.2 (Asset): "version" is "<major>.<minor>"; a loader must not load a major version it does
  // not support, and "minVersion" is the least version a loader needs: above 2.0 is not for us.
  void check_asset_version() const {
    auto parse = [&](const std::string& text, const char* what) {
      static const std::regex pattern("^([0-9]{1,6})\\.([0-9]{1,6})$");
      std::smatch m;
      if (!std::regex_match(text, m, pattern))
        fail(std::string("asset.") + what + " '" + text + "' is not of the form MAJOR.MINOR");
      return std::pair<int, int>(std::stoi(m[1].str()), std::stoi(m[2].str()));
    };
    const auto [major, minor] = parse(model_.asset.version, "version");
    if (major != 2)
      fail("glTF version " + model_.asset.version + " is not supported (relief reads glTF 2.x)");
    (void)minor;
    if (!model_.asset.minVersion.empty()) {
      const auto [min_major, min_minor] = parse(model_.asset.minVersion, "minVersion");
      if (min_major > 2 || (min_major == 2 && min_minor > 0))
        fail("asset.minVersion " + model_.asset.minVersion + " is above 2.0, the version relief reads");
    }
  }

  // §3.12: "If a required extension is not supported, the asset MUST NOT be loaded".
  void check_required_extensions() const {
    for (const std::string& name : model_.extensionsRequired) {
      if (name == "KHR_texture_basisu")
        fail("unsupported required extension KHR_texture_basisu: its KTX2 (Basis Universal) textures cannot be decoded "
             "by relief; " + std::string(kConvertKtx2));
      if (!gltf_extension_supported(name)) fail("unsupported required extension " + name);
    }
  }

  // §3.12: extensionsUsed names every extension the file uses. One that relief does not implement
  // is ignored (a required one was refused above): the picture then differs from a viewer that
  // has it, so say so (and why, where there is more to say: KHR_materials_dispersion).
  void warn_ignored_extensions() const {
    std::set<std::string> seen;
    // (KHR_texture_basisu is reported per texture, by texture_for.)
    for (const std::string& name : model_.extensionsUsed)
      if (!gltf_extension_supported(name) && name != "KHR_texture_basisu" && seen.insert(name).second) {
        const std::string why = scene_detail::gltf_extension_ignored_reason(name);
        warn(path_ + ": ignoring " + name + ": " + (why.empty() ? "" : why + "; ") +
             "the image will differ from viewers that support it");
      }
  }

  // --- Extension values (§3.12) ---------------------------------------------------------------
  // Every member of an extension relief implements is checked for the type its specification
  // gives, wherever relief reads the extension. A wrong one is an error when the file lists the
  // extension in extensionsRequired (the asset cannot be loaded as its author requires), and
  // otherwise a warning, the extension's value being ignored there as a viewer without the
  // extension would. Ids past what tinygltf keeps (32 bits) are out of range: always an error.

  void extension_problem(const std::string& name, const std::string& problem, const std::string& pointer,
                         const std::string& ignoring) {
    if (required_.count(name)) fail(problem + " (" + name + " is in extensionsRequired)");
    extension_warnings_.push_back(path_ + ": " + problem + "; ignoring " + ignoring);
    ignored_.insert(pointer);
  }

  // Extension `name` of the glTF object `owner` (JSON pointer `pointer`, `place` in messages): its
  // object when it is one and `members` (the first wrong member, or "") finds nothing; else null,
  // the problem reported.
  template <typename Members>
  const json* checked_extension(const json& owner, const char* name, const std::string& place, const std::string& pointer,
                                Members members, const std::string& ignoring = "") {
    if (!owner.is_object()) return nullptr;
    auto extensions = owner.find("extensions");
    if (extensions == owner.end() || !extensions->is_object()) return nullptr;
    auto it = extensions->find(name);
    if (it == extensions->end()) return nullptr;
    const std::string problem = it->is_object() ? members(*it) : "is " + json_shown(*it) + ", not an object";
    if (problem.empty()) return &*it;
    extension_problem(name, place + " " + name + " " + problem, pointer + "/extensions/" + name,
                      ignoring.empty() ? std::string(name) + " there" : ignoring);
    return nullptr;
  }

  void check_id_range(const json& object, const char* key, const std::string& place) const {
    auto it = object.find(key);
    if (it != object.end() && it->is_number_unsigned() && it->get<uint64_t>() > uint64_t(INT32_MAX))
      fail(place + " " + key + " " + it->dump() + " is out of range");
  }

  // KHR_texture_transform (its "Properties"): offset and scale are two numbers, rotation a number
  // (radians), texCoord a set index (an integer >= 0).
  void check_texture_transform(const json& info, const std::string& place, const std::string& pointer) {
    const json* tt = checked_extension(info, "KHR_texture_transform", place, pointer, [](const json& t) {
      return first_problem({wrong_numbers(t, "offset", 2), wrong_number(t, "rotation"), wrong_numbers(t, "scale", 2),
                            wrong_index(t, "texCoord")});
    });
    if (tt) check_id_range(*tt, "texCoord", place + " KHR_texture_transform");
  }

  // A textureInfo relief reads (§5.33 "Texture Info", §5.23 for normalTexture): index and texCoord
  // are integers >= 0 (tinygltf reads -1 or 1.0 as absent and cuts large ones to 32 bits); then
  // its KHR_texture_transform.
  void check_texture_info(const json& info, const std::string& place, const std::string& pointer) {
    if (!info.is_object()) fail(place + " is " + json_shown(info) + ", not an object");
    for (const char* key : {"index", "texCoord"}) {
      if (std::string p = wrong_index(info, key); !p.empty()) fail(place + " " + p);
      check_id_range(info, key, place);
    }
    check_texture_transform(info, place, pointer);
  }

  void check_material(const json& m, size_t i) {
    if (!m.is_object()) return;  // tinygltf's to report
    const std::string pointer = "/materials/" + std::to_string(i);
    std::string place = "material " + std::to_string(i);
    if (auto name = m.find("name"); name != m.end() && name->is_string() && !name->get<std::string>().empty())
      place += " (" + name->get<std::string>() + ")";
    auto info = [&](const json& owner, const char* key, const std::string& owner_pointer) {
      if (auto it = owner.find(key); it != owner.end()) check_texture_info(*it, place + " " + key, owner_pointer + "/" + key);
    };
    // The textureInfos load_materials reads (occlusionTexture is not read).
    if (auto pbr = m.find("pbrMetallicRoughness"); pbr != m.end()) {
      if (!pbr->is_object()) fail(place + " pbrMetallicRoughness is " + json_shown(*pbr) + ", not an object");
      info(*pbr, "baseColorTexture", pointer + "/pbrMetallicRoughness");
      info(*pbr, "metallicRoughnessTexture", pointer + "/pbrMetallicRoughness");
    }
    info(m, "normalTexture", pointer);
    info(m, "emissiveTexture", pointer);
    // §3.9.4 alpha coverage: alphaMode a string, alphaCutoff a number (its value: load_alpha_coverage).
    if (std::string p = first_problem({wrong_string(m, "alphaMode"), wrong_number(m, "alphaCutoff")}); !p.empty())
      fail(place + " " + p);
    // KHR_materials_emissive_strength: emissiveStrength, a number.
    checked_extension(m, "KHR_materials_emissive_strength", place, pointer,
                      [](const json& x) { return wrong_number(x, "emissiveStrength"); });
    // KHR_materials_specular, _clearcoat, _sheen, ... (gltf_material_extensions.h): member types,
    // refused values, then their textureInfos as above.
    for (const scene_detail::MaterialExtensionMembers& e : scene_detail::material_extension_members())
      if (const json* x = checked_extension(m, e.name, place, pointer, e.problem))
        for (const char* t : e.textures) info(*x, t, pointer + "/extensions/" + e.name);
    // RELIEF_materials_height (README): heightTexture a textureInfo, scale and midlevel numbers,
    // mode a string. A missing heightTexture or index and a mode of no known name stay errors
    // (load_height), as do ids out of range.
    const json* height = checked_extension(m, "RELIEF_materials_height", place, pointer, [](const json& x) {
      std::string p = first_problem(
          {wrong_object(x, "heightTexture"), wrong_number(x, "scale"), wrong_number(x, "midlevel"), wrong_string(x, "mode")});
      if (auto t = x.find("heightTexture"); p.empty() && t != x.end()) {
        p = first_problem({wrong_index(*t, "index"), wrong_index(*t, "texCoord")});
        if (!p.empty()) p = "heightTexture " + p;
      }
      return p;
    });
    if (height && height->contains("heightTexture")) {
      const json& t = (*height)["heightTexture"];
      check_id_range(t, "index", place + " heightTexture");
      check_id_range(t, "texCoord", place + " heightTexture");
      check_texture_transform(t, place + " heightTexture", pointer + "/extensions/RELIEF_materials_height/heightTexture");
    }
  }

  // KHR_lights_punctual at the root: "lights", an array of lights, each with a string type, color
  // (three numbers), intensity, range and for a spot light spot.innerConeAngle/outerConeAngle
  // (numbers). tinygltf refuses the whole file for a light that is not an object, has no string
  // type, or is a spot without a spot object: those are errors here, with the light named.
  void check_lights(const json& doc) {
    const std::string ext = "KHR_lights_punctual";
    const json* root = checked_extension(doc, "KHR_lights_punctual", "root", "", [](const json& x) {
      auto l = x.find("lights");
      if (l == x.end()) return std::string("has no lights");
      return l->is_array() ? std::string() : "lights is " + json_shown(*l) + ", not an array";
    }, "it and every node's light");
    if (!root) return;
    const json& lights = (*root)["lights"];
    for (size_t i = 0; i < lights.size(); ++i) {
      const json& l = lights[i];
      const std::string place = ext + " light " + std::to_string(i);
      if (!l.is_object()) fail(place + " is " + json_shown(l) + ", not an object");
      if (!l.contains("type")) fail(place + " has no type");
      if (std::string p = wrong_string(l, "type"); !p.empty()) fail(place + " " + p);
      const bool spot = l["type"] == "spot";
      if (spot && !(l.contains("spot") && l["spot"].is_object())) fail(place + " is a spot light without a spot object");
      std::string problem = first_problem({wrong_numbers(l, "color", 3), wrong_number(l, "intensity"),
                                           wrong_number(l, "range"), wrong_string(l, "name"), wrong_object(l, "spot")});
      if (auto s = l.find("spot"); problem.empty() && s != l.end()) {
        problem = first_problem({wrong_number(*s, "innerConeAngle"), wrong_number(*s, "outerConeAngle")});
        if (!problem.empty()) problem = "spot " + problem;
      }
      if (!problem.empty())
        extension_problem(ext, place + " " + problem, "/extensions/" + ext + "/lights/" + std::to_string(i),
                          "light " + std::to_string(i));
    }
  }

  // KHR_draco_mesh_compression on a primitive (its schema): bufferView, a glTF id, and attributes,
  // an object of attribute name -> Draco unique id (integers >= 0); both required. Kept for
  // decode_primitive. Ignored with a warning when wrong and only used: the primitive's accessors are
  // then read as a viewer without the extension reads them.
  void check_draco_extension(const json& primitive, size_t mesh, size_t index) {
    const std::string place = "mesh " + std::to_string(mesh) + " primitive " + std::to_string(index) + ":";
    const std::string pointer = "/meshes/" + std::to_string(mesh) + "/primitives/" + std::to_string(index);
    const json* ext = checked_extension(primitive, "KHR_draco_mesh_compression", place, pointer, [](const json& x) {
      if (!x.contains("bufferView")) return std::string("has no bufferView");
      if (!x.contains("attributes")) return std::string("has no attributes");
      std::string p = first_problem({wrong_index(x, "bufferView"), wrong_object(x, "attributes")});
      if (!p.empty()) return p;
      for (const auto& [name, id] : x["attributes"].items())
        if (!unsigned_integer(id)) return "attributes " + name + " is " + json_shown(id) + ", not a non-negative integer";
      return std::string();
    }, "KHR_draco_mesh_compression there (the primitive's own accessors are read)");
    if (!ext) return;
    check_id_range(*ext, "bufferView", place + " KHR_draco_mesh_compression");
    DracoExtension d;
    d.buffer_view = (*ext)["bufferView"].get<int>();
    for (const auto& [name, id] : (*ext)["attributes"].items()) {
      if (id.get<uint64_t>() > UINT32_MAX)
        fail(place + " KHR_draco_mesh_compression attributes " + name + " " + id.dump() + " is out of range");
      d.attributes.emplace_back(name, id.get<uint32_t>());
    }
    draco_[{int(mesh), int(index)}] = std::move(d);
  }

  void check_extension_values(const json& doc) {
    if (auto r = doc.find("extensionsRequired"); r != doc.end() && r->is_array())
      for (const json& name : *r)
        if (name.is_string()) required_.insert(name.get<std::string>());
    auto array = [&](const char* key) -> const json* {
      auto it = doc.find(key);
      return it != doc.end() && it->is_array() ? &*it : nullptr;
    };
    if (const json* materials = array("materials"))
      for (size_t i = 0; i < materials->size(); ++i) check_material((*materials)[i], i);
    if (const json* textures = array("textures"))
      for (size_t i = 0; i < textures->size(); ++i) {
        // MSFT_texture_dds, EXT_texture_webp, KHR_texture_basisu: source, the index of the DDS, WebP
        // or KTX2 image (its absence stays an error, texture_for).
        const std::string place = "texture " + std::to_string(i);
        for (const char* name : {"MSFT_texture_dds", "EXT_texture_webp", "KHR_texture_basisu"}) {
          const json* ext = checked_extension((*textures)[i], name, place, "/textures/" + std::to_string(i),
                                              [](const json& x) { return wrong_index(x, "source"); });
          if (ext) check_id_range(*ext, "source", place + " " + name);
        }
      }
    if (const json* meshes = array("meshes"))
      for (size_t i = 0; i < meshes->size(); ++i) {
        const json& mesh = (*meshes)[i];
        if (!mesh.is_object() || !mesh.contains("primitives") || !mesh["primitives"].is_array()) continue;
        for (size_t j = 0; j < mesh["primitives"].size(); ++j) {
          check_draco_extension(mesh["primitives"][j], i, j);
          // KHR_materials_variants mappings (gltf_material_extensions.h).
          const std::string place = "mesh " + std::to_string(i) + " primitive " + std::to_string(j);
          checked_extension(mesh["primitives"][j], "KHR_materials_variants", place,
                            "/meshes/" + std::to_string(i) + "/primitives/" + std::to_string(j),
                            scene_detail::variants_mapping_problem);
        }
      }
    if (const json* nodes = array("nodes"))
      for (size_t i = 0; i < nodes->size(); ++i) {
        // KHR_lights_punctual on a node: light, the index of a root-level light (required).
        const json& n = (*nodes)[i];
        std::string place = "node " + std::to_string(i);
        if (n.is_object())
          if (auto name = n.find("name"); name != n.end() && name->is_string() && !name->get<std::string>().empty())
            place += " (" + name->get<std::string>() + ")";
        const json* light = checked_extension(n, "KHR_lights_punctual", place, "/nodes/" + std::to_string(i), [](const json& x) {
          return x.contains("light") ? wrong_index(x, "light") : std::string("has no light");
        });
        if (light) check_id_range(*light, "light", place + " KHR_lights_punctual");
      }
    check_lights(doc);
    checked_extension(doc, "KHR_materials_variants", "root", "", scene_detail::variants_root_problem);
  }

  // --- Materials and textures (§3.9, §3.8) ----------------------------------------------------

  // Reserves the relief texture for `gltf_texture` used as colour or data; decoding happens in
  // build_textures once every material has been seen (so one image can be moved, not copied, when
  // it has a single use).
  int texture_for(int gltf_texture, TextureRole role, const std::string& where) {
    if (gltf_texture < 0) return -1;
    if (size_t(gltf_texture) >= model_.textures.size())
      fail(where + " uses texture " + std::to_string(gltf_texture) + " but the file has only " +
           std::to_string(model_.textures.size()));
    const tinygltf::Texture& t = model_.textures[gltf_texture];
    // MSFT_texture_dds: {"source": N} names a DDS image that replaces (and is preferred to) the
    // texture's own source, which is the fallback for viewers without the extension.
    int source = t.source;
    const std::string texture = "texture " + std::to_string(gltf_texture), pointer = "/textures/" + std::to_string(gltf_texture);
    // EXT_texture_webp likewise: {"source": N} names a WebP image, preferred to the texture's own
    // source (then the PNG/JPEG fallback).
    auto extension_source = [&](const char* name) {
      const tinygltf::Value* ext = extension(t.extensions, name, pointer);
      if (!ext) return false;
      if (ext->Has("source") && ext->Get("source").IsNumber()) source = ext->Get("source").GetNumberAsInt();
      else fail(texture + " has an " + name + " extension without a source");
      return true;
    };
    if (!extension_source("MSFT_texture_dds")) extension_source("EXT_texture_webp");
    // KHR_texture_basisu: {"source": N} names a KTX2 image, which relief cannot decode: the texture's
    // other image is used (a warning says so, once per texture), and without one the file is refused.
    if (const tinygltf::Value* basisu = extension(t.extensions, "KHR_texture_basisu", pointer)) {
      const int ktx2 = basisu->Has("source") && basisu->Get("source").IsNumber() ? basisu->Get("source").GetNumberAsInt() : -1;
      const std::string image = ktx2 >= 0 ? " (image " + std::to_string(ktx2) + ")" : "";
      if (source < 0)
        fail(texture + " has only a KHR_texture_basisu (KTX2) image" + image + ", which relief cannot decode: " + kConvertKtx2);
      if (basisu_warned_.insert(gltf_texture).second)
        warn(path_ + ": " + texture + ": ignoring its KHR_texture_basisu (KTX2) image" + image +
             ", which relief cannot decode; using image " + std::to_string(source));
    }
    if (source < 0) {
      warn(path_ + ": texture " + std::to_string(gltf_texture) + " has no image that relief can read; ignored");
      return -1;
    }
    if (size_t(source) >= model_.images.size())
      fail("texture " + std::to_string(gltf_texture) + " uses image " + std::to_string(source) +
           " but the file has only " + std::to_string(model_.images.size()));
    if (t.sampler >= 0 && size_t(t.sampler) >= model_.samplers.size())
      fail("texture " + std::to_string(gltf_texture) + " uses sampler " + std::to_string(t.sampler) +
           " but the file has only " + std::to_string(model_.samplers.size()));
    TextureKey key{source, t.sampler, role};
    auto [it, inserted] = texture_index_.emplace(key, int(texture_keys_.size()));
    if (inserted) texture_keys_.push_back(key);
    return it->second;
  }

  // Extension `name` of the glTF object at JSON pointer `owner`, unless check_extension_values
  // found it wrong and ignored it.
  const tinygltf::Value* extension(const tinygltf::ExtensionMap& extensions, const char* name,
                                   const std::string& owner) const {
    if (ignored_.count(owner + "/extensions/" + name)) return nullptr;
    return find_extension(extensions, name);
  }

  // A textureInfo (§5.33 "Texture Info", §5.23 normalTexture) of material `material`, at JSON
  // pointer `pointer`, plus KHR_texture_transform. The texture coordinate set it reads is checked
  // against each primitive that uses the material (check_texcoords).
  template <typename Info>
  TextureRef texture_ref(const Info& info, TextureRole role, const std::string& where, const std::string& pointer,
                         size_t material) {
    TextureRef ref;
    ref.texture = texture_for(info.index, role, where);
    if (!ref.valid()) return ref;
    TexcoordUse use{where, info.texCoord};
    // KHR_texture_transform: offset, rotation (radians), scale, and an optional texCoord override
    // (member types checked by check_texture_transform).
    if (const tinygltf::Value* tt = extension(info.extensions, "KHR_texture_transform", pointer)) {
      double v[2];
      if (numbers(*tt, "offset", 2, v)) ref.transform.offset = {float(v[0]), float(v[1])};
      ref.transform.rotation = float(number_or(*tt, "rotation", 0.0));
      if (numbers(*tt, "scale", 2, v)) ref.transform.scale = {float(v[0]), float(v[1])};
      if (tt->Has("texCoord") && tt->Get("texCoord").IsInt()) {
        use.set = tt->Get("texCoord").GetNumberAsInt();
        use.from_transform = true;
      }
    }
    if (use.set < 0) fail(where + " uses texture coordinate set " + std::to_string(use.set));
    // relief keeps TEXCOORD_0 and TEXCOORD_1; a higher set (when the primitive has it) reads set 0
    // with a warning, given by check_texcoords.
    ref.texcoord = use.set <= 1 ? use.set : 0;
    material_texcoords_[material].push_back(std::move(use));
    return ref;
  }

  // textureInfo.texCoord (§5.33): "A mesh primitive MUST have the corresponding texture coordinate
  // attributes for the material to be applicable to it." Checked for every primitive relief reads,
  // for each texture of its material.
  void check_texcoords(int material, const tinygltf::Primitive& p, int mesh_index, int prim_index) {
    const tinygltf::Mesh& gm = model_.meshes[mesh_index];
    for (TexcoordUse& use : material_texcoords_[material]) {
      const std::string set = "TEXCOORD_" + std::to_string(use.set);
      if (!p.attributes.count(set))
        fail(use.where + " uses " + set + (use.from_transform ? " (its KHR_texture_transform texCoord)" : "") +
             ", but primitive " + std::to_string(prim_index) + " of mesh " + std::to_string(mesh_index) +
             (gm.name.empty() ? "" : " (" + gm.name + ")") + " has no " + set);
      if (use.set > 1 && !use.warned) {
        warn(path_ + ": " + use.where + " uses " + set + "; relief reads TEXCOORD_0 and TEXCOORD_1 only, using TEXCOORD_0");
        use.warned = true;
      }
    }
  }

  void load_materials() {
    material_texcoords_.assign(model_.materials.size(), {});
    for (size_t i = 0; i < model_.materials.size(); ++i) {
      const tinygltf::Material& g = model_.materials[i];
      const std::string where = "material " + std::to_string(i) + (g.name.empty() ? "" : " (" + g.name + ")");
      const std::string pointer = "/materials/" + std::to_string(i);
      Material m;
      m.name = g.name.empty() ? "material " + std::to_string(i) : g.name;
      // §3.9.2 metallic-roughness: factors multiply the textures; base colour and emissive
      // textures are sRGB-encoded, metallicRoughness (G roughness, B metallic) is linear.
      const tinygltf::PbrMetallicRoughness& pbr = g.pbrMetallicRoughness;
      if (pbr.baseColorFactor.size() == 4) {
        m.base_color = vec3_or(pbr.baseColorFactor, m.base_color);
        m.alpha = float(pbr.baseColorFactor[3]);
      }
      m.base_color_texture = texture_ref(pbr.baseColorTexture, TextureRole::Color, where + " baseColorTexture",
                                         pointer + "/pbrMetallicRoughness/baseColorTexture", i);
      m.metallic = float(pbr.metallicFactor);
      m.roughness = float(pbr.roughnessFactor);
      m.metallic_roughness_texture =
          texture_ref(pbr.metallicRoughnessTexture, TextureRole::MetallicRoughness, where + " metallicRoughnessTexture",
                      pointer + "/pbrMetallicRoughness/metallicRoughnessTexture", i);
      // §3.9.3 additional textures: the normal map is linear, tangent space, +Y up; `scale`
      // multiplies the X and Y of the sampled normal.
      m.normal_texture = texture_ref(g.normalTexture, TextureRole::Normal, where + " normalTexture", pointer + "/normalTexture", i);
      m.normal_scale = float(g.normalTexture.scale);
      m.emissive = vec3_or(g.emissiveFactor, Vec3f(0.f));
      m.emissive_texture = texture_ref(g.emissiveTexture, TextureRole::Color, where + " emissiveTexture",
                                      pointer + "/emissiveTexture", i);
      // KHR_materials_emissive_strength: emissiveStrength scales emissiveFactor.
      if (const tinygltf::Value* es = extension(g.extensions, "KHR_materials_emissive_strength", pointer))
        m.emissive *= float(number_or(*es, "emissiveStrength", 1.0));
      if (const tinygltf::Value* hx = extension(g.extensions, "RELIEF_materials_height", pointer))
        load_height(*hx, where, pointer + "/extensions/RELIEF_materials_height", i, m);
      load_alpha_coverage(g, where, m);
      // KHR_materials_specular, _clearcoat, _sheen, ... and `relief info`'s line per extension.
      scene_detail::read_material_extensions(
          g,
          {path_, where, pointer,
           [&](const char* name) { return extension(g.extensions, name, pointer); },
           [&](const scene_detail::ExtensionTextureInfo& info, TextureRole role, const std::string& at,
               const std::string& at_pointer) { return texture_ref(info, role, at, at_pointer, i); }},
          m);
      // §3.9.5 double sided.
      m.double_sided = g.doubleSided;
      scene_.materials.push_back(std::move(m));
    }
  }

  // §3.9.4 "Alpha Coverage": alphaMode OPAQUE (the default), MASK or BLEND, and MASK's
  // alphaCutoff, "a number greater than or equal to zero" (the schema's minimum, default 0.5);
  // the JSON types were checked by check_material.
  void load_alpha_coverage(const tinygltf::Material& g, const std::string& where, Material& m) const {
    if (g.alphaMode == "OPAQUE") m.alpha_mode = AlphaMode::Opaque;
    else if (g.alphaMode == "MASK") m.alpha_mode = AlphaMode::Mask;
    else if (g.alphaMode == "BLEND") m.alpha_mode = AlphaMode::Blend;
    else fail(where + " alphaMode '" + g.alphaMode + "' is not OPAQUE, MASK or BLEND");
    if (!(g.alphaCutoff >= 0)) fail(where + " alphaCutoff " + json(g.alphaCutoff).dump() + " is negative; it must be >= 0");
    m.alpha_cutoff = float(g.alphaCutoff);
  }

  // RELIEF_materials_height (README "RELIEF_materials_height"): heightTexture (a textureInfo, with
  // KHR_texture_transform), scale, midlevel, mode "bump" | "displacement" | "both".
  void load_height(const tinygltf::Value& x, const std::string& where, const std::string& pointer, size_t material,
                   Material& m) {
    const std::string ext = where + " RELIEF_materials_height";
    if (!x.Has("heightTexture") || !x.Get("heightTexture").IsObject()) fail(ext + " has no heightTexture object");
    const tinygltf::Value& t = x.Get("heightTexture");
    struct Info {
      int index = -1, texCoord = 0;
      tinygltf::ExtensionMap extensions;
    } info;
    if (!t.Has("index") || !t.Get("index").IsInt() || t.Get("index").GetNumberAsInt() < 0)
      fail(ext + " heightTexture has no valid index");
    info.index = t.Get("index").GetNumberAsInt();
    if (t.Has("texCoord")) {
      if (!t.Get("texCoord").IsInt()) fail(ext + " heightTexture texCoord is not an integer");
      info.texCoord = t.Get("texCoord").GetNumberAsInt();
    }
    if (t.Has("extensions") && t.Get("extensions").IsObject())
      for (const std::string& key : t.Get("extensions").Keys()) info.extensions[key] = t.Get("extensions").Get(key);
    auto number = [&](const char* key, double fallback) {
      if (!x.Has(key)) return float(fallback);
      const tinygltf::Value& v = x.Get(key);
      if (!v.IsNumber() || !std::isfinite(v.GetNumberAsDouble())) fail(ext + " " + key + " is not a finite number");
      return float(v.GetNumberAsDouble());
    };
    const float scale = number("scale", 1.0);
    m.bump_scale = m.displacement_scale = scale;
    m.height_midlevel = number("midlevel", 0.5);
    std::string mode = "bump";
    if (x.Has("mode")) {
      if (!x.Get("mode").IsString()) fail(ext + " mode is not a string");
      mode = x.Get("mode").Get<std::string>();
    }
    if (mode == "bump") m.height_mode = HeightMode::Bump;
    else if (mode == "displacement") m.height_mode = HeightMode::Displacement;
    else if (mode == "both") m.height_mode = HeightMode::Both;
    else fail(ext + " mode '" + mode + "' is not bump, displacement or both");
    m.height_texture = texture_ref(info, TextureRole::Data, where + " heightTexture", pointer + "/heightTexture", material);
  }

  // §3.9.6: "If material is undefined, then a default material MUST be used": base colour 1,
  // metallic 1, roughness 1, no emission, single sided.
  int default_material() {
    if (default_material_ < 0) {
      Material m;
      m.name = "default";
      m.base_color = {1, 1, 1};
      m.metallic = 1;
      m.roughness = 1;
      default_material_ = int(scene_.materials.size());
      scene_.materials.push_back(std::move(m));
    }
    return default_material_;
  }

  static Wrap wrap_mode(int gl) {
    // §3.8.3 samplers: 33071 CLAMP_TO_EDGE, 33648 MIRRORED_REPEAT, 10497 REPEAT (the default).
    switch (gl) {
      case TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE: return Wrap::ClampToEdge;
      case TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT: return Wrap::MirroredRepeat;
      default: return Wrap::Repeat;
    }
  }

  void build_textures() {
    // How many textures each image still has to feed: the last one takes the pixels by move.
    std::map<int, int> uses;
    for (const TextureKey& k : texture_keys_) ++uses[k.image];
    // Images no material uses (e.g. occlusion maps) are dropped first: they would only add to the
    // peak while the textures are built.
    std::erase_if(images_.decoded, [&](const auto& entry) { return uses.count(entry.first) == 0; });
    scene_.textures.reserve(texture_keys_.size());
    for (const TextureKey& k : texture_keys_) {
      const tinygltf::Image& gi = model_.images[k.image];
      auto found = images_.decoded.find(k.image);
      if (found == images_.decoded.end()) {
        // tinygltf only warns when an external image cannot be read; relief refuses the file.
        std::string label = image_label(path_, k.image, gi);
        if (images_.ktx2.count(k.image))
          throw Error(label + ": a KTX2 image (KHR_texture_basisu), which relief cannot decode: " + kConvertKtx2);
        if (!gi.uri.empty()) {
          std::filesystem::path full = std::filesystem::path(path_).parent_path() / gi.uri;
          throw Error(label + ": cannot read image file " + full.string());
        }
        throw Error(label + ": no image data");
      }
      std::string name = !gi.uri.empty() ? gi.uri : (!gi.name.empty() ? gi.name : "image " + std::to_string(k.image));
      Texture t;
      if (--uses[k.image] == 0) {
        t = make_texture(std::move(found->second), k.role, std::move(name));
        images_.decoded.erase(found);
      } else {
        t = make_texture(found->second, k.role, std::move(name));
      }
      if (k.sampler >= 0) {
        const tinygltf::Sampler& s = model_.samplers[k.sampler];
        t.wrap_s = wrap_mode(s.wrapS);
        t.wrap_t = wrap_mode(s.wrapT);
        t.filter = s.magFilter == TINYGLTF_TEXTURE_FILTER_NEAREST ? Filter::Nearest : Filter::Bilinear;
      }
      scene_.textures.push_back(std::move(t));
    }
    images_.decoded.clear();  // images no material uses
  }

  // --- Accessors (§3.6) -----------------------------------------------------------------------

  // Checks that `count` elements of `element_size` bytes, `stride` apart, starting `offset` bytes
  // into buffer view `view_index`, lie inside the view, and the view inside its buffer (§3.6.1).
  // Returns the first element's bytes.
  const unsigned char* checked_range(int view_index, size_t offset, size_t count, size_t element_size, size_t stride,
                                     const std::string& who) const {
    if (view_index < 0 || size_t(view_index) >= model_.bufferViews.size())
      fail(who + " uses buffer view " + std::to_string(view_index) + " but the file has only " +
           std::to_string(model_.bufferViews.size()));
    const tinygltf::BufferView& view = model_.bufferViews[view_index];
    if (view.buffer < 0 || size_t(view.buffer) >= model_.buffers.size())
      fail("buffer view " + std::to_string(view_index) + " uses buffer " + std::to_string(view.buffer) +
           " but the file has only " + std::to_string(model_.buffers.size()));
    const tinygltf::Buffer& buffer = model_.buffers[view.buffer];
    if (view.byteOffset > buffer.data.size() || view.byteLength > buffer.data.size() - view.byteOffset)
      fail("buffer view " + std::to_string(view_index) + " spans bytes " + std::to_string(view.byteOffset) + ".." +
           std::to_string(view.byteOffset + view.byteLength) + " but buffer " + std::to_string(view.buffer) +
           " has " + std::to_string(buffer.data.size()) + " bytes");
    if (count == 0) return buffer.data.data() + view.byteOffset;
    // needed = offset + stride * (count - 1) + element_size, with overflow checks.
    size_t span = 0, needed = 0;
    bool overflow = __builtin_mul_overflow(stride, count - 1, &span) || __builtin_add_overflow(span, element_size, &needed) ||
                    __builtin_add_overflow(needed, offset, &needed);
    if (overflow || needed > view.byteLength)
      fail(who + " needs " + (overflow ? std::string("more than 2^64") : std::to_string(needed)) +
           " bytes but buffer view " + std::to_string(view_index) + " has " + std::to_string(view.byteLength));
    return buffer.data.data() + view.byteOffset + offset;
  }

  // Reads accessor `index` from its buffer view, or, for a KHR_draco_mesh_compression primitive,
  // from `decoded`: the accessor's elements tightly packed (decode_draco_primitive).
  AccessorValues read_accessor(int index, const AttributeFormat& format, const std::string& role, int mesh,
                               const std::vector<unsigned char>* decoded = nullptr) const {
    const std::string who =
        "accessor " + std::to_string(index) + " (" + role + (mesh >= 0 ? " of mesh " + std::to_string(mesh) : "") + ")";
    if (index < 0 || size_t(index) >= model_.accessors.size())
      fail(role + " of mesh " + std::to_string(mesh) + " uses accessor " + std::to_string(index) +
           " but the file has only " + std::to_string(model_.accessors.size()));
    const tinygltf::Accessor& a = model_.accessors[index];
    const int components = type_components(a.type);
    const size_t csize = component_size(a.componentType);
    if (format.components != 0 && components != format.components)
      fail(who + " has " + std::to_string(components) + " components per element, expected " +
           type_name(format.components));
    if (csize == 0) fail(who + " has an invalid component type " + std::to_string(a.componentType));
    if (components == 0) fail(who + " has an invalid type " + std::to_string(a.type));
    const bool is_float = a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT;
    const bool indices = format.use == AccessorUse::Indices;
    // Tools read every accessor as it is; the renderer what the attribute table allows.
    if (!component_allowed(format.use, a.componentType, a.normalized, quantization_))
      fail(who + " has component type " + std::string(a.normalized && !indices ? "normalized " : "") +
           component_name(a.componentType) + (indices ? "; indices must be " : "; " + role + " must be ") +
           allowed_components(format.use, quantization_));
    if (a.count > options_.max_accessor_count)
      fail(who + " has " + std::to_string(a.count) + " elements, more than the limit of " +
           std::to_string(options_.max_accessor_count));

    AccessorValues out;
    out.count = a.count;
    out.components = components;
    const size_t element_size = csize * size_t(components);
    const size_t n = a.count * size_t(components);
    // The decoded values must fit the buffer cap too: an accessor without a bufferView reads as
    // zeros (§3.6.2.3) and would otherwise cost count × element size with no bytes in the file.
    if (!decoded && a.bufferView < 0 && uint64_t(n) * 4 > options_.max_buffer_bytes)
      fail(who + " has no buffer view and " + std::to_string(a.count) + " elements: " + std::to_string(uint64_t(n) * 4) +
           " bytes of zeros, more than the limit of " + std::to_string(options_.max_buffer_bytes));
    if (indices) out.indices.assign(n, 0);
    else out.floats.assign(n, 0.f);  // §3.6.2.3: without a bufferView the accessor starts as zeros

    auto store_element = [&](size_t element, const unsigned char* p) {
      for (int c = 0; c < components; ++c) {
        const unsigned char* q = p + size_t(c) * csize;
        if (indices) out.indices[element * components + c] = read_index(q, a.componentType);
        else
          out.floats[element * components + c] =
              read_component(q, a.componentType, a.normalized && (format.use != AccessorUse::Tool || format.normalize));
      }
    };

    if (decoded) {
      // KHR_draco_mesh_compression: "ignore the bufferView and byteOffset of the accessor".
      if (decoded->size() != a.count * element_size)
        fail(who + " has " + std::to_string(a.count) + " elements but its decoded data has " +
             std::to_string(decoded->size()) + " bytes");
      for (size_t e = 0; e < a.count; ++e) store_element(e, decoded->data() + e * element_size);
    } else if (a.bufferView >= 0) {
      // §3.6.2.4 data alignment: byteStride (when defined) is the distance between elements;
      // otherwise elements are tightly packed.
      size_t stride = element_size;
      if (size_t(a.bufferView) < model_.bufferViews.size() && model_.bufferViews[a.bufferView].byteStride != 0) {
        stride = model_.bufferViews[a.bufferView].byteStride;
        if (stride < element_size)
          fail(who + " has " + std::to_string(element_size) + "-byte elements but buffer view " +
               std::to_string(a.bufferView) + " has byteStride " + std::to_string(stride));
      }
      const unsigned char* base = checked_range(a.bufferView, a.byteOffset, a.count, element_size, stride, who);
      for (size_t e = 0; e < a.count; ++e) store_element(e, base + e * stride);
    }

    // §3.6.2.3 sparse accessors: `count` (index, value) pairs replace elements of the base data.
    if (a.sparse.isSparse) {
      const auto& s = a.sparse;
      const std::string swho = who + " sparse";
      if (s.count < 1 || size_t(s.count) > a.count)
        fail(swho + " count " + std::to_string(s.count) + " is not in 1.." + std::to_string(a.count));
      const int itype = s.indices.componentType;
      if (itype != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && itype != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
          itype != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
        fail(swho + " indices have component type " + component_name(itype) + "; expected unsigned integers");
      if (s.indices.byteOffset < 0 || s.values.byteOffset < 0) fail(swho + " has a negative byteOffset");
      const size_t isize = component_size(itype);
      const unsigned char* ip = checked_range(s.indices.bufferView, size_t(s.indices.byteOffset), size_t(s.count), isize, isize,
                                              swho + " indices");
      const unsigned char* vp = checked_range(s.values.bufferView, size_t(s.values.byteOffset), size_t(s.count),
                                              element_size, element_size, swho + " values");
      for (size_t k = 0; k < size_t(s.count); ++k) {
        uint32_t target = read_index(ip + k * isize, itype);
        if (target >= a.count)
          fail(swho + " index " + std::to_string(target) + " at position " + std::to_string(k) +
               " is out of range (count " + std::to_string(a.count) + ")");
        store_element(target, vp + k * element_size);
      }
    }

    if (!indices && is_float) {
      for (size_t i = 0; i < out.floats.size(); ++i)
        if (!std::isfinite(out.floats[i]))
          fail(who + " has a non-finite value (" + std::to_string(out.floats[i]) + ") in element " +
               std::to_string(i / components));
    }
    return out;
  }

  // --- Meshes (§3.7) --------------------------------------------------------------------------

  // A KHR_draco_mesh_compression primitive's accessors, decoded (gltf_draco.*): by attribute name,
  // and the indices.
  struct DracoData {
    bool used = false;
    std::map<std::string, std::vector<unsigned char>> attributes;
    std::vector<unsigned char> indices;
    const std::vector<unsigned char>* attribute(const std::string& name) const {
      auto it = attributes.find(name);
      return it == attributes.end() ? nullptr : &it->second;
    }
  };

  // The primitive's Draco mesh, when it has a KHR_draco_mesh_compression relief reads. The
  // extension's conformance rules: the compressed data is used first ("The loader must process
  // KHR_draco_mesh_compression first"); attributes it does not list are read from their accessors.
  // A problem with the compressed data is an error naming the primitive, unless the file also
  // carries the uncompressed data (every accessor the Draco mesh fills has a buffer view, and the
  // extension is not in extensionsRequired): then a warning, and the accessors are read as they are.
  DracoData draco_data(const tinygltf::Primitive& p, int mesh_index, int prim_index, int mode, const std::string& where) const {
    DracoData out;
    auto found = draco_.find({mesh_index, prim_index});
    if (found == draco_.end()) return out;
    const DracoExtension& ext = found->second;
    const std::string prefix = where + ": KHR_draco_mesh_compression: ";
    // The attributes relief reads are decoded; every other id the extension lists is only checked.
    static const std::set<std::string> kRead = {"POSITION", "NORMAL", "TANGENT", "TEXCOORD_0", "TEXCOORD_1", "COLOR_0"};
    scene_detail::DracoRequest request;
    request.max_bytes = options_.max_buffer_bytes;
    bool fallback = std::find(model_.extensionsRequired.begin(), model_.extensionsRequired.end(),
                              "KHR_draco_mesh_compression") == model_.extensionsRequired.end();
    auto accessor = [&](int index, const std::string& role) -> const tinygltf::Accessor& {
      if (index < 0 || size_t(index) >= model_.accessors.size())
        fail(role + " of mesh " + std::to_string(mesh_index) + " uses accessor " + std::to_string(index) +
             " but the file has only " + std::to_string(model_.accessors.size()));
      const tinygltf::Accessor& a = model_.accessors[size_t(index)];
      if (a.count > options_.max_accessor_count)
        fail("accessor " + std::to_string(index) + " (" + role + " of mesh " + std::to_string(mesh_index) + ") has " +
             std::to_string(a.count) + " elements, more than the limit of " + std::to_string(options_.max_accessor_count));
      fallback = fallback && a.bufferView >= 0;
      return a;
    };
    for (const auto& [name, id] : ext.attributes) {
      scene_detail::DracoAttributeRequest r;
      r.name = name;
      r.unique_id = id;
      auto in_primitive = p.attributes.find(name);
      r.decode = kRead.count(name) && in_primitive != p.attributes.end();
      if (r.decode) {
        const tinygltf::Accessor& a = accessor(in_primitive->second, name);
        r.accessor = in_primitive->second;
        r.component_type = a.componentType;
        r.components = type_components(a.type);
        r.normalized = a.normalized;
        r.count = a.count;
      }
      request.attributes.push_back(r);
    }
    if (p.indices >= 0) {
      const tinygltf::Accessor& a = accessor(p.indices, "indices");
      request.indices_accessor = p.indices;
      request.index_component_type = a.componentType;
      request.index_count = a.count;
    }
    try {
      // "When using this extension, the mode of primitive must be either TRIANGLES or TRIANGLE_STRIP."
      if (mode != kModeTriangles && mode != kModeTriangleStrip)
        throw Error("mode " + std::to_string(mode) + "; the extension allows TRIANGLES (4) or TRIANGLE_STRIP (5)");
      if (p.indices < 0) throw Error("the primitive has no indices accessor for the Draco mesh's triangles");
      if (ext.buffer_view < 0 || size_t(ext.buffer_view) >= model_.bufferViews.size())
        throw Error("bufferView " + std::to_string(ext.buffer_view) + " does not exist (the file has " +
                    std::to_string(model_.bufferViews.size()) + ")");
      const tinygltf::BufferView& view = model_.bufferViews[size_t(ext.buffer_view)];
      if (view.buffer < 0 || size_t(view.buffer) >= model_.buffers.size())
        throw Error("buffer view " + std::to_string(ext.buffer_view) + " uses buffer " + std::to_string(view.buffer) +
                    " but the file has only " + std::to_string(model_.buffers.size()));
      const std::vector<unsigned char>& bytes = model_.buffers[size_t(view.buffer)].data;
      if (view.byteOffset > bytes.size() || view.byteLength > bytes.size() - view.byteOffset || view.byteLength == 0)
        throw Error("buffer view " + std::to_string(ext.buffer_view) + " (bytes " + std::to_string(view.byteOffset) + "+" +
                    std::to_string(view.byteLength) + ") is not inside buffer " + std::to_string(view.buffer) + " (" +
                    std::to_string(bytes.size()) + " bytes)");
      scene_detail::DracoPrimitive decoded =
          scene_detail::decode_draco_primitive(bytes.data() + view.byteOffset, view.byteLength, request);
      for (size_t k = 0; k < request.attributes.size(); ++k)
        if (request.attributes[k].decode) out.attributes[request.attributes[k].name] = std::move(decoded.attributes[k]);
      out.indices = std::move(decoded.indices);
      out.used = true;
    } catch (const Error& e) {
      if (!fallback) fail(prefix + e.what());
      warn(path_ + ": " + prefix + e.what() + "; reading the primitive's uncompressed accessors instead");
      return DracoData{};
    }
    return out;
  }

  const LocalPrimitive& local_primitive(int mesh_index, int prim_index) {
    auto key = std::make_pair(mesh_index, prim_index);
    auto it = primitives_.find(key);
    if (it != primitives_.end()) return it->second;
    LocalPrimitive lp = decode_primitive(mesh_index, prim_index);
    return primitives_.emplace(key, std::move(lp)).first->second;
  }

  // COLOR_0 (§3.7.2.1: VEC3 or VEC4, a linear RGB or RGBA multiplier; §3.9.2: it multiplies the
  // base colour, its alpha the alpha): RGBA, RGB getting alpha 1. Its component types were
  // checked by read_accessor (AccessorUse::Color).
  std::vector<Vec4f> vertex_colors(const AccessorValues& v, int accessor, int mesh_index) const {
    if (v.components != 3 && v.components != 4)
      fail("accessor " + std::to_string(accessor) + " (COLOR_0 of mesh " + std::to_string(mesh_index) + ") is " +
           type_name(v.components) + "; COLOR_0 must be VEC3 or VEC4");
    const size_t c = size_t(v.components);
    std::vector<Vec4f> out(v.count);
    for (size_t i = 0; i < v.count; ++i)
      out[i] = {v.floats[c * i], v.floats[c * i + 1], v.floats[c * i + 2], c == 4 ? v.floats[c * i + 3] : 1.f};
    return out;
  }

  LocalPrimitive decode_primitive(int mesh_index, int prim_index) {
    const tinygltf::Mesh& gm = model_.meshes[mesh_index];
    const tinygltf::Primitive& p = gm.primitives[prim_index];
    LocalPrimitive lp;
    std::string base = gm.name.empty() ? "mesh " + std::to_string(mesh_index) : gm.name;
    lp.name = gm.primitives.size() > 1 ? base + " #" + std::to_string(prim_index) : base;
    const std::string where = "mesh " + std::to_string(mesh_index) + " primitive " + std::to_string(prim_index);

    const int mode = p.mode < 0 ? kModeTriangles : p.mode;
    if (mode >= kModePoints && mode <= kModeLineStrip) {
      warn(path_ + ": " + where + " draws " + (mode == kModePoints ? "points" : "lines") + " (mode " +
           std::to_string(mode) + "); skipped, relief renders triangles only");
      return lp;
    }
    if (mode > kModeTriangleFan) {
      warn(path_ + ": " + where + " has unknown mode " + std::to_string(mode) + "; skipped");
      return lp;
    }
    auto attr = [&](const char* name) {
      auto a = p.attributes.find(name);
      return a == p.attributes.end() ? -1 : a->second;
    };
    const int pos_acc = attr("POSITION");
    if (pos_acc < 0) {
      // §3.7.2.1: "When positions are not specified, client implementations SHOULD skip primitive's rendering".
      warn(path_ + ": " + where + " has no POSITION; skipped");
      return lp;
    }
    if (!p.targets.empty()) warn(path_ + ": " + where + " has morph targets; relief uses the base shape");
    const DracoData draco = draco_data(p, mesh_index, prim_index, mode, where);

    AccessorValues pos = read_accessor(pos_acc, {3, AccessorUse::Position}, "POSITION", mesh_index, draco.attribute("POSITION"));
    const size_t n = pos.count;
    lp.positions.reserve(n + 1);  // reserve_vertex_padding's room, without a second copy later
    lp.positions.resize(n);
    for (size_t i = 0; i < n; ++i) lp.positions[i] = {pos.floats[3 * i], pos.floats[3 * i + 1], pos.floats[3 * i + 2]};

    auto check_count = [&](const AccessorValues& v, int acc, const char* role) {
      if (v.count != n)
        fail("accessor " + std::to_string(acc) + " (" + role + " of mesh " + std::to_string(mesh_index) + ") has " +
             std::to_string(v.count) + " elements but POSITION has " + std::to_string(n));
    };

    const int nrm_acc = attr("NORMAL");
    if (nrm_acc >= 0) {
      AccessorValues v = read_accessor(nrm_acc, {3, AccessorUse::Normal}, "NORMAL", mesh_index, draco.attribute("NORMAL"));
      check_count(v, nrm_acc, "NORMAL");
      lp.normals.resize(n);
      for (size_t i = 0; i < n; ++i) lp.normals[i] = normalize(Vec3f(v.floats[3 * i], v.floats[3 * i + 1], v.floats[3 * i + 2]));
    }
    const int tan_acc = attr("TANGENT");
    // §3.7.2.1: "When normals are not specified, client implementations MUST calculate flat normals
    // and the provided tangents (if present) MUST be ignored."
    if (tan_acc >= 0 && nrm_acc >= 0) {
      AccessorValues v = read_accessor(tan_acc, {4, AccessorUse::Tangent}, "TANGENT", mesh_index, draco.attribute("TANGENT"));
      check_count(v, tan_acc, "TANGENT");
      lp.tangents.resize(n);
      for (size_t i = 0; i < n; ++i) {
        Vec3f t = normalize(Vec3f(v.floats[4 * i], v.floats[4 * i + 1], v.floats[4 * i + 2]));
        lp.tangents[i] = Vec4f(t, v.floats[4 * i + 3] < 0 ? -1.f : 1.f);  // w is the bitangent sign
      }
    }
    for (int set = 0; set < 2; ++set) {
      const std::string role = "TEXCOORD_" + std::to_string(set);
      const int uv_acc = attr(role.c_str());
      if (uv_acc < 0) continue;
      AccessorValues v = read_accessor(uv_acc, {2, AccessorUse::Texcoord}, role, mesh_index, draco.attribute(role));
      check_count(v, uv_acc, role.c_str());
      auto& uv = set == 0 ? lp.uv0 : lp.uv1;
      uv.resize(n);
      for (size_t i = 0; i < n; ++i) uv[i] = {v.floats[2 * i], v.floats[2 * i + 1]};
    }
    if (const int color_acc = attr("COLOR_0"); color_acc >= 0) {
      AccessorValues v = read_accessor(color_acc, {0, AccessorUse::Color}, "COLOR_0", mesh_index, draco.attribute("COLOR_0"));
      check_count(v, color_acc, "COLOR_0");
      lp.colors = vertex_colors(v, color_acc, mesh_index);
    }

    // Indices, or 0..n-1 for non-indexed geometry (§3.7.2.1).
    std::vector<uint32_t> idx;
    if (p.indices >= 0) {
      AccessorValues v = read_accessor(p.indices, {1, AccessorUse::Indices}, "indices", mesh_index,
                                       draco.used ? &draco.indices : nullptr);
      for (size_t k = 0; k < v.indices.size(); ++k)
        if (v.indices[k] >= n)
          fail("accessor " + std::to_string(p.indices) + " (indices of mesh " + std::to_string(mesh_index) + ") has index " +
               std::to_string(v.indices[k]) + " at position " + std::to_string(k) + " but POSITION has only " +
               std::to_string(n) + " vertices");
      idx = std::move(v.indices);
    } else {
      idx.resize(n);
      for (size_t i = 0; i < n; ++i) idx[i] = uint32_t(i);
    }

    // Topologies ("Meshes", primitive.mode): strips and fans become triangle lists with the
    // winding the specification gives: strip p_i = {v_i, v_{i+(1+i%2)}, v_{i+(2-i%2)}},
    // fan p_i = {v_{i+1}, v_{i+2}, v_0}.
    if (mode == kModeTriangles) {
      if (idx.size() % 3 != 0) {
        warn(path_ + ": " + where + " has " + std::to_string(idx.size()) +
             " triangle indices, not a multiple of 3; the last ones are ignored");
        idx.resize(idx.size() - idx.size() % 3);
      }
      lp.indices = std::move(idx);
    } else {
      for (size_t i = 0; i + 2 < idx.size(); ++i) {
        uint32_t a, b, c;
        if (mode == kModeTriangleStrip) {
          a = idx[i];
          b = idx[i + 1 + i % 2];
          c = idx[i + 2 - i % 2];
        } else {
          a = idx[i + 1];
          b = idx[i + 2];
          c = idx[0];
        }
        if (a == b || b == c || a == c) continue;  // degenerate joins in strips
        lp.indices.insert(lp.indices.end(), {a, b, c});
      }
    }

    const int material = scene_detail::variant_material(
        extension(p.extensions, "KHR_materials_variants",
                  "/meshes/" + std::to_string(mesh_index) + "/primitives/" + std::to_string(prim_index)),
        scene_.active_variant, p.material, scene_.variants.size(), model_.materials.size(), where, path_);
    if (material >= 0) {
      if (size_t(material) >= model_.materials.size())
        fail(where + " uses material " + std::to_string(material) + " but the file has only " +
             std::to_string(model_.materials.size()));
      lp.material = material;
      check_texcoords(material, p, mesh_index, prim_index);
    } else {
      lp.material = default_material();
    }
    lp.usable = true;
    return lp;
  }

  // One world-space relief Mesh for a primitive placed by a node (§3.7.4). The last placement of a
  // primitive takes its decoded arrays instead of copying them.
  void instantiate(LocalPrimitive& lp, const Mat4& world, int node, bool last) {
    count_triangles(lp, node);
    Mesh m;
    if (last) {
      m = take_primitive(lp);
    } else {
      m.name = lp.name;
      m.material = lp.material;
      m.positions.reserve(lp.positions.size() + 1);
      m.positions.assign(lp.positions.begin(), lp.positions.end());
      m.normals = lp.normals;
      m.tangents = lp.tangents;
      m.uv0 = lp.uv0;
      m.uv1 = lp.uv1;
      m.colors = lp.colors;
      m.indices = lp.indices;
    }
    const size_t bad = transform_mesh_to_world(m, world);
    if (bad != SIZE_MAX)
      fail("node " + std::to_string(node) + " transforms vertex " + std::to_string(bad) + " of " + m.name +
           " to a non-finite position");
    scene_.meshes.push_back(std::move(m));
  }

  // The decoded primitive's arrays moved into a Mesh (in object space); the primitive is used up.
  static Mesh take_primitive(LocalPrimitive& lp) {
    Mesh m;
    m.name = lp.name;
    m.material = lp.material;
    m.positions = std::move(lp.positions);
    m.normals = std::move(lp.normals);
    m.tangents = std::move(lp.tangents);
    m.uv0 = std::move(lp.uv0);
    m.uv1 = std::move(lp.uv1);
    m.colors = std::move(lp.colors);
    m.indices = std::move(lp.indices);
    lp.usable = false;
    return m;
  }

  // LoadOptions::max_triangles counts the triangles stored: every flattened copy, an instanced mesh once.
  void count_triangles(const LocalPrimitive& lp, int node) {
    const uint64_t triangles = lp.indices.size() / 3;
    if (triangles > options_.max_triangles || triangles_ > options_.max_triangles - triangles)
      fail("the scene has more than " + std::to_string(options_.max_triangles) +
           " triangles (after instancing by node " + std::to_string(node) + "), the limit");
    triangles_ += triangles;
  }

  // A primitive placed by a node (or by one of its EXT_mesh_gpu_instancing instances).
  struct Placement {
    std::pair<int, int> primitive;  // (mesh, primitive)
    Mat4 world;
    int node;
  };
  std::vector<Placement> placements_;  // in the order the node hierarchy is walked

  // The placements as meshes, in walk order: a primitive placed once, or any primitive unless
  // LoadOptions::keep_instances, becomes world-space copies; otherwise one object-space mesh
  // (Mesh::instanced, at its first placement's position in the list) and one instance per
  // placement. Emissive primitives are always flattened (the light set samples world triangles).
  void place_primitives() {
    std::map<std::pair<int, int>, size_t> uses, left;
    for (const Placement& pl : placements_) uses[pl.primitive]++;
    left = uses;
    std::map<std::pair<int, int>, uint32_t> instanced_mesh;
    std::map<uint32_t, std::vector<Vec3f>> box_corners;  // instanced mesh -> its object-space box corners
    for (const Placement& pl : placements_) {
      LocalPrimitive& lp = primitives_.at(pl.primitive);
      const bool last = --left[pl.primitive] == 0;
      const bool emits = lp.material >= 0 && scene_.materials[size_t(lp.material)].emits();
      const bool instance = options_.keep_instances && uses[pl.primitive] > 1 && !emits;
      if (!instance) {
        if (lp.usable && lp.indices.size() >= 3) instantiate(lp, pl.world, pl.node, last);
        continue;
      }
      auto it = instanced_mesh.find(pl.primitive);
      if (it == instanced_mesh.end()) {
        if (!lp.usable || lp.indices.size() < 3) continue;  // nothing to hit
        count_triangles(lp, pl.node);
        Mesh m = take_primitive(lp);
        m.instanced = true;
        it = instanced_mesh.emplace(pl.primitive, uint32_t(scene_.meshes.size())).first;
        scene_.meshes.push_back(std::move(m));
      }
      MeshInstance inst = make_instance(it->second, pl.world);
      // Every vertex lies in the mesh's box, so finite transformed corners mean finite vertices.
      std::vector<Vec3f>& corners = box_corners[it->second];
      if (corners.empty()) corners = object_box_corners(scene_.meshes[it->second]);
      for (const Vec3f& c : corners)
        if (!is_finite(inst.object_to_world.point(c)))
          fail("node " + std::to_string(pl.node) + " transforms " + scene_.meshes[it->second].name +
               " to non-finite positions");
      scene_.instances.push_back(inst);
    }
    placements_.clear();
    placements_.shrink_to_fit();
  }

  static std::vector<Vec3f> object_box_corners(const Mesh& m) {
    Bounds3f b;
    for (const Vec3f& p : m.positions) b.extend(p);
    std::vector<Vec3f> out;
    for (int c = 0; c < 8; ++c) out.push_back({c & 1 ? b.hi.x : b.lo.x, c & 2 ? b.hi.y : b.lo.y, c & 4 ? b.hi.z : b.lo.z});
    return out;
  }

  // The parsed file's buffers and images are not read once every primitive is decoded and every
  // texture built: free them before the meshes are placed (and long before the BVH build).
  void free_parsed_buffers() {
    for (tinygltf::Buffer& b : model_.buffers) std::vector<unsigned char>().swap(b.data);
    for (tinygltf::Image& im : model_.images) std::vector<unsigned char>().swap(im.image);
    meshopt_views_.clear();
  }

  // --- Scene graph (§3.5) ---------------------------------------------------------------------

  static Mat4 local_transform(const tinygltf::Node& n) {
    // §3.5.3: either `matrix` (column-major) or TRS, "postmultiplied in the T * R * S order".
    if (n.matrix.size() == 16) return Mat4::from_column_major(n.matrix.data());
    Mat4 t, r, s;
    if (n.translation.size() == 3) t = Mat4::translate({float(n.translation[0]), float(n.translation[1]), float(n.translation[2])});
    if (n.rotation.size() == 4) {
      double x = n.rotation[0], y = n.rotation[1], z = n.rotation[2], w = n.rotation[3];
      double len = std::sqrt(x * x + y * y + z * z + w * w);
      if (len > 0) r = Mat4::rotate_quaternion(float(x / len), float(y / len), float(z / len), float(w / len));
    }
    if (n.scale.size() == 3) s = Mat4::scale({float(n.scale[0]), float(n.scale[1]), float(n.scale[2])});
    return t * r * s;
  }

  // Camera-to-world without scale or shear: keeps -Z (view direction) and +Y (up) as close to the
  // node's as possible and makes the frame right-handed and orthonormal.
  static Mat4 orthonormal_frame(const Mat4& w) {
    Vec3f x{w.m[0][0], w.m[1][0], w.m[2][0]}, y{w.m[0][1], w.m[1][1], w.m[2][1]}, z{w.m[0][2], w.m[1][2], w.m[2][2]};
    Vec3f zn = normalize(z);
    if (length(zn) == 0) zn = normalize(cross(x, y));
    if (length(zn) == 0) zn = {0, 0, 1};
    Vec3f yn = normalize(y - zn * dot(y, zn));
    if (length(yn) == 0) yn = normalize(cross(zn, std::fabs(zn.x) < 0.9f ? Vec3f(1, 0, 0) : Vec3f(0, 1, 0)));
    Vec3f xn = cross(yn, zn);
    Mat4 r;
    for (int i = 0; i < 3; ++i) {
      r.m[i][0] = xn[i];
      r.m[i][1] = yn[i];
      r.m[i][2] = zn[i];
      r.m[i][3] = w.m[i][3];
    }
    return r;
  }

  void add_camera(const tinygltf::Node& node, int node_index, const Mat4& world) {
    if (size_t(node.camera) >= model_.cameras.size())
      fail("node " + std::to_string(node_index) + " uses camera " + std::to_string(node.camera) +
           " but the file has only " + std::to_string(model_.cameras.size()));
    const tinygltf::Camera& gc = model_.cameras[node.camera];
    Camera c;
    c.name = !gc.name.empty() ? gc.name : (!node.name.empty() ? node.name : "camera " + std::to_string(node.camera));
    c.camera_to_world = orthonormal_frame(world);
    // §3.10: perspective (yfov, optional aspectRatio) or orthographic (xmag, ymag).
    if (gc.type == "orthographic") {
      c.type = Camera::Type::Orthographic;
      c.xmag = float(std::fabs(gc.orthographic.xmag));
      c.ymag = float(std::fabs(gc.orthographic.ymag));
      if (c.xmag == 0 || c.ymag == 0) fail("camera " + std::to_string(node.camera) + " has a zero xmag or ymag");
    } else {
      c.type = Camera::Type::Perspective;
      if (gc.perspective.yfov > 0) c.yfov = float(gc.perspective.yfov);
      c.aspect = gc.perspective.aspectRatio > 0 ? float(gc.perspective.aspectRatio) : 0.f;
    }
    scene_.cameras.push_back(std::move(c));
  }

  void add_light(const tinygltf::Node& node, int node_index, const Mat4& world) {
    // KHR_lights_punctual: node.extensions.KHR_lights_punctual.light indexes the root-level
    // lights; the light sits at the node's origin and points down the node's -Z.
    // A light check_extension_values found wrong (and ignored) is not added: the node's, the
    // light's own, or the whole root extension.
    const tinygltf::Value* ext = extension(node.extensions, "KHR_lights_punctual", "/nodes/" + std::to_string(node_index));
    if (!ext || !ext->Has("light") || !ext->Get("light").IsNumber()) return;
    const int li = ext->Get("light").GetNumberAsInt();
    if (ignored_.count("/extensions/KHR_lights_punctual") ||
        ignored_.count("/extensions/KHR_lights_punctual/lights/" + std::to_string(li)))
      return;
    if (li < 0 || size_t(li) >= model_.lights.size())
      fail("node " + std::to_string(node_index) + " uses light " + std::to_string(li) + " but the file has only " +
           std::to_string(model_.lights.size()));
    const tinygltf::Light& gl = model_.lights[li];
    PunctualLight l;
    if (gl.type == "directional") l.type = PunctualLight::Type::Directional;
    else if (gl.type == "spot") l.type = PunctualLight::Type::Spot;
    else if (gl.type == "point") l.type = PunctualLight::Type::Point;
    else {
      warn(path_ + ": light " + std::to_string(li) + " has unknown type '" + gl.type + "'; ignored");
      return;
    }
    l.name = !gl.name.empty() ? gl.name : (!node.name.empty() ? node.name : "light " + std::to_string(li));
    l.position = world.point({0, 0, 0});
    Vec3f dir = normalize(world.vector({0, 0, -1}));
    if (length(dir) > 0) l.direction = dir;
    l.color = vec3_or(gl.color, {1, 1, 1});
    l.intensity = float(gl.intensity);
    l.range = gl.range > 0 ? float(gl.range) : 0.f;
    if (l.type == PunctualLight::Type::Spot) {
      l.inner_cone = float(gl.spot.innerConeAngle);
      l.outer_cone = float(gl.spot.outerConeAngle);
    }
    scene_.lights.push_back(std::move(l));
  }

  // The recursion itself keeps a small frame (a chain of kMaxNodeDepth nodes must fit the stack,
  // also under AddressSanitizer, whose frames give every temporary string a slot): the checks and
  // the node's contents are in enter_node, which is not inlined into it.
  void visit(int node_index, const Mat4& parent, std::vector<char>& on_path, int depth) {
    const Mat4 world = enter_node(node_index, parent, on_path, depth);
    for (int child : model_.nodes[node_index].children) visit(child, world, on_path, depth + 1);
    on_path[node_index] = 0;
  }

  // Checks a node met at `depth` below a root, marks it on the path, records its mesh placements,
  // camera and light; returns its global transform.
  [[gnu::noinline]] Mat4 enter_node(int node_index, const Mat4& parent, std::vector<char>& on_path, int depth) {
    if (depth > kMaxNodeDepth) fail("the node hierarchy is deeper than " + std::to_string(kMaxNodeDepth) + " levels");
    // §3.5.2 forbids a node with two parents; a DAG of them would expand exponentially.
    if (++node_instances_ > kMaxNodeInstances)
      fail("the node hierarchy expands to more than " + std::to_string(kMaxNodeInstances) + " node instances");
    if (node_index < 0 || size_t(node_index) >= model_.nodes.size())
      fail("node " + std::to_string(node_index) + " does not exist (the file has " + std::to_string(model_.nodes.size()) +
           " nodes)");
    // §3.5.2: nodes form disjoint strict trees; a cycle would recurse forever.
    if (on_path[node_index]) fail("node " + std::to_string(node_index) + " is its own ancestor (cycle in the node hierarchy)");
    on_path[node_index] = 1;
    const tinygltf::Node& node = model_.nodes[node_index];
    // §3.5.3: global transform = parent's global * local.
    const Mat4 world = parent * local_transform(node);
    if (node.mesh >= 0) {
      if (size_t(node.mesh) >= model_.meshes.size())
        fail("node " + std::to_string(node_index) + " uses mesh " + std::to_string(node.mesh) + " but the file has only " +
             std::to_string(model_.meshes.size()));
      // EXT_mesh_gpu_instancing (gltf_instancing.h): the node draws its mesh once per instance.
      const std::vector<Mat4> instances = scene_detail::gpu_instance_transforms(
          model_, node_index, world,
          [&](int accessor, const std::string& role) { return accessor_floats(accessor, true, role); },
          kMaxNodeInstances - node_instances_, path_);
      node_instances_ += instances.size();
      for (size_t p = 0; p < model_.meshes[node.mesh].primitives.size(); ++p) {
        local_primitive(node.mesh, int(p));  // decoded now, while the file's buffers are held
        if (instances.empty()) placements_.push_back({{node.mesh, int(p)}, world, node_index});
        for (const Mat4& w : instances) placements_.push_back({{node.mesh, int(p)}, w, node_index});
      }
    }
    if (node.camera >= 0) add_camera(node, node_index, world);
    add_light(node, node_index, world);
    return world;
  }

  void flatten_default_scene() {
    // §3.5.1: `scene` names the scene to show; without it relief shows scene 0, and a file with no
    // scenes at all shows every root node (a node that is nobody's child).
    std::vector<int> roots;
    if (model_.defaultScene >= 0) {
      if (size_t(model_.defaultScene) >= model_.scenes.size())
        fail("default scene " + std::to_string(model_.defaultScene) + " does not exist (the file has " +
             std::to_string(model_.scenes.size()) + " scenes)");
      roots = model_.scenes[model_.defaultScene].nodes;
    } else if (!model_.scenes.empty()) {
      roots = model_.scenes[0].nodes;
    } else {
      std::vector<char> is_child(model_.nodes.size(), 0);
      for (const tinygltf::Node& n : model_.nodes)
        for (int c : n.children)
          if (c >= 0 && size_t(c) < is_child.size()) is_child[c] = 1;
      for (size_t i = 0; i < model_.nodes.size(); ++i)
        if (!is_child[i]) roots.push_back(int(i));
    }
    std::vector<char> on_path(model_.nodes.size(), 0);
    for (int r : roots) visit(r, Mat4::identity(), on_path, 0);
  }
};

}  // namespace

namespace scene_detail {

struct GltfFile::Impl {
  GltfLoader loader;
  tinygltf::Model* model = nullptr;
  Impl(const std::string& path, const LoadOptions& options) : loader(path, options) {}
};

GltfFile::GltfFile(const std::string& path, const LoadOptions& options) : impl_(std::make_unique<Impl>(path, options)) {
  impl_->model = &impl_->loader.parse_only();
}
GltfFile::~GltfFile() = default;
const tinygltf::Model& GltfFile::model() const { return *impl_->model; }
std::vector<float> GltfFile::values(int accessor, const std::string& what) const {
  return impl_->loader.accessor_floats(accessor, false, what);
}
std::vector<float> GltfFile::floats(int accessor, const std::string& what) const {
  return impl_->loader.accessor_floats(accessor, true, what);
}
std::vector<uint32_t> GltfFile::indices(int accessor, const std::string& what) const {
  return impl_->loader.accessor_indices(accessor, what);
}
const std::vector<unsigned char>* GltfFile::data_uri_image_bytes(int image) const {
  return impl_->loader.data_uri_image_bytes(image);
}

}  // namespace scene_detail

Scene load_gltf(const std::string& path, const LoadOptions& options) { return GltfLoader(path, options).load_file(); }

Scene load_gltf_from_memory(const unsigned char* data, size_t size, const std::string& name, const LoadOptions& options) {
  return GltfLoader(name, options).load(data, size);
}

}  // namespace relief
