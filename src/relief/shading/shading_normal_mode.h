// How a shading normal that differs from the surface it perturbs is turned into light transport:
// `--shading-normals microfacet|flip|chiang|estevez`. One code path per mode, all in the shading
// component (see surface_bsdf.h for the dispatch the path tracer calls).
//
//   microfacet  Schüssler, Heitz, Hanika, Dachsbacher 2017, "Microfacet-based Normal Mapping for
//               Robust Monte Carlo Path Tracing" (ACM TOG 36(6), SIGGRAPH Asia): the BSDF is put on
//               the perturbed facet of a two-facet microsurface whose mean normal is the unperturbed
//               surface normal (microfacet_normal_mapping.h). Energy conserving, reciprocal.
//               The default.
//   flip        The classic rule: the repaired, valid-reflection shading normal drives the BSDF
//               (shading_frame.h: repair_shading_normal, ensure_valid_reflection).
//   chiang      flip, and the diffuse lobe multiplied by Chiang, Li, Burley 2019, "Taming the
//               Shadow Terminator" (SIGGRAPH Talks) shadowing term (shadow_terminator.h).
//   estevez     flip, and the BSDF multiplied by the Conty Estevez, Lecocq, Stein 2019 term
//               ("A Microfacet-Based Shadowing Function to Solve the Bump Terminator Problem",
//               Ray Tracing Gems ch. 12) (shadow_terminator.h).
#pragma once

#include <string>

namespace relief {

enum class ShadingNormalMode { Microfacet, Flip, Chiang, Estevez };

inline constexpr ShadingNormalMode kDefaultShadingNormalMode = ShadingNormalMode::Microfacet;

// "microfacet", "flip", "chiang" or "estevez"; throws relief::Error("--shading-normals: ...").
ShadingNormalMode parse_shading_normal_mode(const std::string& text);
const char* shading_normal_mode_name(ShadingNormalMode mode);

}  // namespace relief
