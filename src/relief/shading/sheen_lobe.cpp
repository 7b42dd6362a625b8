// The Charlie sheen lobe and its albedo table; see sheen_lobe.h.
//
// References: Estevez & Kulla 2017, "Production Friendly Microfacet Sheen BRDF" (D, eq. 2; the Λ
// fit, §3 and its table of the five parameters at r = 0 and r = 1); KHR_materials_sheen ("Sheen
// BRDF": f = sheenColor D G / (4 |N·L| |N·V|); "Albedo-scaling technique": E(μ) is the directional
// albedo of that BRDF with sheenColor 1).
#include "relief/shading/sheen_lobe.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace relief {

namespace {

float clamp01(float x) { return std::min(std::max(x, 0.f), 1.f); }

// The paper's L(x) = a / (1 + b x^c) + d x + e, parameters at r = 0 and r = 1 interpolated by
// t = (1 - r)²: p = t p(r=0) + (1 - t) p(r=1).
float charlie_l(float x, float alpha) {
  const float t = (1.f - alpha) * (1.f - alpha);
  const float a = t * 25.3245f + (1.f - t) * 21.5473f;
  const float b = t * 3.32435f + (1.f - t) * 3.82987f;
  const float c = t * 0.16801f + (1.f - t) * 0.19823f;
  const float d = t * -1.27393f + (1.f - t) * -1.97760f;
  const float e = t * -4.85967f + (1.f - t) * -4.32054f;
  return a / (1.f + b * std::pow(x, c)) + d * x + e;
}

// The full BRDF value D G / (4 μo μi) for sheenColor 1, from the sheen-frame directions (both z > 0).
// lambda_o, lambda_i: Λ(wo), Λ(wi).
float charlie_brdf(Vec3f wo, Vec3f wi, float alpha, float lambda_o, float lambda_i) {
  const Vec3f h = normalize(wo + wi);
  const float sin_h = std::sqrt(std::max(0.f, 1.f - h.z * h.z));
  const float g = 1.f / (1.f + lambda_o + lambda_i);
  return charlie_d(sin_h, alpha) * g / (4.f * wo.z * wi.z);
}

// The roughness axis: from the clamp's roughness sqrt(kSheenMinAlpha) (below it α is the same) to 1.
float min_roughness() { return std::sqrt(kSheenMinAlpha); }

struct AlbedoTable {
  std::array<float, kSheenTableMu * kSheenTableRoughness> e{};  // [roughness][μ]
  AlbedoTable() {
    const float r0 = min_roughness();
    for (int r = 0; r < kSheenTableRoughness; ++r)
      for (int m = 0; m < kSheenTableMu; ++m)
        e[r * kSheenTableMu + m] = sheen_albedo_quadrature(float(m) / (kSheenTableMu - 1),
                                                           r0 + (1.f - r0) * float(r) / (kSheenTableRoughness - 1),
                                                           kSheenTableQuadrature, kSheenTableQuadrature);
  }
};

const AlbedoTable& albedo_table() {
  static const AlbedoTable table;  // built once, on first use (thread-safe static initialisation)
  return table;
}

}  // namespace

float sheen_alpha(float roughness) {
  const float r = clamp01(roughness);
  return std::max(r * r, kSheenMinAlpha);
}

float charlie_d(float sin_m, float alpha) {
  const float inv = 1.f / alpha;
  return (2.f + inv) * std::pow(clamp01(sin_m), inv) / (2.f * kPi);
}

float charlie_lambda(float mu, float alpha) {
  const float x = clamp01(mu);
  if (x < 0.5f) return std::exp(charlie_l(x, alpha));
  return std::exp(2.f * charlie_l(0.5f, alpha) - charlie_l(1.f - x, alpha));
}

SheenLobe sheen_lobe(const SheenParams& s, Vec3f ns, Vec3f wo) {
  SheenLobe l;
  l.frame = Frame::from_normal(ns);
  l.wo = l.frame.to_local(wo);
  l.alpha = sheen_alpha(s.roughness);
  l.valid = wo.z > 0 && l.wo.z > 0;
  if (l.valid) l.lambda_o = charlie_lambda(l.wo.z, l.alpha);
  return l;
}

float sheen_eval_pdf(const SheenLobe& l, Vec3f wi_local, float* pdf) {
  *pdf = 0.f;
  if (!l.valid || !(wi_local.z > 0)) return 0.f;
  const Vec3f wi = l.frame.to_local(wi_local);
  if (!(wi.z > 0)) return 0.f;
  *pdf = 1.f / (2.f * kPi);
  return charlie_brdf(l.wo, wi, l.alpha, l.lambda_o, charlie_lambda(wi.z, l.alpha));
}

std::optional<Vec3f> sheen_sample(const SheenLobe& l, Vec2f u) {
  if (!l.valid) return std::nullopt;
  // Uniform on the hemisphere: z = u1 (the density of z is uniform on [0, 1]), φ = 2π u2.
  const float z = u.x, r = std::sqrt(std::max(0.f, 1.f - z * z)), phi = 2.f * kPi * u.y;
  if (!(z > 0)) return std::nullopt;
  const Vec3f wi = l.frame.to_world(Vec3f(r * std::cos(phi), r * std::sin(phi), z));
  if (!(wi.z > 0)) return std::nullopt;
  return wi;
}

float sheen_albedo_quadrature(float mu, float roughness, int n_cos, int n_phi) {
  const float alpha = sheen_alpha(roughness);
  // wo at the cosine μ (lifted off the horizon, where the integrand's 1/μ has its limit).
  const float zo = std::max(clamp01(mu), 1e-3f);
  const Vec3f wo(std::sqrt(1.f - zo * zo), 0.f, zo);
  const float lambda_o = charlie_lambda(zo, alpha);
  // ∫ f cos θi dω = ∫_0^1 dz ∫_0^2π dφ f z; symmetric in φ ↦ -φ, so twice the half range.
  double sum = 0;
  for (int i = 0; i < n_cos; ++i) {
    const float z = (i + 0.5f) / n_cos, s = std::sqrt(1.f - z * z), lambda_i = charlie_lambda(z, alpha);
    for (int j = 0; j < n_phi; ++j) {
      const float phi = kPi * (j + 0.5f) / n_phi;
      sum += double(charlie_brdf(wo, Vec3f(s * std::cos(phi), s * std::sin(phi), z), alpha, lambda_o, lambda_i)) * z;
    }
  }
  return float(sum * (1.0 / n_cos) * (2.0 * kPi / n_phi));
}

float sheen_albedo(float mu, float roughness) {
  const AlbedoTable& t = albedo_table();
  const float r0 = min_roughness();
  const float x = clamp01(mu) * (kSheenTableMu - 1);
  const float y = clamp01((std::max(roughness, r0) - r0) / (1.f - r0)) * (kSheenTableRoughness - 1);
  const int x0 = std::min(int(x), kSheenTableMu - 2), y0 = std::min(int(y), kSheenTableRoughness - 2);
  const float fx = x - x0, fy = y - y0;
  const float* row0 = &t.e[y0 * kSheenTableMu];
  const float* row1 = row0 + kSheenTableMu;
  const float a = row0[x0] + (row0[x0 + 1] - row0[x0]) * fx;
  const float b = row1[x0] + (row1[x0 + 1] - row1[x0]) * fx;
  return a + (b - a) * fy;
}

}  // namespace relief
