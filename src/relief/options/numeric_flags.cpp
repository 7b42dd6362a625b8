#include "relief/options/numeric_flags.h"

#include <algorithm>
#include <charconv>
#include <system_error>

#include "relief/error.h"

namespace relief {

namespace {

using K = NumberKind;
constexpr int64_t kInt32Max = std::numeric_limits<int32_t>::max();
constexpr int64_t kInt64Max = std::numeric_limits<int64_t>::max();

// The ranges, and why:
// - sizes, samples, depths, threads and the input caps are the C++ fields' ranges cut to what
//   means something (a cap of 0 would refuse every input; 16384 is the largest image relief makes);
// - --seed: the renderer takes 64 bits (RenderOptions::seed, an int64, is cast to uint64), and a
//   negative seed is only another spelling of one of 2^63 and up, so seeds are 0 to 2^63-1, the
//   same for render and furnace (whose field is a uint64);
// - bump and displacement scales may be negative (the height inverted) or 0 (off), but finite;
// - --fov 0 is "the scene's camera's", anything else must make a camera: (0, 180);
// - --noise-threshold is an error relative to sqrt(brightness): 1 already stops nearly everything.
constexpr NumericFlag kFlags[] = {
    {.name = "--bump-scale", .commands = "render view", .kind = K::Real, .valid = "finite"},
    {.name = "--displacement-scale", .commands = "render view", .kind = K::Real, .valid = "finite"},
    {.name = "--displacement-rate", .commands = "render view", .kind = K::Real, .low = 0, .low_open = true,
     .valid = "finite, > 0"},
    {.name = "--displacement-budget", .commands = "render view", .kind = K::ByteCount, .min = 1, .max = kInt64Max,
     .valid = "byte count > 0 (K/M/G)"},
    {.name = "--width", .commands = "render view", .min = 1, .max = 16384, .valid = "1 to 16384"},
    {.name = "--height", .commands = "render view", .min = 1, .max = 16384, .valid = "1 to 16384"},
    {.name = "--spp", .commands = "render view furnace", .min = 1, .max = kInt32Max, .valid = "1 or more"},
    // Adaptive sampling (film/adaptive_sampling.h): 0 is off; Cycles takes thresholds up to 1 too.
    {.name = "--noise-threshold", .commands = "render", .kind = K::Real, .low = 0, .high = 1,
     .valid = "0 (off), or > 0 and <= 1"},
    {.name = "--min-spp", .commands = "render", .min = 0, .max = kInt32Max, .valid = "0 (automatic) or more"},
    {.name = "--max-depth", .commands = "render view", .min = 0, .max = kInt32Max, .valid = "0 or more"},
    {.name = "--seed", .commands = "render view furnace", .min = 0, .max = kInt64Max, .valid = "0 to 2^63-1"},
    {.name = "--threads", .commands = "render view furnace bake", .min = 0, .max = kInt32Max, .valid = "0 or more"},
    {.name = "--fov", .commands = "render view", .kind = K::Real, .low = 0, .high = 180, .high_open = true,
     .valid = "0 (the camera's), or > 0 and < 180"},
    {.name = "--exposure", .commands = "render view merge", .kind = K::Real, .valid = "finite"},
    {.name = "--max-image-dimension", .commands = "render view info tangents bake", .min = 1, .max = kInt32Max,
     .valid = "1 or more"},
    {.name = "--max-image-pixels", .commands = "render view info tangents bake", .min = 1, .max = kInt64Max,
     .valid = "1 or more"},
    {.name = "--max-buffer-bytes", .commands = "render view info tangents bake", .kind = K::ByteCount, .min = 1,
     .max = kInt64Max, .valid = "byte count > 0 (K/M/G)"},
    {.name = "--max-accessor-count", .commands = "render view info tangents bake", .min = 1, .max = kInt64Max,
     .valid = "1 or more"},
    {.name = "--max-triangles", .commands = "render view info tangents bake", .min = 1, .max = kInt64Max,
     .valid = "1 or more"},
    {.name = "--checkpoint-every", .commands = "render", .kind = K::Real, .low = 0, .valid = "finite, >= 0"},
    // relief view: a TCP port, 0 = any free one.
    {.name = "--port", .commands = "view", .min = 0, .max = 65535, .valid = "0 to 65535"},
    {.name = "--strength", .commands = "texture", .kind = K::Real, .low = 0, .low_open = true,
     .valid = "finite, > 0"},
    // relief bake: the map size has the image cap of --width; a ray reach is a distance; --bits is
    // 8 or 16 (the table bounds it, bake_tool refuses the values between).
    {.name = "--size", .commands = "bake", .min = 1, .max = 16384, .valid = "1 to 16384"},
    {.name = "--uv-set", .commands = "bake", .min = 0, .max = 1, .valid = "0 or 1"},
    {.name = "--max-front", .commands = "bake", .kind = K::Real, .low = 0, .valid = "finite, >= 0"},
    {.name = "--max-back", .commands = "bake", .kind = K::Real, .low = 0, .valid = "finite, >= 0"},
    {.name = "--samples", .commands = "bake", .min = 1, .max = 1024, .valid = "1 to 1024"},
    {.name = "--padding", .commands = "bake", .min = 0, .max = 4096, .valid = "0 to 4096"},
    {.name = "--bits", .commands = "bake", .min = 8, .max = 16, .valid = "8 or 16"},
};

// from_chars takes no '+'; a user may write one (CLI11, which parsed these before, took it).
std::string_view without_plus(std::string_view t) {
  if (t.size() > 1 && t[0] == '+' && t[1] != '+' && t[1] != '-') t.remove_prefix(1);
  return t;
}

bool parse_int64(std::string_view t, int64_t& out) {
  t = without_plus(t);
  const char* end = t.data() + t.size();
  auto [p, ec] = std::from_chars(t.data(), end, out);
  return ec == std::errc() && p == end;
}

bool parse_byte_count(std::string_view t, int64_t& out) {
  uint64_t unit = 1;
  if (!t.empty()) {
    const char last = char(std::toupper(static_cast<unsigned char>(t.back())));
    if (last == 'K' || last == 'M' || last == 'G') {
      unit = last == 'K' ? uint64_t(1) << 10 : last == 'M' ? uint64_t(1) << 20 : uint64_t(1) << 30;
      t.remove_suffix(1);
    }
  }
  if (t.empty() || !std::all_of(t.begin(), t.end(), [](char c) { return c >= '0' && c <= '9'; })) return false;
  uint64_t v = 0;
  const char* end = t.data() + t.size();
  auto [p, ec] = std::from_chars(t.data(), end, v);
  if (ec != std::errc() || p != end || v > uint64_t(kInt64Max) / unit) return false;
  out = int64_t(v * unit);
  return true;
}

// "nan", "inf" and out-of-range texts (1e999) parse as not finite, and are refused by the range.
double parse_double(std::string_view t) {
  t = without_plus(t);
  double v = 0;
  const char* end = t.data() + t.size();
  auto [p, ec] = std::from_chars(t.data(), end, v, std::chars_format::general);
  if (ec == std::errc() && p == end) return v;
  return NAN;
}

bool real_in_range(const NumericFlag& f, double v) {
  return std::isfinite(v) && (f.low_open ? v > f.low : v >= f.low) && (f.high_open ? v < f.high : v <= f.high);
}

const NumericFlag& integer_row(std::string_view name) {
  const NumericFlag& f = numeric_flag(name);
  if (f.kind == K::Real) throw std::logic_error(std::string(name) + " is a real flag, not an integer one");
  return f;
}

const NumericFlag& real_row(std::string_view name) {
  const NumericFlag& f = numeric_flag(name);
  if (f.kind != K::Real) throw std::logic_error(std::string(name) + " is an integer flag, not a real one");
  return f;
}

}  // namespace

std::string NumericFlag::expected() const {
  switch (kind) {
    case K::Integer: return "an integer from " + numeric_text(min) + " to " + numeric_text(max);
    case K::ByteCount:
      return "a byte count from " + numeric_text(min) + " to " + numeric_text(max) + " (K, M, G suffixes)";
    case K::Real: break;
  }
  std::string s = "a finite number";
  if (std::isfinite(low)) s += (low_open ? " > " : " >= ") + numeric_text(low);
  if (std::isfinite(high)) s += std::string(std::isfinite(low) ? " and" : "") + (high_open ? " < " : " <= ") + numeric_text(high);
  return s;
}

bool NumericFlag::used_by(std::string_view command) const {
  for (size_t start = 0; start < commands.size();) {
    const size_t space = std::min(commands.find(' ', start), commands.size());
    if (commands.substr(start, space - start) == command) return true;
    start = space + 1;
  }
  return false;
}

std::span<const NumericFlag> numeric_flags() { return kFlags; }

const NumericFlag& numeric_flag(std::string_view name) {
  for (const NumericFlag& f : kFlags)
    if (f.name == name) return f;
  throw std::logic_error("no numeric flag " + std::string(name) + " in options/numeric_flags.cpp");
}

void reject_numeric_flag(const NumericFlag& flag, std::string_view shown) {
  throw Error(std::string(flag.name) + ": expected " + flag.expected() + ", got '" + std::string(shown) + "'");
}

int64_t parse_integer_flag(std::string_view name, std::string_view text) {
  const NumericFlag& f = integer_row(name);
  int64_t v = 0;
  const bool parsed = f.kind == K::ByteCount ? parse_byte_count(text, v) : parse_int64(text, v);
  if (!parsed || v < f.min || v > f.max) reject_numeric_flag(f, text);
  return v;
}

double parse_real_flag(std::string_view name, std::string_view text, bool single) {
  const NumericFlag& f = real_row(name);
  const double v = single ? double(float(parse_double(text))) : parse_double(text);
  if (!real_in_range(f, v)) reject_numeric_flag(f, text);
  return v;
}

int64_t check_integer_flag(std::string_view name, int64_t value, std::string_view shown) {
  const NumericFlag& f = integer_row(name);
  if (value < f.min || value > f.max) reject_numeric_flag(f, shown.empty() ? numeric_text(value) : std::string(shown));
  return value;
}

double check_real_flag(std::string_view name, double value, bool single, std::string_view shown) {
  const NumericFlag& f = real_row(name);
  const double v = single ? double(float(value)) : value;
  if (!real_in_range(f, v)) reject_numeric_flag(f, shown.empty() ? numeric_text(value) : std::string(shown));
  return v;
}

std::string numeric_text(int64_t value) { return std::to_string(value); }

std::string numeric_text(double value) {
  char buf[64];
  auto [p, ec] = std::to_chars(buf, buf + sizeof(buf), value);
  return ec == std::errc() ? std::string(buf, p) : std::to_string(value);
}

void numeric_flag_detail::require_fits(std::string_view name, int64_t lowest, uint64_t highest) {
  const NumericFlag& f = integer_row(name);
  if (f.min < lowest || (f.max > 0 && uint64_t(f.max) > highest))
    throw std::logic_error(std::string(name) + ": the table's range does not fit the option's C++ type");
}

}  // namespace relief
