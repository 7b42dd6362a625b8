// The sheen lobe of KHR_materials_sheen: the "Charlie" microfacet sheen of Estevez & Kulla 2017,
// "Production Friendly Microfacet Sheen BRDF" (Sony Pictures Imageworks), in the local shading frame
// of bsdf.h around the base's shading normal ns:
//   f(wo, wi) = sheenColor D(h) G(wo, wi) / (4 |ns·wo| |ns·wi|)
//   D(m) = (2 + 1/α) sin^(1/α)(θm) / (2π)                      (the paper's eq. 2; α = roughness²)
//   G = 1 / (1 + Λ(wo) + Λ(wi))                                  (height-correlated Smith form)
// with the paper's fit of Λ (§3: L(x) = a / (1 + b x^c) + d x + e, the five parameters interpolated
// between their r = 0 and r = 1 values by (1 - r)²; Λ(μ) = exp(L(μ)) for μ < 1/2 and
// exp(2 L(1/2) - L(1 - μ)) above). The terminator softening of the paper's §4 is not used (the
// extension does not ask for it).
//
// The extension's albedo scaling of the layers beneath needs the lobe's directional albedo
//   E(μ, roughness) = ∫ D G / (4 μ |ns·wi|) |ns·wi| dwi   (sheenColor = 1)
// which is TABULATED here: computed once, on first use (about 0.2 s), by deterministic midpoint
// quadrature over (cos θi, φ) on a grid of 32 μ × 16 roughness nodes (roughness from the clamp's
// sqrt(kSheenMinAlpha) to 1), and looked up bilinearly (sheen_albedo).
//
// Sampling: uniform over the hemisphere of ns (the paper's recommendation for this broad lobe),
// pdf 1 / (2π); directions below the local frame's horizon are refused (no value, no density), the
// valid-reflection protection the flip mode gives the base.
#pragma once

#include <optional>

#include "relief/math/frame.h"
#include "relief/math/vec.h"
#include "relief/shading/bsdf_layers.h"

namespace relief {

// α of the Charlie distribution from perceptual roughness: roughness², clamped to [kSheenMinAlpha, 1].
// Why 0.07: below it the lobe reflects MORE than it receives at grazing views (its directional
// albedo, by quadrature at cos θo = 0.005: 2.10 at α = 0.01, 1.19 at 0.04, 1.04 at 0.06, 0.988 at
// 0.07), and the extension's albedo scaling 1 - max(sheenColor) E would turn negative. Sheen
// roughness below 0.265 therefore renders as 0.265.
inline constexpr float kSheenMinAlpha = 0.07f;
float sheen_alpha(float roughness);

// The Charlie distribution D for sin θm = sin_m, and the paper's Λ fit at μ = cos θ (exposed for tests).
float charlie_d(float sin_m, float alpha);
float charlie_lambda(float mu, float alpha);

// The sheen seen from one wo.
struct SheenLobe {
  Frame frame;         // around ns (local-frame coordinates)
  Vec3f wo{0, 0, 1};   // wo in the sheen frame
  float alpha = 1;
  float lambda_o = 0;  // Λ(wo)
  bool valid = false;  // wo above the sheen normal's and the local frame's horizons
};
// ns: the base's shading normal in the local frame (unit, ns.z > 0).
SheenLobe sheen_lobe(const SheenParams& s, Vec3f ns, Vec3f wo);

// D G / (4 |ns·wo| |ns·wi|) for sheenColor = 1 (the caller multiplies by the colour), and the
// density of sheen_sample in *pdf (1/(2π) where wi is valid, else 0).
float sheen_eval_pdf(const SheenLobe& l, Vec3f wi, float* pdf);
std::optional<Vec3f> sheen_sample(const SheenLobe& l, Vec2f u);

// E(μ, roughness) from the table (μ = cos θ to ns, clamped to [0, 1]).
float sheen_albedo(float mu, float roughness);
// The same integral by midpoint quadrature on n_cos × n_phi cells of (cos θi, φ): what the table
// holds at its nodes (with kSheenTableQuadrature cells); exposed for tests.
float sheen_albedo_quadrature(float mu, float roughness, int n_cos, int n_phi);
inline constexpr int kSheenTableMu = 32, kSheenTableRoughness = 16;
inline constexpr int kSheenTableQuadrature = 64;

}  // namespace relief
