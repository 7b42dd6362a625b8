// libFuzzer target: relief::decode_image as the loaders call it (PNG/JPEG/HDR/TGA/BMP through
// stb_image, EXR through OpenEXR from memory), under small limits.
#include "fuzz_common.h"
#include "relief/error.h"
#include "relief/image/image.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  relief::fuzz::silence_warnings();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    relief::Image img = relief::decode_image(data, size, "fuzz", relief::fuzz::options().image_limits());
    // What the renderer assumes of a decoded image.
    if (img.pixels.size() != size_t(img.width) * img.height * img.channels) __builtin_trap();
  } catch (const relief::Error&) {
  }
  return 0;
}
