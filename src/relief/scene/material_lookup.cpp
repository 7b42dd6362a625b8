#include "relief/scene/material_lookup.h"

namespace relief {

Vec4f lookup_texture_ref(const Scene& scene, const TextureRef& ref, const Vec2f uv[2]) {
  const Texture& tex = scene.textures[ref.texture];
  Vec2f st = uv[ref.texcoord == 1 ? 1 : 0];
  if (!ref.transform.identity()) st = ref.transform.apply(st);
  return sample_texture(tex, st);
}

Vec3f material_emission(const Scene& scene, const Material& m, const Vec2f uv[2]) {
  Vec3f e = m.emissive;
  if (m.emissive_texture.valid() && !is_black(e)) e *= lookup_texture_ref(scene, m.emissive_texture, uv).xyz();
  return e;
}

}  // namespace relief
