#include "relief/texture/texture.h"

#include <cmath>

namespace relief {

Vec2f TextureTransform::apply(Vec2f uv) const {
  // KHR_texture_transform ("Overview"): matrix = translation * rotation * scale, where the GLSL
  // rotation is mat3(cos, sin, 0, -sin, cos, 0, 0, 0, 1), column-major, i.e. rows [cos -sin; sin cos].
  Vec2f d = apply_vector(uv);
  return {d.x + offset.x, d.y + offset.y};
}

Vec2f TextureTransform::apply_vector(Vec2f d) const {
  float c = std::cos(rotation), s = std::sin(rotation);
  Vec2f scaled{d.x * scale.x, d.y * scale.y};
  return {c * scaled.x - s * scaled.y, s * scaled.x + c * scaled.y};
}

namespace {

int wrap_coordinate(int i, int n, Wrap mode) {
  if (i >= 0 && i < n) return i;  // the common case: no division
  switch (mode) {
    case Wrap::ClampToEdge:
      return std::clamp(i, 0, n - 1);
    case Wrap::MirroredRepeat: {
      int period = 2 * n;
      int m = ((i % period) + period) % period;
      return m < n ? m : period - 1 - m;
    }
    case Wrap::Repeat:
    default:
      return ((i % n) + n) % n;
  }
}

// Reduces a texel coordinate to a range whose int conversion is safe without changing the result:
// periodic wraps move by whole periods, ClampToEdge clamps (everything beyond an edge reads it).
float reduce_coordinate(float f, int n, Wrap mode) {
  if (f >= -1.f && f < float(n)) return f;
  if (mode == Wrap::ClampToEdge) return std::clamp(f, -1.f, float(n));
  const float period = 2.f * float(n);
  return f - std::floor(f / period) * period;
}

template <int C>
Vec4f texel(const float* p) {
  if constexpr (C == 1) return {p[0], p[0], p[0], 1};
  else if constexpr (C == 2) return {p[0], p[1], 0, 1};  // two-channel normal maps: X, Y (Z reconstructed by the decoder)
  else if constexpr (C == 3) return {p[0], p[1], p[2], 1};
  else return {p[0], p[1], p[2], p[3]};
}

template <int C>
Vec4f lookup(const Texture& tex, float fx, float fy) {
  const Image& img = tex.image;
  const float* data = img.pixels.data();
  auto at = [&](int x, int y) { return texel<C>(data + (size_t(y) * img.width + x) * C); };
  if (tex.filter == Filter::Nearest) {
    int x = wrap_coordinate(int(std::floor(fx + 0.5f)), img.width, tex.wrap_s);
    int y = wrap_coordinate(int(std::floor(fy + 0.5f)), img.height, tex.wrap_t);
    return at(x, y);
  }
  const float flx = std::floor(fx), fly = std::floor(fy);
  const int x0 = int(flx), y0 = int(fly);
  const float tx = fx - flx, ty = fy - fly;
  const int xa = wrap_coordinate(x0, img.width, tex.wrap_s), xb = wrap_coordinate(x0 + 1, img.width, tex.wrap_s);
  const int ya = wrap_coordinate(y0, img.height, tex.wrap_t), yb = wrap_coordinate(y0 + 1, img.height, tex.wrap_t);
  const Vec4f a = at(xa, ya), b = at(xb, ya), c = at(xa, yb), d = at(xb, yb);
  const float wa = (1 - tx) * (1 - ty), wb = tx * (1 - ty), wc = (1 - tx) * ty, wd = tx * ty;
  return {a.x * wa + b.x * wb + c.x * wc + d.x * wd, a.y * wa + b.y * wb + c.y * wc + d.y * wd,
          a.z * wa + b.z * wb + c.z * wc + d.z * wd, a.w * wa + b.w * wb + c.w * wc + d.w * wd};
}

}  // namespace

Vec4f sample_texture(const Texture& tex, Vec2f uv) {
  const Image& img = tex.image;
  if (img.empty()) return {1, 1, 1, 1};
  if (!std::isfinite(uv.x) || !std::isfinite(uv.y)) uv = {0, 0};
  // Texel centres sit at half-integer coordinates.
  const float fx = reduce_coordinate(uv.x * img.width - 0.5f, img.width, tex.wrap_s);
  const float fy = reduce_coordinate(uv.y * img.height - 0.5f, img.height, tex.wrap_t);
  switch (img.channels) {
    case 1: return lookup<1>(tex, fx, fy);
    case 2: return lookup<2>(tex, fx, fy);
    case 3: return lookup<3>(tex, fx, fy);
    default: return lookup<4>(tex, fx, fy);
  }
}

}  // namespace relief
