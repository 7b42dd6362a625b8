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
#include "relief/shading/thin_film_iridescence.h"

namespace relief {

namespace {


float clamp01(float x) { return std::min(std::max(x, 0.f), 1.f); }

// Schlick's approximation with an explicit F90 (KHR_materials_specular):
// F = F0 + (F90 - F0) (1 - |v·h|)^5.
Vec3f fresnel_schlick(Vec3f f0, Vec3f f90, float v_dot_h) {
  const float t = schlick_weight(clamp01(std::fabs(v_dot_h)));
  return f0 + (f90 - f0) * t;
}

// Probability of sampling the specular lobe for this wo: the ratio of rough lobe weights, with the
// Fresnel terms evaluated at the macro-normal (Schlick at cos θo; sample-direction independent, so
// it is a valid one-sample MIS selection probability). 0 when there is no specular lobe at all
// (specular == 0 and metallic == 0), 1 for pure metal (no diffuse lobe).
float specular_probability(const BsdfParams& p, const BsdfLobes& l, Vec3f wo) {
  if (l.metallic >= 1.f) return 1.f;
  if (l.metallic <= 0.f && l.specular <= 0.f) return 0.f;
  const float cos_o = clamp01(wo.z);
  const float fd = max_component(fresnel_schlick(l.f0, l.f90, cos_o));
  // (1 - m) fd + m fm; for a dielectric (m == 0) that is exactly fd (fm is finite), so the metal
  // Fresnel term is only computed where it counts.
  const float w_spec =
      l.metallic > 0.f ? (1.f - l.metallic) * fd + l.metallic * max_component(fresnel_schlick(p.base_color, Vec3f(1.f), cos_o))
                       : fd;
  const float w_diff = (1.f - l.metallic) * (1.f - fd) * l.base_max;
  const float sum = w_spec + w_diff;
  if (!(sum > 0)) return 0.5f;
  if (w_diff <= 0) return 1.f;
  if (w_spec <= 0) return 0.f;
  // Keep both lobes reachable with a reasonable rate: a smooth highlight on a bright diffuse base has
  // a tiny Fresnel weight, and sampling it 4% of the time makes noisy highlights.
  return std::clamp(w_spec / sum, 0.1f, 0.9f);
}

Vec3f reflect(Vec3f w, Vec3f n) { return n * (2.f * dot(w, n)) - w; }

// ggx_smith_root(w, α²) = sqrt(α² (x² + y²) + z²) (bsdf.h) is the common factor of GGX's Smith Λ.
// With it Λ(w) = (s / |w.z| - 1) / 2 (Heitz 2014, eq. 72 in tan form: (-1 + sqrt(1 + α² tan²θ)) / 2).

// Height-correlated G2 divided by the BRDF denominator 4 |wo.z| |wi.z| (the "visibility" term):
//   G2 / (4 zo zi) = 1 / (4 zo zi (1 + Λo + Λi)),  1 + Λo + Λi = (so/zo + si/zi) / 2
//   =>            = 0.5 / (so zi + si zo),
// from the two Smith roots. Finite even at grazing angles, and symmetric in (wo, wi).
inline float smith_visibility(const BsdfDir& o, const BsdfDir& i) {
  const float denom = o.smith * i.w.z + i.smith * o.w.z;
  return denom > 0 ? 0.5f / denom : 0.f;
}

// D(m) = α² / (π (cos²θ (α² - 1) + 1)²) = α² / (π (sin²θ + α² cos²θ)²) for unit m; the second form
// avoids the cancellation in 1 - cos²θ near the normal.
inline float ggx_d_of(Vec3f m, float alpha) {
  if (!(m.z > 0)) return 0.f;
  const float a2 = alpha * alpha;
  const float len2 = dot(m, m);
  const float t = (m.x * m.x + m.y * m.y + a2 * m.z * m.z) / len2;
  return a2 / (kPi * t * t);
}

// G1 = 1 / (1 + Λ) = 2 z / (z + sqrt(α² (x² + y²) + z²)), from the Smith root s.
inline float g1_of(float z, float s) { return z > 0 ? 2.f * z / (z + s) : 0.f; }

// The one-sample MIS density of both lobes for wi (bsdf_pdf), from the pair's wo·h and D(h).
// The specular lobe's is D_wo(h) / (4 |wo·h|) (Heitz 2018, eq. 17 with the reflection Jacobian of
// Walter et al. 2007, eq. 14), D_wo(h) = G1(wo) (wo·h) D(h) / wo.z.
inline float lobe_density(const BsdfView& o, float wi_z, float v_dot_h, float d) {
  float density = 0.f;
  if (o.ps > 0.f) {
    float spdf = 0.f;
    if (v_dot_h > 0) spdf = o.g1 * v_dot_h * d / o.w.z / (4.f * v_dot_h);
    density += o.ps * spdf;
  }
  if (o.ps < 1.f) density += (1.f - o.ps) * cosine_hemisphere_pdf(wi_z);
  return density;
}

float extended_pdf(const BsdfLobes& l, const BsdfView& o, Vec3f wi);

// bsdf_pdf for wo, wi above the horizon.
float pdf_above(const BsdfLobes& l, const BsdfView& o, Vec3f wi) {
  if (l.extended) [[unlikely]] return extended_pdf(l, o, wi);
  const Vec3f h = normalize(o.w + wi);
  return lobe_density(o, wi.z, dot(o.w, h), ggx_d_of(h, l.alpha));
}

BsdfView view_of(const BsdfParams& p, const BsdfLobes& l, Vec3f wo, bool with_ps) {
  BsdfView v;
  v.w = wo;
  v.smith = ggx_smith_root(wo, l.alpha2);
  if (!(wo.z > 0)) return v;  // no sample, no density: ps and g1 stay 0
  v.ps = with_ps ? specular_probability(p, l, wo) : 0.f;
  v.g1 = g1_of(wo.z, v.smith);
  return v;
}

}  // namespace

float ggx_d(Vec3f m, float alpha) { return ggx_d_of(m, alpha); }

float ggx_g1(Vec3f w, float alpha) { return g1_of(w.z, ggx_smith_root(w, alpha * alpha)); }

float ggx_vndf_pdf(Vec3f wo, Vec3f m, float alpha) {
  if (!(wo.z > 0)) return 0.f;
  const float o_dot_m = dot(wo, m);
  if (!(o_dot_m > 0)) return 0.f;
  return ggx_g1(wo, alpha) * o_dot_m * ggx_d(m, alpha) / wo.z;
}

namespace {

[[gnu::always_inline]] inline Vec3f sample_vndf(Vec3f wo, float alpha_x, float alpha_y, float u1, float u2) {
  // Heitz 2018, section 3: (1) stretch wo into the configuration where the GGX microsurface is the
  // hemisphere (alpha = 1); (2) sample the visible, projected hemisphere: a uniform disk point in an
  // orthonormal basis around the stretched view, with the part of the disk hidden by the horizon
  // folded away by warping t2; (3) lift onto the hemisphere and unstretch the normal.
  const Vec3f vh = normalize(Vec3f(alpha_x * wo.x, alpha_y * wo.y, wo.z));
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
  return normalize(Vec3f(alpha_x * nh.x, alpha_y * nh.y, std::max(0.f, nh.z)));
}

}  // namespace

Vec3f ggx_sample_vndf(Vec3f wo, float alpha, float u1, float u2) { return sample_vndf(wo, alpha, alpha, u1, u2); }

Vec3f ggx_sample_vndf(Vec3f wo, float alpha_x, float alpha_y, float u1, float u2) {
  return sample_vndf(wo, alpha_x, alpha_y, u1, u2);
}

namespace {

// f(wo, wi) and, when `pdf` is given, bsdf_pdf(wo, wi) in one go, for wo and wi above the horizon:
// the half vector, D(h), the lobe parameters, the Smith roots and the lobe selection probability
// are computed once and shared. Every value is the same expression, in the same order, as the
// separate functions compute it, so the results are bit-identical to calling bsdf_eval and bsdf_pdf
// (performance only).
//
// The glTF mix of the lobes (glTF 2.0 Appendix B) from the specular term without Fresnel, `spec`,
// and the two Fresnel terms, computed only where used (fresnel_d: the dielectric's, fresnel_m: the
// metal's; functions of nothing but the pair's v·h).
template <class FresnelD, class FresnelM>
[[gnu::always_inline]] inline Vec3f mix_lobes(const BsdfParams& p, const BsdfLobes& l, float spec, FresnelD fresnel_d,
                                              FresnelM fresnel_m, Vec3f* diffuse) {
  Vec3f f(0.f);
  if (l.metallic < 1.f) {
    // Dielectric: Lambertian base scaled by 1 - max(F), plus the Fresnel-weighted specular layer.
    // With specular == 0, F == 0 and this is exactly base_color / π.
    const Vec3f fr = fresnel_d();
    // (diffuse_weight: the share the transmission lobes leave to the diffuse, 1 without them.)
    const Vec3f dielectric = p.base_color * kInvPi * p.diffuse_weight * (1.f - max_component(fr)) + fr * spec;
    f = l.metallic > 0.f ? dielectric * (1.f - l.metallic) : dielectric;
    if (diffuse) *diffuse = p.base_color * kInvPi * p.diffuse_weight * (1.f - max_component(fr)) * (1.f - l.metallic);
  } else if (diffuse) {
    *diffuse = Vec3f(0.f);
  }
  if (l.metallic > 0.f) {
    const Vec3f metal = fresnel_m() * spec;
    f += metal * l.metallic;
  }
  return f;
}

Vec3f extended_eval_and_pdf(const BsdfParams& p, const BsdfLobes& l, const BsdfView& o, Vec3f wi, float* pdf,
                            Vec3f* diffuse);

[[gnu::always_inline]] inline Vec3f eval_and_pdf(const BsdfParams& p, const BsdfLobes& l, const BsdfView& o,
                                                 const BsdfDir& i, float* pdf, Vec3f* diffuse = nullptr) {
  if (l.extended) [[unlikely]] return extended_eval_and_pdf(p, l, o, i.w, pdf, diffuse);
  const Vec3f wo = o.w, wi = i.w;
  const Vec3f h = normalize(wo + wi);
  const float v_dot_h = dot(wo, h);  // == dot(wi, h): reciprocal
  const float d = ggx_d_of(h, l.alpha);
  // Microfacet specular_brdf without Fresnel: D G2 / (4 |wo.z| |wi.z|).
  const float spec = d * smith_visibility(o, i);
  const Vec3f f = mix_lobes(
      p, l, spec, [&] { return fresnel_schlick(l.f0, l.f90, v_dot_h); },
      [&] { return fresnel_schlick(p.base_color, Vec3f(1.f), v_dot_h); }, diffuse);
  if (pdf) *pdf = lobe_density(o, wi.z, v_dot_h, d);
  return f;
}

// --- The extended path: KHR_materials_anisotropy's lobe (anisotropic_ggx.h) and
// KHR_materials_iridescence's Fresnel (thin_film_iridescence.h), for lobes with l.extended only.
// The same structure as eval_and_pdf / pdf_above with D, the Smith roots and G1(wo) of the
// anisotropic lobe where l.anisotropic, and F = mix(F_schlick, F_film, weight) where iridescent. ---

// D(h) and the specular lobe's BsdfView with G1(wo) of the lobe in use.
struct ExtendedLobe {
  float d = 0;
  BsdfView o;
};
ExtendedLobe extended_lobe(const BsdfLobes& l, const BsdfView& o, Vec3f h) {
  ExtendedLobe e{0.f, o};
  if (!l.anisotropic) {
    e.d = ggx_d_of(h, l.alpha);
    return e;
  }
  e.d = anisotropic_ggx_d(l.aniso, h);
  e.o.smith = anisotropic_ggx_smith_root(l.aniso, o.w);
  e.o.g1 = o.w.z > 0 ? g1_of(o.w.z, e.o.smith) : 0.f;
  return e;
}

float extended_pdf(const BsdfLobes& l, const BsdfView& o, Vec3f wi) {
  const Vec3f h = normalize(o.w + wi);
  const ExtendedLobe e = extended_lobe(l, o, h);
  return lobe_density(e.o, wi.z, dot(o.w, h), e.d);
}

Vec3f extended_eval_and_pdf(const BsdfParams& p, const BsdfLobes& l, const BsdfView& o, Vec3f wi, float* pdf,
                            Vec3f* diffuse) {
  const Vec3f h = normalize(o.w + wi);
  const float v_dot_h = dot(o.w, h);
  const ExtendedLobe e = extended_lobe(l, o, h);
  const BsdfDir i{wi, l.anisotropic ? anisotropic_ggx_smith_root(l.aniso, wi) : ggx_smith_root(wi, l.alpha2)};
  const float spec = e.d * smith_visibility(e.o, i);
  const IridescenceParams& film = p.layers.iridescence;
  const float w = std::min(film.weight, 1.f);
  // KHR_materials_iridescence: F = mix(F_base, F_film, weight), for the dielectric (base IOR
  // BsdfParams::ior) and for the metal (η3 from F0, thin_film_iridescence.h).
  auto with_film = [&](Vec3f f_base, Vec3f base_ior) {
    if (!(w > 0)) return f_base;
    return f_base + (thin_film_fresnel(v_dot_h, film.ior, film.thickness_nm, base_ior) - f_base) * w;
  };
  const Vec3f f = mix_lobes(
      p, l, spec, [&] { return with_film(fresnel_schlick(l.f0, l.f90, v_dot_h), Vec3f(p.ior)); },
      [&] { return with_film(fresnel_schlick(p.base_color, Vec3f(1.f), v_dot_h), ior_from_f0(p.base_color)); }, diffuse);
  if (pdf) *pdf = lobe_density(e.o, wi.z, v_dot_h, e.d);
  return f;
}

// The direction bsdf_sample draws, before its pdf check (wo above the horizon).
std::optional<Vec3f> draw_direction(const BsdfLobes& l, const BsdfView& o, Vec3f u) {
  // The lobe is chosen by u.y, which is then rescaled to [0, 1) inside the chosen lobe's share
  // and goes on, with u.z, to sample the direction: the 2D points (u.y, u.z) stay stratified
  // across both lobes, where a separate choice number would hand each lobe a random subset of
  // them (Sobol' nets would no longer be nets). u.x is not used.
  const float ps = o.ps;
  const float uc = sample_number(u.y);
  Vec3f wi;
  if (uc < ps) {
    const float u1 = std::min(uc / ps, kOneMinusEpsilon);
    const Vec3f m = l.anisotropic ? anisotropic_ggx_sample_vndf(l.aniso, o.w, u1, u.z) : ggx_sample_vndf(o.w, l.alpha, u1, u.z);
    wi = normalize(reflect(o.w, m));
  } else {
    wi = sample_cosine_hemisphere(clamp_below_one((uc - ps) / (1.f - ps)), u.z);
  }
  if (!(wi.z > 0)) return std::nullopt;
  return wi;
}

bool usable_pdf(float pdf) { return pdf > 0 && std::isfinite(pdf); }

}  // namespace

BsdfLobes bsdf_lobes(const BsdfParams& p) {
  BsdfLobes l;
  l.metallic = clamp01(p.metallic);
  l.specular = clamp01(p.specular);  // specularFactor is defined on [0, 1]
  l.f0 = vmin(p.specular_color * dielectric_f0(p.ior), Vec3f(1.f)) * l.specular;
  l.f90 = Vec3f(l.specular);
  l.alpha = ggx_alpha(p.roughness);
  l.alpha2 = l.alpha * l.alpha;
  l.base_max = std::max(max_component(p.base_color), 0.f) * p.diffuse_weight;
  const BsdfLayers& layers = p.layers;
  if (layers.anisotropy.strength > 0 || layers.iridescence.weight > 0) [[unlikely]] {
    l.extended = true;
    l.anisotropic = layers.anisotropy.strength > 0;
    if (l.anisotropic) l.aniso = anisotropic_ggx(l.alpha, layers.anisotropy);
  }
  return l;
}

BsdfView bsdf_view(const BsdfParams& p, const BsdfLobes& l, Vec3f wo) { return view_of(p, l, wo, true); }

Vec3f bsdf_eval_pdf(const BsdfParams& p, const BsdfLobes& l, const BsdfView& o, const BsdfDir& i, float* pdf) {
  if (!(o.w.z > 0) || !(i.w.z > 0)) {
    *pdf = 0.f;
    return Vec3f(0.f);
  }
  return eval_and_pdf(p, l, o, i, pdf);
}

std::optional<Vec3f> bsdf_sample_direction(const BsdfLobes& l, const BsdfView& o, Vec3f u) {
  if (!(o.w.z > 0)) return std::nullopt;
  const std::optional<Vec3f> wi = draw_direction(l, o, u);
  // bsdf_sample's pdf is eval_and_pdf's, which is pdf_above's, bit for bit.
  if (!wi || !usable_pdf(pdf_above(l, o, *wi))) return std::nullopt;
  return wi;
}

Vec3f bsdf_eval(const BsdfParams& p, Vec3f wo, Vec3f wi) {
  if (!(wo.z > 0) || !(wi.z > 0)) return Vec3f(0.f);
  const BsdfLobes l = bsdf_lobes(p);
  return eval_and_pdf(p, l, view_of(p, l, wo, false), bsdf_dir(l, wi), nullptr);
}

Vec3f bsdf_eval_pdf(const BsdfParams& p, Vec3f wo, Vec3f wi, float* pdf) {
  if (!(wo.z > 0) || !(wi.z > 0)) {
    *pdf = 0.f;
    return Vec3f(0.f);
  }
  const BsdfLobes l = bsdf_lobes(p);
  return eval_and_pdf(p, l, view_of(p, l, wo, true), bsdf_dir(l, wi), pdf);
}

Vec3f bsdf_eval_pdf_diffuse(const BsdfParams& p, Vec3f wo, Vec3f wi, float* pdf, Vec3f* diffuse) {
  if (!(wo.z > 0) || !(wi.z > 0)) {
    *pdf = 0.f;
    *diffuse = Vec3f(0.f);
    return Vec3f(0.f);
  }
  const BsdfLobes l = bsdf_lobes(p);
  return eval_and_pdf(p, l, view_of(p, l, wo, true), bsdf_dir(l, wi), pdf, diffuse);
}

float bsdf_pdf(const BsdfParams& p, Vec3f wo, Vec3f wi) {
  if (!(wo.z > 0) || !(wi.z > 0)) return 0.f;
  const BsdfLobes l = bsdf_lobes(p);
  return pdf_above(l, view_of(p, l, wo, true), wi);
}

std::optional<BsdfSample> bsdf_sample(const BsdfParams& p, Vec3f wo, Vec3f u) {
  if (!(wo.z > 0)) return std::nullopt;
  const BsdfLobes l = bsdf_lobes(p);
  return bsdf_sample(p, l, view_of(p, l, wo, true), u);
}

std::optional<BsdfSample> bsdf_sample(const BsdfParams& p, const BsdfLobes& l, const BsdfView& o, Vec3f u) {
  if (!(o.w.z > 0)) return std::nullopt;
  const std::optional<Vec3f> wi = draw_direction(l, o, u);
  if (!wi) return std::nullopt;
  // The one-sample MIS density of both lobes, computed exactly as bsdf_pdf does, and f computed
  // exactly as bsdf_eval does, sharing the lobe parameters, ps, the half vector and D(h).
  float pdf = 0.f;
  const Vec3f f = eval_and_pdf(p, l, o, bsdf_dir(l, *wi), &pdf);
  if (!usable_pdf(pdf)) return std::nullopt;
  BsdfSample s;
  s.wi = *wi;
  s.pdf = pdf;
  s.value = f * (wi->z / pdf);
  return s;
}

}  // namespace relief
