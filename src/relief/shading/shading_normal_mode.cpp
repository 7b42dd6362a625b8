#include "relief/shading/shading_normal_mode.h"

#include "relief/error.h"

namespace relief {

ShadingNormalMode parse_shading_normal_mode(const std::string& text) {
  if (text == "microfacet") return ShadingNormalMode::Microfacet;
  if (text == "flip") return ShadingNormalMode::Flip;
  if (text == "chiang") return ShadingNormalMode::Chiang;
  if (text == "estevez") return ShadingNormalMode::Estevez;
  throw Error("--shading-normals: unknown mode '" + text + "' (known: microfacet, flip, chiang, estevez)");
}

const char* shading_normal_mode_name(ShadingNormalMode mode) {
  switch (mode) {
    case ShadingNormalMode::Microfacet: return "microfacet";
    case ShadingNormalMode::Flip: return "flip";
    case ShadingNormalMode::Chiang: return "chiang";
    case ShadingNormalMode::Estevez: return "estevez";
  }
  return "?";
}

}  // namespace relief
