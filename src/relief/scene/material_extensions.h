// The parts of a glTF material beyond core metallic-roughness: alpha coverage and the
// KHR_materials_* layers, as plain data (scene.h's Material holds one of each). Factors multiply
// their textures, as every extension's text says; a layer whose factor is 0 (the default) is absent.
// Each struct names the extension it comes from; the loaders fill them, render/shading_point.cpp
// turns them into the BSDF's local-frame parameters (shading/bsdf_layers.h).
#pragma once

#include <string>
#include <vector>

#include "relief/math/vec.h"
#include "relief/texture/texture.h"

namespace relief {

// glTF 2.0 §3.9.4 "Alpha Coverage": alpha = baseColorFactor.a × baseColorTexture.a × COLOR_0.a.
enum class AlphaMode : uint8_t { Opaque, Mask, Blend };

// KHR_materials_clearcoat.
struct ClearcoatMaterial {
  float factor = 0;            // clearcoatFactor
  TextureRef texture;          // clearcoatTexture, R
  float roughness = 0;         // clearcoatRoughnessFactor
  TextureRef roughness_texture;  // clearcoatRoughnessTexture, G
  TextureRef normal_texture;   // clearcoatNormalTexture (same tangent frame as the base normal map)
  float normal_scale = 1;
  bool present() const { return factor > 0; }
};

// KHR_materials_sheen.
struct SheenMaterial {
  Vec3f color{0, 0, 0};        // sheenColorFactor
  TextureRef color_texture;    // sheenColorTexture, RGB sRGB
  float roughness = 0;         // sheenRoughnessFactor
  TextureRef roughness_texture;  // sheenRoughnessTexture, A
  bool present() const { return max_component(color) > 0; }
};

// KHR_materials_transmission.
struct TransmissionMaterial {
  float factor = 0;            // transmissionFactor
  TextureRef texture;          // transmissionTexture, R
  bool present() const { return factor > 0; }
};

// KHR_materials_volume. thickness 0 = thin-walled (no volume).
struct VolumeMaterial {
  float thickness = 0;         // thicknessFactor
  TextureRef thickness_texture;  // G
  float attenuation_distance = 0;  // attenuationDistance; 0 = infinite (no absorption)
  Vec3f attenuation_color{1, 1, 1};
  bool present() const { return thickness > 0; }
};

// KHR_materials_anisotropy.
struct AnisotropyMaterial {
  float strength = 0;          // anisotropyStrength
  float rotation = 0;          // anisotropyRotation, radians, counter-clockwise from the tangent
  TextureRef texture;          // anisotropyTexture: RG direction in tangent space ([0,1] → [-1,1]), B strength
  bool present() const { return strength > 0 || texture.valid(); }
};

// KHR_materials_iridescence.
struct IridescenceMaterial {
  float factor = 0;            // iridescenceFactor
  TextureRef texture;          // R
  float ior = 1.3f;            // iridescenceIor
  float thickness_min = 100, thickness_max = 400;  // nanometres
  TextureRef thickness_texture;  // G: thickness = mix(min, max, g)
  bool present() const { return factor > 0; }
};

// KHR_materials_diffuse_transmission.
struct DiffuseTransmissionMaterial {
  float factor = 0;            // diffuseTransmissionFactor
  TextureRef texture;          // A
  Vec3f color{1, 1, 1};        // diffuseTransmissionColorFactor
  TextureRef color_texture;    // RGB sRGB
  bool present() const { return factor > 0; }
};

// One line of `relief info` per extension a material uses: the extension and what relief does
// with it ("rendered: ...", or "ignored: ..." for what relief cannot render).
struct MaterialExtensionUse {
  std::string extension;
  std::string what;
};

}  // namespace relief
