// EXT_mesh_gpu_instancing (glTF vendor extension): a node with a mesh draws that mesh once per
// instance, each instance placed by a TRANSLATION / ROTATION / SCALE triple read from accessors
// (extensions.EXT_mesh_gpu_instancing.attributes). Private to src/relief/scene/ (the glTF loader
// calls it while it walks the node hierarchy).
#pragma once

#include <tiny_gltf.h>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "relief/math/transform.h"

namespace relief::scene_detail {

// Reads an accessor's values as floats with glTF's normalisation applied (the loader's own
// bounds, stride, sparse and finiteness checks), `role` naming it in messages.
using InstanceAccessorReader = std::function<std::vector<float>(int accessor, const std::string& role)>;

// The object-to-world transform of every instance of node `node_index`: its global transform
// `node_world` times the instance's T * R * S (the extension's instance transforms are in the
// node's local space, composed like a child node's TRS, glTF 2.0 §3.5.3). Empty when the node has
// no EXT_mesh_gpu_instancing. Throws relief::Error("FILE: problem") for a malformed extension: an
// attribute that names no accessor, the wrong type or component type, accessors of different
// counts, a zero or non-finite rotation, more than `max_instances` instances.
std::vector<Mat4> gpu_instance_transforms(const tinygltf::Model& model, int node_index, const Mat4& node_world,
                                          const InstanceAccessorReader& read, uint64_t max_instances,
                                          const std::string& file);

}  // namespace relief::scene_detail
