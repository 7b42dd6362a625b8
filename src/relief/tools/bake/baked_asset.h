// `relief bake --output-asset OUT.glb`: LOW as the baker saw it (world space, its tangents, the
// vertices split where MikkTSpace split them) with the baked maps applied, one self-contained GLB
// that `relief render` reads back with the very tangent frames the bake used.
#pragma once

#include <string>

#include "relief/scene/scene.h"
#include "relief/tools/bake/baked_map_images.h"

namespace relief::bake {

// How the asset carries HIGH's detail: the tangent-space normal map (normalTexture), or the height
// map as displacement (RELIEF_materials_height, mode "displacement", with the bake's scale and
// midlevel). Not both in one material: relief's displacement already turns the shading normals
// to the displaced surface, and a normal map on top would count the detail twice.
enum class AssetDetail { NormalMap, Displacement };

struct BakedAssetMaps {
  std::string normal_png;  // PNG file of the tangent-space normal map (OpenGL convention), if baked
  std::string height_png;  // PNG file of the height map, if baked
  HeightEncoding height;
  int uv_set = 0;
};

// Writes `path`. LOW's materials keep their factors (base colour, metallic, roughness, emission,
// double-sidedness); their own textures are not carried over (the baked maps replace the detail).
void write_baked_asset(const Scene& low, const BakedAssetMaps& maps, AssetDetail detail, const std::string& path);

}  // namespace relief::bake
