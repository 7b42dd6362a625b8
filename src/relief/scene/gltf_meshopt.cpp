#include "relief/scene/gltf_meshopt.h"

#include <meshoptimizer.h>

#include "relief/error.h"

namespace relief::scene_detail {

namespace {

using nlohmann::json;

std::string shown(const json& v) {
  std::string text = v.dump(-1, ' ', false, json::error_handler_t::replace);
  return text.size() <= 40 ? text : text.substr(0, 37) + "...";
}

// A JSON integer >= 0 (the schema's "integer"; 4.0 is not one).
uint64_t unsigned_member(const json& object, const char* key, bool required) {
  auto it = object.find(key);
  if (it == object.end()) {
    if (required) throw Error(std::string("has no ") + key);
    return 0;
  }
  if (it->is_number_unsigned()) return it->get<uint64_t>();
  if (it->is_number_integer() && it->get<int64_t>() >= 0) return uint64_t(it->get<int64_t>());
  throw Error(std::string(key) + " is " + shown(*it) + ", not a non-negative integer");
}

const char* mode_name(MeshoptMode mode) {
  switch (mode) {
    case MeshoptMode::Attributes: return "ATTRIBUTES";
    case MeshoptMode::Triangles: return "TRIANGLES";
    case MeshoptMode::Indices: return "INDICES";
  }
  return "?";
}

const char* filter_name(MeshoptFilter filter) {
  switch (filter) {
    case MeshoptFilter::None: return "NONE";
    case MeshoptFilter::Octahedral: return "OCTAHEDRAL";
    case MeshoptFilter::Quaternion: return "QUATERNION";
    case MeshoptFilter::Exponential: return "EXPONENTIAL";
  }
  return "?";
}

// meshoptimizer's decoders return 0 or a negative code: -1 for an unknown header byte or
// bitstream version, -2 for data that ends before the stream does (truncated or corrupt), -3 for
// bytes left over after it (the view's byteLength or count is wrong).
std::string codec_failure(MeshoptMode mode, int code) {
  const char* why = code == -1   ? "unknown header or bitstream version"
                    : code == -2 ? "truncated or corrupt data"
                    : code == -3 ? "bytes left over after the stream (byteLength or count is wrong)"
                                 : "corrupt data";
  return std::string(mode_name(mode)) + " stream does not decode: " + why + " (meshoptimizer code " +
         std::to_string(code) + ")";
}

}  // namespace

MeshoptView parse_meshopt_view(const json& extension) {
  if (!extension.is_object()) throw Error("is " + shown(extension) + ", not an object");
  MeshoptView v;
  v.buffer = unsigned_member(extension, "buffer", true);
  v.byte_offset = unsigned_member(extension, "byteOffset", false);
  v.byte_length = unsigned_member(extension, "byteLength", true);
  v.byte_stride = unsigned_member(extension, "byteStride", true);
  v.count = unsigned_member(extension, "count", true);
  auto mode = extension.find("mode");
  if (mode == extension.end()) throw Error("has no mode");
  if (*mode == "ATTRIBUTES") v.mode = MeshoptMode::Attributes;
  else if (*mode == "TRIANGLES") v.mode = MeshoptMode::Triangles;
  else if (*mode == "INDICES") v.mode = MeshoptMode::Indices;
  else throw Error("mode is " + shown(*mode) + ", not \"ATTRIBUTES\", \"TRIANGLES\" or \"INDICES\"");
  if (auto filter = extension.find("filter"); filter != extension.end()) {
    if (*filter == "NONE") v.filter = MeshoptFilter::None;
    else if (*filter == "OCTAHEDRAL") v.filter = MeshoptFilter::Octahedral;
    else if (*filter == "QUATERNION") v.filter = MeshoptFilter::Quaternion;
    else if (*filter == "EXPONENTIAL") v.filter = MeshoptFilter::Exponential;
    else
      throw Error("filter is " + shown(*filter) + ", not \"NONE\", \"OCTAHEDRAL\", \"QUATERNION\" or \"EXPONENTIAL\"");
  }
  return v;
}

void check_meshopt_view(const MeshoptView& v, uint64_t parent_byte_length, uint64_t parent_byte_stride) {
  const std::string stride = "byteStride " + std::to_string(v.byte_stride);
  // EXT_meshopt_compression, "JSON schema updates": the conditions the extension object must meet.
  if (parent_byte_stride != 0 && parent_byte_stride != v.byte_stride)
    throw Error(stride + " differs from the buffer view's byteStride " + std::to_string(parent_byte_stride));
  uint64_t decoded = 0;
  if (__builtin_mul_overflow(v.count, v.byte_stride, &decoded) || decoded != parent_byte_length)
    throw Error("count " + std::to_string(v.count) + " × " + stride + " is not the buffer view's byteLength " +
                std::to_string(parent_byte_length));
  switch (v.mode) {
    case MeshoptMode::Attributes:
      // (meshopt_decodeVertexBuffer asserts 0 < vertex_size <= 256, vertex_size % 4 == 0.)
      if (v.byte_stride == 0 || v.byte_stride % 4 != 0 || v.byte_stride > 256)
        throw Error("mode ATTRIBUTES needs a byteStride divisible by 4 and at most 256, not " + std::to_string(v.byte_stride));
      break;
    case MeshoptMode::Triangles:
      if (v.count % 3 != 0) throw Error("mode TRIANGLES needs a count divisible by 3, not " + std::to_string(v.count));
      [[fallthrough]];
    case MeshoptMode::Indices:
      if (v.byte_stride != 2 && v.byte_stride != 4)
        throw Error(std::string("mode ") + mode_name(v.mode) + " needs byteStride 2 or 4, not " + std::to_string(v.byte_stride));
      if (v.filter != MeshoptFilter::None)
        throw Error(std::string("mode ") + mode_name(v.mode) + " takes no filter, not " + filter_name(v.filter));
      break;
  }
  switch (v.filter) {
    case MeshoptFilter::None: break;
    case MeshoptFilter::Octahedral:
      if (v.byte_stride != 4 && v.byte_stride != 8) throw Error("filter OCTAHEDRAL needs byteStride 4 or 8, not " + std::to_string(v.byte_stride));
      break;
    case MeshoptFilter::Quaternion:
      if (v.byte_stride != 8) throw Error("filter QUATERNION needs byteStride 8, not " + std::to_string(v.byte_stride));
      break;
    case MeshoptFilter::Exponential:
      if (v.byte_stride % 4 != 0) throw Error("filter EXPONENTIAL needs a byteStride divisible by 4, not " + std::to_string(v.byte_stride));
      break;
  }
}

std::vector<unsigned char> decode_meshopt_view(const unsigned char* data, size_t size, const MeshoptView& v) {
  std::vector<unsigned char> out(size_t(v.count * v.byte_stride));
  if (v.count == 0) return out;
  const size_t count = size_t(v.count), stride = size_t(v.byte_stride);
  int code = 0;
  switch (v.mode) {
    case MeshoptMode::Attributes: code = meshopt_decodeVertexBuffer(out.data(), count, stride, data, size); break;
    case MeshoptMode::Triangles: code = meshopt_decodeIndexBuffer(out.data(), count, stride, data, size); break;
    case MeshoptMode::Indices: code = meshopt_decodeIndexSequence(out.data(), count, stride, data, size); break;
  }
  if (code != 0) throw Error(codec_failure(v.mode, code));
  // Appendix B (Filters): applied in place to the decoded elements.
  switch (v.filter) {
    case MeshoptFilter::None: break;
    case MeshoptFilter::Octahedral: meshopt_decodeFilterOct(out.data(), count, stride); break;
    case MeshoptFilter::Quaternion: meshopt_decodeFilterQuat(out.data(), count, stride); break;
    case MeshoptFilter::Exponential: meshopt_decodeFilterExp(out.data(), count, stride); break;
  }
  return out;
}

bool is_meshopt_fallback_buffer(const json& buffer) {
  if (!buffer.is_object()) return false;
  auto extensions = buffer.find("extensions");
  if (extensions == buffer.end() || !extensions->is_object()) return false;
  auto ext = extensions->find("EXT_meshopt_compression");
  if (ext == extensions->end() || !ext->is_object()) return false;
  auto fallback = ext->find("fallback");
  return fallback != ext->end() && fallback->is_boolean() && fallback->get<bool>();
}

}  // namespace relief::scene_detail
