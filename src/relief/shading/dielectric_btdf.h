// KHR_materials_transmission's specular transmission: a rough dielectric BTDF (Walter, Marschner,
// Li, Torrance 2007, "Microfacet Models for Refraction through Rough Surfaces", EGSR), GGX with the
// material's roughness, sampled by visible normals (Heitz 2018), with its thin-walled variant; and
// the dielectric base that mixes it in, as glTF layers it (KHR_materials_transmission,
// KHR_materials_diffuse_transmission, KHR_materials_ior):
//
//   dielectric = fresnel_mix(specular_brdf, mix(mix(diffuse, diffuse_transmission, dt), btdf, t))
//
// The Fresnel-weighted specular reflection and the (1 - t)(1 - dt) diffuse are the base BSDF's own
// (bsdf.h, BsdfParams::diffuse_weight); this file adds the two lobes below the surface:
//   t (1 - F) tint btdf                          (the transmitted share; tint = base colour)
//   (1 - t) dt (1 - F) diffuse_transmission      (diffuse_transmission_lobe.h; / η² into a volume)
// each times (1 - metallic) (glTF: mix(dielectric, metal, metallic)).
//
// Directions are in a local frame with z = the normal the lobes act on and wo above (wo.z > 0),
// as in bsdf.h. Relative IOR η = η(wi's side) / η(wo's side): ior when the viewer is outside,
// 1 / ior from inside a volume (TransmissionParams::from_inside); the thin-walled variant does
// not bend light. The BTDF is the radiance form (it carries the 1/η² of radiance crossing into a
// denser medium: Veach 1997 §5.2, as Walter's eq. 21 divided by η²).
#pragma once

#include <optional>

#include "relief/shading/bsdf.h"
#include "relief/shading/surface_bsdf.h"

namespace relief {

struct DielectricBtdf {
  float alpha = 1;         // GGX alpha (ggx_alpha of the roughness)
  float eta = 1.5f;        // η(wi's side) / η(wo's side) for a refraction
  Vec3f f0{0.04f}, f90{1}; // Schlick Fresnel of the interface (the base's: KHR_materials_ior × specular)
  Vec3f tint{1};           // the refracted light's colour (glTF: the base colour)
  bool thin_walled = false;
};

// Below this |η - 1| the interface does not bend light and a refraction is the Dirac event
// wi = -wo (Walter's half vector h = -(wo + η wi) degenerates at η = 1): dielectric_btdf_sample
// returns it with delta set, dielectric_btdf_eval_pdf gives 0 there.
inline constexpr float kIndexMatchedEta = 1e-3f;

// The transmitted share t = 1 of the dielectric, f(wo, wi) without the cosine, and the density
// with which dielectric_btdf_sample draws wi:
//  - wi below (wi.z < 0): (1 - F(wo·h)) tint × the BTDF (Walter eq. 21 / η², with the generalized
//    half vector h of eq. 16 and the separable Smith G1(wo) G1(wi) of eq. 23); thin-walled: the
//    reflection lobe D G / (4 |wo.z| |wi.z|) mirrored through the surface (wi ↦ (x, y, -z)), the
//    straight-through transmission of a thin sheet, roughened.
//  - wi above (wi.z > 0): the total internal reflection of that share, (1 - F) × the microfacet
//    mirror lobe at facets that cannot refract wo (sin θt > 1; only from inside, η < 1), so light
//    that cannot leave is reflected rather than lost.
Vec3f dielectric_btdf_eval_pdf(const DielectricBtdf& d, Vec3f wo, Vec3f wi, float* pdf);
// u: two numbers in [0, 1) for the visible normal. transmitted is set for refractions (not for
// total internal reflection); delta for the index-matched case above.
std::optional<BsdfSample> dielectric_btdf_sample(const DielectricBtdf& d, Vec3f wo, Vec2f u);

// --- The dielectric base with the transmission lobes (the layered composite's hook, layered_bsdf.cpp) ---

// Whether the shading point has a lobe below the surface (the path tracer's crossing rule).
inline bool bsdf_transmits(const BsdfParams& p) {
  return p.layers.transmission.weight > 0 || p.layers.diffuse_transmission.weight > 0;
}

// What glTF's mix(mix(diffuse, diffuse_transmission, dt), btdf, t) leaves to the base's diffuse
// lobe: BsdfParams::diffuse_weight for a point with these layers (1 without transmission).
inline float transmission_diffuse_weight(const BsdfLayers& l) {
  return (1.f - l.transmission.weight) * (1.f - l.diffuse_transmission.weight);
}

// The base (base_surface_bsdf_*: the plain BSDF through the shading-normal mode, its diffuse
// already scaled by diffuse_weight) plus the transmission lobes of the header comment. The lobes
// act on the shading normal: the mapped normal (the microsurface's facet ωp in the matte and
// schussler modes, the frame's z in the others), or the unperturbed one where the viewer is below
// the facet. One-sample MIS over {base, btdf, diffuse transmission}: u_layer chooses, by weights
// from the Fresnel at wo, and the pdf is the exact mixture of the three densities.
Vec3f dielectric_base_eval_pdf(const SurfaceBsdfView& b, Vec3f wi, float* pdf);
std::optional<BsdfSample> dielectric_base_sample(const SurfaceBsdfView& b, Vec3f u, Vec2f u_walk, float u_layer);

}  // namespace relief
