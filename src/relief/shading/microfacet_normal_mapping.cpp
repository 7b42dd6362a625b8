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

// microfacet_g1, inlined where the walk uses it.
inline float g1_of(const MicrofacetSurface& s, Vec3f w) {
  if (!(w.z > 0)) return 0.f;
  float pa = 0;
  const float total = projected_area(s, w, &pa);
  return total > 0 ? std::min(1.f, w.z / total) : 0.f;
}

// The first-facet branches for one ωo: the weights of the two that continue on ωp, kp = λp(ωo) and
// kt = λt(ωo) r(ωo) (their sum is at most 1; the rest is the mirror lobe), and ωo'.
struct Branches {
  float kp = 0, kt = 0;
  Vec3f wo_t;
};

Branches branch_weights(const MicrofacetSurface& s, Vec3f wo) {
  Branches b;
  float pa = 0;
  const float total = projected_area(s, wo, &pa);
  const float lp = total > 0 ? pa / total : 1.f;
  b.kp = lp;
  b.wo_t = mirror_t(s, wo);
  const float lt = 1.f - lp;
  float r = 1.f;
  if (!(dot(wo, s.wp) > 0)) {
    r = 0.f;  // the reflected ray moves away from ωp
  } else if (!(b.wo_t.z > 0)) {
    // Only part of the ωt-reflected light reaches ωp: pa(ωo') / ta(ωo), where ta(ωo) > pa(ωo')
    // because <ωo',ωg> = pa(ωo') - ta(ωo) < 0.
    const float ta = std::max(dot(wo, s.wt), 0.f) * s.at;
    r = ta > 0 ? std::clamp(std::max(dot(b.wo_t, s.wp), 0.f) * s.ap / ta, 0.f, 1.f) : 0.f;
  }
  b.kt = lt * r;
  return b;
}

// The wrapped BSDF on ωp, with the terms each direction brings computed once however many of the
// walk's branches it is in: the material's lobes, ωo and ωo' as incoming directions on ωp (BsdfView)
// and ωi, ωi' as outgoing ones (BsdfDir), each moved into the facet frame once.
struct FacetBsdf {
  const BsdfParams& p;
  const MicrofacetSurface& s;
  const BsdfLobes& l;
  FacetBsdf(const BsdfParams& params, const MicrofacetSurface& surface, const BsdfLobes& lobes)
      : p(params), s(surface), l(lobes) {}
  BsdfView view(Vec3f w_in) const { return bsdf_view(p, l, s.fp.to_local(w_in)); }
  BsdfDir dir(Vec3f w_out) const { return bsdf_dir(l, s.fp.to_local(w_out)); }
  // f · <ω_out,ωp> and the pdf, both directions in the ωg frame.
  Vec3f eval(const BsdfView& in, const BsdfDir& out, float* pdf) const {
    const Vec3f f = bsdf_eval_pdf(p, l, in, out, pdf);
    return f * std::max(out.w.z, 0.f);
  }
};

// MicrofacetView::o for a non-flat surface, made on first use.
const BsdfView& wo_view(const FacetBsdf& fb, const MicrofacetView& v) {
  if (!v.o_ready) {
    v.o = fb.view(v.wo);
    v.o_ready = true;
  }
  return v.o;
}

