// Helpers shared by the glTF and OBJ loaders (private to src/relief/scene/).
#pragma once

#include <string>

#include "relief/texture/texture.h"

namespace relief::scene_detail {

// "a\nb\n" -> "a; b": tinygltf/tinyobjloader messages as one line.
std::string one_line(const std::string& text);

// Prints "warning: MESSAGE" on stderr.
void warn(const std::string& message);

}  // namespace relief::scene_detail
