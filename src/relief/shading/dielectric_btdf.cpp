// The rough dielectric BTDF and the dielectric base with transmission; see dielectric_btdf.h.
//
// References (formulas re-derived from these; no code taken from other renderers):
//  - Walter, Marschner, Li, Torrance 2007, "Microfacet Models for Refraction through Rough
//    Surfaces" (EGSR): the refraction half vector (eq. 16), the Jacobian of the half-vector
//    transform for refraction (eq. 17) and reflection (eq. 14), the BTDF (eq. 21), the separable
//    Smith G (eq. 23), GGX's D and G1 (eqs. 33, 34).
//  - Heitz 2018, "Sampling the GGX Distribution of Visible Normals" (JCGT 7(4)): the facet m is
//    drawn from D_wo(m) = G1(wo) max(0, wo·m) D(m) / wo.z (bsdf.h, ggx_sample_vndf), and then
//    refracted (or, where it cannot refract, reflected) — the pdf of wi is D_wo(m) times the
//    Jacobian |∂m/∂wi|.
//  - Veach 1997, "Robust Monte Carlo Methods for Light Transport Simulation", §5.2: radiance
//    crossing into a medium of relative index η is scaled by η², so the radiance BTDF is Walter's
//    (written for quantities that do not scale) divided by η².
//  - KHR_materials_transmission / _volume / _ior / _diffuse_transmission: the layering of the
//    header comment; thin-walled surfaces do not refract; the base colour tints transmission.
#include "relief/shading/dielectric_btdf.h"

#include <algorithm>
#include <cmath>

#include "relief/math/distribution.h"
#include "relief/shading/diffuse_transmission_lobe.h"
#include "relief/shading/layered_bsdf.h"
#include "relief/shading/microfacet_normal_mapping.h"

