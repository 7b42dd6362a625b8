// The glTF metallic-roughness BSDF; see bsdf.h.
//
// References (formulas re-derived from these, no code taken from other renderers):
//  - glTF 2.0 specification, Appendix B "BRDF Implementation": metal_brdf = specular_brdf * Schlick
//    Fresnel with F0 = baseColor; dielectric_brdf = Fresnel mix of a Lambertian base over the specular
//    layer; material = mix(dielectric_brdf, metal_brdf, metallic); alpha = roughness^2.
//  - KHR_materials_specular, "Implementation": the dielectric layer uses
//      F0 = min(((ior-1)/(ior+1))^2 * specularColor, 1) * specular,  F90 = specular   (ior = 1.5, so
//      ((ior-1)/(ior+1))^2 = 0.04)
//      dielectric_brdf = (1 - max_value(F)) * diffuse_brdf + F * specular_brdf
//    which equals the extension's fresnel_mix, (1 - specular * max_value(F_schlick(f0,1))) * base +
//    specular * F_schlick(f0,1) * layer, because Schlick is linear in (F0, F90).
//  - Walter et al. 2007, "Microfacet Models for Refraction through Rough Surfaces": GGX D(m) and the
//    microfacet reflection BRDF D G F / (4 |wo.n| |wi.n|).
//  - Heitz 2014, "Understanding the Masking-Shadowing Function in Microfacet-Based BRDFs" (JCGT 3(2)):
//    Smith Λ for GGX, G1 = 1 / (1 + Λ) and the *height-correlated* G2 = 1 / (1 + Λ(wo) + Λ(wi)),
//    which is what this file uses (not the separable G1 G1 product).
//  - Heitz 2018, "Sampling the GGX Distribution of Visible Normals" (JCGT 7(4)): D_wo(m) and the
//    sampling routine (stretch, sample a projected hemisphere, unstretch).
#include "relief/shading/bsdf.h"

#include <algorithm>
#include <cmath>

#include "relief/math/distribution.h"

