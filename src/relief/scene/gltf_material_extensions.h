// The KHR_materials_* extensions of a glTF material beyond metallic-roughness (clearcoat, sheen,
// transmission, volume, ior, specular, anisotropy, iridescence, diffuse_transmission, and
// dispersion, which relief reports but cannot render), and KHR_materials_variants. Private to
// src/relief/scene/: the glTF loader checks each extension's JSON with the members below (its
// policy: a wrong member is an error when the extension is in extensionsRequired, else a warning
// and the extension ignored), then reads the checked values into Material (material_extensions.h)
// with read_material_extensions, and picks each primitive's material for the chosen variant.
#pragma once

#include <tiny_gltf.h>

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "relief/scene/scene.h"

namespace relief::scene_detail {

// --- Checking, on the file's JSON ---------------------------------------------------------------

// A material extension relief reads: `problem` gives its first member of the wrong JSON type, or a
// value its text refuses (ior between 0 and 1, attenuationDistance <= 0), "" when none; `textures`
// are its textureInfo members (each then checked like the core ones: index and texCoord integers
// >= 0, KHR_texture_transform).
struct MaterialExtensionMembers {
  const char* name;
  std::function<std::string(const nlohmann::json& extension)> problem;
  std::vector<const char*> textures;
};
const std::vector<MaterialExtensionMembers>& material_extension_members();

// KHR_materials_variants at the root ({"variants": [{"name": S}, ...]}) and on a primitive
// ({"mappings": [{"variants": [I, ...], "material": I, "name": S}, ...]}): the first wrong member, or "".
std::string variants_root_problem(const nlohmann::json& extension);
std::string variants_mapping_problem(const nlohmann::json& extension);

// --- Reading, from tinygltf's values once checked ------------------------------------------------

// An extension's textureInfo as the loader's texture_ref reads it (normalTextureInfo: with scale).
struct ExtensionTextureInfo {
  int index = -1, texCoord = 0;
  float scale = 1;
  tinygltf::ExtensionMap extensions;
};

struct MaterialExtensionReader {
  std::string file;     // for messages: "FILE: ..."
  std::string where;    // "material 0 (Paint)"
  std::string pointer;  // "/materials/0"
  // The material's extension `name` (null when absent, or ignored because its check failed).
  std::function<const tinygltf::Value*(const char* name)> extension;
  // The relief texture of a textureInfo in `role` (colour textures sRGB, the others linear).
  std::function<TextureRef(const ExtensionTextureInfo&, TextureRole, const std::string& where, const std::string& pointer)>
      texture;
};

// Fills m's ior, specular (factors and textures), clearcoat, sheen, transmission, volume,
// anisotropy, iridescence and diffuse_transmission from g's extensions, clamping values outside
// the ranges the extensions give (a warning each), and m.extensions_used with one line per
// extension of the material (what relief does with it). A textureInfo without an index, or whose
// index names no texture, is an error.
void read_material_extensions(const tinygltf::Material& g, const MaterialExtensionReader& reader, Material& m);

// Why relief ignores a glTF extension it lists in no gltf_extension_supported (for the warning),
// or "" for the general reason.
std::string gltf_extension_ignored_reason(const std::string& name);

// --- KHR_materials_variants ---------------------------------------------------------------------

// The root extension's variant names (empty when the file has none).
std::vector<std::string> read_variant_names(const tinygltf::Value* root_extension);

// The index of `requested` among `names`; -1 for "" (the default materials). A name the file does
// not have, or any name when the file has no variants, is an error naming `file`.
int choose_variant(const std::vector<std::string>& names, const std::string& requested, const std::string& file);

// The material primitive `where` uses for `variant` (-1: its own `material`): the mapping that
// lists the variant, else `material`. Every mapping's variants and material are checked against
// the file's counts (an error naming `file` and `where`); a file without root variants has none to map.
int variant_material(const tinygltf::Value* mapping_extension, int variant, int material, size_t variant_count,
                     size_t material_count, const std::string& where, const std::string& file);

}  // namespace relief::scene_detail
