// What a material's textures say at a point given only its UVs (no footprint, level 0 bilinear):
// the lookup of any textureInfo (its UV set and KHR_texture_transform applied) and the emission.
// Both the shading point (render/) and light sampling (lights/) need them, so they live with the
// Material they read, below both.
#pragma once

#include "relief/scene/scene.h"

namespace relief {

// Texel of `ref` at the point whose UV sets are uv[0], uv[1] (sample_texture of the transformed UV).
Vec4f lookup_texture_ref(const Scene& scene, const TextureRef& ref, const Vec2f uv[2]);

// Emitted radiance of a material at a UV (no sidedness): emissiveFactor times emissiveTexture.
Vec3f material_emission(const Scene& scene, const Material& m, const Vec2f uv[2]);

}  // namespace relief
