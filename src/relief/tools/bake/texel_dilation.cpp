#include "relief/tools/bake/texel_dilation.h"

#include <tbb/parallel_for.h>

namespace relief::bake {

namespace {

struct Fill {
  uint32_t texel;
  Vec3f tangent_normal, object_normal;
  float height;
};

}  // namespace

void dilate_texels(int size, int steps, std::vector<uint8_t>* filled, std::vector<Vec3f>* tn, std::vector<Vec3f>* on,
                   std::vector<float>* height) {
  std::vector<std::vector<Fill>> rows(static_cast<size_t>(size));
  for (int step = 0; step < steps; ++step) {
    tbb::parallel_for(0, size, [&](int y) {
      std::vector<Fill>& row = rows[size_t(y)];
      row.clear();
      for (int x = 0; x < size; ++x) {
        const size_t i = size_t(y) * size_t(size) + size_t(x);
        if ((*filled)[i]) continue;
        Fill f{uint32_t(i), Vec3f(0.f), Vec3f(0.f), 0.f};
        int n = 0;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int nx = x + dx, ny = y + dy;
            if ((dx == 0 && dy == 0) || nx < 0 || ny < 0 || nx >= size || ny >= size) continue;
            const size_t j = size_t(ny) * size_t(size) + size_t(nx);
            if (!(*filled)[j]) continue;
            ++n;
            f.tangent_normal += (*tn)[j];
            if (on) f.object_normal += (*on)[j];
            f.height += (*height)[j];
          }
        if (n == 0) continue;
        const Vec3f t = normalize(f.tangent_normal);
        f.tangent_normal = is_black(t) ? Vec3f(0, 0, 1) : t;
        if (on) f.object_normal = normalize(f.object_normal);
        f.height /= float(n);
        row.push_back(f);
      }
    });
    size_t added = 0;
    for (const std::vector<Fill>& row : rows)
      for (const Fill& f : row) {
        (*filled)[f.texel] = 1;
        (*tn)[f.texel] = f.tangent_normal;
        if (on) (*on)[f.texel] = f.object_normal;
        (*height)[f.texel] = f.height;
        ++added;
      }
    if (added == 0) break;  // nothing left to reach
  }
}

}  // namespace relief::bake
