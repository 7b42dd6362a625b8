#include "relief/scene/load_scene.h"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "relief/error.h"
#include "relief/scene/scene_instances.h"

namespace relief {

Scene load_scene(const std::string& path, const LoadOptions& options) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  if (ext == ".gltf" || ext == ".glb") return load_gltf(path, options);
  if (ext == ".obj") {
    if (!options.variant.empty())
      throw file_error(path, "variant '" + options.variant + "' asked for, but an OBJ file has no KHR_materials_variants");
    return load_obj(path, options);
  }
  throw file_error(path, "unknown scene format '" + ext + "' (expected .gltf, .glb or .obj)");
}

Bounds3f Scene::bounds() const { return scene_bounds(*this); }

// Light sources inside the scene: punctual lights, or a mesh whose material emits. The environment
// is not counted (it lights the scene from outside and is chosen separately).
bool Scene::has_emitters() const {
  if (!lights.empty()) return true;
  for (const Mesh& m : meshes)
    if (m.material >= 0 && size_t(m.material) < materials.size() && materials[m.material].emits()) return true;
  return false;
}

}  // namespace relief
