// BC4 / BC5 encoding through stb_dxt (Debian libstb-dev's stb_dxt.h, stb_compress_bc4_block /
// stb_compress_bc5_block): relief's decoder (bc5.h) is its own; only the encoder is borrowed.
#pragma once

#include <cstdint>
#include <vector>

namespace relief::bc {

// Encodes a width x height image of `channels` (1: BC4, 2: BC5) interleaved 8-bit values into
// blocks, row-major; edge blocks repeat the last row/column.
std::vector<uint8_t> encode_bc_image(const uint8_t* texels, int width, int height, int channels);

}  // namespace relief::bc
