#include "relief/tools/view/normal_map_report.h"

#include <map>
#include <ostream>

#include "relief/error.h"
#include "relief/tools/view/json_writer.h"

namespace relief {

std::vector<NormalMapReport> normal_map_reports(const Scene& scene) {
  std::vector<NormalMapReport> out;
  std::map<int, NormalMapStats> by_texture;
  for (size_t i = 0; i < scene.materials.size(); ++i) {
    const Material& m = scene.materials[i];
    if (!m.normal_texture.valid() || size_t(m.normal_texture.texture) >= scene.textures.size()) continue;
    const int t = m.normal_texture.texture;
    auto it = by_texture.find(t);
    if (it == by_texture.end()) it = by_texture.emplace(t, normal_map_stats(scene.textures[size_t(t)])).first;
    out.push_back({int(i), m.name, it->second});
  }
  return out;
}

std::optional<TangentCheck> scene_tangent_check(const std::string& scene_path, const LoadOptions& load,
                                                std::ostream& notes) {
  if (scene_path.empty()) return std::nullopt;
  try {
    const TangentCheck c = check_file_tangents(scene_path, load, notes);
    if (c.corners == 0) return std::nullopt;
    return c;
  } catch (const Error& e) {
    notes << "relief view: no tangent check: " << e.what() << "\n";
    return std::nullopt;
  }
}

std::string normal_maps_json(const std::vector<NormalMapReport>& reports, const std::vector<bool>& directx_in_use) {
  JsonWriter w;
  w.begin_array();
  for (const NormalMapReport& r : reports) {
    const ConventionGuess& g = r.stats.convention;
    const bool in_use = size_t(r.material) < directx_in_use.size() && directx_in_use[size_t(r.material)];
    w.begin_object()
        .field("material", r.material_name)
        .field("convention_in_use", in_use ? "directx" : "opengl")
        .field("guess", !g.decided() ? "undecided" : g.directx ? "directx" : "opengl")
        .field("confidence", g.confidence)
        .field("two_channel", r.stats.two_channel)
        .field("mean_length", r.stats.mean_length)
        .field("disagrees", g.decided() && g.directx != in_use)
        .end_object();
  }
  w.end_array();
  return w.str();
}

std::string tangent_check_json(const std::optional<TangentCheck>& c) {
  if (!c) return "null";
  JsonWriter w;
  w.begin_object()
      .field("corners", uint64_t(c->corners))
      .field("sign_disagreements", uint64_t(c->sign_disagreements))
      .field("median_deg", c->median_deg)
      .field("p99_deg", c->p99_deg)
      .field("max_deg", c->max_deg)
      .end_object();
  return w.str();
}

}  // namespace relief
