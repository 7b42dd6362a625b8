// The baked maps as images: the encodings that `relief render` decodes back (shading/shading_frame:
// decode_normal_texel; RELIEF_materials_height: (texel - midlevel) * scale).
#pragma once

#include "relief/image/image.h"
#include "relief/tools/bake/bake.h"

namespace relief::bake {

// Tangent-space normals as RGB = n * 0.5 + 0.5; DirectX maps store -y (green down).
Image tangent_normal_image(const BakeMaps& maps, bool directx);
// Object-space (LOW's world space) normals as RGB = n * 0.5 + 0.5.
Image object_normal_image(const BakeMaps& maps);
// The height normalised to [0, 1] over the hit texels and LOW's surface (distance 0, the
// midlevel): texel = h / scale + midlevel, so that (texel - midlevel) * scale is the distance again.
struct HeightEncoding {
  float scale = 1, midlevel = 0.5f;
};
HeightEncoding height_encoding(const BakeMaps& maps);
Image height_image(const BakeMaps& maps, const HeightEncoding& encoding);
// 1 where the texel is inside LOW's layout but no ray found HIGH, else 0.
Image miss_image(const BakeMaps& maps);

}  // namespace relief::bake
