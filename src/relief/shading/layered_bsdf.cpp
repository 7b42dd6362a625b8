// The layered glTF BSDF; see layered_bsdf.h.
//
// Structure (glTF's material model: KHR_materials_clearcoat "Layering", KHR_materials_sheen
// "Albedo-scaling technique"), every lobe in the local shading frame:
//
//   f = k(wo) f_coat + (1 - k(wo)) (sheenColor f_sheen + s(wo, wi) f_base),   k(wo) = clearcoat F(|wo·nc|)
//
//   f_coat  clearcoat_lobe.h: GGX, IOR 1.5, the coat's roughness and normal nc (no Fresnel in it)
//   f_sheen sheen_lobe.h: Charlie, around the base's shading normal ns
//   f_base  the metallic-roughness BSDF through the shading-normal mode (base_surface_bsdf_*),
//           whose dielectric part is where transmission and diffuse transmission go (base_stack_*)
//
// The coat is the extension's formula as written: KHR_materials_clearcoat ("Layering", fresnel_coat)
//   coated_material = mix(material, clearcoat_brdf, clearcoat · clearcoat_fresnel),
//   clearcoat_fresnel = 0.04 + (1 - 0.04) (1 - |V·Nc|)^5     (clearcoat_lobe.h's clearcoat_fresnel)
// with V = wo. Energy: the coat reflects clearcoat F E_coat(wo) ≤ clearcoat F and the layers
// beneath get 1 - clearcoat F of their albedo, so coat over a lossless base is ≤ 1, not 1 (the
// attenuation is the extension's shortcut: no refraction, no internal reflection;
// tools/material_furnace.h measures it).
// Reciprocity: the weight depends on the view only (the extension is written for a rasteriser,
// where V is the eye), so with a coat f(wo, wi) ≠ f(wi, wo) by the factor difference
// |k(wo) - k(wi)| (the coat lobe and the rest are each reciprocal; layered_bsdf_test checks both).
// Symmetric variants were tried and measured with the furnace: the coat weight and the attenuation
// both clearcoat · max(F(wo), F(wi)) gave albedos above 1 (1.013 at a grazing view of a
// roughness-0.3 coat over white Lambert); min for the coat weight and max for the attenuation, or
// Appendix B's microfacet Fresnel F(wo·h) in the coat lobe, stay ≤ 1 but lose about half the light
// at grazing views (albedo 0.50–0.52 at cos θo = 0.1, roughness 0.6, against 0.93 with the formula
// as written). The path tracer needs no reciprocity (MIS uses the densities the samplers draw
// from), so the extension's formula stands.
//
// The sheen. KHR_materials_sheen: sheen_material = sheen_brdf + material · sheen_albedo_scaling,
//   s(wo, wi) = min(1 - max(sheenColor) E(|wo·ns|), 1 - max(sheenColor) E(|wi·ns|))
// with E the sheen's directional albedo (sheen_lobe.h's table), the extension's own reciprocal form.
//
// Sampling: one-sample MIS over the three lobes (Veach 1997, §9.2.4, the one-sample model), the
// lobe chosen by u_layer with probabilities that depend on wo only (each lobe's estimated share of
// the reflected energy, floored so that a faint coat highlight still gets samples); the density
// returned by evaluation and sampling is the exact mixture Σ q_k pdf_k(wi), so the path tracer's
// MIS sees the density the sampler draws from. A Dirac event of the base (the schussler mode's
// mirror) passes through with its weight scaled by the layers' attenuation.
#include "relief/shading/layered_bsdf.h"

#include <algorithm>
#include <cmath>

#include "relief/shading/clearcoat_lobe.h"
#include "relief/shading/dielectric_btdf.h"
#include "relief/shading/sheen_lobe.h"