// microfacet_eval_pdf for a non-flat surface and ωo, ωi above the horizon, with ωo's BsdfView and
// branches from `v`; `g1_wi`, when not negative, is g1_of(s, wi), which the caller already has.
//
// Two evaluations of the wrapped BSDF serve the four branches. The tangent facet's mirror
// ω ↦ ω' = ω - 2<ω,ωt>ωt is a reflection whose plane contains ωp (ωt ⊥ ωp): it keeps every
// direction's height <ω,ωp> and the angle between any two directions. The wrapped BSDF is isotropic
// about ωp: f and pdf depend on their directions only through those (the heights, and via the half
// vector h: h's height and <ωo,h>; D, G2, G1, Schlick F, the lobe probability and the cosine pdf are
// all functions of these, bsdf.cpp). So f(ωo', ωi') = f(ωo, ωi) and f(ωo', ωi) = f(ωo, ωi'), with the
// same for the pdf and the factor <ω_out,ωp>, and the header's sum of four terms is
//   E(ωo, ωi) (kp g_direct + kt g_via_t) + E(ωo, ωi') (kp g_via_t + kt g_direct),
// E(a, b) = f(a, b) <b,ωp> (and the pdf likewise). Exact in real arithmetic; in floats it differs
// from the four evaluations by rounding only.
// --- KHR_materials_anisotropy (an anisotropic lobe on ωp, anisotropic_ggx.h) ---
// The mirror symmetry that merges the four branches into two holds for BSDFs isotropic about ωp
// only; an anisotropic lobe's direction is mirrored too. So the four terms of the header, each
// with its own evaluation: kp [E(ωo,ωi) g_direct + E(ωo,ωi') g_via_t] + kt [E(ωo',ωi) g_direct +
// E(ωo',ωi') g_via_t]. Only lobes with BsdfLobes::anisotropic come here.
Vec3f eval_walk_anisotropic(const FacetBsdf& fb, const MicrofacetView& v, Vec3f wi, Vec3f wi_t, float g_direct,
                            float g_via_t, float* pdf) {
  Vec3f sum(0.f);
  float density = 0.f;
  auto add = [&](float k, float g, const BsdfView& in, Vec3f w_out) {
    if (!(k > 0 && g > 0)) return;
    float q = 0;
    const Vec3f fc = fb.eval(in, fb.dir(w_out), &q);
    sum += fc * (k * g);
    density += k * g * q;
  };
  if (v.kp > 0) {
    const BsdfView& in = wo_view(fb, v);
    add(v.kp, g_direct, in, wi);
    add(v.kp, g_via_t, in, wi_t);
  }
  if (v.kt > 0) {
    const BsdfView in_t = fb.view(v.wo_t);
    add(v.kt, g_direct, in_t, wi);
    add(v.kt, g_via_t, in_t, wi_t);
  }
  *pdf = density;
  return sum / wi.z;
}
// --- end KHR_materials_anisotropy ---

Vec3f eval_walk(const FacetBsdf& fb, const MicrofacetView& v, Vec3f wi, float* pdf, float g1_wi = -1.f) {
  const MicrofacetSurface& s = fb.s;
  const Vec3f wi_t = mirror_t(s, wi);
  const float g_direct = dot(wi, s.wp) > 0 ? (g1_wi >= 0 ? g1_wi : g1_of(s, wi)) : 0.f;  // leaves ωp toward ωi
  const float g_via_t = dot(wi_t, s.wp) > 0 ? 1.f - g1_of(s, wi_t) : 0.f;  // meets ωt, then ωi
  if (fb.l.anisotropic) [[unlikely]] return eval_walk_anisotropic(fb, v, wi, wi_t, g_direct, g_via_t, pdf);
  // A branch's weight k g; one with k or g not positive adds nothing.
  auto weight = [](float k, float g) { return k > 0 && g > 0 ? k * g : 0.f; };
  const float w_same = weight(v.kp, g_direct) + weight(v.kt, g_via_t);   // E(ωo, ωi) = E(ωo', ωi')
  const float w_cross = weight(v.kp, g_via_t) + weight(v.kt, g_direct);  // E(ωo, ωi') = E(ωo', ωi)
  Vec3f sum(0.f);
  float density = 0.f;
  if (w_same > 0 || w_cross > 0) {
    const BsdfView& in = wo_view(fb, v);
    auto add = [&](float w, Vec3f w_out) {
      if (!(w > 0)) return;
      float q = 0;
      const Vec3f fc = fb.eval(in, fb.dir(w_out), &q);
      sum += fc * w;
      density += w * q;
    };
    add(w_same, wi);
    add(w_cross, wi_t);
  }
  *pdf = density;
  return sum / wi.z;
}

// The colour of the light that leaves by the tangent facet's mirror: the paper's facet is a white
// mirror, which makes the flanks of bumps on dark or coloured materials reflect the environment
// unfiltered (bright rims). relief filters it by the wrapped material's reflectance at that angle
// (microfacet_reflectance_estimate at c = <ωo,ωt>). 1 for a white Lambertian or an F = 1 conductor
// (the furnaces are unchanged); it depends on ωo only through <ωo,ωt>, which the mirror preserves,
// so the Dirac lobe stays reciprocal.
Vec3f mirror_tint(const BsdfParams& p, float c) { return microfacet_reflectance_estimate(p, schlick_weight(std::clamp(c, 0.f, 1.f))); }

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

Vec3f microfacet_reflectance_estimate(const BsdfParams& p, float t) {
  const float m = std::clamp(p.metallic, 0.f, 1.f), sp = std::clamp(p.specular, 0.f, 1.f);
  const Vec3f f0d = vmin(p.specular_color * dielectric_f0(p.ior), Vec3f(1.f)) * sp;
  const Vec3f fd = f0d + (Vec3f(sp) - f0d) * t;
  // (diffuse_weight: what the transmission lobes leave to the diffuse; 1, exactly, without them.)
  const Vec3f dielectric = p.base_color * p.diffuse_weight * (1.f - max_component(fd)) + fd;
  const Vec3f fm = p.base_color + (Vec3f(1.f) - p.base_color) * t;
  return vmin(vmax(dielectric * (1.f - m) + fm * m, Vec3f(0.f)), Vec3f(1.f));
}

