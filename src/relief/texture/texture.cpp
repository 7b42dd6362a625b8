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

Vec4f texel(const Image& img, int x, int y) {
  const float* p = &img.pixels[(size_t(y) * img.width + x) * img.channels];
  switch (img.channels) {
    case 1: return {p[0], p[0], p[0], 1};
    case 2: return {p[0], p[1], 0, 1};  // two-channel normal maps: X, Y (Z reconstructed by the decoder)
    case 3: return {p[0], p[1], p[2], 1};
    default: return {p[0], p[1], p[2], p[3]};
  }
}

}  // namespace

Vec4f sample_texture(const Texture& tex, Vec2f uv) {
  const Image& img = tex.image;
  if (img.empty()) return {1, 1, 1, 1};
  if (!std::isfinite(uv.x) || !std::isfinite(uv.y)) uv = {0, 0};
  // Texel centres sit at half-integer coordinates.
  float fx = uv.x * img.width - 0.5f, fy = uv.y * img.height - 0.5f;
  // Keep the integer conversion in range for absurd UVs (repeat is periodic, so this is exact).
  fx = std::fmod(fx, float(img.width) * 1024.f);
  fy = std::fmod(fy, float(img.height) * 1024.f);
  if (tex.filter == Filter::Nearest) {
    int x = wrap_coordinate(int(std::floor(fx + 0.5f)), img.width, tex.wrap_s);
    int y = wrap_coordinate(int(std::floor(fy + 0.5f)), img.height, tex.wrap_t);
    return texel(img, x, y);
  }
  int x0 = int(std::floor(fx)), y0 = int(std::floor(fy));
  float tx = fx - x0, ty = fy - y0;
  int xa = wrap_coordinate(x0, img.width, tex.wrap_s), xb = wrap_coordinate(x0 + 1, img.width, tex.wrap_s);
  int ya = wrap_coordinate(y0, img.height, tex.wrap_t), yb = wrap_coordinate(y0 + 1, img.height, tex.wrap_t);
  Vec4f a = texel(img, xa, ya), b = texel(img, xb, ya), c = texel(img, xa, yb), d = texel(img, xb, yb);
  auto mix = [&](float va, float vb, float vc, float vd) {
    return (va * (1 - tx) + vb * tx) * (1 - ty) + (vc * (1 - tx) + vd * tx) * ty;
  };
  return {mix(a.x, b.x, c.x, d.x), mix(a.y, b.y, c.y, d.y), mix(a.z, b.z, c.z, d.z), mix(a.w, b.w, c.w, d.w)};
}

}  // namespace relief
