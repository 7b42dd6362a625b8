// Microfacet-based normal mapping: Schüssler, Heitz, Hanika, Dachsbacher 2017, "Microfacet-based
// Normal Mapping for Robust Monte Carlo Path Tracing" (ACM TOG 36(6), SIGGRAPH Asia 2017).
//
// A wrapper around any BSDF (here the glTF metallic-roughness one) in the local frame of the
// *unperturbed* surface normal ωg (z = ωg). The perturbed normal ωp and its tangent facet ωt (in the
// plane of ωg and ωp, perpendicular to ωp, tilted the other way) form a microsurface whose mean
// normal is ωg: with facet areas Ap = <ωp,ωg>, At = <ωt,ωg> per unit of geometric area,
// Ap ωp + At ωt = ωg (dotting with ωp and ωt gives the areas), and Ap<ωp,ωg> + At<ωt,ωg> = 1.
// The BSDF sits on ωp; ωt is a perfect mirror (F = 1). The paper's quantities, with
// pa(ω) = <ω,ωp>⁺ Ap and ta(ω) = <ω,ωt>⁺ At the facets' projected areas toward ω:
//   λp(ω) = pa / (pa + ta), λt = 1 - λp      probability that a ray from ω first meets ωp / ωt
//   G1(ω) = min(1, <ω,ωg>⁺ / (pa + ta))       projected-area masking (1 when ω sees both facets)
// Light paths on this microsurface have at most three events, all of them closed form:
//   ωo → p → ωi                     λp(ωo) f(ωo, ωi) <ωi,ωp> G1(ωi)
//   ωo → p → t → ωi                 λp(ωo) f(ωo, ωi') <ωi',ωp> (1 - G1(ωi'))
//   ωo → t → p → ωi                 λt(ωo) r(ωo) f(ωo', ωi) <ωi,ωp> G1(ωi)
//   ωo → t → p → t → ωi             λt(ωo) r(ωo) f(ωo', ωi') <ωi',ωp> (1 - G1(ωi'))
//   ωo → t → (mirror) → reflect(ωo, ωt)   weight λt(ωo) (1 - r(ωo)): a Dirac lobe (its colour:
//                                          the material's reflectance estimate, see mirror_tint)
// (each divided by <ωi,ωg> to make f), where ω' = ω - 2<ω,ωt>ωt is ω mirrored by the tangent facet
// (an involution with unit Jacobian). A ray leaving ωp either escapes (probability G1) or meets ωt,
// after which it cannot meet ωp again (its ωp component is unchanged and positive); a ray reflected
// by ωt meets ωp (the paper's assumption) with r = 1, except where ωo' lies below the horizon:
// there only the fraction r = pa(ωo') / ta(ωo) of the ωt-reflected light can reach ωp — the value
// that makes the t→p term the exact reverse of the p→t term (reciprocity), the rest leaves as the
// mirror reflection. Where ωo does not see ωp at all (λp = 0, r = 0) the microsurface is a mirror.
//
// With this bookkeeping the model is energy conserving (an albedo-1 BSDF on ωp gives albedo 1:
// every event of the walk keeps or reflects all light) and reciprocal (the ωo → p → ωi term is
// symmetric and the middle two are each other's reverse; tested in microfacet_normal_mapping_test).
//
// Sampling is the paper's random walk (choose the first facet by projected area, reflect off ωt,
// sample the BSDF on ωp, escape with probability G1 or reflect off ωt), and since the walk has at
// most these five outcomes its density is the closed-form sum of the four continuous terms with
// the BSDF's own sampling pdf in place of f<ω,ωp>: microfacet_eval_pdf returns exactly the density
// microfacet_sample draws from (its continuous part), so MIS weights use the true sampling pdf.
#pragma once

#include <optional>

#include "relief/math/frame.h"
#include "relief/shading/bsdf.h"

