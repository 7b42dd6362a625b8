// Reading every float layer of an EXR file back, the inverse of write_exr (image.h): the layers a
// render wrote (radiance as R, G, B and each AOV as NAME, NAME.U/V or NAME.R/G/B). read_image reads
// only the colour channels; this is for tools and the Python module (relief.read_exr).
#pragma once

#include <string>
#include <vector>

#include "relief/image/image.h"

namespace relief {

struct NamedImage {
  std::string name;  // "" for the unprefixed R, G, B, A (or Y) channels
  Image image;
};

// Channels are grouped by the prefix before their last '.'; an unprefixed channel other than
// R, G, B, A, Y is a one-channel layer of its own name (write_exr's one-channel AOVs). Within a
// layer the channels are ordered R, G, B, A, U, V, Y, then by name; every value is read as a 32-bit
// float. Layers come in name order. Throws relief::Error("FILE: problem") (also over `limits`).
std::vector<NamedImage> read_exr_layers(const std::string& path, const ImageLimits& limits = {});

}  // namespace relief
