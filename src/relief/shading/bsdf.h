// The glTF metallic-roughness BSDF: Lambertian diffuse + GGX microfacet specular (Smith
// height-correlated masking-shadowing, Schlick Fresnel), mixed by `metallic` as glTF 2.0 Appendix B
// describes, with KHR_materials_specular scaling the dielectric specular layer.
//
// Everything here works in the local shading frame: z is the shading normal, directions are unit
// vectors pointing away from the surface (wo toward the viewer, wi toward the light). The BSDF never
// sees a normal map or a tangent; ShadingFrame builds the frame.
#pragma once

#include <algorithm>
#include <cmath>
#include <optional>

#include "relief/math/vec.h"
#include "relief/shading/anisotropic_ggx.h"
#include "relief/shading/bsdf_layers.h"

namespace relief {

struct BsdfParams {
  Vec3f base_color{1, 1, 1};
  float metallic = 0;
  float roughness = 1;         // perceptual roughness; GGX alpha = roughness^2
  float specular = 1;          // KHR_materials_specular specularFactor (0 = pure diffuse dielectric)
  Vec3f specular_color{1, 1, 1};
  float ior = 1.5f;            // KHR_materials_ior (the dielectric's F0 = ((ior - 1) / (ior + 1))², 0.04 at 1.5)
  BsdfLayers layers;           // clearcoat, sheen, transmission, ... (bsdf_layers.h); none = the plain BSDF
  // The share of the dielectric's Fresnel-weighted base that stays Lambertian reflection: glTF's
  // mix(mix(diffuse, diffuse_transmission, dt), btdf, transmission) gives (1 - t)(1 - dt) to the
  // diffuse (render/shading_point.cpp sets it; the transmission lobes are dielectric_btdf.h and
  // diffuse_transmission_lobe.h). 1 = all of it: multiplying by 1 is exact, so images are as before.
  float diffuse_weight = 1;
};

struct BsdfSample {
  Vec3f wi;     // local frame
  Vec3f value;  // f(wo, wi) * |cos θi| / pdf: the path throughput factor
  float pdf = 0;
  bool delta = false;  // a specular (Dirac) event: `pdf` is meaningless, `value` is the weight
  // wi crosses the surface (a refraction or a diffuse transmission, dielectric_btdf.h): the path
  // tracer then wants wi below the geometric surface, where it wants a reflection's above it.
  bool transmitted = false;
};

// f(wo, wi), without the cosine. Zero when wo or wi is below the shading hemisphere (z <= 0).
Vec3f bsdf_eval(const BsdfParams& p, Vec3f wo, Vec3f wi);
// Solid-angle density with which bsdf_sample picks wi given wo.
float bsdf_pdf(const BsdfParams& p, Vec3f wo, Vec3f wi);
// bsdf_eval and bsdf_pdf together (bit-identical to the two calls, about half the work of both).
Vec3f bsdf_eval_pdf(const BsdfParams& p, Vec3f wo, Vec3f wi, float* pdf);
// bsdf_eval_pdf, and the Lambertian (diffuse) part of f in `diffuse` (f minus the specular lobes),
// for shading terms that act on the diffuse lobe only (shadow_terminator.h).
Vec3f bsdf_eval_pdf_diffuse(const BsdfParams& p, Vec3f wo, Vec3f wi, float* pdf, Vec3f* diffuse);
// Picks wi: the diffuse lobe by cosine sampling, the specular lobe by GGX visible normals
// (Heitz 2018, "Sampling the GGX Distribution of Visible Normals"). u in [0,1)^3; u.y chooses the
// lobe and, rescaled, samples the direction with u.z (u.x is unused).
std::optional<BsdfSample> bsdf_sample(const BsdfParams& p, Vec3f wo, Vec3f u);

// --- The same BSDF in parts, for a caller that evaluates one material at several direction pairs
// (microfacet_normal_mapping.cpp: up to four pairs made of two directions on each side). What
// depends on the material only (BsdfLobes) or on one direction only (BsdfDir; BsdfView for a wo) is
// computed once and shared among the pairs. Every value is the same expression, in the same order,
// as in bsdf_eval_pdf / bsdf_pdf / bsdf_sample, so the results are bit-identical to those calls.
struct BsdfLobes {
  Vec3f f0, f90;                     // dielectric Fresnel parameters (KHR_materials_specular)
  float metallic = 0, specular = 0;  // clamped to [0, 1]
  float alpha = 1, alpha2 = 1;       // GGX alpha (ggx_alpha) and its square
  float base_max = 0;                // max(max_component(base_color), 0): the diffuse lobe's weight
  // KHR_materials_anisotropy / KHR_materials_iridescence (BsdfParams::layers): `extended` sends
  // eval, pdf and sampling to bsdf.cpp's separate extended path; false (every material without
  // these layers) leaves the lobes above exactly as they were.
  bool extended = false;
  bool anisotropic = false;          // the specular lobe is anisotropic_ggx.h's, with `aniso`
  AnisotropicGgx aniso;              // set only where anisotropic (uninitialised otherwise: no cost)
};
BsdfLobes bsdf_lobes(const BsdfParams& p);

// sqrt(α² (x² + y²) + z²): the root in GGX's Smith Λ(w) (bsdf.cpp). Inline, as bsdf_dir, because
// the microfacet walk calls them per direction.
inline float ggx_smith_root(Vec3f w, float alpha2) { return std::sqrt(alpha2 * (w.x * w.x + w.y * w.y) + w.z * w.z); }

struct BsdfDir {
  Vec3f w{0, 0, 1};  // local frame
  float smith = 1;   // ggx_smith_root(w, α²)
};
inline BsdfDir bsdf_dir(const BsdfLobes& l, Vec3f w) { return {w, ggx_smith_root(w, l.alpha2)}; }

struct BsdfView : BsdfDir {  // a wo
  float ps = 0;  // probability that bsdf_sample picks the specular lobe (0 for wo below the horizon)
  float g1 = 0;  // ggx_g1(wo, alpha)
};
BsdfView bsdf_view(const BsdfParams& p, const BsdfLobes& l, Vec3f wo);

// bsdf_eval_pdf(p, o.w, i.w, pdf).
Vec3f bsdf_eval_pdf(const BsdfParams& p, const BsdfLobes& l, const BsdfView& o, const BsdfDir& i, float* pdf);
// bsdf_sample(p, o.w, u), for a caller that also evaluates at o (the path tracer's light sample).
std::optional<BsdfSample> bsdf_sample(const BsdfParams& p, const BsdfLobes& l, const BsdfView& o, Vec3f u);
// The direction bsdf_sample(p, o.w, u) returns (l and o made from p), without its f and value:
// nothing exactly where bsdf_sample returns nothing (wo or wi below the horizon, or a zero or
// non-finite pdf).
std::optional<Vec3f> bsdf_sample_direction(const BsdfLobes& l, const BsdfView& o, Vec3f u);

// Schlick's Fresnel weight (1 - c)^5 for c = cos θ in [0, 1], by multiplications (x² x² x).
inline float schlick_weight(float c) {
  const float x = 1.f - c, x2 = x * x;
  return x2 * x2 * x;
}

// KHR_materials_ior: the dielectric's F0 = ((ior - 1) / (ior + 1))², before KHR_materials_specular
// scales it; the literal 0.04 at the default 1.5, so that materials without the extension keep
// their bits (the formula rounds to 0.04000001 in float).
inline float dielectric_f0(float ior) {
  if (ior == 1.5f) return 0.04f;
  const float r = (ior - 1.f) / (ior + 1.f);
  return r * r;
}

// GGX alpha = roughness², clamped to [1e-3, 1] (inline: the path tracer and bsdf_lobes call it per vertex).
inline float ggx_alpha(float roughness) {
  constexpr float kMinAlpha = 1e-3f;
  const float r = std::min(std::max(roughness, 0.f), 1.f);
  return std::max(r * r, kMinAlpha);
}

// GGX pieces, exposed for tests.
float ggx_d(Vec3f m, float alpha);                     // normal distribution D(m)
float ggx_g1(Vec3f w, float alpha);                    // Smith masking for one direction
float ggx_vndf_pdf(Vec3f wo, Vec3f m, float alpha);    // D_wo(m) = G1(wo) max(0, wo·m) D(m) / wo.z
Vec3f ggx_sample_vndf(Vec3f wo, float alpha, float u1, float u2);
// Heitz 2018's routine with α_x along the frame's x axis and α_y along y (anisotropic_ggx.h);
// with α_x = α_y = α it is ggx_sample_vndf bit for bit.
Vec3f ggx_sample_vndf(Vec3f wo, float alpha_x, float alpha_y, float u1, float u2);

}  // namespace relief
