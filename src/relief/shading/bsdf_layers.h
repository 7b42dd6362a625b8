// The BSDF's layers beyond the metallic-roughness base (glTF's material structure: a clearcoat over
// a sheen over the base, whose dielectric part mixes diffuse, diffuse transmission and specular
// transmission): plain local-frame parameters, filled per shading point from a material's
// extensions (render/shading_point.cpp). Directions are in the shading frame of bsdf.h (z = the
// shading normal); the BSDF never sees a texture or a file.
#pragma once

#include "relief/math/vec.h"

namespace relief {

struct ClearcoatParams {
  float weight = 0;          // clearcoat factor × texture, in [0, 1]; 0 = no coat
  float roughness = 0;       // perceptual; GGX alpha = roughness²
  Vec3f normal{0, 0, 1};     // the coat's own normal (clearcoatNormalTexture) in the local frame
};

struct SheenParams {
  Vec3f color{0, 0, 0};      // 0 = no sheen
  float roughness = 0;       // perceptual; the Charlie distribution's alpha = roughness²
};

struct TransmissionParams {
  float weight = 0;          // transmission factor × texture: the dielectric base's share that refracts
  bool thin_walled = true;   // KHR_materials_volume thickness 0 (or absent)
  // The viewer is inside the volume (a back-face hit of a volumetric material): the relative IOR
  // across the surface is 1 / ior instead of ior (render/shading_point.cpp sets it).
  bool from_inside = false;
};

struct DiffuseTransmissionParams {
  float weight = 0;          // diffuse transmission factor × texture
  Vec3f color{1, 1, 1};
};

struct AnisotropyParams {
  float strength = 0;        // in [0, 1]; 0 = isotropic GGX
  Vec2f direction{1, 0};     // unit, in the local frame's xy plane (the tangent frame, rotated)
};

struct IridescenceParams {
  float weight = 0;          // 0 = no thin film
  float ior = 1.3f;
  float thickness_nm = 400;
};

struct BsdfLayers {
  ClearcoatParams clearcoat;
  SheenParams sheen;
  TransmissionParams transmission;
  DiffuseTransmissionParams diffuse_transmission;
  AnisotropyParams anisotropy;
  IridescenceParams iridescence;
  // Any layer present: the BSDF takes the layered path (shading/layered_bsdf.*); otherwise the
  // metallic-roughness BSDF alone, exactly as before the layers existed.
  bool any() const {
    return clearcoat.weight > 0 || max_component(sheen.color) > 0 || transmission.weight > 0 ||
           diffuse_transmission.weight > 0 || anisotropy.strength > 0 || iridescence.weight > 0;
  }
};

}  // namespace relief
