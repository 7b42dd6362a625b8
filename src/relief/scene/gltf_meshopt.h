// EXT_meshopt_compression (Khronos glTF extension, ratified): buffer views whose bytes are stored
// compressed by meshoptimizer's codecs, decoded here into the bytes the view holds before any
// accessor is read. Private to src/relief/scene/ (the glTF loader calls it).
//
// A compressed view carries {"buffer", "byteOffset", "byteLength", "byteStride", "count", "mode",
// "filter"} in its EXT_meshopt_compression object: `byteLength` bytes at `byteOffset` of `buffer`
// decode, by `mode` (ATTRIBUTES: meshopt_decodeVertexBuffer, TRIANGLES: meshopt_decodeIndexBuffer,
// INDICES: meshopt_decodeIndexSequence) and then `filter` (OCTAHEDRAL, QUATERNION, EXPONENTIAL:
// meshopt_decodeFilterOct/Quat/Exp, in place), into `count` elements of `byteStride` bytes: the
// parent view's bytes. The parent's own buffer may be a fallback (uncompressed data for viewers
// without the extension) or a placeholder without data ({"byteLength": N}, or tagged
// {"extensions": {"EXT_meshopt_compression": {"fallback": true}}}); relief never reads either.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace relief::scene_detail {

enum class MeshoptMode : uint8_t { Attributes, Triangles, Indices };
enum class MeshoptFilter : uint8_t { None, Octahedral, Quaternion, Exponential };

// One buffer view's EXT_meshopt_compression object.
struct MeshoptView {
  uint64_t buffer = 0;       // the buffer holding the compressed bytes
  uint64_t byte_offset = 0;  // into that buffer
  uint64_t byte_length = 0;  // compressed bytes
  uint64_t byte_stride = 0;  // bytes per decoded element
  uint64_t count = 0;        // decoded elements
  MeshoptMode mode = MeshoptMode::Attributes;
  MeshoptFilter filter = MeshoptFilter::None;
};

// The extension object as the JSON gives it (member types, required members, mode and filter
// names), or relief::Error("problem", no file) naming the first wrong member.
MeshoptView parse_meshopt_view(const nlohmann::json& extension);

// The extension's rules ("For the extension object to be valid, the following must hold") against
// the parent view's byteLength and byteStride (0 when it has none); relief::Error("problem") else.
// Also what meshoptimizer asserts on (so that no input reaches an assertion in the library).
void check_meshopt_view(const MeshoptView& view, uint64_t parent_byte_length, uint64_t parent_byte_stride);

// Decodes the `size` compressed bytes at `data` (checked by check_meshopt_view, size ==
// view.byte_length) into view.count * view.byte_stride bytes; relief::Error("problem") when the
// codec refuses the stream (truncated, corrupt, wrong version).
std::vector<unsigned char> decode_meshopt_view(const unsigned char* data, size_t size, const MeshoptView& view);

// True for a buffer object whose EXT_meshopt_compression says {"fallback": true}.
bool is_meshopt_fallback_buffer(const nlohmann::json& buffer);

}  // namespace relief::scene_detail
