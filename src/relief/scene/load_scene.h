// Scene loaders: glTF 2.0 (.gltf/.glb, tinygltf) and OBJ+MTL (tinyobjloader). Each validates
// everything the renderer will assume (indices in range, finite positions, buffer sizes, textures
// decodable) and throws relief::Error("FILE: problem") otherwise.
#pragma once

#include <string>

#include "relief/scene/scene.h"

namespace relief {

Scene load_gltf(const std::string& path);
Scene load_obj(const std::string& path);
// Dispatches on the extension (.gltf, .glb, .obj; case-insensitive); anything else is an error.
Scene load_scene(const std::string& path);

// glTF extensions relief understands (anything else in extensionsRequired is an error).
bool gltf_extension_supported(const std::string& name);

}  // namespace relief
