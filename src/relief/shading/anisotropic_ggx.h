// Anisotropic GGX (KHR_materials_anisotropy): the base's specular microfacet lobe with different
// roughnesses along and across a direction in the surface plane, for shading points whose
// BsdfParams::layers.anisotropy.strength > 0 (bsdf.cpp takes this path only there; the isotropic
// lobe is untouched).
//
//  - KHR_materials_anisotropy, "Implementation": α_t = mix(α, 1, strength²) along the anisotropy
//    direction, α_b = α across it (α = roughness²), so strength 0 is the isotropic lobe and
//    strength 1 stretches the microfacet slopes fully along the direction (a highlight elongated
//    across it, as brushed metal's streaks across the brushing).
//  - Heitz 2014, "Understanding the Masking-Shadowing Function in Microfacet-Based BRDFs" (JCGT 3(2)),
//    §5.3 (anisotropic distributions, stretched coordinates): D(m) = 1 / (π α_t α_b
//    (x²/α_t² + y²/α_b² + z²)²) for unit m with (x, y) along (t, b), and Smith Λ(ω) =
//    (-1 + sqrt(1 + (α_t² x² + α_b² y²) / z²)) / 2, i.e. the isotropic Λ with α² (x² + y²)
//    replaced by α_t² x² + α_b² y² — the same "Smith root" form bsdf.cpp uses.
//  - Heitz 2018, "Sampling the GGX Distribution of Visible Normals" (JCGT 7(4)): the sampling
//    routine takes α_x ≠ α_y by stretching with (α_x, α_y) (bsdf.h's two-alpha ggx_sample_vndf).
//
// Everything is in the local shading frame (z = the facet normal the lobe sits on); the anisotropy
// frame is t = (d.x, d.y, 0), b = z × t for the unit direction d of AnisotropyParams.
#pragma once

#include "relief/math/frame.h"
#include "relief/math/vec.h"
#include "relief/shading/bsdf_layers.h"

namespace relief {

// The lobe's parameters: the two roughnesses and the direction (dir_x, dir_y: unit, local xy
// plane). No default member initialisers: BsdfLobes holds one for every material and sets it only
// where the lobe is anisotropic, so that other materials pay no stores for it.
struct AnisotropicGgx {
  float alpha_t, alpha_b;
  float dir_x, dir_y;
};

// α_t = mix(α, 1, strength²), α_b = α (KHR_materials_anisotropy); α = ggx_alpha(roughness).
AnisotropicGgx anisotropic_ggx(float alpha, const AnisotropyParams& a);

// ω in the anisotropy frame (x along d, y along z × d, z unchanged).
inline Vec3f to_anisotropy_frame(const AnisotropicGgx& g, Vec3f w) {
  return {w.x * g.dir_x + w.y * g.dir_y, w.y * g.dir_x - w.x * g.dir_y, w.z};
}
inline Vec3f from_anisotropy_frame(const AnisotropicGgx& g, Vec3f w) {
  return {w.x * g.dir_x - w.y * g.dir_y, w.x * g.dir_y + w.y * g.dir_x, w.z};
}

// sqrt(α_t² x² + α_b² y² + z²) (x, y in the anisotropy frame): Λ(ω) = (root / |z| - 1) / 2.
float anisotropic_ggx_smith_root(const AnisotropicGgx& g, Vec3f w);
float anisotropic_ggx_d(const AnisotropicGgx& g, Vec3f m);   // D(m), m not necessarily unit
float anisotropic_ggx_g1(const AnisotropicGgx& g, Vec3f w);  // 1 / (1 + Λ(ω))
// D_wo(m) = G1(wo) max(0, wo·m) D(m) / wo.z (Heitz 2018, eq. 1).
float anisotropic_ggx_vndf_pdf(const AnisotropicGgx& g, Vec3f wo, Vec3f m);
// A visible normal for wo (u1, u2 in [0, 1)): Heitz 2018's routine in the anisotropy frame.
Vec3f anisotropic_ggx_sample_vndf(const AnisotropicGgx& g, Vec3f wo, float u1, float u2);

// The direction as a lobe sitting on a tilted facet sees it (the microfacet shading-normal modes
// evaluate the base on the facet ωp, microfacet_normal_mapping.h): d (in the unperturbed frame's xy
// plane) projected onto the facet's plane, d - (d·ωp) ωp, normalised and written in the facet's
// frame `facet` (n = ωp). The tangent frame's direction thus follows the mapped normal, as
// KHR_materials_anisotropy asks (its direction is re-orthogonalised against the shading normal).
// A direction along ωp (a 90° facet tilted exactly toward d) keeps the facet's own t axis.
Vec2f anisotropy_direction_on_facet(Vec2f d, const Frame& facet);

}  // namespace relief
