// WebP images (EXT_texture_webp textures, and WebP files named by an MTL or --env) through libwebp.
//
// A WebP file is a RIFF container: "RIFF", a 32-bit little-endian size, "WEBP", then VP8 (lossy),
// VP8L (lossless) or VP8X (extended: alpha, animation, metadata) chunks (Google, "WebP Container
// Specification"). Still images decode to 8-bit RGB, or RGBA when the file has alpha; animated
// files are refused.
#pragma once

#include <cstddef>
#include <string>

#include "relief/image/image.h"

namespace relief {

// "RIFF" at byte 0 and "WEBP" at byte 8.
bool has_webp_magic(const unsigned char* data, size_t size);

// Reads the header (WebPGetFeatures), checks the size against `limits` (check_image_dimensions)
// before any pixel is allocated, then decodes into the RawImage (U8, 3 or 4 channels). Throws
// relief::Error "NAME: problem" on a file libwebp refuses, an animated one or one over the limits.
RawImage decode_webp(const unsigned char* data, size_t size, const std::string& name, const ImageLimits& limits);

}  // namespace relief
