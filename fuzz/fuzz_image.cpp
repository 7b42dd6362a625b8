// libFuzzer target: relief::decode_image_raw as the loaders call it (PNG/JPEG/HDR/TGA/BMP through
// stb_image, EXR through OpenEXR from memory, DDS BC4/BC5 through relief's own reader), under small
// limits; then the float form and a normal-map texture built from it, with texel fetches.
#include "fuzz_common.h"
#include "relief/error.h"
#include "relief/image/image.h"
#include "relief/texture/texture.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  relief::fuzz::silence_warnings();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    relief::RawImage raw = relief::decode_image_raw(data, size, "fuzz", relief::fuzz::options().image_limits());
    // What the renderer assumes of a decoded image.
    if (raw.data.size() != relief::pixel_bytes(raw.format, raw.width, raw.height, raw.channels)) __builtin_trap();
    relief::Image img = relief::to_float_image(raw);
    if (img.pixels.size() != size_t(img.width) * img.height * img.channels) __builtin_trap();
    relief::Texture t = relief::make_texture(std::move(raw), relief::TextureRole::Normal, "fuzz");
    for (size_t l = 0; l < t.levels.size(); ++l) {
      const relief::TexelLevel& L = t.levels[l];
      (void)t.texel(L.width - 1, L.height - 1, int(l));
      (void)t.texel(0, 0, int(l));
    }
  } catch (const relief::Error&) {
  }
  return 0;
}
