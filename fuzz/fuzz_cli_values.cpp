// libFuzzer target: the CLI value parsers (vectors, on/off, --env colours, --aov lists, tone maps).
// The first byte picks the parser; the rest is the value text. --env values naming an image file
// are skipped (they read files; image decoding has its own target).
#include <string>

#include "fuzz_common.h"
#include "relief/options/option_values.h"
#include "relief/error.h"
#include "relief/film/film.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  relief::fuzz::silence_warnings();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  try {
    switch (data[0] % 5) {
      case 0: {
        relief::Vec3f v = relief::parse_vec3("--fuzz", text);
        if (!relief::is_finite(v)) __builtin_trap();
        break;
      }
      case 1: relief::parse_on_off("--fuzz", text); break;
      case 2: {
        std::string lower = text;
        for (char& c : lower) c = char(std::tolower(static_cast<unsigned char>(c)));
        for (const char* ext : {".hdr", ".exr", ".png", ".jpg"})
          if (lower.size() >= 4 && lower.compare(lower.size() - 4, 4, ext) == 0) return -1;
        relief::Environment env = relief::parse_environment(text);
        if (env.kind == relief::Environment::Kind::Constant &&
            (!relief::is_finite(env.color) || env.color.x < 0 || env.color.y < 0 || env.color.z < 0))
          __builtin_trap();
        break;
      }
      case 3: relief::parse_aov_list(text); break;
      case 4: relief::parse_tone_map(text); break;
    }
  } catch (const relief::Error&) {
  }
  return 0;
}