namespace relief {

namespace {

float clamp01(float x) { return std::min(std::max(x, 0.f), 1.f); }
Vec3f flip_z(Vec3f w) { return {w.x, w.y, -w.z}; }
Vec3f reflect(Vec3f w, Vec3f n) { return n * (2.f * dot(w, n)) - w; }

// max over channels of Schlick's F = F0 + (F90 - F0) (1 - |c|)^5 (the base's Fresnel, bsdf.cpp):
// the share that reflects, the rest (1 - F) being what the transmission lobes get.
float fresnel_max(const DielectricBtdf& d, float c) {
  return max_component(d.f0 + (d.f90 - d.f0) * schlick_weight(clamp01(std::fabs(c))));
}

// Smith G1 of the side w lies on (the microsurface seen from below is the same heightfield:
// Walter eq. 34 depends on |tan θ| only; the χ+ sign conditions are checked by the callers).
float g1_either_side(Vec3f w, float alpha) { return ggx_g1(w.z >= 0 ? w : flip_z(w), alpha); }

// sin²θt = (1 - cos²θi) / η² ≥ 1: no refracted direction through a facet at cosine c (Snell).
bool total_internal_reflection(float c, float eta) { return 1.f - c * c >= eta * eta; }

bool index_matched(float eta) { return std::fabs(eta - 1.f) < kIndexMatchedEta; }

}  // namespace

Vec3f dielectric_btdf_eval_pdf(const DielectricBtdf& d, Vec3f wo, Vec3f wi, float* pdf) {
  *pdf = 0.f;
  if (!(wo.z > 0) || !(wi.z != 0) || !is_finite(wi)) return Vec3f(0.f);
  if (wi.z > 0) {
    // Total internal reflection of the transmitted share: facets h = the reflection half vector
    // (eq. 13) that cannot refract wo. Only where wi's side is the less dense (η < 1).
    if (d.thin_walled || !(d.eta < 1.f)) return Vec3f(0.f);
    const Vec3f h = normalize(wo + wi);
    const float c = dot(wo, h);
    if (!(c > 0) || !(dot(wi, h) > 0) || !total_internal_reflection(c, d.eta)) return Vec3f(0.f);
    *pdf = ggx_vndf_pdf(wo, h, d.alpha) / (4.f * c);  // the reflection Jacobian 1 / (4 |wo·h|), eq. 14
    const float g = ggx_g1(wo, d.alpha) * ggx_g1(wi, d.alpha);
    return Vec3f((1.f - fresnel_max(d, c)) * ggx_d(h, d.alpha) * g / (4.f * wo.z * wi.z));
  }
  if (d.thin_walled) {
    // The reflection lobe mirrored through the sheet: wi's mirror image wr above, h = half vector
    // of (wo, wr). Both faces of a thin sheet bend the light back: it leaves parallel, roughened.
    const Vec3f wr = flip_z(wi);
    const Vec3f h = normalize(wo + wr);
    const float c = dot(wo, h);
    if (!(c > 0) || !(dot(wr, h) > 0)) return Vec3f(0.f);
    *pdf = ggx_vndf_pdf(wo, h, d.alpha) / (4.f * c);
    const float g = ggx_g1(wo, d.alpha) * ggx_g1(wr, d.alpha);
    return d.tint * ((1.f - fresnel_max(d, c)) * ggx_d(h, d.alpha) * g / (4.f * wo.z * wr.z));
  }
  if (index_matched(d.eta)) return Vec3f(0.f);  // a Dirac event there (dielectric_btdf_sample)
  // Eq. 16: h_t = -(η_o wo + η_i wi), here in units of wo's index; on the side of the normal.
  Vec3f h = -(wo + wi * d.eta);
  const float len = length(h);
  if (!(len > 0)) return Vec3f(0.f);
  h = h / len;
  if (h.z < 0) h = -h;
  const float oh = dot(wo, h), ih = dot(wi, h);
  // χ+ of eq. 21: wo in front of the facet, wi behind it.
  if (!(oh > 0) || !(ih < 0)) return Vec3f(0.f);
  const float denom = oh + d.eta * ih;
  if (!(denom != 0)) return Vec3f(0.f);
  const float denom2 = denom * denom;
  // Eq. 17: |∂ω_h/∂ω_i| = η_i² |wi·h| / (η_o wo·h + η_i wi·h)².
  *pdf = ggx_vndf_pdf(wo, h, d.alpha) * d.eta * d.eta * std::fabs(ih) / denom2;
  // Eq. 21 divided by η² (radiance): |wi·h||wo·h| / (|wi.z||wo.z|) (1 - F) G D / (wo·h + η wi·h)².
  const float g = ggx_g1(wo, d.alpha) * g1_either_side(wi, d.alpha);
  const float f = oh * std::fabs(ih) / (wo.z * std::fabs(wi.z)) * (1.f - fresnel_max(d, oh)) * g * ggx_d(h, d.alpha) / denom2;
  return d.tint * f;
}

std::optional<BsdfSample> dielectric_btdf_sample(const DielectricBtdf& d, Vec3f wo, Vec2f u) {
  if (!(wo.z > 0)) return std::nullopt;
  const Vec3f m = ggx_sample_vndf(wo, d.alpha, sample_number(u.x), sample_number(u.y));
  const float c = dot(wo, m);
  if (!(c > 0)) return std::nullopt;
  BsdfSample s;
  if (!d.thin_walled && index_matched(d.eta)) {
    // No bending: straight through, the limit of Walter's weight (1 - F) G / (G1(wo) η²) at η = 1
    // (wi = -wo, whose G1 is wo's).
    s.wi = -wo;
    s.delta = true;
    s.transmitted = true;
    s.pdf = 1.f;
    s.value = d.tint * ((1.f - fresnel_max(d, c)) * ggx_g1(wo, d.alpha));
    return s;
  }
  Vec3f wi;
  if (d.thin_walled) {
    wi = flip_z(normalize(reflect(wo, m)));
    s.transmitted = true;
  } else {
    const float sin2_t = (1.f - c * c) / (d.eta * d.eta);
    if (sin2_t >= 1.f) {
      wi = normalize(reflect(wo, m));  // total internal reflection (the eval's wi.z > 0 branch)
    } else {
      // Snell at the facet: wt = -wo / η + (cos θi / η - cos θt) m.
      wi = normalize(wo * (-1.f / d.eta) + m * (c / d.eta - std::sqrt(1.f - sin2_t)));
      s.transmitted = true;
    }
  }
  if (s.transmitted ? !(wi.z < 0) : !(wi.z > 0)) return std::nullopt;  // the facet sent it to the wrong side
  float pdf = 0.f;
  const Vec3f f = dielectric_btdf_eval_pdf(d, wo, wi, &pdf);
  if (!(pdf > 0) || !std::isfinite(pdf)) return std::nullopt;
  s.wi = wi;
  s.pdf = pdf;
  s.value = f * (std::fabs(wi.z) / pdf);
  return s;
}

namespace {

// The transmission lobes at one shading point, seen from its wo.
struct TransmissionLobes {
  DielectricBtdf btdf;
  Frame frame;            // the lobes' frame in the local frame (z = the normal they act on)
  bool in_local = true;   // it is the local frame itself
  Vec3f wo;               // in the lobes' frame
  float w_t = 0, w_dt = 0;  // the lobes' weights: (1 - metallic) t, (1 - metallic)(1 - t) dt
  Vec3f dt_color;
  float p_base = 1, p_t = 0, p_dt = 0;  // one-sample MIS selection probabilities
};

TransmissionLobes transmission_lobes(const SurfaceBsdfView& b) {
  const BsdfParams& p = *b.p;
  const BsdfLobes& l = b.v.l;
  const ShadingNormalModel& m = *b.m;
  TransmissionLobes t;
  // The lobes act on the mapped normal: in the microsurface modes the facet ωp (the walk is a
  // reflection model; refraction through the facet is what a normal-mapped glass pane does), in
  // the others the frame's z, which is the mapped normal already. Where the viewer is below ωp
  // (grazing views of steep maps) the unperturbed normal takes over, so there is no black pixel.
  if (uses_microsurface(m.mode) && !m.micro.flat && dot(b.v.wo, m.micro.wp) > 0) {
    t.frame = m.micro.fp;
    t.in_local = false;
  }
  t.wo = t.in_local ? b.v.wo : t.frame.to_local(b.v.wo);
  t.btdf.alpha = l.alpha;
  const float ior = p.ior > 0 ? p.ior : 1.5f;
  t.btdf.eta = p.layers.transmission.from_inside ? 1.f / ior : ior;
  t.btdf.f0 = l.f0;
  t.btdf.f90 = l.f90;
  t.btdf.tint = vmax(p.base_color, Vec3f(0.f));
  t.btdf.thin_walled = p.layers.transmission.thin_walled;
  const float dielectric = 1.f - l.metallic;
  const float tw = clamp01(p.layers.transmission.weight), dtw = clamp01(p.layers.diffuse_transmission.weight);
  // On a tilted facet, only the light that reaches ωp (1 - m(ωo), matte_normal_mapping.h) meets the
  // transmitting facet; the tangent facet's share m stays with the walk's reflection, so reflection
  // and transmission together stay ≤ 1: (1 - m)(R_p + T_p) + m A.
  const float reach = t.in_local ? 1.f : 1.f - microfacet_mirror_weight(m.micro, b.v.wo);
  t.w_t = dielectric * tw * reach;
  t.w_dt = dielectric * (1.f - tw) * dtw * reach;
  t.dt_color = vmax(p.layers.diffuse_transmission.color, Vec3f(0.f));
  if (!(t.wo.z > 0)) return t;  // no transmission seen from below the lobes' horizon
  // Selection by each part's albedo estimate at wo (any positive probabilities are unbiased; the
  // pdf below is the exact mixture): the base reflects F and the diffuse share, the lobes 1 - F.
  const float fr = fresnel_max(t.btdf, t.wo.z);
  const float e_t = t.w_t * (1.f - fr) * std::max(max_component(t.btdf.tint), 1e-3f);
  const float e_dt = t.w_dt * (1.f - fr) * std::max(max_component(t.dt_color), 1e-3f);
  const float e_base = l.metallic + dielectric * (fr + (1.f - fr) * l.base_max);
  const float sum = e_base + e_t + e_dt;
  if (!(sum > 0)) return t;
  t.p_t = e_t / sum;
  t.p_dt = e_dt / sum;
  t.p_base = std::max(0.f, 1.f - t.p_t - t.p_dt);
  return t;
}

// The lobes' f (times their weights, converted to the local frame's cosine) and mixture density.
Vec3f lobes_eval_pdf(const TransmissionLobes& t, Vec3f wi, float* pdf_t, float* pdf_dt) {
  *pdf_t = *pdf_dt = 0.f;
  if (!(t.wo.z > 0)) return Vec3f(0.f);
  const Vec3f w = t.in_local ? wi : t.frame.to_local(wi);
  Vec3f f(0.f);
  if (t.w_t > 0) f += dielectric_btdf_eval_pdf(t.btdf, t.wo, w, pdf_t) * t.w_t;
  if (t.w_dt > 0) {
    // (1 - F) at the half vector of wo and wi's mirror image: symmetric in (wo, wi), so the lobe
    // stays reciprocal. Into (or out of) a volume it carries the same 1/η² radiance scaling as the
    // BTDF: otherwise light entering diffusely and leaving by refraction would gain η².
    const Vec3f h = normalize(t.wo + flip_z(w));
    const float scale = t.btdf.thin_walled ? 1.f : 1.f / (t.btdf.eta * t.btdf.eta);
    f += diffuse_transmission_eval_pdf(t.dt_color, t.wo, w, pdf_dt) * (t.w_dt * scale * (1.f - fresnel_max(t.btdf, dot(t.wo, h))));
  }
  // The lobes' energy is in their own frame (∫ f |w.z| dω); the path tracer multiplies by the
  // local frame's cosine |wi.z|, so f is rescaled by |w.z| / |wi.z| where the frames differ.
  if (!t.in_local) f = wi.z != 0 ? f * (std::fabs(w.z) / std::fabs(wi.z)) : Vec3f(0.f);
  return f;
}

}  // namespace

Vec3f dielectric_base_eval_pdf(const SurfaceBsdfView& b, Vec3f wi, float* pdf) {
  const TransmissionLobes t = transmission_lobes(b);
  float pdf_base = 0.f, pdf_t = 0.f, pdf_dt = 0.f;
  Vec3f f = base_surface_bsdf_eval_pdf(b, wi, &pdf_base);
  f += lobes_eval_pdf(t, wi, &pdf_t, &pdf_dt);
  *pdf = t.p_base * pdf_base + t.p_t * pdf_t + t.p_dt * pdf_dt;
  return f;
}

std::optional<BsdfSample> dielectric_base_sample(const SurfaceBsdfView& b, Vec3f u, Vec2f u_walk, float u_layer) {
  const TransmissionLobes t = transmission_lobes(b);
  const float uc = sample_number(u_layer);
  std::optional<BsdfSample> s;
  float chosen_p = t.p_base, chosen_w = 1.f;
  if (uc < t.p_base || !(t.p_t + t.p_dt > 0)) {
    s = base_surface_bsdf_sample(b, u, u_walk);
  } else {
    const bool btdf = uc < t.p_base + t.p_t;
    chosen_p = btdf ? t.p_t : t.p_dt;
    chosen_w = btdf ? t.w_t : t.w_dt;
    const Vec2f ud{u.y, u.z};
    s = btdf ? dielectric_btdf_sample(t.btdf, t.wo, ud) : diffuse_transmission_sample(t.dt_color, t.wo, ud);
    if (s && !t.in_local) s->wi = t.frame.to_world(s->wi);
  }
  if (!s) return s;
  if (s->delta) {
    // A Dirac event of one lobe: its weight over the probability of choosing it.
    if (!(chosen_p > 0)) return std::nullopt;
    s->value = s->value * (chosen_w / chosen_p);
    return s;
  }
  // One-sample MIS over the lobes: f of all of them over the mixture's density.
  float pdf = 0.f;
  const Vec3f f = dielectric_base_eval_pdf(b, s->wi, &pdf);
  if (!(pdf > 0) || !std::isfinite(pdf)) return std::nullopt;
  s->pdf = pdf;
  s->value = f * (std::fabs(s->wi.z) / pdf);
  return s;
}

}  // namespace relief
