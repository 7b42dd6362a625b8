// KHR_draco_mesh_compression (Khronos glTF extension): a primitive's attributes and indices stored
// as one Draco-compressed mesh in a buffer view, decoded here with libdraco (draco::Decoder) into
// the bytes its accessors describe. Private to src/relief/scene/ (the glTF loader calls it).
//
// The extension object is {"bufferView": V, "attributes": {"POSITION": id, "NORMAL": id, ...}}:
// each id is the unique id of an attribute of the Draco mesh. "When loading each accessor, you
// must ignore the bufferView and byteOffset of the accessor and go to the previously decoded Draco
// geometry": the accessors keep their count, type, componentType and normalized, and the decoded
// values are written in exactly that layout (tightly packed), so the loader reads them like any
// other accessor's bytes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace relief::scene_detail {

// An accessor to fill from the Draco mesh.
struct DracoAttributeRequest {
  std::string name;         // "POSITION", "TEXCOORD_0", ... (for messages)
  int accessor = -1;        // glTF accessor index (for messages)
  uint32_t unique_id = 0;   // the extension's attribute id
  int component_type = 0;   // glTF componentType (5120 byte ... 5126 float)
  int components = 0;       // 1..4 (SCALAR..VEC4)
  bool normalized = false;  // accessor.normalized
  uint64_t count = 0;       // accessor.count: must be the Draco mesh's point count
  bool decode = true;       // false: only check that the id exists (attributes relief does not read)
};

struct DracoRequest {
  std::vector<DracoAttributeRequest> attributes;
  int indices_accessor = -1;         // glTF accessor of the primitive's indices
  int index_component_type = 0;      // 5121, 5123 or 5125
  uint64_t index_count = 0;          // must be 3 × the Draco mesh's face count
  uint64_t max_bytes = 0;            // refuse to write more decoded bytes than this in all
};

struct DracoPrimitive {
  std::vector<std::vector<unsigned char>> attributes;  // parallel to DracoRequest::attributes (empty when !decode)
  std::vector<unsigned char> indices;                  // index_count indices of index_component_type
};

// Decodes the Draco mesh in the `size` bytes at `data` and converts it to the requested layouts.
// Integer accessors take integer Draco values as they are (they must fit the type), float
// accessors take float values; a float Draco attribute (Draco dequantizes positions, normals and
// texture coordinates) written to a normalized integer accessor is rounded to the nearest code,
// c = round(f · (2^n - 1)) unsigned or round(f · (2^(n-1) - 1)) signed, the inverse of glTF 2.0
// §3.11's decoding. Throws relief::Error("problem", no file) for a stream libdraco refuses, a point
// cloud, an attribute id the mesh lacks, a count that is not the mesh's, a component count that
// differs, or a value the accessor's type cannot hold.
DracoPrimitive decode_draco_primitive(const unsigned char* data, size_t size, const DracoRequest& request);

}  // namespace relief::scene_detail
