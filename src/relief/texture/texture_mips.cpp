#include "relief/texture/texture_mips.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "relief/texture/texel_fetch.h"

namespace relief {

namespace {

// Channels carried through the chain in float: what fetch returns, trimmed to the stored count
// (normal maps: always X, Y, Z).
int float_channels(const Texture& t) { return t.role == TextureRole::Normal ? 3 : std::min(t.levels[0].channels, 4); }

// Decoded level-0 texels as the chain's first float input (normal maps: unit vectors in [-1, 1]).
void level0_values(const Texture& t, int x, int y, int c, float* out) {
  const Vec4f v = t.texel(x, y, 0);
  if (t.role == TextureRole::Normal) {
    Vec3f n{2 * v.x - 1, 2 * v.y - 1, 2 * v.z - 1};
    const float len = length(n);
    n = len > 0 ? n / len : Vec3f(0, 0, 1);
    out[0] = n.x, out[1] = n.y, out[2] = n.z;
    return;
  }
  // fetch's layout: 1 channel -> (v, v, v, 1), 2 -> (g, g, g, a) or (0, g, b, 1) for green_blue,
  // 3/4 -> (r, g, b[, a]).
  const TexelLevel& L = t.levels[0];
  if (L.channels == 1) out[0] = v.x;
  else if (L.channels == 2 && t.green_blue) out[0] = v.y, out[1] = v.z;
  else if (L.channels == 2) out[0] = v.x, out[1] = v.w;
  else
    for (int k = 0; k < c; ++k) out[k] = k == 0 ? v.x : k == 1 ? v.y : k == 2 ? v.z : v.w;
}

float encode_value(const Texture& t, float v, int channel, int channels) {
  if (t.role == TextureRole::Normal) return std::clamp(0.5f * v + 0.5f, 0.f, 1.f);
  const int colour = channels >= 3 ? 3 : 1;
  if (t.srgb_source && channel < colour) return linear_to_srgb(v);
  return v;
}

void store_level(const Texture& t, TexelLevel& L, const std::vector<float>& values) {
  const size_t n = values.size();
  L.data.resize(pixel_bytes(L.format, L.width, L.height, L.channels));
  for (size_t i = 0; i < n; ++i) {
    const float e = encode_value(t, values[i], int(i % size_t(L.channels)), L.channels);
    if (L.format == PixelFormat::U8) {
      L.data[i] = uint8_t(std::lround(std::clamp(e, 0.f, 1.f) * 255.f));
    } else if (L.format == PixelFormat::U16) {
      const uint16_t q = uint16_t(std::lround(std::clamp(e, 0.f, 1.f) * 65535.f));
      std::memcpy(L.data.data() + 2 * i, &q, 2);
    } else {
      std::memcpy(L.data.data() + 4 * i, &e, 4);
    }
  }
}

}  // namespace

void build_mip_chain(Texture& t) {
  if (t.levels.empty()) return;
  t.levels.resize(1);
  const TexelLevel& base = t.levels[0];
  if (base.width <= 1 && base.height <= 1) return;
  const int c = float_channels(t);
  // Storage of levels >= 1: integer bases keep their width, BC bases become 8-bit, float stays float.
  const PixelFormat format = base.format == PixelFormat::U16 ? PixelFormat::U16
                             : base.format == PixelFormat::F32 ? PixelFormat::F32
                                                               : PixelFormat::U8;
  int w = base.width, h = base.height;
  std::vector<float> prev, next;
  for (int level = 1; w > 1 || h > 1; ++level) {
    const int nw = std::max(1, w / 2), nh = std::max(1, h / 2);
    next.assign(size_t(nw) * nh * c, 0.f);
    float tmp[4];
    for (int y = 0; y < nh; ++y) {
      const int y0 = int(int64_t(y) * h / nh), y1 = int(int64_t(y + 1) * h / nh);
      for (int x = 0; x < nw; ++x) {
        const int x0 = int(int64_t(x) * w / nw), x1 = int(int64_t(x + 1) * w / nw);
        float sum[4] = {0, 0, 0, 0};
        for (int sy = y0; sy < y1; ++sy)
          for (int sx = x0; sx < x1; ++sx) {
            const float* v;
            if (level == 1) {
              level0_values(t, sx, sy, c, tmp);
              v = tmp;
            } else {
              v = &prev[(size_t(sy) * w + sx) * c];
            }
            for (int k = 0; k < c; ++k) sum[k] += v[k];
          }
        const float inv = 1.f / float((x1 - x0) * (y1 - y0));
        for (int k = 0; k < c; ++k) next[(size_t(y) * nw + x) * c + k] = sum[k] * inv;
      }
    }
    TexelLevel L;
    L.width = nw;
    L.height = nh;
    L.format = format;
    L.channels = c;
    store_level(t, L, next);
    t.levels.push_back(std::move(L));
    prev.swap(next);
    w = nw;
    h = nh;
  }
}

}  // namespace relief
