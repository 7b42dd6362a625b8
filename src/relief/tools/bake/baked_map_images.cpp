#include "relief/tools/bake/baked_map_images.h"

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
  HeightEncoding e;
  const float range = maps.height_max - maps.height_min;
  // A flat bake (every hit at one distance) keeps scale 1 around that distance.
  e.scale = range > 0 ? range : 1.f;
  e.midlevel = -maps.height_min / e.scale;
  if (!(range > 0)) e.midlevel = 0.5f - maps.height_min;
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
