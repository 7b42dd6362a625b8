// Scene loaders: glTF 2.0 (.gltf/.glb, tinygltf) and OBJ+MTL (tinyobjloader). Each validates
// everything the renderer will assume (indices in range, finite positions, buffer sizes, textures
// decodable) and throws relief::Error("FILE: problem") otherwise. Inputs are untrusted: every size
// a file claims is checked against LoadOptions before anything is allocated, and files the asset
// refers to (buffers, images, material libraries, textures) must lie inside the asset's folder.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

#include "relief/image/image.h"
#include "relief/scene/scene.h"

namespace relief {

struct LoadOptions {
  int max_image_dimension = kMaxImageDimension;   // per side, every decoded image
  uint64_t max_image_pixels = uint64_t(1) << 28;  // width * height, every decoded image
  uint64_t max_buffer_bytes = uint64_t(1) << 31;  // any file read (scene, .bin, image, .mtl) and glTF buffer.byteLength
  uint64_t max_accessor_count = uint64_t(1) << 28;  // glTF accessor.count
  uint64_t max_triangles = uint64_t(1) << 27;     // all meshes of the scene together, after instancing
  bool allow_external_paths = false;  // let uris/paths leave the asset's folder (.., absolute, symlinks)
  // glTF: a mesh primitive placed by several nodes (or by EXT_mesh_gpu_instancing) is kept once in
  // object space with one Scene::instances entry per placement (max_triangles then counts it
  // once); false flattens every placement to its own world-space copy. Emissive meshes are always
  // flattened (the light set samples world-space triangles).
  bool keep_instances = false;
  // KHR_materials_variants: the variant whose materials the meshes take ("" = the file's defaults).
  // A name the file lacks, or any name for a file without variants (OBJ too), is an error.
  std::string variant;

  ImageLimits image_limits() const { return {max_image_dimension, max_image_pixels, max_buffer_bytes}; }
};

Scene load_gltf(const std::string& path, const LoadOptions& options = {});
Scene load_obj(const std::string& path, const LoadOptions& options = {});
// Dispatches on the extension (.gltf, .glb, .obj; case-insensitive); anything else is an error.
Scene load_scene(const std::string& path, const LoadOptions& options = {});

// The same loaders on bytes in memory (tests, fuzzing). `name` names the input in messages; its
// folder is the asset folder that external uris resolve in (a folder that does not exist resolves
// nothing). glTF: JSON text or a GLB container (told apart by the "glTF" magic).
Scene load_gltf_from_memory(const unsigned char* data, size_t size, const std::string& name,
                            const LoadOptions& options = {});
// OBJ text; `read_mtl` (if given) supplies the text of each mtllib file by the name the OBJ uses,
// returning false for a missing one; without it material libraries are read from name's folder.
using MtlSource = std::function<bool(const std::string& mtl_name, std::string* text)>;
Scene load_obj_from_memory(std::string_view obj_text, const std::string& name, const LoadOptions& options = {},
                           const MtlSource& read_mtl = {});

// glTF extensions relief understands (anything else in extensionsRequired is an error).
bool gltf_extension_supported(const std::string& name);

}  // namespace relief
