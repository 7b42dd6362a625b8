// The `matte` shading-normal mode (the default): microfacet-based normal mapping without a Dirac
// lobe. Built on Schüssler, Heitz, Hanika, Dachsbacher 2017, "Microfacet-based Normal Mapping for
// Robust Monte Carlo Path Tracing" (ACM TOG 36(6)), whose microsurface and walk are
// microfacet_normal_mapping.h (notation as there: ωg = z, ωp the perturbed facet, ωt the tangent
// facet, areas Ap = <ωp,ωg>, At = <ωt,ωg>, branch weights kp = λp(ωo), kt = λt(ωo) r(ωo)), and on
// the energy-compensation lobe of Kulla, Conty 2017, "Revisiting Physically Based Shading at
// Imageworks" (SIGGRAPH course, §"Energy compensation": f_ms = (1-E(ωo))(1-E(ωi)) / (π(1-E_avg))).
//
// Why: in Schüssler's model the light that meets the tangent facet and leaves without reaching ωp,
// a fraction m(ωo) = λt(ωo) (1 - r(ωo)) (microfacet_mirror_weight), leaves by a perfect mirror, a
// Dirac lobe. Light sampling cannot reach a Dirac lobe, so a small bright light seen in it is found
// by BSDF samples alone: glints on a Lambertian material and fireflies (49x flip's noise on a
// steep-bump Lambert sphere under a small quad light, brightest pixel 64 against 1.48). Here that
// energy leaves by a smooth lobe instead, as it would if the tangent facet were a rough diffuser:
//
//   f(ωo, ωi) = f_walk(ωo, ωi) + A min(m(ωo) m(ωi) / M, C / π),      M = ∫_H m(ω) <ω,ωg> dω
//
// f_walk: the four continuous terms of Schüssler's walk (microfacet_eval_pdf), unchanged.
//   Energy: ∫ A m(ωo) m(ωi) <ωi,ωg> / M dωi = A m(ωo), exactly the mirror's energy m(ωo) times A,
//   so with A = 1 the albedo of every ωo is Schüssler's (1 for an albedo-1 BSDF: the white furnace),
//   less what the cap C removes (below).
//   Reciprocity: the new term is symmetric in (ωo, ωi) (the cap too), and f_walk is reciprocal.
// The cap C = kMatteLobeCap = 4: the lobe is never brighter than C times a Lambertian of albedo A.
//   At small tilts m(ω) is non-zero only in a thin band of grazing directions and M ≈ π θp²/2 is
//   small, so m(ωo) m(ωi) / M reaches tens of times 1/π for grazing view and grazing light: a rim
//   light at silhouettes (bumpsphere's brightest pixel was 2.75x flip's, which the goal puts
//   at 2x). No reciprocal, non-negative lobe that returns exactly m(ωo) for every ωo avoids it (a
//   direction with m = 0 can neither send nor receive, so the band's energy stays in the band);
//   the cap trades that sliver of energy for the rim. Measured (relief furnace --spp 256, matte):
//   mean 1.0001, p5 0.9962, min 0.9792 with and without the cap (it binds on too few paths to
//   show); relief_bench --part efficiency, bumpsphere: brightest 3.33 → 2.26 (flip 1.21), noise
//   1.27x → 0.96x flip's; textured: noise 1.21x → 1.07x flip's, mean -0.4%. C = 3 gave the same
//   brightest pixel with the furnace's min at 0.957, C = 2.5 its min at 0.88.
//   No Dirac lobe, no black fringes (the energy stays), no leaks (zero below the horizon: m = 0).
// M in closed form: under a uniform sky of radiance 1, per unit geometric area, the flux that meets
//   the microsurface is π; the flux that meets ωp is π Ap (every direction of ωp's hemisphere sees
//   the sky, directly or through the mirror ωt — the walk's assumption), and the rest, the light
//   that touches ωt only, is ∫ m(ω) <ω,ωg> dω (each ω entering with <ω,ωg> dω leaves by the mirror
//   with probability m(ω)). So M = π (1 - Ap) = π At² / (1 + Ap) (the second form keeps precision
//   for small tilts). tests/matte_normal_mapping_test.cpp checks it by quadrature.
// A, the lobe's colour: one constant per shading point (a colour depending on ωo or ωi would break
//   the symmetry): the material's mean reflectance microfacet_reflectance_estimate(p, 1/21), the
//   mirror's tint averaged over cosine-weighted directions. 1 for a white Lambertian or an F = 1
//   conductor.
//   The lobe is matte whatever the material: on a smooth metal the tangent facet's share of the
//   light is blurred rather than mirrored, which is the price of having no Dirac lobe.
//   At a 90° tilt (ωt = ωg, m ≡ 1) the surface is a Lambertian of albedo A; at small tilts m is
//   non-zero only near grazing ωo and the mode is Schüssler's continuous walk.
//
// Sampling: the walk's first-facet choice keeps its three outcomes; the third, taken with
// probability m(ωo), now samples the matte lobe (no new sample dimensions: the walk's mirror
// branch used none of u: the first try's proposal uses u.y, u.z, its acceptance u_walk.x rescaled
// within the branch's interval). Its directions are drawn with density
// ∝ m(ω) <ω,ωg> by rejection: propose ω ∝ <ω,ωt>⁺ (a cosine lobe about ωt, density <ω,ωt>⁺/π) and
// accept with probability m(ω) <ω,ωg> / (At <ω,ωt>), which is at most 1 (where ω sees both facets
// <ω,ωg> = <ω,ωp> Ap + <ω,ωt> At, so m <ω,ωg> = λt (1-r)(pa + ta) = At <ω,ωt> (1-r); where ω does
// not see ωp, m = 1 and <ω,ωg> ≤ At <ω,ωt>), with proposals below the horizon rejected. One try
// accepts with probability a = M / (π At) = At / (1 + Ap) (tan(θp/2)); after kMatteTries failed tries
// the sample fails (the path ends). The density of a returned direction is then exactly
//   pdf_matte(ω) = (1 - (1-a)^K) m(ω) <ω,ωg> / M,
// closed form, and the mode's pdf is pdf_walk(ωi) + m(ωo) pdf_matte(ωi): what matte_eval_pdf
// returns is the density matte_sample draws from, so MIS uses the true pdf (as for Schüssler's
// mode). A matte sample's weight f cos / pdf is at most A / (1 - (1-a)^K) (A exactly at 90°).
// Tries after the first take their numbers from a hash of (u.y, u.z, try): deterministic per
// sample, so images stay the same for any thread count.
//
#pragma once

