#include "relief/shading/shading_normal_mode.h"

#include "relief/error.h"

namespace relief {

ShadingNormalMode parse_shading_normal_mode(const std::string& text) {
  for (ShadingNormalMode m : kAllShadingNormalModes)
    if (text == shading_normal_mode_name(m)) return m;
  if (text == "microfacet") return ShadingNormalMode::Schussler;  // the former name
  throw Error("--shading-normals: unknown mode '" + text + "' (known: " + shading_normal_mode_list() + ")");
}

const char* shading_normal_mode_name(ShadingNormalMode mode) {
  switch (mode) {
    case ShadingNormalMode::Matte: return "matte";
    case ShadingNormalMode::Schussler: return "schussler";
    case ShadingNormalMode::Flip: return "flip";
    case ShadingNormalMode::Chiang: return "chiang";
    case ShadingNormalMode::Estevez: return "estevez";
  }
  return "?";
}

const char* shading_normal_mode_list() { return "matte|schussler|flip|chiang|estevez"; }

}  // namespace relief