namespace relief {

// The microsurface at a shading point: ωp in the ωg frame (unit, wp.z > 0).
struct MicrofacetSurface {
  Vec3f wp{0, 0, 1}, wt{1, 0, 0};
  float ap = 1, at = 0;  // facet areas <ωp,ωg>, <ωt,ωg>
  Frame fp;              // frame around ωp for the wrapped BSDF
  bool flat = true;      // ωp == ωg: the wrapper is the plain BSDF
};

// `wp` in the local ωg frame; a normal below the horizon is lifted to kMinPerturbedZ first.
MicrofacetSurface make_microfacet_surface(Vec3f wp);
inline constexpr float kMinPerturbedZ = 1e-3f;

// The wrapped material's reflectance, estimated from its lobe weights with the Schlick weight t:
// (1 - metallic) (base (1 - max F_d) + F_d) + metallic F_m, F = F0 + (F90 - F0) t (bsdf.cpp's
// Fresnel model), clamped to [0, 1]. t = (1 - c)^5 gives it at the cosine c (the mirror's colour);
// t = 1/21, the cosine-weighted hemispherical mean of (1 - c)^5 (2 ∫ (1-c)^5 c dc = 2 B(2,6)),
// gives the material's mean (the matte mode's redistribution lobe, matte_normal_mapping.h).
Vec3f microfacet_reflectance_estimate(const BsdfParams& p, float t);

// Projected-area masking and the first-facet probability (exposed for tests).
float microfacet_g1(const MicrofacetSurface& s, Vec3f w);
float microfacet_lambda_p(const MicrofacetSurface& s, Vec3f w);
// The weight of the Dirac (mirror) lobe for ωo: λt(ωo) (1 - r(ωo)).
float microfacet_mirror_weight(const MicrofacetSurface& s, Vec3f wo);

// f(ωo, ωi) of the microsurface (without the cosine <ωi,ωg>) and the density of its continuous
// sampled part. Zero for ωo or ωi below the horizon. No randomness.
Vec3f microfacet_eval_pdf(const BsdfParams& p, const MicrofacetSurface& s, Vec3f wo, Vec3f wi, float* pdf);

// The random walk. u: the wrapped BSDF's three numbers; u_walk: (first facet, escape).
// A Dirac event comes back with delta = true and the mirror's colour as its value: 1 for white
// materials (the paper's white mirror), otherwise filtered by the material (see mirror_tint).
std::optional<BsdfSample> microfacet_sample(const BsdfParams& p, const MicrofacetSurface& s, Vec3f wo, Vec3f u,
                                            Vec2f u_walk);

// What microfacet_eval_pdf and microfacet_sample compute from (p, s, ωo) alone, for a caller that
// evaluates and samples at the same ωo (the path tracer's light sample and BSDF sample at one
// vertex): made once, it gives both bit-identical results with that work done once.
struct MicrofacetView {
  MicrofacetView(const BsdfParams& p, const MicrofacetSurface& s, Vec3f wo);  // (built in place: no copies)
  Vec3f wo;       // ωo in the ωg frame
  BsdfLobes l;    // the wrapped material's lobes
  // ωo as the wrapped BSDF sees it: in the ωp frame (the ωg frame where s is flat). Where s is not
  // flat it is made on first use (o_ready): a vertex whose walk leaves by the mirror lobe, without
  // a light sample to evaluate, never needs it.
  mutable BsdfView o;
  mutable bool o_ready = false;
  // The first-facet branches (not flat, ωo above the horizon): kp = λp(ωo) continues on ωp,
  // kt = λt(ωo) r(ωo) is reflected by ωt onto ωp (the rest is the mirror lobe); wo_t = ωo'.
  float kp = 0, kt = 0;
  Vec3f wo_t;
};
// microfacet_eval_pdf(p, s, v.wo, wi, pdf) and microfacet_sample(p, s, v.wo, u, u_walk), v made
// from (p, s).
Vec3f microfacet_eval_pdf(const BsdfParams& p, const MicrofacetSurface& s, const MicrofacetView& v, Vec3f wi, float* pdf);
std::optional<BsdfSample> microfacet_sample(const BsdfParams& p, const MicrofacetSurface& s, const MicrofacetView& v,
                                            Vec3f u, Vec2f u_walk);

}  // namespace relief
