#include "relief/scene/gltf_textures.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <vector>

#include "relief/image/image.h"

namespace relief::scene_detail {

bool convert_srgb_to_linear(Image& image) {
  if (image.empty() || image.channels <= 0) return false;
  if (image.source_bits > 16) return false;  // float formats store linear values already
  const int colour_channels = image.channels >= 3 ? 3 : 1;
  // 8/16-bit files decode to exactly k / (2^bits - 1): a table of the transfer function for every
  // code value replaces millions of pow() calls for large textures.
  const int levels = image.source_bits <= 8 ? 256 : 65536;
  const float max_code = float(levels - 1);
  std::vector<float> table(levels);
  for (int k = 0; k < levels; ++k) table[k] = srgb_to_linear(float(k) / max_code);
  const size_t pixels = size_t(image.width) * image.height;
  for (size_t p = 0; p < pixels; ++p) {
    float* px = &image.pixels[p * image.channels];
    for (int c = 0; c < colour_channels; ++c) {
      float v = px[c];
      float code = std::round(std::clamp(v, 0.f, 1.f) * max_code);
      // Values that are not code values (should not happen for 8/16-bit files) use the exact formula.
      px[c] = std::fabs(code - v * max_code) < 1e-3f ? table[int(code)] : srgb_to_linear(v);
    }
  }
  return true;
}

std::string one_line(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (size_t i = 0; i < text.size(); ++i) {
    char c = text[i];
    if (c == '\r' || c == '\n') {
      // Collapse runs of line breaks into one separator.
      while (i + 1 < text.size() && (text[i + 1] == '\r' || text[i + 1] == '\n')) ++i;
      if (i + 1 < text.size() && !out.empty()) out += "; ";
    } else {
      out += c;
    }
  }
  while (!out.empty() && (out.back() == ' ' || out.back() == ';')) out.pop_back();
  return out;
}

void warn(const std::string& message) { std::cerr << "warning: " << message << "\n"; }

}  // namespace relief::scene_detail
