#include "relief/scene/gltf_draco.h"

#include <draco/compression/decode.h>
#include <draco/mesh/mesh.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>

#include "relief/error.h"

namespace relief::scene_detail {

namespace {

// glTF 2.0 §3.6.2.2 component types.
constexpr int kByte = 5120, kUByte = 5121, kShort = 5122, kUShort = 5123, kUInt = 5125, kFloat = 5126;

size_t component_bytes(int type) {
  switch (type) {
    case kByte:
    case kUByte: return 1;
    case kShort:
    case kUShort: return 2;
    case kUInt:
    case kFloat: return 4;
    default: return 0;
  }
}

const char* component_text(int type) {
  switch (type) {
    case kByte: return "byte";
    case kUByte: return "unsigned byte";
    case kShort: return "short";
    case kUShort: return "unsigned short";
    case kUInt: return "unsigned int";
    case kFloat: return "float";
    default: return "unknown";
  }
}

// The range of an integer component type.
struct IntRange {
  int64_t low, high;
};
IntRange int_range(int type) {
  switch (type) {
    case kByte: return {-128, 127};
    case kUByte: return {0, 255};
    case kShort: return {-32768, 32767};
    case kUShort: return {0, 65535};
    default: return {0, int64_t(UINT32_MAX)};
  }
}

// The largest code of a normalized integer type: 2^(n-1) - 1 signed, 2^n - 1 unsigned (§3.11).
double normalized_scale(int type) { return double(int_range(type).high); }

void put_component(unsigned char* out, int type, double float_value, int64_t int_value) {
  switch (type) {
    case kFloat: {
      const float f = float(float_value);
      std::memcpy(out, &f, 4);
      return;
    }
    case kByte: {
      const int8_t c = int8_t(int_value);
      std::memcpy(out, &c, 1);
      return;
    }
    case kUByte: out[0] = uint8_t(int_value); return;
    case kShort: {
      const int16_t c = int16_t(int_value);
      std::memcpy(out, &c, 2);
      return;
    }
    case kUShort: {
      const uint16_t c = uint16_t(int_value);
      std::memcpy(out, &c, 2);
      return;
    }
    default: {
      const uint32_t c = uint32_t(int_value);
      std::memcpy(out, &c, 4);
      return;
    }
  }
}

bool is_float_type(draco::DataType t) { return t == draco::DT_FLOAT32 || t == draco::DT_FLOAT64; }

std::string ids_of(const draco::PointCloud& mesh) {
  std::string ids;
  for (int32_t i = 0; i < mesh.num_attributes(); ++i) {
    if (!ids.empty()) ids += ", ";
    ids += std::to_string(mesh.attribute(i)->unique_id());
  }
  return ids.empty() ? "none" : ids;
}

// One attribute of the Draco mesh in the accessor's layout (component_type, components, tightly packed).
std::vector<unsigned char> convert_attribute(const draco::PointAttribute& a, const DracoAttributeRequest& r,
                                             uint64_t points) {
  const std::string what = r.name + " (Draco id " + std::to_string(r.unique_id) + ")";
  if (a.num_components() != r.components)
    throw Error(what + " has " + std::to_string(a.num_components()) + " components but accessor " +
                std::to_string(r.accessor) + " has " + std::to_string(r.components));
  const size_t csize = component_bytes(r.component_type);
  if (csize == 0) throw Error("accessor " + std::to_string(r.accessor) + " has an invalid component type");
  std::vector<unsigned char> out(size_t(points) * size_t(r.components) * csize);
  const bool from_float = is_float_type(a.data_type());
  double f[4] = {0, 0, 0, 0};
  int64_t c[4] = {0, 0, 0, 0};
  for (uint64_t i = 0; i < points; ++i) {
    const draco::AttributeValueIndex avi = a.mapped_index(draco::PointIndex(uint32_t(i)));
    if (avi.value() >= a.size()) throw Error(what + " maps vertex " + std::to_string(i) + " to a value it does not have");
    // Draco converts its stored type: to float (dividing by the type's maximum when the Draco
    // attribute is normalized), or to a 64-bit integer (exactly, for integer types).
    const bool ok = r.component_type == kFloat || from_float ? a.ConvertValue<double>(avi, int8_t(r.components), f)
                                                             : a.ConvertValue<int64_t>(avi, int8_t(r.components), c);
    if (!ok) throw Error(what + " value " + std::to_string(i) + " cannot be read");
    unsigned char* dst = out.data() + size_t(i) * size_t(r.components) * csize;
    for (int k = 0; k < r.components; ++k, dst += csize) {
      if (r.component_type == kFloat) {
        put_component(dst, kFloat, f[k], 0);
        continue;
      }
      const IntRange range = int_range(r.component_type);
      int64_t code = c[k];
      if (from_float) {
        if (!std::isfinite(f[k])) throw Error(what + " value " + std::to_string(i) + " is not finite");
        // A dequantized float written back as the accessor's code: the nearest one (§3.11 inverted).
        const double scaled = r.normalized ? f[k] * normalized_scale(r.component_type) : f[k];
        if (!(scaled >= double(range.low) - 0.5 && scaled <= double(range.high) + 0.5))
          throw Error(what + " value " + std::to_string(f[k]) + " does not fit accessor " + std::to_string(r.accessor) +
                      "'s " + (r.normalized ? "normalized " : "") + component_text(r.component_type));
        code = std::clamp<int64_t>(std::llround(scaled), range.low, range.high);
      } else if (code < range.low || code > range.high) {
        throw Error(what + " value " + std::to_string(code) + " does not fit accessor " + std::to_string(r.accessor) + "'s " +
                    component_text(r.component_type));
      }
      put_component(dst, r.component_type, 0, code);
    }
  }
  return out;
}

DracoPrimitive decode(const unsigned char* data, size_t size, const DracoRequest& request) {
  draco::DecoderBuffer buffer;
  buffer.Init(reinterpret_cast<const char*>(data), size);
  const draco::StatusOr<draco::EncodedGeometryType> type = draco::Decoder::GetEncodedGeometryType(&buffer);
  if (!type.ok()) throw Error("the buffer view is not a Draco stream: " + type.status().error_msg_string());
  if (type.value() != draco::TRIANGULAR_MESH) throw Error("the Draco stream holds a point cloud, not a triangle mesh");
  draco::Decoder decoder;
  draco::StatusOr<std::unique_ptr<draco::Mesh>> decoded = decoder.DecodeMeshFromBuffer(&buffer);
  if (!decoded.ok()) throw Error("the Draco stream does not decode: " + decoded.status().error_msg_string());
  const std::unique_ptr<draco::Mesh> mesh = std::move(decoded).value();
  if (!mesh) throw Error("the Draco stream does not decode to a mesh");
  const uint64_t points = mesh->num_points();

  DracoPrimitive out;
  uint64_t bytes = 0;
  auto charge = [&](uint64_t more) {
    if (__builtin_add_overflow(bytes, more, &bytes) || bytes > request.max_bytes)
      throw Error("the decoded mesh needs more than the limit of " + std::to_string(request.max_bytes) + " bytes");
  };
  out.attributes.resize(request.attributes.size());
  for (size_t k = 0; k < request.attributes.size(); ++k) {
    const DracoAttributeRequest& r = request.attributes[k];
    const draco::PointAttribute* a = mesh->GetAttributeByUniqueId(r.unique_id);
    if (!a)
      throw Error("attribute " + r.name + " has id " + std::to_string(r.unique_id) +
                  ", which the Draco stream does not have (its ids: " + ids_of(*mesh) + ")");
    if (!r.decode) continue;
    if (r.count != points)
      throw Error("the Draco stream has " + std::to_string(points) + " vertices but accessor " + std::to_string(r.accessor) +
                  " (" + r.name + ") has count " + std::to_string(r.count));
    charge(points * uint64_t(r.components) * component_bytes(r.component_type));
    out.attributes[k] = convert_attribute(*a, r, points);
  }

  // Indices: the mesh's faces, three corners each, in the index accessor's type.
  const uint64_t faces = mesh->num_faces();
  if (request.index_count != 3 * faces)
    throw Error("the Draco stream has " + std::to_string(faces) + " triangles (" + std::to_string(3 * faces) +
                " indices) but accessor " + std::to_string(request.indices_accessor) + " (indices) has count " +
                std::to_string(request.index_count));
  const size_t isize = component_bytes(request.index_component_type);
  if (isize == 0 || request.index_component_type == kFloat || request.index_component_type == kByte ||
      request.index_component_type == kShort)
    throw Error("accessor " + std::to_string(request.indices_accessor) + " (indices) has component type " +
                component_text(request.index_component_type) + "; indices must be unsigned integers");
  charge(3 * faces * isize);
  out.indices.resize(size_t(3 * faces) * isize);
  const int64_t highest = int_range(request.index_component_type).high;
  for (uint64_t f = 0; f < faces; ++f) {
    const draco::Mesh::Face& face = mesh->face(draco::FaceIndex(uint32_t(f)));
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = face[k].value();
      if (v >= points)
        throw Error("Draco triangle " + std::to_string(f) + " uses vertex " + std::to_string(v) + " of " + std::to_string(points));
      if (int64_t(v) > highest)
        throw Error("vertex index " + std::to_string(v) + " does not fit accessor " + std::to_string(request.indices_accessor) +
                    "'s " + component_text(request.index_component_type) + " indices");
      put_component(out.indices.data() + size_t(3 * f + uint64_t(k)) * isize, request.index_component_type, 0, v);
    }
  }
  return out;
}

}  // namespace

DracoPrimitive decode_draco_primitive(const unsigned char* data, size_t size, const DracoRequest& request) {
  try {
    return decode(data, size, request);
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    // libdraco sizes its tables from the stream: a hostile one can ask for more than there is.
    throw Error(std::string("the Draco stream does not decode: ") + e.what());
  }
}

}  // namespace relief::scene_detail
