#include "relief/scene/gltf_instancing.h"

#include <cmath>

#include "relief/error.h"

namespace relief::scene_detail {

namespace {

// The extension's attribute table: TRANSLATION and SCALE are float VEC3; ROTATION is a VEC4 unit
// quaternion (x, y, z, w) as float, normalized byte or normalized short.
struct InstanceAttribute {
  const char* name;
  int type;
  bool rotation;
};
constexpr InstanceAttribute kAttributes[] = {
    {"TRANSLATION", TINYGLTF_TYPE_VEC3, false},
    {"ROTATION", TINYGLTF_TYPE_VEC4, true},
    {"SCALE", TINYGLTF_TYPE_VEC3, false},
};

bool component_ok(const tinygltf::Accessor& a, bool rotation) {
  if (a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT) return true;
  return rotation && a.normalized &&
         (a.componentType == TINYGLTF_COMPONENT_TYPE_BYTE || a.componentType == TINYGLTF_COMPONENT_TYPE_SHORT);
}

}  // namespace

std::vector<Mat4> gpu_instance_transforms(const tinygltf::Model& model, int node_index, const Mat4& node_world,
                                          const InstanceAccessorReader& read, uint64_t max_instances,
                                          const std::string& file) {
  const tinygltf::Node& node = model.nodes[size_t(node_index)];
  auto ext = node.extensions.find("EXT_mesh_gpu_instancing");
  if (ext == node.extensions.end()) return {};
  const std::string where = "node " + std::to_string(node_index) + " EXT_mesh_gpu_instancing";
  auto fail = [&](const std::string& problem) { return file_error(file, where + " " + problem); };
  if (!ext->second.IsObject() || !ext->second.Has("attributes") || !ext->second.Get("attributes").IsObject())
    throw fail("has no attributes object");
  const tinygltf::Value& attrs = ext->second.Get("attributes");

  std::vector<float> values[3];
  bool present[3] = {false, false, false};
  int64_t count = -1;
  std::string count_from;
  for (int k = 0; k < 3; ++k) {
    const InstanceAttribute& at = kAttributes[k];
    if (!attrs.Has(at.name)) continue;
    const tinygltf::Value& v = attrs.Get(at.name);
    const std::string role = std::string(at.name) + " of " + where;
    if (!v.IsNumber() || v.GetNumberAsInt() < 0 || size_t(v.GetNumberAsInt()) >= model.accessors.size())
      throw fail(std::string(at.name) + " names no accessor (the file has " + std::to_string(model.accessors.size()) +
                 ")");
    const int index = v.GetNumberAsInt();
    const tinygltf::Accessor& a = model.accessors[size_t(index)];
    if (a.type != at.type)
      throw fail(std::string(at.name) + " accessor " + std::to_string(index) + " is not " +
                 (at.type == TINYGLTF_TYPE_VEC3 ? "VEC3" : "VEC4"));
    if (!component_ok(a, at.rotation))
      throw fail(std::string(at.name) + " accessor " + std::to_string(index) + " has component type " +
                 std::to_string(a.componentType) + "; " + at.name + " must be " +
                 (at.rotation ? "float, or normalized byte/short" : "float"));
    // "All attribute accessors in a given node must have the same count."
    if (count >= 0 && int64_t(a.count) != count)
      throw fail(std::string(at.name) + " accessor " + std::to_string(index) + " has " + std::to_string(a.count) +
                 " elements but " + count_from + " has " + std::to_string(count));
    if (a.count > max_instances)
      throw fail("has " + std::to_string(a.count) + " instances, more than the limit of " + std::to_string(max_instances));
    count = int64_t(a.count);
    count_from = at.name;
    values[k] = read(index, role);
    present[k] = true;
  }
  if (count < 0) throw fail("has none of TRANSLATION, ROTATION, SCALE");

  std::vector<Mat4> out(static_cast<size_t>(count));
  for (size_t i = 0; i < out.size(); ++i) {
    Mat4 t, r, s;
    const float* tv = present[0] ? &values[0][3 * i] : nullptr;
    const float* rv = present[1] ? &values[1][4 * i] : nullptr;
    const float* sv = present[2] ? &values[2][3 * i] : nullptr;
    if (tv) t = Mat4::translate({tv[0], tv[1], tv[2]});
    if (rv) {
      const double x = rv[0], y = rv[1], z = rv[2], w = rv[3];
      const double len = std::sqrt(x * x + y * y + z * z + w * w);
      if (!(len > 0) || !std::isfinite(len))
        throw fail("ROTATION of instance " + std::to_string(i) + " is not a rotation quaternion (length " +
                   std::to_string(len) + ")");
      r = Mat4::rotate_quaternion(float(x / len), float(y / len), float(z / len), float(w / len));
    }
    if (sv) s = Mat4::scale({sv[0], sv[1], sv[2]});
    out[i] = node_world * (t * r * s);
    for (const auto& row : out[i].m)
      for (float e : row)
        if (!std::isfinite(e))
          throw fail("instance " + std::to_string(i) + " has a non-finite transform (with the node's)");
  }
  return out;
}

}  // namespace relief::scene_detail
