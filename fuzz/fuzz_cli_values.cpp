// libFuzzer target: the CLI value parsers (vectors, on/off, --env colours, --aov lists, tone maps)
// and every numeric flag of options/numeric_flags.h. The first byte picks the parser or the flag;
// the rest is the value text. --env values naming an image file are skipped (they read files; image
// decoding has its own target). A number that parses must be in its flag's range (and pass the
// check of parsed values), or the target traps.
#include <cmath>
#include <string>

#include "fuzz_common.h"
#include "relief/options/option_values.h"
#include "relief/error.h"
#include "relief/film/film.h"
#include "relief/options/numeric_flags.h"

namespace {

constexpr size_t kParsers = 5;  // the cases of the switch below; numeric flags come after them

void fuzz_numeric_flag(const relief::NumericFlag& f, const std::string& text) {
  if (f.kind != relief::NumberKind::Real) {
    int64_t v = 0;
    try {
      v = relief::parse_integer_flag(f.name, text);
    } catch (const relief::Error&) {
      return;
    }
    if (v < f.min || v > f.max || relief::check_integer_flag(f.name, v) != v) __builtin_trap();
    return;
  }
  for (bool single : {true, false}) {  // kept as a float (most) or a double (--checkpoint-every)
    double v = 0;
    try {
      v = relief::parse_real_flag(f.name, text, single);
    } catch (const relief::Error&) {
      continue;
    }
    const bool in_range = std::isfinite(v) && (f.low_open ? v > f.low : v >= f.low) &&
                          (f.high_open ? v < f.high : v <= f.high) && (!single || std::isfinite(float(v)));
    if (!in_range || (single && double(float(v)) != v) || relief::check_real_flag(f.name, v, single) != v)
      __builtin_trap();
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  relief::fuzz::silence_warnings();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  const auto flags = relief::numeric_flags();
  const size_t pick = data[0] % (kParsers + flags.size());
  if (pick >= kParsers) {
    fuzz_numeric_flag(flags[pick - kParsers], text);
    return 0;
  }
  try {
    switch (pick) {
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
