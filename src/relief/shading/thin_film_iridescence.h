// Thin-film interference on the specular Fresnel (KHR_materials_iridescence): a film of IOR η2 and
// thickness d between the outside (IOR 1) and the base (IOR η3), after Belcour & Barla 2017,
// "A Practical Extension to Microfacet Theory for the Modeling of Varying Iridescence" (ACM TOG
// 36(4)). Used by bsdf.cpp only where BsdfParams::layers.iridescence.weight > 0, as
// F = mix(F_base, F_film, weight) (KHR_materials_iridescence, "Implementation").
//
// The model (re-derived here, notation of the paper's §3–4):
//  - Airy summation (§3, eq. 3–5): per polarisation the film's amplitude reflectance with real
//    interface amplitudes r12, r23 (dielectrics without total internal reflection: the outside IOR
//    is 1 ≤ η3, so the film→base interface never reflects totally) and r21 = -r12, t12 t21 = 1 - r12²
//    (Stokes) is r = r12 + (1 - r12²) r23 e^{iδ} / (1 + r12 r23 e^{iδ}), δ = 2π OPD / λ with the
//    optical path difference OPD = 2 η2 d cos θ2. Its intensity |r|² as a Fourier series in δ is
//      R = C0 + 2 Σ_{m≥1} Cm cos(m δ),   C0 = R12 + Rs,   Cm = q^m (Rs - T),
//      T = 1 - R12,  Rs = T² R23 / (1 - R12 R23),  q = -r12 r23
//    (expand r in powers of e^{iδ} and collect |r|²'s coefficients; the signs of r12 and r23 carry
//    the interfaces' phase shifts of 0 or π, the paper's φ). The series is cut after kFilmOrders
//    terms; |q| ≤ sqrt(R12 R23), so the rest is at most 2 |q|^(M+1) |Rs - T| / (1 - |q|).
//  - Spectral integration in the Fourier domain (§4, eq. 9–11): with a colour-matching function
//    written as a sum of Gaussians in wavenumber κ = 1/λ, ∫ s(κ) cos(2π m OPD κ) dκ is a Gaussian's
//    Fourier transform, A sqrt(2π) σ exp(-2π² σ² (m OPD)²) cos(2π m OPD κ0) per Gaussian: the film's
//    XYZ are closed form, no wavelength loop. The Gaussians here are the multi-lobe fits of the CIE
//    1931 2° matching functions of Wyman, Sloan, Shirley 2013, "Simple Analytic Approximations to
//    the CIE XYZ Color Matching Functions" (JCGT 2(2), §2, the multi-lobe table), each lobe (μ, σ1,
//    σ2) moved to wavenumber as one Gaussian of the same area centred at 1/μ with width
//    (σ1 + σ2) / (2 μ²) (the lobes are nearly symmetric; this is the one approximation of the CIE
//    curves, shared by the brute-force reference of the tests).
//  - XYZ → linear sRGB (IEC 61966-2-1 matrix), white-balanced to the equal-energy illuminant: a
//    wavelength-independent reflectance R maps to (R, R, R), so the film's incoherent part, and a
//    film of thickness 0 (for which the Airy sum is exactly the base's own Fresnel reflectance),
//    keep the grey of the dielectric Fresnel. Out-of-gamut results are clamped to [0, 1].
//  - Metals (KHR_materials_iridescence, "metallic"): the base's complex IOR is approximated per
//    channel from F0 = baseColor by the real η3 = (1 + √F0) / (1 - √F0) (normal-incidence Fresnel
//    inverted, extinction ignored), and each channel's film is evaluated with its own η3.
#pragma once

#include "relief/math/vec.h"

namespace relief {

inline constexpr int kFilmOrders = 3;  // M, the Airy series' last order

// The film's Fresnel reflectance in linear sRGB at cos θ1 = |v·h| (outside IOR 1), film IOR
// `film_ior`, thickness in nanometres, base IOR per channel (all equal for a dielectric base).
Vec3f thin_film_fresnel(float cos_theta, float film_ior, float thickness_nm, Vec3f base_ior);
Vec3f thin_film_fresnel(float cos_theta, float film_ior, float thickness_nm, float base_ior);

// η3 = (1 + √F0) / (1 - √F0) per channel, F0 clamped to [0, 0.9999].
Vec3f ior_from_f0(Vec3f f0);

// --- The pieces, exposed for the tests' brute-force reference ---

// The spectral model: the three matching functions (x̄, ȳ, z̄) per unit wavenumber at κ (1/nm).
Vec3f film_xyz_sensitivity(double kappa);
// Their integrals over κ (the normalisation of a flat reflectance).
Vec3f film_xyz_sensitivity_area();
// XYZ (each divided by its matching function's area) → linear sRGB, white-balanced so that
// (1, 1, 1) maps to (1, 1, 1).
Vec3f film_xyz_to_rgb(Vec3f xyz_normalised);

}  // namespace relief
