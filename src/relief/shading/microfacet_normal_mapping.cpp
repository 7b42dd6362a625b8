// Microfacet-based normal mapping (Schüssler et al. 2017); the model and its derivation are in the
// header. Written from the paper; no code taken from other renderers.
#include "relief/shading/microfacet_normal_mapping.h"

#include <algorithm>
#include <cmath>

namespace relief {

namespace {

// ω mirrored by the tangent facet, seen from the facet it travels to: ω - 2<ω,ωt>ωt.
Vec3f mirror_t(const MicrofacetSurface& s, Vec3f w) { return w - s.wt * (2.f * dot(w, s.wt)); }

// pa + ta: the microsurface's projected area toward ω (≥ <ω,ωg> for ω above the horizon).
float projected_area(const MicrofacetSurface& s, Vec3f w, float* pa) {
  *pa = std::max(dot(w, s.wp), 0.f) * s.ap;
  return *pa + std::max(dot(w, s.wt), 0.f) * s.at;
}

// The weights of the two first-facet branches that continue on ωp: kp = λp(ωo), kt = λt(ωo) r(ωo).
// Their sum is at most 1; the rest is the mirror lobe. `wo_t` gets ωo'.
void branch_weights(const MicrofacetSurface& s, Vec3f wo, float* kp, float* kt, Vec3f* wo_t) {
  float pa = 0;
  const float total = projected_area(s, wo, &pa);
  const float lp = total > 0 ? pa / total : 1.f;
  *kp = lp;
  *wo_t = mirror_t(s, wo);
  const float lt = 1.f - lp;
  float r = 1.f;
  if (!(dot(wo, s.wp) > 0)) {
    r = 0.f;  // the reflected ray moves away from ωp
  } else if (!(wo_t->z > 0)) {
    // Only part of the ωt-reflected light reaches ωp: pa(ωo') / ta(ωo), where ta(ωo) > pa(ωo')
    // because <ωo',ωg> = pa(ωo') - ta(ωo) < 0.
    const float ta = std::max(dot(wo, s.wt), 0.f) * s.at;
    r = ta > 0 ? std::clamp(std::max(dot(*wo_t, s.wp), 0.f) * s.ap / ta, 0.f, 1.f) : 0.f;
  }
  *kt = lt * r;
}

// The wrapped BSDF on ωp: f · <ω_in,ωp> and the pdf, both directions in the ωg frame.
Vec3f on_facet(const BsdfParams& p, const MicrofacetSurface& s, Vec3f w_in, Vec3f w_out, float* pdf) {
  const Vec3f a = s.fp.to_local(w_in), b = s.fp.to_local(w_out);
  const Vec3f f = bsdf_eval_pdf(p, a, b, pdf);
  return f * std::max(b.z, 0.f);
}

// The colour of the light that leaves by the tangent facet's mirror: the paper's facet is a white
// mirror, which makes the flanks of bumps on dark or coloured materials reflect the environment
// unfiltered (bright rims). relief filters it by the wrapped material's reflectance at that angle,
// estimated from its lobe weights: (1 - metallic) (base (1 - max F_d) + F_d) + metallic F_m with
// the Schlick terms at c = <ωo,ωt> (bsdf.cpp's Fresnel model). 1 for a white Lambertian or an
// F = 1 conductor (the furnaces are unchanged); it depends on ωo only through <ωo,ωt>, which the
// mirror preserves, so the Dirac lobe stays reciprocal.
Vec3f mirror_tint(const BsdfParams& p, float c) {
  const float m = std::clamp(p.metallic, 0.f, 1.f), sp = std::clamp(p.specular, 0.f, 1.f);
  const float t = std::pow(1.f - std::clamp(c, 0.f, 1.f), 5.f);
  const Vec3f f0d = vmin(p.specular_color * 0.04f, Vec3f(1.f)) * sp;
  const Vec3f fd = f0d + (Vec3f(sp) - f0d) * t;
  const Vec3f dielectric = p.base_color * (1.f - max_component(fd)) + fd;
  const Vec3f fm = p.base_color + (Vec3f(1.f) - p.base_color) * t;
  return vmin(vmax(dielectric * (1.f - m) + fm * m, Vec3f(0.f)), Vec3f(1.f));
}

}  // namespace

MicrofacetSurface make_microfacet_surface(Vec3f wp) {
  MicrofacetSurface s;
  if (!(wp.z < 1.f - 1e-6f) || !is_finite(wp)) return s;  // flat (or garbage): the plain BSDF
  if (wp.z < kMinPerturbedZ) {
    // Below (or on) the horizon: keep the azimuth, lift to the lowest admissible height.
    const float h = std::sqrt(wp.x * wp.x + wp.y * wp.y);
    if (!(h > 0)) return s;
    const float sin_t = std::sqrt(1.f - kMinPerturbedZ * kMinPerturbedZ);
    wp = {wp.x / h * sin_t, wp.y / h * sin_t, kMinPerturbedZ};
  }
  const float sin_p = std::sqrt(wp.x * wp.x + wp.y * wp.y);
  if (!(sin_p > 1e-6f)) return s;
  s.flat = false;
  s.wp = wp;
  // ωt = (-cosθp cosφ, -cosθp sinφ, sinθp): perpendicular to ωp, in the plane of ωg and ωp.
  s.wt = {-wp.x / sin_p * wp.z, -wp.y / sin_p * wp.z, sin_p};
  s.ap = wp.z;
  s.at = sin_p;
  s.fp.n = wp;
  s.fp.t = s.wt;
  s.fp.b = cross(wp, s.wt);
  return s;
}

float microfacet_g1(const MicrofacetSurface& s, Vec3f w) {
  if (!(w.z > 0)) return 0.f;
  float pa = 0;
  const float total = projected_area(s, w, &pa);
  return total > 0 ? std::min(1.f, w.z / total) : 0.f;
}

float microfacet_lambda_p(const MicrofacetSurface& s, Vec3f w) {
  float pa = 0;
  const float total = projected_area(s, w, &pa);
  return total > 0 ? pa / total : 1.f;
}

float microfacet_mirror_weight(const MicrofacetSurface& s, Vec3f wo) {
  if (s.flat || !(wo.z > 0)) return 0.f;
  float kp, kt;
  Vec3f wo_t;
  branch_weights(s, wo, &kp, &kt, &wo_t);
  return std::max(0.f, 1.f - kp - kt);
}

Vec3f microfacet_eval_pdf(const BsdfParams& p, const MicrofacetSurface& s, Vec3f wo, Vec3f wi, float* pdf) {
  if (s.flat) return bsdf_eval_pdf(p, wo, wi, pdf);
  *pdf = 0.f;
  if (!(wo.z > 0) || !(wi.z > 0)) return Vec3f(0.f);
  float kp, kt;
  Vec3f wo_t;
  branch_weights(s, wo, &kp, &kt, &wo_t);
  const Vec3f wi_t = mirror_t(s, wi);
  const float g_direct = dot(wi, s.wp) > 0 ? microfacet_g1(s, wi) : 0.f;  // leaves ωp toward ωi
  const float g_via_t = dot(wi_t, s.wp) > 0 ? 1.f - microfacet_g1(s, wi_t) : 0.f;  // meets ωt, then ωi
  Vec3f sum(0.f);
  float density = 0.f;
  auto add = [&](float k, Vec3f w_in, Vec3f w_out, float g) {
    if (!(k > 0) || !(g > 0)) return;
    float q = 0;
    const Vec3f fc = on_facet(p, s, w_in, w_out, &q);
    sum += fc * (k * g);
    density += k * g * q;
  };
  add(kp, wo, wi, g_direct);
  add(kp, wo, wi_t, g_via_t);
  add(kt, wo_t, wi, g_direct);
  add(kt, wo_t, wi_t, g_via_t);
  *pdf = density;
  return sum / wi.z;
}

std::optional<BsdfSample> microfacet_sample(const BsdfParams& p, const MicrofacetSurface& s, Vec3f wo, Vec3f u,
                                            Vec2f u_walk) {
  if (s.flat) return bsdf_sample(p, wo, u);
  if (!(wo.z > 0)) return std::nullopt;
  float kp, kt;
  Vec3f wo_t;
  branch_weights(s, wo, &kp, &kt, &wo_t);
  Vec3f w_in;
  if (u_walk.x < kp) {
    w_in = wo;  // first meets ωp
  } else if (u_walk.x < kp + kt) {
    w_in = wo_t;  // meets ωt, is reflected onto ωp
  } else {
    // Meets ωt and leaves by mirror reflection: the Dirac lobe, chosen with exactly its weight.
    BsdfSample d;
    d.wi = normalize(s.wt * (2.f * dot(wo, s.wt)) - wo);
    if (!(d.wi.z > 0)) return std::nullopt;
    d.value = mirror_tint(p, dot(wo, s.wt));
    d.pdf = 0.f;
    d.delta = true;
    return d;
  }
  std::optional<BsdfSample> inner = bsdf_sample(p, s.fp.to_local(w_in), u);
  if (!inner) return std::nullopt;
  Vec3f wi = normalize(s.fp.to_world(inner->wi));
  if (!(u_walk.y < microfacet_g1(s, wi))) wi = normalize(mirror_t(s, wi));  // meets ωt on the way out
  if (!(wi.z > 0)) return std::nullopt;
  BsdfSample out;
  out.wi = wi;
  const Vec3f f = microfacet_eval_pdf(p, s, wo, wi, &out.pdf);
  if (!(out.pdf > 0) || !std::isfinite(out.pdf)) return std::nullopt;
  out.value = f * (wi.z / out.pdf);
  return out;
}

}  // namespace relief
