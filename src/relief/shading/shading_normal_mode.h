// How a shading normal that differs from the surface it perturbs is turned into light transport:
// `--shading-normals matte|schussler|flip|chiang|estevez`. One code path per mode, all in the
// shading component (see surface_bsdf.h for the dispatch the path tracer calls).
//
//   matte       The default. Schüssler et al.'s two-facet microsurface (below), with the tangent
//               facet's escaping mirror reflection — the model's only Dirac lobe — replaced by a
//               reciprocal, energy-conserving matte lobe of the same energy, so that a material
//               without a Dirac lobe gets none and light sampling with MIS reaches every path
//               (matte_normal_mapping.h). Named for what it guarantees: a matte material stays
//               matte however steep its normal map.
//   schussler   Schüssler, Heitz, Hanika, Dachsbacher 2017, "Microfacet-based Normal Mapping for
//               Robust Monte Carlo Path Tracing" (ACM TOG 36(6), SIGGRAPH Asia): the BSDF is put on
//               the perturbed facet of a two-facet microsurface whose mean normal is the unperturbed
//               surface normal, the tangent facet is a mirror (microfacet_normal_mapping.h). Energy
//               conserving, reciprocal; the mirror gives glints and fireflies on matte materials
//               under small lights. Called `microfacet` before the matte mode existed, and still
//               accepted under that name (command lines and saved view settings keep their image).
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

// (The values are part of the render's settings hash, renderer.cpp: Schussler keeps the value the
// former Microfacet had, and a new mode takes the next one.)
enum class ShadingNormalMode { Schussler, Flip, Chiang, Estevez, Matte };

inline constexpr ShadingNormalMode kDefaultShadingNormalMode = ShadingNormalMode::Matte;

// Every mode, the default first (what `relief furnace` prints, the tests iterate).
inline constexpr ShadingNormalMode kAllShadingNormalModes[] = {ShadingNormalMode::Matte, ShadingNormalMode::Schussler,
                                                               ShadingNormalMode::Flip, ShadingNormalMode::Chiang,
                                                               ShadingNormalMode::Estevez};

// The modes built on the two-facet microsurface: the local frame is the unperturbed normal's and
// the perturbed normal is a facet (ShadingNormalModel::micro); their sampling density is closed form
// and is exactly what eval returns, so MIS uses the true pdf.
inline constexpr bool uses_microsurface(ShadingNormalMode m) {
  return m == ShadingNormalMode::Schussler || m == ShadingNormalMode::Matte;
}

// "matte", "schussler" (or its former name "microfacet"), "flip", "chiang" or "estevez"; throws
// relief::Error("--shading-normals: ...").
ShadingNormalMode parse_shading_normal_mode(const std::string& text);
const char* shading_normal_mode_name(ShadingNormalMode mode);
// "matte|schussler|flip|chiang|estevez", for help texts and error messages.
const char* shading_normal_mode_list();

}  // namespace relief
