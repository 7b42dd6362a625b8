#include "relief/image/bc5.h"

namespace relief::bc {

void bc4_decode_block(const uint8_t* block, float out[16]) {
  for (int i = 0; i < 16; ++i) out[i] = bc4_texel(block, i);
}

void bc5_decode_block(const uint8_t* block, float red[16], float green[16]) {
  bc4_decode_block(block, red);
  bc4_decode_block(block + kBc4BlockBytes, green);
}

void bc_decode_image(const uint8_t* blocks, int width, int height, int channels, float* out) {
  const int bx_count = (width + 3) / 4, block_bytes = channels == 1 ? kBc4BlockBytes : kBc5BlockBytes;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const uint8_t* b = blocks + (size_t(y / 4) * bx_count + x / 4) * block_bytes;
      const int i = (y % 4) * 4 + x % 4;
      float* px = out + (size_t(y) * width + x) * channels;
      for (int c = 0; c < channels; ++c) px[c] = bc4_texel(b + c * kBc4BlockBytes, i);
    }
}

}  // namespace relief::bc
