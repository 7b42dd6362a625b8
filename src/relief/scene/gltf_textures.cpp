#include "relief/scene/gltf_textures.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <vector>

#include "relief/image/image.h"

namespace relief::scene_detail {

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
