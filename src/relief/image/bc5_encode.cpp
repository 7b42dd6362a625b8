#include "relief/image/bc5_encode.h"

#include <algorithm>
#include <cstdlib>
#include <cstring>

#define STB_DXT_IMPLEMENTATION
#define STB_DXT_STATIC
#include <stb_dxt.h>

namespace relief::bc {

std::vector<uint8_t> encode_bc_image(const uint8_t* texels, int width, int height, int channels) {
  const int bx = (width + 3) / 4, by = (height + 3) / 4, block_bytes = channels == 1 ? 8 : 16;
  std::vector<uint8_t> out(size_t(bx) * by * block_bytes);
  for (int j = 0; j < by; ++j)
    for (int i = 0; i < bx; ++i) {
      unsigned char src[32];
      for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 4; ++x) {
          const int sx = std::min(i * 4 + x, width - 1), sy = std::min(j * 4 + y, height - 1);
          for (int c = 0; c < channels; ++c) src[(y * 4 + x) * channels + c] = texels[(size_t(sy) * width + sx) * channels + c];
        }
      unsigned char* dest = out.data() + (size_t(j) * bx + i) * block_bytes;
      if (channels == 1) stb_compress_bc4_block(dest, src);
      else stb_compress_bc5_block(dest, src);
    }
  return out;
}

}  // namespace relief::bc
