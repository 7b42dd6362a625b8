// Writing glTF from relief's tools (`relief tangents -o`, `relief bake --output-asset`): accessors
// appended to buffer 0 of a tinygltf::Model, and the model written as one self-contained GLB.
#pragma once

#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace relief {

// Bytes of one component of a glTF accessor's componentType (glTF 2.0 §3.6.2.2).
inline size_t component_bytes(int type) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    default: return 4;
  }
}

// Appends values encoded as `component_type` to buffer 0 and returns a new accessor index.
template <class T>
int append_accessor(tinygltf::Model& m, const std::vector<T>& values, int component_type, int type, bool normalized,
                    int target) {
  tinygltf::Buffer& buf = m.buffers[0];
  while (buf.data.size() % 4) buf.data.push_back(0);
  const size_t offset = buf.data.size();
  const size_t cb = component_bytes(component_type);
  const int comps = tinygltf::GetNumComponentsInType(type);
  for (T v : values) {
    unsigned char bytes[4];
    switch (component_type) {
      case TINYGLTF_COMPONENT_TYPE_FLOAT: { float f = static_cast<float>(v); std::memcpy(bytes, &f, 4); break; }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: { uint32_t u = uint32_t(v); std::memcpy(bytes, &u, 4); break; }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: { uint16_t u = uint16_t(v); std::memcpy(bytes, &u, 2); break; }
      case TINYGLTF_COMPONENT_TYPE_SHORT: { int16_t s = int16_t(v); std::memcpy(bytes, &s, 2); break; }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: bytes[0] = uint8_t(v); break;
      default: bytes[0] = uint8_t(int8_t(v)); break;
    }
    buf.data.insert(buf.data.end(), bytes, bytes + cb);
  }
  // Vertex attribute elements must start on 4-byte boundaries (glTF 2.0 §3.6.2.4): pad each element.
  const size_t element = cb * size_t(comps);
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = offset;
  view.byteLength = buf.data.size() - offset;
  view.target = target;
  if (target == TINYGLTF_TARGET_ARRAY_BUFFER && element % 4) {
    // Re-pack with a stride rounded up to 4 bytes.
    std::vector<unsigned char> packed(buf.data.begin() + long(offset), buf.data.end());
    const size_t stride = (element + 3) / 4 * 4, count = packed.size() / element;
    buf.data.resize(offset);
    for (size_t i = 0; i < count; ++i) {
      buf.data.insert(buf.data.end(), packed.begin() + long(i * element), packed.begin() + long((i + 1) * element));
      buf.data.insert(buf.data.end(), stride - element, 0);
    }
    view.byteLength = buf.data.size() - offset;
    view.byteStride = stride;
  }
  m.bufferViews.push_back(view);
  tinygltf::Accessor acc;
  acc.bufferView = int(m.bufferViews.size()) - 1;
  acc.componentType = component_type;
  acc.type = type;
  acc.normalized = normalized;
  acc.count = values.size() / size_t(comps);
  if (type == TINYGLTF_TYPE_VEC3 && component_type == TINYGLTF_COMPONENT_TYPE_FLOAT && acc.count) {
    // POSITION needs min/max (glTF 2.0 §3.7.2.1); harmless on other VEC3s.
    acc.minValues.assign(3, INFINITY);
    acc.maxValues.assign(3, -INFINITY);
    for (size_t i = 0; i < acc.count; ++i)
      for (int c = 0; c < 3; ++c) {
        acc.minValues[c] = std::min(acc.minValues[c], double(values[3 * i + c]));
        acc.maxValues[c] = std::max(acc.maxValues[c], double(values[3 * i + c]));
      }
  }
  m.accessors.push_back(acc);
  return int(m.accessors.size()) - 1;
}

// Writes `model` as a GLB (JSON and buffer 0 in one file) through a temporary name, so `path` is
// never half-written. Throws relief::Error("PATH: cannot write GLB...").
void write_glb(tinygltf::Model& model, const std::string& path);

}  // namespace relief