namespace relief {

namespace {

constexpr float kMinAlpha = 1e-3f;
// Dielectric F0 for ior 1.5: ((1.5 - 1) / (1.5 + 1))^2.
constexpr float kDielectricF0 = 0.04f;

float clamp01(float x) { return std::min(std::max(x, 0.f), 1.f); }

float pow5(float x) {
  float x2 = x * x;
  return x2 * x2 * x;
}

// Schlick's approximation with an explicit F90 (KHR_materials_specular):
// F = F0 + (F90 - F0) (1 - |v·h|)^5.
Vec3f fresnel_schlick(Vec3f f0, Vec3f f90, float v_dot_h) {
  const float t = pow5(1.f - clamp01(std::fabs(v_dot_h)));
  return f0 + (f90 - f0) * t;
}

// sqrt(alpha^2 (x^2 + y^2) + z^2): the common factor of GGX's Smith Λ. With it
// Λ(w) = (s / |w.z| - 1) / 2 (Heitz 2014, eq. 72 in tan form: (-1 + sqrt(1 + α² tan²θ)) / 2).
float smith_root(Vec3f w, float alpha2) {
  return std::sqrt(alpha2 * (w.x * w.x + w.y * w.y) + w.z * w.z);
}

// Height-correlated G2 divided by the BRDF denominator 4 |wo.z| |wi.z| (the "visibility" term):
//   G2 / (4 zo zi) = 1 / (4 zo zi (1 + Λo + Λi)),  1 + Λo + Λi = (so/zo + si/zi) / 2
//   =>            = 0.5 / (so zi + si zo).
// Finite even at grazing angles, and symmetric in (wo, wi).
float smith_visibility(Vec3f wo, Vec3f wi, float alpha2) {
  const float so = smith_root(wo, alpha2), si = smith_root(wi, alpha2);
  const float denom = so * wi.z + si * wo.z;
  return denom > 0 ? 0.5f / denom : 0.f;
}

struct Lobes {
  Vec3f f0, f90;  // dielectric Fresnel parameters (KHR_materials_specular)
  float metallic, specular;
};

Lobes lobes(const BsdfParams& p) {
  Lobes l;
  l.metallic = clamp01(p.metallic);
  l.specular = clamp01(p.specular);  // specularFactor is defined on [0, 1]
  l.f0 = vmin(p.specular_color * kDielectricF0, Vec3f(1.f)) * l.specular;
  l.f90 = Vec3f(l.specular);
  return l;
}

// Probability of sampling the specular lobe for this wo: the ratio of rough lobe weights, with the
// Fresnel terms evaluated at the macro-normal (Schlick at cos θo; sample-direction independent, so
// it is a valid one-sample MIS selection probability). 0 when there is no specular lobe at all
// (specular == 0 and metallic == 0), 1 for pure metal (no diffuse lobe).
float specular_probability(const BsdfParams& p, const Lobes& l, Vec3f wo) {
  if (l.metallic >= 1.f) return 1.f;
  if (l.metallic <= 0.f && l.specular <= 0.f) return 0.f;
  const float cos_o = clamp01(wo.z);
  const float fd = max_component(fresnel_schlick(l.f0, l.f90, cos_o));
  const float fm = max_component(fresnel_schlick(p.base_color, Vec3f(1.f), cos_o));
  const float w_spec = (1.f - l.metallic) * fd + l.metallic * fm;
  const float w_diff = (1.f - l.metallic) * (1.f - fd) * std::max(max_component(p.base_color), 0.f);
  const float sum = w_spec + w_diff;
  if (!(sum > 0)) return 0.5f;
  if (w_diff <= 0) return 1.f;
  if (w_spec <= 0) return 0.f;
  // Keep both lobes reachable with a reasonable rate: a smooth highlight on a bright diffuse base has
  // a tiny Fresnel weight, and sampling it 4% of the time makes noisy highlights.
  return std::clamp(w_spec / sum, 0.1f, 0.9f);
}

Vec3f reflect(Vec3f w, Vec3f n) { return n * (2.f * dot(w, n)) - w; }

// Solid-angle density of the specular lobe's wi: D_wo(h) / (4 |wo·h|) (Heitz 2018, eq. 17 with the
// reflection Jacobian of Walter et al. 2007, eq. 14).
float specular_pdf(Vec3f wo, Vec3f wi, float alpha) {
  const Vec3f h = normalize(wo + wi);
  const float o_dot_h = dot(wo, h);
  if (!(o_dot_h > 0)) return 0.f;
  return ggx_vndf_pdf(wo, h, alpha) / (4.f * o_dot_h);
}

}  // namespace

float ggx_alpha(float roughness) {
  const float r = clamp01(roughness);
  return std::max(r * r, kMinAlpha);
}

float ggx_d(Vec3f m, float alpha) {
  if (!(m.z > 0)) return 0.f;
  // D(m) = α² / (π (cos²θ (α² - 1) + 1)²) = α² / (π (sin²θ + α² cos²θ)²) for unit m; the second form
  // avoids the cancellation in 1 - cos²θ near the normal.
  const float a2 = alpha * alpha;
  const float len2 = dot(m, m);
  const float t = (m.x * m.x + m.y * m.y + a2 * m.z * m.z) / len2;
  return a2 / (kPi * t * t);
}

float ggx_g1(Vec3f w, float alpha) {
  if (!(w.z > 0)) return 0.f;
  // G1 = 1 / (1 + Λ) = 2 z / (z + sqrt(α² (x² + y²) + z²)).
  return 2.f * w.z / (w.z + smith_root(w, alpha * alpha));
}

float ggx_vndf_pdf(Vec3f wo, Vec3f m, float alpha) {
  if (!(wo.z > 0)) return 0.f;
  const float o_dot_m = dot(wo, m);
  if (!(o_dot_m > 0)) return 0.f;
  return ggx_g1(wo, alpha) * o_dot_m * ggx_d(m, alpha) / wo.z;
}

Vec3f ggx_sample_vndf(Vec3f wo, float alpha, float u1, float u2) {
  // Heitz 2018, section 3: (1) stretch wo into the configuration where the GGX microsurface is the
  // hemisphere (alpha = 1); (2) sample the visible, projected hemisphere: a uniform disk point in an
  // orthonormal basis around the stretched view, with the part of the disk hidden by the horizon
  // folded away by warping t2; (3) lift onto the hemisphere and unstretch the normal.
  const Vec3f vh = normalize(Vec3f(alpha * wo.x, alpha * wo.y, wo.z));
  const float len2 = vh.x * vh.x + vh.y * vh.y;
  const Vec3f t1 = len2 > 0 ? Vec3f(-vh.y, vh.x, 0.f) / std::sqrt(len2) : Vec3f(1.f, 0.f, 0.f);
  const Vec3f t2 = cross(vh, t1);
  const float r = std::sqrt(u1);
  const float phi = 2.f * kPi * u2;
  const float p1 = r * std::cos(phi);
  float p2 = r * std::sin(phi);
  const float s = 0.5f * (1.f + vh.z);
  p2 = (1.f - s) * std::sqrt(std::max(0.f, 1.f - p1 * p1)) + s * p2;
  const Vec3f nh = t1 * p1 + t2 * p2 + vh * std::sqrt(std::max(0.f, 1.f - p1 * p1 - p2 * p2));
  return normalize(Vec3f(alpha * nh.x, alpha * nh.y, std::max(0.f, nh.z)));
}

namespace {

// f(wo, wi) and, when `pdf` is given, bsdf_pdf(wo, wi) in one go: the half vector, D(h), the lobe
// parameters and the lobe selection probability are computed once and shared. Every value is the
// same expression, in the same order, as the separate functions compute it, so the results are
// bit-identical to calling bsdf_eval and bsdf_pdf (performance only). `ps` < 0: compute it here.
Vec3f eval_and_pdf(const BsdfParams& p, const Lobes& l, Vec3f wo, Vec3f wi, float ps, float* pdf,
                   Vec3f* diffuse = nullptr) {
  const float alpha = ggx_alpha(p.roughness);
  const Vec3f h = normalize(wo + wi);
  const float v_dot_h = dot(wo, h);  // == dot(wi, h): reciprocal
  const float a2 = alpha * alpha;
  const float d = ggx_d(h, alpha);
  // Microfacet specular_brdf without Fresnel: D G2 / (4 |wo.z| |wi.z|).
  const float spec = d * smith_visibility(wo, wi, a2);

  Vec3f f(0.f);
  if (l.metallic < 1.f) {
    // Dielectric: Lambertian base scaled by 1 - max(F), plus the Fresnel-weighted specular layer.
    // With specular == 0, F == 0 and this is exactly base_color / π.
    const Vec3f fr = fresnel_schlick(l.f0, l.f90, v_dot_h);
    const Vec3f dielectric = p.base_color * kInvPi * (1.f - max_component(fr)) + fr * spec;
    f = l.metallic > 0.f ? dielectric * (1.f - l.metallic) : dielectric;
    if (diffuse) *diffuse = p.base_color * kInvPi * (1.f - max_component(fr)) * (1.f - l.metallic);
  } else if (diffuse) {
    *diffuse = Vec3f(0.f);
  }
  if (l.metallic > 0.f) {
    const Vec3f metal = fresnel_schlick(p.base_color, Vec3f(1.f), v_dot_h) * spec;
    f += metal * l.metallic;
  }
  if (pdf) {
    if (ps < 0.f) ps = specular_probability(p, l, wo);
    float density = 0.f;
    if (ps > 0.f) {
      // specular_pdf(wo, wi, alpha) = ggx_vndf_pdf(wo, h, alpha) / (4 wo·h), with D(h) shared.
      float spdf = 0.f;
      if (v_dot_h > 0) spdf = ggx_g1(wo, alpha) * v_dot_h * d / wo.z / (4.f * v_dot_h);
      density += ps * spdf;
    }
    if (ps < 1.f) density += (1.f - ps) * cosine_hemisphere_pdf(wi.z);
    *pdf = density;
  }
  return f;
}

}  // namespace

Vec3f bsdf_eval(const BsdfParams& p, Vec3f wo, Vec3f wi) {
  if (!(wo.z > 0) || !(wi.z > 0)) return Vec3f(0.f);
  return eval_and_pdf(p, lobes(p), wo, wi, -1.f, nullptr);
}

Vec3f bsdf_eval_pdf(const BsdfParams& p, Vec3f wo, Vec3f wi, float* pdf) {
  if (!(wo.z > 0) || !(wi.z > 0)) {
    *pdf = 0.f;
    return Vec3f(0.f);
  }
  return eval_and_pdf(p, lobes(p), wo, wi, -1.f, pdf);
}

Vec3f bsdf_eval_pdf_diffuse(const BsdfParams& p, Vec3f wo, Vec3f wi, float* pdf, Vec3f* diffuse) {
  if (!(wo.z > 0) || !(wi.z > 0)) {
    *pdf = 0.f;
    *diffuse = Vec3f(0.f);
    return Vec3f(0.f);
  }
  return eval_and_pdf(p, lobes(p), wo, wi, -1.f, pdf, diffuse);
}

float bsdf_pdf(const BsdfParams& p, Vec3f wo, Vec3f wi) {
  if (!(wo.z > 0) || !(wi.z > 0)) return 0.f;
  const Lobes l = lobes(p);
  const float ps = specular_probability(p, l, wo);
  float pdf = 0.f;
  if (ps > 0.f) pdf += ps * specular_pdf(wo, wi, ggx_alpha(p.roughness));
  if (ps < 1.f) pdf += (1.f - ps) * cosine_hemisphere_pdf(wi.z);
  return pdf;
}

std::optional<BsdfSample> bsdf_sample(const BsdfParams& p, Vec3f wo, Vec3f u) {
  if (!(wo.z > 0)) return std::nullopt;
  const Lobes l = lobes(p);
  const float ps = specular_probability(p, l, wo);
  // The lobe is chosen by u.y, which is then rescaled to [0, 1) inside the chosen lobe's share
  // and goes on, with u.z, to sample the direction: the 2D points (u.y, u.z) stay stratified
  // across both lobes, where a separate choice number would hand each lobe a random subset of
  // them (Sobol' nets would no longer be nets). u.x is not used.
  constexpr float kBelowOne = 0x1.fffffep-1f;
  const float uc = std::clamp(std::isfinite(u.y) ? u.y : 0.f, 0.f, kBelowOne);
  Vec3f wi;
  if (uc < ps) {
    const Vec3f m = ggx_sample_vndf(wo, ggx_alpha(p.roughness), std::min(uc / ps, kBelowOne), u.z);
    wi = normalize(reflect(wo, m));
  } else {
    wi = sample_cosine_hemisphere(std::clamp((uc - ps) / (1.f - ps), 0.f, kBelowOne), u.z);
  }
  if (!(wi.z > 0)) return std::nullopt;
  // The one-sample MIS density of both lobes, computed exactly as bsdf_pdf does, and f computed
  // exactly as bsdf_eval does, sharing the lobe parameters, ps, the half vector and D(h).
  float pdf = 0.f;
  const Vec3f f = eval_and_pdf(p, l, wo, wi, ps, &pdf);
  if (!(pdf > 0) || !std::isfinite(pdf)) return std::nullopt;
  BsdfSample s;
  s.wi = wi;
  s.pdf = pdf;
  s.value = f * (wi.z / pdf);
  return s;
}

}  // namespace relief
