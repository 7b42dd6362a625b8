#include "relief/tools/bake/baked_map_images.h"

#include <algorithm>

namespace relief::bake {

namespace {

Image vector_image(int size, const std::vector<Vec3f>& v, float y_sign) {
  Image img(size, size, 3);
  for (size_t i = 0; i < v.size(); ++i) {
    img.pixels[3 * i] = v[i].x * 0.5f + 0.5f;
    img.pixels[3 * i + 1] = y_sign * v[i].y * 0.5f + 0.5f;
    img.pixels[3 * i + 2] = v[i].z * 0.5f + 0.5f;
  }
  return img;
}

}  // namespace

Image tangent_normal_image(const BakeMaps& maps, bool directx) {
  return vector_image(maps.size, maps.tangent_normal, directx ? -1.f : 1.f);
}

Image object_normal_image(const BakeMaps& maps) { return vector_image(maps.size, maps.object_normal, 1.f); }

HeightEncoding height_encoding(const BakeMaps& maps) {
  // The range spans the hits and 0 (LOW's own surface), so the midlevel is a code of the map.
  const float lo = std::min(maps.height_min, 0.f), hi = std::max(maps.height_max, 0.f);
  HeightEncoding e;
  e.scale = hi > lo ? hi - lo : 1.f;  // a flat bake on LOW keeps scale 1
  e.midlevel = -lo / e.scale;
  return e;
}

Image height_image(const BakeMaps& maps, const HeightEncoding& e) {
  Image img(maps.size, maps.size, 1);
  for (size_t i = 0; i < maps.height.size(); ++i) img.pixels[i] = maps.height[i] / e.scale + e.midlevel;
  return img;
}

Image miss_image(const BakeMaps& maps) {
  Image img(maps.size, maps.size, 1);
  for (size_t i = 0; i < maps.miss.size(); ++i) img.pixels[i] = maps.miss[i] ? 1.f : 0.f;
  return img;
}

}  // namespace relief::bake
