// What `relief view` says about a scene's normal maps and tangents, once per session: per material
// with a normal map, `relief texture --guess-convention`'s verdict and `--stats`' two-channel and
// mean-length figures (tools/texture_tool.h), and whether the guess disagrees with the convention
// in use; for the scene file, `relief tangents --check`'s comparison of its TANGENT with MikkTSpace
// (tools/tangent_tool.h). A wrong green channel or a tangent basis that is not MikkTSpace's are the
// two mistakes the inspector exists to find, so the page shows these next to it.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "relief/scene/load_scene.h"
#include "relief/scene/scene.h"
#include "relief/tools/tangent_tool.h"
#include "relief/tools/texture_tool.h"

namespace relief {

struct NormalMapReport {
  int material = 0;     // index into Scene::materials
  std::string material_name;
  NormalMapStats stats;  // of the material's normal texture
};

// One report per material with a normal texture, in material order (a texture shared by several
// materials is measured once).
std::vector<NormalMapReport> normal_map_reports(const Scene& scene);

// `relief tangents --check` on the scene file (glTF or OBJ); nullopt for a built-in demo, a file
// without TANGENT, or one the tool cannot read (it says so on `notes`).
std::optional<TangentCheck> scene_tangent_check(const std::string& scene_path, const LoadOptions& load,
                                                std::ostream& notes);

// docs/view_api.md's "normal_maps" array; `directx_in_use[i]` is the convention material i renders
// with now (the file's or the state's override).
std::string normal_maps_json(const std::vector<NormalMapReport>& reports, const std::vector<bool>& directx_in_use);
// docs/view_api.md's "tangent_check": null or the figures.
std::string tangent_check_json(const std::optional<TangentCheck>& check);

}  // namespace relief
