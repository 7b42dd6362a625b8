// Texture: compact texels (as the file stored them: 8-bit, 16-bit, float or BC blocks; see
// texture_store.h), how they are addressed (wrap, filter) and decoded (sRGB or linear, normal-map
// Z reconstruction). Sampling returns linear values.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "relief/image/image.h"
#include "relief/math/vec.h"

namespace relief {

enum class Wrap { Repeat, ClampToEdge, MirroredRepeat };  // glTF sampler wrapS/wrapT
enum class Filter { Nearest, Bilinear };

// What a texture is used for, which decides how it is stored and decoded.
enum class TextureRole : uint8_t {
  Color,   // sRGB-encoded 8/16-bit colour (base colour, emissive): decoded on fetch
  Data,    // linear values as stored (metallic-roughness, environment maps)
  Normal,  // tangent-space normal map: linear, alpha dropped, stored as X, Y where Z is redundant
  // glTF metallicRoughnessTexture: linear; glTF reads only G (roughness) and B (metalness), so a
  // three- or four-channel image keeps just those two (R, usually occlusion, and A are dropped).
  MetallicRoughness,
};

// One level of texels: `format` values (or blocks), `channels` per texel, row-major.
struct TexelLevel {
  int width = 0, height = 0;
  PixelFormat format = PixelFormat::U8;
  int channels = 0;
  std::vector<uint8_t> data;
  size_t bytes() const { return data.size(); }
};

struct Texture {
  std::string name;     // file name or "image N" for messages and `relief info`
  std::vector<TexelLevel> levels;  // [0] = the image (mip levels follow once built)
  TextureRole role = TextureRole::Data;
  bool srgb_source = false;     // colour channels are sRGB-encoded and decoded on fetch
  bool reconstruct_z = false;   // normal map stored without Z: fetch adds Z = sqrt(max(0, 1 - x² - y²))
  bool green_blue = false;      // two stored channels are the file's G and B: fetch returns (0, G, B, 1)
  int source_bits = 8;          // bits per channel in the file (8, 16, 32 for float formats)
  int source_channels = 0;      // channels in the file
  PixelFormat source_format = PixelFormat::U8;
  Wrap wrap_s = Wrap::Repeat;
  Wrap wrap_t = Wrap::Repeat;
  Filter filter = Filter::Bilinear;

  bool empty() const { return levels.empty() || levels[0].width == 0 || levels[0].height == 0; }
  int width() const { return levels.empty() ? 0 : levels[0].width; }
  int height() const { return levels.empty() ? 0 : levels[0].height; }
  // Channels as lookups return them: a normal map stored as X, Y comes back with Z (3).
  int channels() const { return levels.empty() ? 0 : (reconstruct_z ? 3 : levels[0].channels); }
  size_t bytes() const;  // texel memory, every level
  // The decoded (linear) value of one texel of a level, as lookups see it.
  Vec4f texel(int x, int y, int level = 0) const;
};

// A texture from a decoded file: 8-bit stays 8-bit, 16-bit 16-bit, float float, BC blocks stay
// blocks. Colour: 8/16-bit values are marked sRGB (decoded on fetch through a table). Normal:
// alpha is dropped, and a blue channel that is only sqrt(1 - x² - y²) (within 8-bit quantisation)
// or unused (all zero) is dropped too, Z being reconstructed on fetch. MetallicRoughness: a three-
// or four-channel image keeps only G and B.
Texture make_texture(RawImage image, TextureRole role, std::string name);
// The same from float pixels (built-in scenes, tests, environment maps): stored as floats.
Texture make_texture(const Image& image, TextureRole role, std::string name);

// Texel memory of a set of textures (the render log's figure).
size_t texture_memory_bytes(const std::vector<Texture>& textures);

// KHR_texture_transform: uv' = T(offset) * R(rotation) * S(scale) * uv (extension spec, "Overview").
struct TextureTransform {
  Vec2f offset{0, 0};
  float rotation = 0;  // radians, counter-clockwise in UV space
  Vec2f scale{1, 1};
  bool identity() const { return offset.x == 0 && offset.y == 0 && rotation == 0 && scale.x == 1 && scale.y == 1; }
  Vec2f apply(Vec2f uv) const;
  // The linear part applied to a UV-space direction (no offset): what the tangent frame needs.
  Vec2f apply_vector(Vec2f d) const;
};

// A material's reference to a texture (glTF textureInfo).
struct TextureRef {
  int texture = -1;  // index into Scene::textures, -1 = none
  int texcoord = 0;  // which UV set (TEXCOORD_n)
  TextureTransform transform;
  bool valid() const { return texture >= 0; }
};

// Bilinear (or nearest) lookup with the texture's wrap modes; uv (0,0) is the top-left corner of the
// image, as glTF defines it (glTF 2.0 §3.8.2 "Images": first pixel is the upper left).
// Returns the stored (linear) channel values; missing channels: grey repeats, alpha missing is 1.
Vec4f sample_texture(const Texture& tex, Vec2f uv);
// Trilinear: bilinear lookups in the two mip levels around `lod` (log2 of the footprint's width in
// level-0 texels), blended linearly; lod <= 0 is the level-0 lookup above. Every level uses the
// texture's wrap modes at its own size.
Vec4f sample_texture(const Texture& tex, Vec2f uv, float lod);
// The weight of the coarser level for a fractional lod f: the blend is narrowed to the middle 70%
// of each level step (f <= 0.15: finer level only, f >= 0.85: coarser only, linear between; the
// "brilinear" shortcut of GPUs), which saves the second level's lookups on 30% of the lods and
// stays continuous in lod.
inline float trilinear_weight(float f) { return f <= 0.15f ? 0.f : f >= 0.85f ? 1.f : (f - 0.15f) * (1.f / 0.7f); }
// Footprint lookup from UV differentials (du/dx, dv/dx) and (du/dy, dv/dy): trilinear at the level
// of the longer axis when the footprint is nearly round; when one axis is more than 1.5 times the
// other, up to kMaxAnisotropy trilinear taps spread along the longer axis at the level of
// max(shorter axis, longer / taps) (the cheap anisotropic filter of GPUs, e.g. the OpenGL
// EXT_texture_filter_anisotropic description).
constexpr int kMaxAnisotropy = 4;
// The cheap form for secondary rays, whose footprints are estimates anyway: one bilinear lookup in
// the level nearest to `lod` (GL's LINEAR_MIPMAP_NEAREST).
Vec4f sample_texture_nearest_level(const Texture& tex, Vec2f uv, float lod);
Vec4f sample_texture(const Texture& tex, Vec2f uv, Vec2f duvdx, Vec2f duvdy);

}  // namespace relief
