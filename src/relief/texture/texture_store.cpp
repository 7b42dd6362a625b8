// Building compact textures: tables, storage choice per role (texture.h), texel access for tests
// and tools, memory accounting.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

#include "relief/texture/texel_fetch.h"
#include "relief/texture/texture.h"
#include "relief/texture/texture_mips.h"

namespace relief {

namespace texture_detail {

float kLinear8[256], kSrgb8[256], kLinear16[65536], kSrgb16[65536], kReconstructZ8[65536];

namespace {

// Fills the tables during static initialisation (no texture exists before main()).
struct FillTables {
  FillTables() {
    for (int k = 0; k < 256; ++k) kLinear8[k] = float(k) / 255.f, kSrgb8[k] = srgb_to_linear(float(k) / 255.f);
    for (int k = 0; k < 65536; ++k) kLinear16[k] = float(k) / 65535.f, kSrgb16[k] = srgb_to_linear(float(k) / 65535.f);
    for (int k = 0; k < 65536; ++k) kReconstructZ8[k] = reconstruct_z_encoded(kLinear8[k >> 8], kLinear8[k & 255]);
  }
} const fill_tables;

}  // namespace

}  // namespace texture_detail

namespace {

using texture_detail::dispatch;

// Value of channel c of texel i (U8/U16/F32 levels), as stored, in [0,1] for integer formats.
float stored_value(const TexelLevel& L, size_t i, int c) {
  const size_t at = i * size_t(L.channels) + size_t(c);
  switch (L.format) {
    case PixelFormat::U8: return L.data[at] / 255.f;
    case PixelFormat::U16: {
      uint16_t v;
      std::memcpy(&v, L.data.data() + 2 * at, 2);
      return v / 65535.f;
    }
    case PixelFormat::F32: {
      float v;
      std::memcpy(&v, L.data.data() + 4 * at, 4);
      return v;
    }
    default: return 0;
  }
}

size_t element_bytes(PixelFormat f) { return f == PixelFormat::U16 ? 2 : f == PixelFormat::F32 ? 4 : 1; }

// Keeps channels first .. first + keep - 1 of an interleaved U8/U16/F32 level.
void keep_channels(TexelLevel& L, int keep, int first = 0) {
  const size_t e = element_bytes(L.format), texels = size_t(L.width) * size_t(L.height);
  const size_t from = size_t(L.channels) * e, to = size_t(keep) * e, skip = size_t(first) * e;
  for (size_t i = 0; i < texels; ++i) std::memmove(L.data.data() + i * to, L.data.data() + i * from + skip, to);
  L.data.resize(texels * to);
  L.data.shrink_to_fit();
  L.channels = keep;
}

// Whether a three-channel normal map's blue says nothing X and Y do not: every texel's blue is 0
// (an unused channel), or Z = sqrt(1 - x² - y²) up to quantisation (mean angle between the stored
// and reconstructed normals at most 0.25°, none above 3°, |(x, y)| <= 1 within 1%).
bool blue_is_redundant(const TexelLevel& L) {
  const size_t texels = size_t(L.width) * size_t(L.height);
  bool all_zero = true;
  double sum_angle = 0;
  const float cos_max = std::cos(3.f * kPi / 180.f);
  bool ok = true;
  for (size_t i = 0; i < texels; ++i) {
    const float ez = stored_value(L, i, 2);
    if (ez != 0) all_zero = false;
    if (!ok) continue;
    const float x = 2 * stored_value(L, i, 0) - 1, y = 2 * stored_value(L, i, 1) - 1, z = 2 * ez - 1;
    const float r2 = x * x + y * y;
    if (r2 > 1.02f) {
      ok = false;
      continue;
    }
    const float zr = std::sqrt(std::max(0.f, 1.f - r2));
    const float la = std::sqrt(r2 + z * z), lb = std::sqrt(r2 + zr * zr);
    if (!(la > 0) || !(lb > 0)) {
      ok = false;
      continue;
    }
    const float c = std::clamp((r2 + z * zr) / (la * lb), -1.f, 1.f);
    if (c < cos_max) ok = false;
    sum_angle += std::acos(c);
  }
  if (all_zero) return true;
  return ok && sum_angle / double(std::max<size_t>(texels, 1)) <= 0.25 * kPi / 180.0;
}

}  // namespace

size_t Texture::bytes() const {
  size_t b = 0;
  for (const TexelLevel& L : levels) b += L.bytes();
  return b;
}

Vec4f Texture::texel(int x, int y, int level) const {
  const TexelLevel& L = levels.at(size_t(level));
  x = std::clamp(x, 0, L.width - 1);
  y = std::clamp(y, 0, L.height - 1);
  const texture_detail::DecodeInfo d = texture_detail::decode_info(*this);
  return dispatch(L, [&]<PixelFormat F, int C>() { return texture_detail::fetch<F, C>(L, x, y, d); });
}

Texture make_texture(RawImage image, TextureRole role, std::string name) {
  Texture t;
  t.name = std::move(name);
  t.role = role;
  t.source_bits = image.source_bits;
  t.source_channels = image.channels;
  t.source_format = image.format;
  TexelLevel L;
  L.width = image.width;
  L.height = image.height;
  L.format = image.format;
  L.channels = image.channels;
  L.data = std::move(image.data);
  const bool integer = L.format == PixelFormat::U8 || L.format == PixelFormat::U16;
  const bool interleaved = integer || L.format == PixelFormat::F32;
  if (role == TextureRole::Color) t.srgb_source = integer;  // float formats hold linear values
  if (role == TextureRole::Normal && interleaved && L.width > 0 && L.height > 0) {
    if (L.channels == 4) keep_channels(L, 3);  // glTF ignores a normal map's alpha
    if (L.channels == 3 && blue_is_redundant(L)) keep_channels(L, 2);
  }
  if (role == TextureRole::Normal && L.channels == 2) t.reconstruct_z = true;
  if (role == TextureRole::MetallicRoughness && interleaved && L.channels >= 3 && L.width > 0 && L.height > 0) {
    keep_channels(L, 2, 1);  // G roughness, B metalness (glTF 2.0 §3.9.2); R and A are never read
    t.green_blue = true;
  }
  t.levels.push_back(std::move(L));
  build_mip_chain(t);
  return t;
}

Texture make_texture(const Image& image, TextureRole role, std::string name) {
  RawImage raw;
  raw.width = image.width;
  raw.height = image.height;
  raw.channels = image.channels;
  raw.format = PixelFormat::F32;
  raw.source_bits = image.source_bits;
  raw.data.resize(image.pixels.size() * sizeof(float));
  if (!image.pixels.empty()) std::memcpy(raw.data.data(), image.pixels.data(), raw.data.size());
  Texture t = make_texture(std::move(raw), role == TextureRole::Color ? TextureRole::Data : role, std::move(name));
  t.role = role;  // float pixels are linear already
  return t;
}

size_t texture_memory_bytes(const std::vector<Texture>& textures) {
  size_t b = 0;
  for (const Texture& t : textures) b += t.bytes();
  return b;
}

}  // namespace relief
