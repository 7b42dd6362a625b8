// KHR_materials_iridescence's thin-film Fresnel (src/relief/shading/thin_film_iridescence.*): it is
// the base's own Fresnel reflectance at thickness 0, it matches a brute-force evaluation (the exact
// Airy reflectance |r|², by complex amplitudes, integrated over many wavelengths against the same
// matching functions), it stays in [0, 1], the metal IOR inverts F0, and in the BSDF the factor
// mixes F_base and F_film (weight 0: the plain BSDF).
#include "relief/shading/thin_film_iridescence.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>

#include "relief/shading/bsdf.h"
#include "test_support.h"

namespace relief {
namespace {

using test::spherical;

// Unpolarised Fresnel reflectance of the interface 1 → η (dielectric), exact.
double fresnel_exact(double cos1, double eta) {
  const double sin2 = (1 - cos1 * cos1) / (eta * eta), cos2 = std::sqrt(1 - sin2);
  const double rs = (cos1 - eta * cos2) / (cos1 + eta * cos2), rp = (eta * cos1 - cos2) / (eta * cos1 + cos2);
  return 0.5 * (rs * rs + rp * rp);
}

// The exact film reflectance at one wavelength (nm): r = (r12 + r23 e^{iδ}) / (1 + r12 r23 e^{iδ})
// per polarisation (the closed form of the Airy sum), averaged.
double airy_exact(double cos1, double eta2, double eta3, double d, double lambda) {
  const double s1 = 1 - cos1 * cos1;
  const double cos2 = std::sqrt(1 - s1 / (eta2 * eta2)), cos3 = std::sqrt(1 - s1 / (eta3 * eta3));
  const double r12[2] = {(cos1 - eta2 * cos2) / (cos1 + eta2 * cos2), (eta2 * cos1 - cos2) / (eta2 * cos1 + cos2)};
  const double r23[2] = {(eta2 * cos2 - eta3 * cos3) / (eta2 * cos2 + eta3 * cos3),
                         (eta3 * cos2 - eta2 * cos3) / (eta3 * cos2 + eta2 * cos3)};
  const std::complex<double> e = std::polar(1.0, 2 * test::kPiD * 2 * eta2 * d * cos2 / lambda);
  double sum = 0;
  for (int k = 0; k < 2; ++k) sum += std::norm((r12[k] + r23[k] * e) / (1.0 + r12[k] * r23[k] * e));
  return 0.5 * sum;
}

// ∫ R(κ) s(κ) dκ / ∫ s(κ) dκ per matching function by the midpoint rule over κ in [1/1000, 1/300]
// (the Gaussians' tails beyond lie more than 6σ out), 40000 steps: for films up to 1 μm the
// integrand's period in κ is ≥ 1/(2 η2 d) ≈ 2.5e-4 /nm, 100 steps of 1e-7 per period, so the
// quadrature error is far below the tolerance.
Vec3f brute_force(double cos1, double eta2, double eta3, double d) {
  const int n = 40000;
  const double k0 = 1.0 / 1000, k1 = 1.0 / 300, dk = (k1 - k0) / n;
  double xyz[3] = {0, 0, 0};
  for (int i = 0; i < n; ++i) {
    const double k = k0 + (i + 0.5) * dk;
    const double r = airy_exact(cos1, eta2, eta3, d, 1.0 / k);
    const Vec3f s = film_xyz_sensitivity(k);
    for (int c = 0; c < 3; ++c) xyz[c] += r * s[c] * dk;
  }
  const Vec3f area = film_xyz_sensitivity_area();
  const Vec3f rgb = film_xyz_to_rgb(Vec3f(float(xyz[0] / area.x), float(xyz[1] / area.y), float(xyz[2] / area.z)));
  return vmin(vmax(rgb, Vec3f(0.f)), Vec3f(1.f));
}

// The series' cut-off error bound (header): 2 |q|^(M+1) |Rs - T| / (1 - |q|) with |q| ≤ sqrt(R12 R23)
// and |Rs - T| ≤ 1, the larger of the two polarisations', times the RGB matrix's row sums (≤ 4).
double truncation_bound(double cos1, double eta2, double eta3) {
  const double s1 = 1 - cos1 * cos1;
  const double cos2 = std::sqrt(1 - s1 / (eta2 * eta2)), cos3 = std::sqrt(1 - s1 / (eta3 * eta3));
  const double r12[2] = {(cos1 - eta2 * cos2) / (cos1 + eta2 * cos2), (eta2 * cos1 - cos2) / (eta2 * cos1 + cos2)};
  const double r23[2] = {(eta2 * cos2 - eta3 * cos3) / (eta2 * cos2 + eta3 * cos3),
                         (eta3 * cos2 - eta2 * cos3) / (eta3 * cos2 + eta2 * cos3)};
  double worst = 0;
  for (int k = 0; k < 2; ++k) {
    const double q = std::fabs(r12[k] * r23[k]);
    worst = std::max(worst, 2 * std::pow(q, kFilmOrders + 1) / (1 - q));
  }
  return 4 * worst;
}

TEST(ThinFilmIridescence, ZeroThicknessIsTheBaseFresnel) {
  for (double eta2 : {1.2, 1.5, 2.0})
    for (double eta3 : {1.0, 1.5, 3.0})
      for (double cos1 : {1.0, 0.7, 0.3, 0.05}) {
        const Vec3f f = thin_film_fresnel(float(cos1), float(eta2), 0.f, float(eta3));
        const double exact = fresnel_exact(cos1, eta3);
        const double tol = truncation_bound(cos1, eta2, eta3) + 1e-5;  // + float rounding
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(f[c], exact, tol) << eta2 << " " << eta3 << " " << cos1;
      }
}

// Tolerance: the series' cut-off bound, + 2e-3 for float arithmetic over the Fourier terms and the
// clamping of the two results at slightly different out-of-gamut values.
TEST(ThinFilmIridescence, MatchesBruteForceAirySpectralIntegration) {
  double worst = 0;
  for (double d : {50.0, 150.0, 300.0, 550.0, 900.0})
    for (double eta2 : {1.3, 1.8})
      for (double eta3 : {1.5, 2.5})
        for (double cos1 : {1.0, 0.6, 0.2}) {
          const Vec3f f = thin_film_fresnel(float(cos1), float(eta2), float(d), float(eta3));
          const Vec3f ref = brute_force(cos1, eta2, eta3, d);
          const double tol = truncation_bound(cos1, eta2, eta3) + 2e-3;
          for (int c = 0; c < 3; ++c) {
            worst = std::max(worst, double(std::fabs(f[c] - ref[c])));
            EXPECT_NEAR(f[c], ref[c], tol) << "d " << d << " eta2 " << eta2 << " eta3 " << eta3 << " cos " << cos1;
          }
        }
  std::printf("thin film vs brute force: largest difference %.2e\n", worst);
}

TEST(ThinFilmIridescence, BoundedAndFinite) {
  for (double d = 0; d <= 1200; d += 37)
    for (double eta2 : {1.0, 1.33, 2.0, 3.0})
      for (double cos1 = 0; cos1 <= 1.0; cos1 += 0.05) {
        const Vec3f f = thin_film_fresnel(float(cos1), float(eta2), float(d), ior_from_f0(Vec3f(0.9f, 0.5f, 0.04f)));
        for (int c = 0; c < 3; ++c) {
          EXPECT_TRUE(std::isfinite(f[c]));
          EXPECT_GE(f[c], 0.f);
          EXPECT_LE(f[c], 1.f);
        }
      }
  // The film does colour the Fresnel: a 300 nm film of IOR 1.8 on glass is not grey.
  const Vec3f f = thin_film_fresnel(1.f, 1.8f, 300.f, 1.5f);
  EXPECT_GT(max_component(f) - std::min({f.x, f.y, f.z}), 0.05f);
}

TEST(ThinFilmIridescence, MetalIorInvertsF0) {
  const Vec3f f0(0.04f, 0.5f, 0.95f);
  const Vec3f eta = ior_from_f0(f0);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(((eta[c] - 1) / (eta[c] + 1)) * ((eta[c] - 1) / (eta[c] + 1)), f0[c], 1e-5f);
}

// In the BSDF: f is linear in the factor (F = mix(F_base, F_film, w) and f is linear in F), and
// factor 0 is the plain BSDF bit for bit (the extended path is not taken).
TEST(ThinFilmIridescence, FactorMixesTheFresnelInTheBsdf) {
  for (float metallic : {0.f, 1.f}) {
    BsdfParams p;
    p.base_color = {0.8f, 0.6f, 0.3f};
    p.metallic = metallic;
    p.roughness = 0.3f;
    p.layers.iridescence.ior = 1.6f;
    p.layers.iridescence.thickness_nm = 350;
    const Vec3f wo = spherical(0.5, 0.2), wi = spherical(0.6, 3.0);
    const Vec3f plain = bsdf_eval(p, wo, wi);
    p.layers.iridescence.weight = 1.f;
    const Vec3f full = bsdf_eval(p, wo, wi);
    p.layers.iridescence.weight = 0.5f;
    const Vec3f half = bsdf_eval(p, wo, wi);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(half[c], 0.5f * (plain[c] + full[c]), 1e-4f * full[c] + 1e-6f);
    EXPECT_GT(length(full - plain), 1e-3f);  // the film changes the highlight
    // Reciprocal and within energy bounds: f(wo, wi) = f(wi, wo).
    const Vec3f back = bsdf_eval(p, wi, wo);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(half[c], back[c], 1e-5f * half[c] + 1e-7f);
    p.layers.iridescence.weight = 0.f;
    const Vec3f zero = bsdf_eval(p, wo, wi);
    EXPECT_EQ(zero.x, plain.x);
    EXPECT_EQ(zero.y, plain.y);
    EXPECT_EQ(zero.z, plain.z);
  }
}

// Directional albedo of the iridescent specular lobe stays ≤ 1: the film's F ≤ 1 replaces
// Schlick's, and the lobe's single-scattering albedo with F = 1 is below 1. (Tested on the metal
// and on the dielectric's specular layer alone, base colour black: glTF's dielectric mix
// (1 - max F(h)) diffuse + F(h) specular per direction pair is not a strict bound by itself,
// with or without the film.) Midpoint quadrature, 300×600 cells.
TEST(ThinFilmIridescence, AlbedoBounded) {
  for (float metallic : {0.f, 1.f}) {
    BsdfParams p;
    p.base_color = Vec3f(metallic > 0 ? 1.f : 0.f);
    p.metallic = metallic;
    p.roughness = 0.4f;
    p.layers.iridescence.weight = 1.f;
    p.layers.iridescence.ior = 1.8f;
    p.layers.iridescence.thickness_nm = 400;
    for (double t : {0.2, 1.0, 1.4}) {
      const Vec3f wo = spherical(t, 0.0);
      for (int c = 0; c < 3; ++c) {
        const double a = test::integrate_hemisphere([&](Vec3f wi) { return double(bsdf_eval(p, wo, wi)[c]) * wi.z; }, 300, 600);
        EXPECT_LE(a, 1.0 + 1e-2) << metallic << " " << t << " " << c;
      }
    }
  }
}

}  // namespace
}  // namespace relief
