// Texture: an image plus how it is addressed (wrap, filter) and whether its values are colour (sRGB)
// or data (linear). Sampling returns linear values.
#pragma once

#include <string>

#include "relief/image/image.h"
#include "relief/math/vec.h"

namespace relief {

enum class Wrap { Repeat, ClampToEdge, MirroredRepeat };  // glTF sampler wrapS/wrapT
enum class Filter { Nearest, Bilinear };

struct Texture {
  std::string name;     // file name or "image N" for messages and `relief info`
  // Linear values: colour textures (base colour, emissive) are converted from sRGB at load; data
  // textures (normal, metallic-roughness) keep the values as stored, in [0,1] for 8/16-bit files.
  Image image;
  bool srgb_source = false;  // was converted from sRGB (for `relief info`)
  Wrap wrap_s = Wrap::Repeat;
  Wrap wrap_t = Wrap::Repeat;
  Filter filter = Filter::Bilinear;
};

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

}  // namespace relief
