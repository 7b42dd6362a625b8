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

// The chain's float input for one decoded level-0 texel (normal maps: unit vectors in [-1, 1]).
[[gnu::always_inline]] inline void level0_values(const Texture& t, int stored_channels, Vec4f v, int c, float* out) {
  if (t.role == TextureRole::Normal) {
    Vec3f n{2 * v.x - 1, 2 * v.y - 1, 2 * v.z - 1};
    const float len = length(n);
    n = len > 0 ? n / len : Vec3f(0, 0, 1);
    out[0] = n.x, out[1] = n.y, out[2] = n.z;
    return;
  }
  // fetch's layout: 1 channel -> (v, v, v, 1), 2 -> (g, g, g, a) or (0, g, b, 1) for green_blue,
  // 3/4 -> (r, g, b[, a]).
  if (stored_channels == 1) out[0] = v.x;
  else if (stored_channels == 2 && t.green_blue) out[0] = v.y, out[1] = v.z;
  else if (stored_channels == 2) out[0] = v.x, out[1] = v.w;
  else
    for (int k = 0; k < c; ++k) out[k] = k == 0 ? v.x : k == 1 ? v.y : k == 2 ? v.z : v.w;
}

// Row y of level 0 as the chain's float input, c values per texel: one format dispatch per row.
void level0_row(const Texture& t, int y, int c, float* out) {
  const TexelLevel& L = t.levels[0];
  const texture_detail::DecodeInfo d = texture_detail::decode_info(t);
  texture_detail::dispatch(L, [&]<PixelFormat F, int C>() {
    for (int x = 0; x < L.width; ++x)
      level0_values(t, L.channels, texture_detail::fetch<F, C>(L, x, y, d), c, out + size_t(x) * size_t(c));
  });
}

// 8-bit sRGB encoding without a pow per value: code k is the nearest in encoded space, i.e. the
// number of thresholds srgb_to_linear((k + 0.5) / 255), k = 0..254, at or below the linear value.
// A 4096-bucket table gives the code at each bucket's lower edge; at most a step or two follow
// (the steepest part of the curve, 12.92 near black, puts 0.8 codes in a bucket).
struct SrgbEncode8 {
  static constexpr int kBuckets = 4096;
  float threshold[256];
  uint8_t start[kBuckets + 1];
  SrgbEncode8() {
    for (int k = 0; k < 255; ++k) threshold[k] = srgb_to_linear((float(k) + 0.5f) / 255.f);
    threshold[255] = 2.f;  // above every clamped value: the walk stops at 255
    int code = 0;
    for (int b = 0; b <= kBuckets; ++b) {
      const float lower = float(b) / float(kBuckets);
      while (threshold[code] <= lower) ++code;
      start[b] = uint8_t(code);
    }
  }
  uint8_t operator()(float v) const {
    v = std::clamp(v, 0.f, 1.f);
    int code = start[int(v * float(kBuckets))];  // the code at the bucket's lower edge (<= v's code)
    while (threshold[code] <= v) ++code;
    return uint8_t(code);
  }
};

float encode_value(const Texture& t, float v, int channel, int channels) {
  if (t.role == TextureRole::Normal) return std::clamp(0.5f * v + 0.5f, 0.f, 1.f);
  const int colour = channels >= 3 ? 3 : 1;
  if (t.srgb_source && channel < colour) return linear_to_srgb(v);
  return v;
}

void store_level(const Texture& t, TexelLevel& L, const std::vector<float>& values) {
  static const SrgbEncode8 srgb8;
  const int channels = L.channels;
  const size_t texels = values.size() / size_t(channels);
  L.data.resize(pixel_bytes(L.format, L.width, L.height, channels));
  const int colour = channels >= 3 ? 3 : 1;
  const bool srgb = t.srgb_source && t.role != TextureRole::Normal;
  for (size_t i = 0; i < texels; ++i)
    for (int channel = 0; channel < channels; ++channel) {
      const size_t at = i * size_t(channels) + size_t(channel);
      if (L.format == PixelFormat::U8) {
        if (srgb && channel < colour) {
          L.data[at] = srgb8(values[at]);
        } else {
          const float e = std::clamp(encode_value(t, values[at], channel, channels), 0.f, 1.f);
          L.data[at] = uint8_t(int(e * 255.f + 0.5f));  // round half up; e >= 0
        }
      } else if (L.format == PixelFormat::U16) {
        const float e = std::clamp(encode_value(t, values[at], channel, channels), 0.f, 1.f);
        const uint16_t q = uint16_t(int(e * 65535.f + 0.5f));
        std::memcpy(L.data.data() + 2 * at, &q, 2);
      } else {
        const float e = encode_value(t, values[at], channel, channels);
        std::memcpy(L.data.data() + 4 * at, &e, 4);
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
  std::vector<float> prev, next, rows;  // rows: level 0's source rows of one output row, decoded
  for (int level = 1; w > 1 || h > 1; ++level) {
    const int nw = std::max(1, w / 2), nh = std::max(1, h / 2);
    next.assign(size_t(nw) * nh * c, 0.f);
    const size_t row_values = size_t(w) * size_t(c);
    std::vector<int> x_from(size_t(nw) + 1);  // output texel x averages source columns [x_from[x], x_from[x + 1])
    for (int x = 0; x <= nw; ++x) x_from[size_t(x)] = int(int64_t(x) * w / nw);
    for (int y = 0; y < nh; ++y) {
      const int y0 = int(int64_t(y) * h / nh), y1 = int(int64_t(y + 1) * h / nh);
      if (level == 1) {
        rows.resize(size_t(y1 - y0) * row_values);
        for (int sy = y0; sy < y1; ++sy) level0_row(t, sy, c, rows.data() + size_t(sy - y0) * row_values);
      }
      const float* src = level == 1 ? rows.data() : prev.data() + size_t(y0) * row_values;
      const int rows_in = y1 - y0;
      for (int x = 0; x < nw; ++x) {
        const int x0 = x_from[size_t(x)], x1 = x_from[size_t(x) + 1];
        float sum[4] = {0, 0, 0, 0};
        for (int sy = 0; sy < rows_in; ++sy) {
          const float* v = src + size_t(sy) * row_values + size_t(x0) * c;
          for (int sx = x0; sx < x1; ++sx, v += c)
            for (int k = 0; k < c; ++k) sum[k] += v[k];
        }
        const float inv = 1.f / float((x1 - x0) * rows_in);
        float* out = &next[(size_t(y) * nw + x) * c];
        for (int k = 0; k < c; ++k) out[k] = sum[k] * inv;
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
