// Helpers shared by the glTF and OBJ loaders (private to src/relief/scene/).
#pragma once

#include <string>

#include "relief/texture/texture.h"

namespace relief::scene_detail {

// Converts the colour channels of an 8/16-bit image from sRGB to linear in place (channel 0 for
// grey and grey+alpha images, channels 0..2 otherwise; alpha is always linear). Float images
// (HDR/EXR, source_bits 32) are already linear and are left alone. Returns whether it converted.
bool convert_srgb_to_linear(Image& image);

// "a\nb\n" -> "a; b": tinygltf/tinyobjloader messages as one line.
std::string one_line(const std::string& text);

// Prints "warning: MESSAGE" on stderr.
void warn(const std::string& message);

}  // namespace relief::scene_detail
