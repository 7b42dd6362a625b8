// DDS files holding BC4 or BC5 textures (relief's own reader of the header, from Microsoft's
// "DDS_HEADER structure", "DDS_PIXELFORMAT structure" and "DDS_HEADER_DXT10 structure" pages).
//
// Layout: "DDS " magic; DDS_HEADER (124 bytes: dwSize = 124, dwFlags, dwHeight, dwWidth,
// dwPitchOrLinearSize, dwDepth, dwMipMapCount, 11 reserved, DDS_PIXELFORMAT (32 bytes: dwSize = 32,
// dwFlags, dwFourCC, bit count and 4 masks), dwCaps, dwCaps2, dwCaps3, dwCaps4, reserved); if the
// FourCC is "DX10", DDS_HEADER_DXT10 (20 bytes: dxgiFormat, resourceDimension, miscFlag, arraySize,
// miscFlags2); then the top mip level's blocks. Accepted: DXGI_FORMAT_BC5_UNORM (83) and
// BC5_TYPELESS (82), legacy FourCC "ATI2" / "BC5U"; BC4_UNORM (80), BC4_TYPELESS (79), "ATI1" /
// "BC4U". Only the top level is read (relief builds its own mip chain). Cube maps, volumes, texture
// arrays, signed (SNORM) and every other format are refused with a one-line error.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "relief/image/image.h"

namespace relief {

constexpr uint32_t kDxgiFormatBc4Typeless = 79, kDxgiFormatBc4Unorm = 80, kDxgiFormatBc4Snorm = 81;
constexpr uint32_t kDxgiFormatBc5Typeless = 82, kDxgiFormatBc5Unorm = 83, kDxgiFormatBc5Snorm = 84;

bool has_dds_magic(const unsigned char* data, size_t size);

// Parses and checks the header (dimensions against `limits` before any allocation) and returns the
// top level's blocks as a RawImage of format BC4 (1 channel) or BC5 (2 channels).
RawImage decode_dds(const unsigned char* data, size_t size, const std::string& name, const ImageLimits& limits);

// Writes a DDS file image: DX10 header with DXGI_FORMAT_BC5_UNORM (or BC4_UNORM for 1 channel),
// one mip level, then `blocks` (for relief texture and the tests).
std::string encode_dds(int width, int height, int channels, const uint8_t* blocks, size_t block_bytes);

}  // namespace relief
