// BC4 / BC5 block decoding (relief's own, from the format descriptions): Khronos Data Format
// Specification 1.3, §21.2 "BC4" and §21.3 "BC5" (the DXGI BC4_UNORM / BC5_UNORM layouts), and
// Microsoft's "Texture Block Compression in Direct3D 11" (same layout, same palette rules).
//
// A BC4 block is 8 bytes for a 4x4 tile of one channel: two 8-bit endpoints red0, red1, then
// sixteen 3-bit palette indices, texel (x, y) at bits 3·(4y + x) of the 48-bit little-endian
// integer in bytes 2..7. The palette is
//   red0 >  red1 (8 values): p0 = red0, p1 = red1, p(i) = ((8 - i)·red0 + (i - 1)·red1) / 7, i = 2..7
//   red0 <= red1 (6 values): p0 = red0, p1 = red1, p(i) = ((6 - i)·red0 + (i - 1)·red1) / 5, i = 2..5,
//                            p6 = 0, p7 = 255
// and values are p / 255 (UNORM). A BC5 block is 16 bytes: the red BC4 block, then the green one.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace relief::bc {

constexpr int kBc4BlockBytes = 8;
constexpr int kBc5BlockBytes = 16;

// The value in [0, 1] of texel i = 4·y + x (0..15) of one BC4 block.
inline float bc4_texel(const uint8_t* block, int i) {
  const int r0 = block[0], r1 = block[1];
  uint64_t all;
  std::memcpy(&all, block, 8);  // little-endian hosts (x86-64, AArch64): bytes 2..7 are bits 16..63
  const int k = int((all >> (16 + 3 * i)) & 7);
  float v;
  if (k == 0) v = float(r0);
  else if (k == 1) v = float(r1);
  else if (r0 > r1) v = (float(8 - k) * r0 + float(k - 1) * r1) * (1.f / 7.f);
  else if (k < 6) v = (float(6 - k) * r0 + float(k - 1) * r1) * (1.f / 5.f);
  else v = k == 6 ? 0.f : 255.f;
  return v * (1.f / 255.f);
}

// All sixteen values of a block, row-major.
void bc4_decode_block(const uint8_t* block, float out[16]);
// Red and green of a BC5 block, row-major.
void bc5_decode_block(const uint8_t* block, float red[16], float green[16]);

// Decodes a whole BC4 (channels 1) or BC5 (channels 2) image of width x height into interleaved
// floats (width·height·channels values).
void bc_decode_image(const uint8_t* blocks, int width, int height, int channels, float* out);

}  // namespace relief::bc
