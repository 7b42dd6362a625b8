// libFuzzer target: relief::decode_image_raw as the loaders call it (PNG/JPEG/HDR/TGA/BMP through
// stb_image, EXR through OpenEXR from memory, DDS BC4/BC5 through relief's own reader, WebP through
// libwebp), under small limits; then the float form and a normal-map texture built from it, with
// texel fetches. The same
// bytes also go to decode_render_part (film/render_parts.h: every EXR channel and the part's
// header attributes, the input of `relief merge`).
#include "fuzz_common.h"
#include "relief/error.h"
#include "relief/image/image.h"
#include "relief/film/render_parts.h"
#include "relief/texture/texture.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  relief::fuzz::silence_warnings();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const relief::RenderPart part = relief::decode_render_part(data, size, "fuzz", relief::fuzz::options().image_limits());
    // What merge_render_parts assumes of a part.
    const relief::Accumulation& acc = part.acc;
    if (acc.radiance.size() != size_t(acc.width) * acc.height * 3 || acc.aovs.size() != acc.aov_kinds.size() ||
        acc.sample_count() == 0 || acc.samples_done > part.planned_spp)
      __builtin_trap();
    for (size_t a = 0; a < acc.aovs.size(); ++a)
      if (acc.aovs[a].size() != size_t(acc.width) * acc.height * relief::aov_channels(acc.aov_kinds[a])) __builtin_trap();
  } catch (const relief::Error&) {
  }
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
