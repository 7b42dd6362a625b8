// The clearcoat lobe; see clearcoat_lobe.h.
//
// References: KHR_materials_clearcoat ("Clearcoat BRDF": the glTF specular_brdf with the coat's
// roughness and normal, IOR 1.5); Walter et al. 2007, "Microfacet Models for Refraction through
// Rough Surfaces" (GGX D, the reflection Jacobian, eq. 14); Heitz 2014, "Understanding the
// Masking-Shadowing Function in Microfacet-Based BRDFs" (height-correlated Smith G2); Heitz 2018,
// "Sampling the GGX Distribution of Visible Normals" (bsdf.h's ggx_sample_vndf and ggx_d).
#include "relief/shading/clearcoat_lobe.h"

#include <algorithm>
#include <cmath>

namespace relief {

namespace {

// The coat's IOR is fixed at 1.5 by the extension: F0 = ((1.5 - 1) / (1.5 + 1))² = 0.04.
constexpr float kCoatF0 = 0.04f;

Vec3f reflect(Vec3f w, Vec3f n) { return n * (2.f * dot(w, n)) - w; }

}  // namespace

float clearcoat_fresnel(float cos_theta) {
  const float c = std::min(std::max(std::fabs(cos_theta), 0.f), 1.f);
  return kCoatF0 + (1.f - kCoatF0) * schlick_weight(c);
}

ClearcoatLobe clearcoat_lobe(const ClearcoatParams& c, Vec3f wo) {
  ClearcoatLobe l;
  l.frame = Frame::from_normal(c.normal);
  l.wo = l.frame.to_local(wo);
  l.alpha = ggx_alpha(c.roughness);
  l.alpha2 = l.alpha * l.alpha;
  l.smith_o = ggx_smith_root(l.wo, l.alpha2);
  l.valid = wo.z > 0 && l.wo.z > 0;
  if (l.valid) l.g1_o = 2.f * l.wo.z / (l.wo.z + l.smith_o);
  return l;
}

float clearcoat_eval_pdf(const ClearcoatLobe& l, Vec3f wi_local, float* pdf) {
  *pdf = 0.f;
  if (!l.valid || !(wi_local.z > 0)) return 0.f;
  const Vec3f wi = l.frame.to_local(wi_local);
  if (!(wi.z > 0)) return 0.f;
  const Vec3f h = normalize(l.wo + wi);
  const float o_dot_h = dot(l.wo, h);
  if (!(o_dot_h > 0)) return 0.f;
  const float d = ggx_d(h, l.alpha);
  // Height-correlated G2 / (4 zo zi) = 0.5 / (so zi + si zo) from the Smith roots s (Heitz 2014,
  // eq. 99 with Λ = (s/z - 1) / 2): finite at grazing angles and symmetric in (wo, wi).
  const float denom = l.smith_o * wi.z + ggx_smith_root(wi, l.alpha2) * l.wo.z;
  const float f = denom > 0 ? d * 0.5f / denom : 0.f;
  // D_wo(h) / (4 wo·h) with D_wo(h) = G1(wo) (wo·h) D(h) / wo.z: the wo·h cancels.
  *pdf = l.g1_o * d / (4.f * l.wo.z);
  return f;
}

std::optional<Vec3f> clearcoat_sample(const ClearcoatLobe& l, Vec2f u) {
  if (!l.valid) return std::nullopt;
  const Vec3f m = ggx_sample_vndf(l.wo, l.alpha, u.x, u.y);
  const Vec3f wi = normalize(reflect(l.wo, m));
  if (!(wi.z > 0)) return std::nullopt;
  const Vec3f wi_local = l.frame.to_world(wi);
  if (!(wi_local.z > 0)) return std::nullopt;
  return wi_local;
}

}  // namespace relief