float microfacet_g1(const MicrofacetSurface& s, Vec3f w) { return g1_of(s, w); }

float microfacet_lambda_p(const MicrofacetSurface& s, Vec3f w) {
  float pa = 0;
  const float total = projected_area(s, w, &pa);
  return total > 0 ? pa / total : 1.f;
}

float microfacet_mirror_weight(const MicrofacetSurface& s, Vec3f wo) {
  if (s.flat || !(wo.z > 0)) return 0.f;
  const Branches b = branch_weights(s, wo);
  return std::max(0.f, 1.f - b.kp - b.kt);
}

MicrofacetView::MicrofacetView(const BsdfParams& p, const MicrofacetSurface& s, Vec3f w)
    : wo(w), l(bsdf_lobes(p)), o(s.flat ? bsdf_view(p, l, w) : BsdfView{}), o_ready(s.flat) {
  // KHR_materials_anisotropy: the lobe on ωp sees the direction projected onto ωp's plane.
  if (l.anisotropic && !s.flat) [[unlikely]] {
    const Vec2f d = anisotropy_direction_on_facet({l.aniso.dir_x, l.aniso.dir_y}, s.fp);
    l.aniso.dir_x = d.x;
    l.aniso.dir_y = d.y;
  }
  if (s.flat || !(w.z > 0)) return;  // (ωo below the horizon: no walk, eval and sample return nothing)
  const Branches b = branch_weights(s, w);
  kp = b.kp;
  kt = b.kt;
  wo_t = b.wo_t;
}

Vec3f microfacet_eval_pdf(const BsdfParams& p, const MicrofacetSurface& s, Vec3f wo, Vec3f wi, float* pdf) {
  return microfacet_eval_pdf(p, s, MicrofacetView(p, s, wo), wi, pdf);
}

Vec3f microfacet_eval_pdf(const BsdfParams& p, const MicrofacetSurface& s, const MicrofacetView& v, Vec3f wi, float* pdf) {
  if (s.flat) return bsdf_eval_pdf(p, v.l, v.o, bsdf_dir(v.l, wi), pdf);
  *pdf = 0.f;
  if (!(v.wo.z > 0) || !(wi.z > 0)) return Vec3f(0.f);
  return eval_walk(FacetBsdf(p, s, v.l), v, wi, pdf);
}

std::optional<BsdfSample> microfacet_sample(const BsdfParams& p, const MicrofacetSurface& s, Vec3f wo, Vec3f u,
                                            Vec2f u_walk) {
  return microfacet_sample(p, s, MicrofacetView(p, s, wo), u, u_walk);
}

std::optional<BsdfSample> microfacet_sample(const BsdfParams& p, const MicrofacetSurface& s, const MicrofacetView& v,
                                            Vec3f u, Vec2f u_walk) {
  if (s.flat) return bsdf_sample(p, v.l, v.o, u);
  const Vec3f wo = v.wo;
  if (!(wo.z > 0)) return std::nullopt;
  bool via_t = false;
  if (u_walk.x < v.kp) {
    // first meets ωp
  } else if (u_walk.x < v.kp + v.kt) {
    via_t = true;  // meets ωt, is reflected onto ωp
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
  const FacetBsdf fb(p, s, v.l);
  // Only the direction of the wrapped BSDF's sample is used: its f and pdf are not those of the
  // walk, whose own come from eval_walk (with ωo's view from v).
  const std::optional<Vec3f> inner = bsdf_sample_direction(v.l, via_t ? fb.view(v.wo_t) : wo_view(fb, v), u);
  if (!inner) return std::nullopt;
  Vec3f wi = normalize(s.fp.to_world(*inner));
  float g1_wi = g1_of(s, wi);  // escape probability; eval_walk's G1(ωi) while ωi stays as it is
  if (!(u_walk.y < g1_wi)) {
    wi = normalize(mirror_t(s, wi));  // meets ωt on the way out
    g1_wi = -1.f;
  }
  if (!(wi.z > 0)) return std::nullopt;
  BsdfSample out;
  out.wi = wi;
  // The walk's own f and pdf, so that they are microfacet_eval_pdf's bit for bit.
  const Vec3f f = eval_walk(fb, v, wi, &out.pdf, g1_wi);
  if (!(out.pdf > 0) || !std::isfinite(out.pdf)) return std::nullopt;
  out.value = f * (wi.z / out.pdf);
  return out;
}

}  // namespace relief