namespace relief {

namespace {

// Floors of the lobe-selection shares (they change the noise only, never the expectation).
constexpr float kMinCoatShare = 0.2f;    // of the coat's weight: smooth coats seen head-on (F = 0.04)
constexpr float kMinSheenShare = 0.05f;  // of max(sheenColor)
constexpr float kMinBaseShare = 0.05f;

// --- The base stack: the metallic-roughness base, whose dielectric part glTF splits further:
//   dielectric = fresnel_mix(specular_brdf, mix(mix(diffuse, diffuse_transmission), btdf, transmission))
// (KHR_materials_transmission and KHR_materials_diffuse_transmission). HOOK for the transmission
// lobes (shading/dielectric_btdf.h, shading/diffuse_transmission_lobe.h): the dielectric base's
// diffuse share is split into diffuse / diffuse transmission / specular transmission HERE, in these
// two functions and nowhere else; the layers above only see f_base, its density and its samples
// (wi may then lie below the horizon: the layers use |cos| for their attenuations and the sample
// value uses |wi.z|). Without those layers they are the plain base. The transmission lobes and
// their one-sample choice among base, btdf and diffuse transmission are dielectric_btdf.h's
// dielectric_base_*; u_base is the layer number rescaled to the base's share. ---
Vec3f base_stack_eval_pdf(const SurfaceBsdfView& b, Vec3f wi, float* pdf) {
  if (bsdf_transmits(*b.p)) return dielectric_base_eval_pdf(b, wi, pdf);
  return base_surface_bsdf_eval_pdf(b, wi, pdf);
}

std::optional<BsdfSample> base_stack_sample(const SurfaceBsdfView& b, Vec3f u, Vec2f u_walk, float u_base) {
  if (bsdf_transmits(*b.p)) return dielectric_base_sample(b, u, u_walk, u_base);
  return base_surface_bsdf_sample(b, u, u_walk);
}

// The base's shading normal in the local frame: the facet ωp of the microsurface modes (their frame
// is the unperturbed normal's), z for the others (their frame is the shading normal's).
Vec3f base_shading_normal(const ShadingNormalModel& m) {
  return uses_microsurface(m.mode) && !m.micro.flat ? m.micro.wp : Vec3f(0.f, 0.f, 1.f);
}

// The layers above the base, seen from one wo.
struct Layers {
  bool coat = false, sheen = false;
  ClearcoatLobe c;
  float coat_weight = 0, fresnel_o = 0;  // clearcoat, F(|wo·nc|)
  SheenLobe s;
  Vec3f sheen_color{0.f};
  float sheen_max = 0, sheen_roughness = 0, albedo_o = 0;  // max(sheenColor), E(|wo·ns|)
  Vec3f ns{0, 0, 1};
  float q_coat = 0, q_sheen = 0, q_base = 1;  // lobe-selection probabilities
};

float clamp01(float x) { return std::min(std::max(x, 0.f), 1.f); }

Layers layers_for(const SurfaceBsdfView& b) {
  const BsdfParams& p = *b.p;
  const Vec3f wo = b.v.wo;
  Layers L;
  L.coat_weight = clamp01(p.layers.clearcoat.weight);
  if (L.coat_weight > 0) {
    L.coat = true;
    L.c = clearcoat_lobe(p.layers.clearcoat, wo);
    L.fresnel_o = clearcoat_fresnel(dot(wo, p.layers.clearcoat.normal));
  }
  L.sheen_color = vmin(vmax(p.layers.sheen.color, Vec3f(0.f)), Vec3f(1.f));
  L.sheen_max = max_component(L.sheen_color);
  L.ns = base_shading_normal(*b.m);
  if (L.sheen_max > 0) {
    L.sheen = true;
    L.sheen_roughness = p.layers.sheen.roughness;
    L.s = sheen_lobe(p.layers.sheen, L.ns, wo);
    L.albedo_o = sheen_albedo(std::fabs(dot(wo, L.ns)), L.sheen_roughness);
  }
  // Selection: each lobe's estimated share of the light reflected toward wo.
  const float through_coat = 1.f - L.coat_weight * L.fresnel_o;
  const float a_coat = L.coat && L.c.valid ? L.coat_weight * std::max(L.fresnel_o, kMinCoatShare) : 0.f;
  const float a_sheen = L.sheen && L.s.valid ? through_coat * L.sheen_max * std::max(L.albedo_o, kMinSheenShare) : 0.f;
  const float base_albedo = clamp01(max_component(microfacet_reflectance_estimate(p, schlick_weight(clamp01(wo.z)))));
  const float a_base = through_coat * (1.f - L.sheen_max * L.albedo_o) * std::max(base_albedo, kMinBaseShare);
  const float sum = a_coat + a_sheen + a_base;
  if (sum > 0 && std::isfinite(sum)) {
    L.q_coat = a_coat / sum;
    L.q_sheen = a_sheen / sum;
    L.q_base = std::max(0.f, 1.f - L.q_coat - L.q_sheen);
  }
  return L;
}

// k(wo) and s(wo, wi) of the comment at the top.
float coat_mix(const Layers& L) { return L.coat ? L.coat_weight * L.fresnel_o : 0.f; }
float sheen_scale(const Layers& L, Vec3f wi) {
  if (!L.sheen) return 1.f;
  const float e_i = sheen_albedo(std::fabs(dot(wi, L.ns)), L.sheen_roughness);
  return std::max(0.f, std::min(1.f - L.sheen_max * L.albedo_o, 1.f - L.sheen_max * e_i));
}

// The coat and the sheen lie on their own normals n (nc; ns, which in the microsurface modes is the
// facet ωp, not the frame's z): their light arrives with the cosine wi·n, while the path tracer
// multiplies f by the local frame's cosine wi.z. So f carries (wi·n) / wi.z, and f |wi.z| is the
// lobe's own f (wi·n): its albedo stays the lobe's (≤ 1; with z instead, a coat normal tilted 0.4
// rad gave 1.05 under a white base). Only called where the lobe is non-zero (wi.z > 0, wi·n > 0).
float own_cosine(Vec3f wi, Vec3f n) { return dot(wi, n) / wi.z; }

Vec3f eval_layers(const SurfaceBsdfView& b, const Layers& L, Vec3f wi, float* pdf) {
  float pdf_base = 0.f;
  const Vec3f f_base = base_stack_eval_pdf(b, wi, &pdf_base);
  float density = L.q_base * pdf_base;
  Vec3f under = f_base * sheen_scale(L, wi);
  if (L.sheen) {
    float pdf_sheen = 0.f;
    const float f_sheen = sheen_eval_pdf(L.s, wi, &pdf_sheen);
    if (f_sheen > 0) under += L.sheen_color * (f_sheen * own_cosine(wi, L.ns));
    density += L.q_sheen * pdf_sheen;
  }
  Vec3f f = under;
  if (L.coat) {
    float pdf_coat = 0.f;
    const float f_coat = clearcoat_eval_pdf(L.c, wi, &pdf_coat);
    const float k = coat_mix(L);
    f = under * (1.f - k);
    if (f_coat > 0) f += Vec3f(k * f_coat * own_cosine(wi, b.p->layers.clearcoat.normal));
    density += L.q_coat * pdf_coat;
  }
  *pdf = density;
  return f;
}

}  // namespace

Vec3f layered_bsdf_eval_pdf(const SurfaceBsdfView& b, Vec3f wi, float* pdf) {
  return eval_layers(b, layers_for(b), wi, pdf);
}

std::optional<BsdfSample> layered_bsdf_sample(const SurfaceBsdfView& b, Vec3f u, Vec2f u_walk, float u_layer) {
  const Layers L = layers_for(b);
  const float uc = std::min(std::max(u_layer, 0.f), 1.f);
  std::optional<Vec3f> wi;
  if (uc < L.q_coat) {
    wi = clearcoat_sample(L.c, Vec2f(u.y, u.z));
  } else if (uc < L.q_coat + L.q_sheen) {
    wi = sheen_sample(L.s, Vec2f(u.y, u.z));
  } else {
    const float u_base = L.q_base > 0 ? std::min((uc - L.q_coat - L.q_sheen) / L.q_base, 0.99999994f) : 0.f;
    std::optional<BsdfSample> s = base_stack_sample(b, u, u_walk, std::max(u_base, 0.f));
    if (!s) return s;
    if (s->delta) {
      // A Dirac event of the base: only the base carries it, attenuated by the layers above,
      // chosen with probability q_base.
      if (!(L.q_base > 0)) return std::nullopt;
      s->value = s->value * ((1.f - coat_mix(L)) * sheen_scale(L, s->wi) / L.q_base);
      return s;
    }
    wi = s->wi;
  }
  if (!wi) return std::nullopt;
  float pdf = 0.f;
  const Vec3f f = eval_layers(b, L, *wi, &pdf);
  if (!(pdf > 0) || !std::isfinite(pdf)) return std::nullopt;
  BsdfSample s;
  s.wi = *wi;
  s.transmitted = wi->z < 0;  // only the base stack samples below the horizon (its transmission lobes)
  s.pdf = pdf;
  s.value = f * (std::fabs(wi->z) / pdf);
  return s;
}

}  // namespace relief