#include <optional>

#include "relief/shading/microfacet_normal_mapping.h"

namespace relief {

inline constexpr int kMatteTries = 8;
inline constexpr float kMatteLobeCap = 4.f;

// The matte lobe's shape min(m(ωo) m(ωi) / M, C / π) (A times it is the lobe), for norm = M.
float matte_lobe_shape(float m_o, float m_i, float norm);

// M = ∫_H m(ω) <ω,ωg> dω = π (1 - Ap) for the surface (0 when flat).
float matte_lobe_norm(const MicrofacetSurface& s);
// A: the lobe's colour for material p.
Vec3f matte_lobe_color(const BsdfParams& p);
// The matte lobe's sampling density pdf_matte(ω) (zero below the horizon or where flat).
float matte_lobe_pdf(const MicrofacetSurface& s, Vec3f w);

// f(ωo, ωi) (no cosine) and the density with which matte_sample draws ωi (it has no Dirac part).
// v: made from (p, s, ωo) as for microfacet_eval_pdf.
Vec3f matte_eval_pdf(const BsdfParams& p, const MicrofacetSurface& s, const MicrofacetView& v, Vec3f wi, float* pdf);
std::optional<BsdfSample> matte_sample(const BsdfParams& p, const MicrofacetSurface& s, const MicrofacetView& v,
                                       Vec3f u, Vec2f u_walk);

}  // namespace relief
