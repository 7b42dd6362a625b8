// Thin-film interference Fresnel; the model, its derivation and its sources are in the header.
// Written from the papers; no code taken from other renderers.
#include "relief/shading/thin_film_iridescence.h"

#include <algorithm>
#include <cmath>

namespace relief {

namespace {

// One Gaussian of a matching function in wavenumber: amplitude A (per unit κ), centre κ0 (1/nm),
// width σ (1/nm).
struct Lobe {
  double a, k0, sigma;
};

// Wyman, Sloan, Shirley 2013, multi-lobe fit: weight α, mean μ, left and right widths (nm).
struct WymanLobe {
  double alpha, mu, s1, s2;
};
constexpr WymanLobe kX[3] = {{1.056, 599.8, 37.9, 31.0}, {0.362, 442.0, 16.0, 26.7}, {-0.065, 501.1, 20.4, 26.2}};
constexpr WymanLobe kY[2] = {{0.821, 568.8, 46.9, 40.5}, {0.286, 530.9, 16.3, 31.1}};
constexpr WymanLobe kZ[2] = {{1.217, 437.0, 11.8, 36.0}, {0.681, 459.0, 26.0, 13.8}};

// A lobe moved to wavenumber (header): same area α sqrt(π/2) (σ1 + σ2), centre 1/μ, width
// (σ1 + σ2) / (2 μ²), hence amplitude α μ².
constexpr Lobe to_wavenumber(WymanLobe w) { return {w.alpha * w.mu * w.mu, 1.0 / w.mu, 0.5 * (w.s1 + w.s2) / (w.mu * w.mu)}; }

struct Curves {
  Lobe x[3], y[2], z[2];
};
constexpr Curves kCurves = {{to_wavenumber(kX[0]), to_wavenumber(kX[1]), to_wavenumber(kX[2])},
                            {to_wavenumber(kY[0]), to_wavenumber(kY[1])},
                            {to_wavenumber(kZ[0]), to_wavenumber(kZ[1])}};
constexpr double kTwoPi = 6.283185307179586;
constexpr double kSqrtTwoPi = 2.5066282746310002;

template <int N>
double gaussians_at(const Lobe (&l)[N], double kappa) {
  double s = 0;
  for (const Lobe& g : l) s += g.a * std::exp(-0.5 * (kappa - g.k0) * (kappa - g.k0) / (g.sigma * g.sigma));
  return s;
}

// ∫ s(κ) cos(2π x κ) dκ for the Gaussians of one matching function (header, §4 of the paper).
template <int N>
float fourier_at(const Lobe (&l)[N], float x) {
  float s = 0;
  for (const Lobe& g : l) {
    const float sig = float(g.sigma);
    s += float(g.a * kSqrtTwoPi * g.sigma) * std::exp(-float(2.0 * kPi * kPi) * sig * sig * x * x) *
         std::cos(float(kTwoPi * g.k0) * x);
  }
  return s;
}

template <int N>
double area_of(const Lobe (&l)[N]) {
  double s = 0;
  for (const Lobe& g : l) s += g.a * kSqrtTwoPi * g.sigma;
  return s;
}

const Vec3f kArea(float(area_of(kCurves.x)), float(area_of(kCurves.y)), float(area_of(kCurves.z)));

// Linear sRGB from XYZ (IEC 61966-2-1), rows.
constexpr float kXyzToRgb[3][3] = {{3.2404542f, -1.5371385f, -0.4985314f},
                                   {-0.9692660f, 1.8760108f, 0.0415560f},
                                   {0.0556434f, -0.2040259f, 1.0572252f}};
Vec3f matrix_times(Vec3f v) {
  return {kXyzToRgb[0][0] * v.x + kXyzToRgb[0][1] * v.y + kXyzToRgb[0][2] * v.z,
          kXyzToRgb[1][0] * v.x + kXyzToRgb[1][1] * v.y + kXyzToRgb[1][2] * v.z,
          kXyzToRgb[2][0] * v.x + kXyzToRgb[2][1] * v.y + kXyzToRgb[2][2] * v.z};
}
const Vec3f kWhite = matrix_times(Vec3f(1.f));  // the E-white's RGB before balancing

// The Airy series' coefficients (header) of one polarisation, from the signed amplitudes.
struct Series {
  float c0 = 0, q = 0, k = 0;  // Cm = q^m k
};
Series series_of(float r12, float r23) {
  const float R12 = r12 * r12, R23 = r23 * r23, T = 1.f - R12;
  const float rs = T * T * R23 / std::max(1.f - R12 * R23, 1e-12f);
  return {R12 + rs, -r12 * r23, rs - T};
}

// The film over one base IOR, in linear sRGB.
Vec3f film_rgb(float cos1, float eta2, float d, float eta3) {
  if (!(cos1 > 1e-6f)) return Vec3f(1.f);  // grazing: every interface reflects fully (and 0/0 otherwise)
  // Snell (outside IOR 1): sin θ2 = sin θ1 / η2, sin θ3 = sin θ1 / η3.
  const float sin1_2 = std::max(0.f, 1.f - cos1 * cos1);
  const float cos2 = std::sqrt(std::max(0.f, 1.f - sin1_2 / (eta2 * eta2)));
  const float cos3 = std::sqrt(std::max(0.f, 1.f - sin1_2 / (eta3 * eta3)));
  // Fresnel amplitudes (s and p; both interfaces in the same sign convention).
  const float r12s = (cos1 - eta2 * cos2) / (cos1 + eta2 * cos2);
  const float r12p = (eta2 * cos1 - cos2) / (eta2 * cos1 + cos2);
  const float r23s = (eta2 * cos2 - eta3 * cos3) / (eta2 * cos2 + eta3 * cos3);
  const float r23p = (eta3 * cos2 - eta2 * cos3) / (eta3 * cos2 + eta2 * cos3);
  const Series s = series_of(r12s, r23s), p = series_of(r12p, r23p);
  const float opd = 2.f * eta2 * d * cos2;  // nm
  // C0 is wavelength independent: it integrates to C0 × area, i.e. C0 after normalisation.
  Vec3f xyz(0.5f * (s.c0 + p.c0));
  float qs = 1.f, qp = 1.f;
  for (int m = 1; m <= kFilmOrders; ++m) {
    qs *= s.q;
    qp *= p.q;
    const float cm = 0.5f * (qs * s.k + qp * p.k);  // the unpolarised mean of the two series
    const float x = float(m) * opd;
    xyz += Vec3f(fourier_at(kCurves.x, x), fourier_at(kCurves.y, x), fourier_at(kCurves.z, x)) / kArea * (2.f * cm);
  }
  return film_xyz_to_rgb(xyz);
}

}  // namespace

Vec3f film_xyz_sensitivity(double kappa) {
  return {float(gaussians_at(kCurves.x, kappa)), float(gaussians_at(kCurves.y, kappa)), float(gaussians_at(kCurves.z, kappa))};
}

Vec3f film_xyz_sensitivity_area() { return kArea; }

Vec3f film_xyz_to_rgb(Vec3f xyz) { return matrix_times(xyz) / kWhite; }

Vec3f ior_from_f0(Vec3f f0) {
  Vec3f eta;
  for (int c = 0; c < 3; ++c) {
    const float s = std::sqrt(std::clamp(f0[c], 0.f, 0.9999f));
    eta[c] = (1.f + s) / (1.f - s);
  }
  return eta;
}

Vec3f thin_film_fresnel(float cos_theta, float film_ior, float thickness_nm, float base_ior) {
  const float c = std::clamp(std::fabs(cos_theta), 0.f, 1.f);
  const Vec3f rgb = film_rgb(c, std::max(film_ior, 1.f), std::max(thickness_nm, 0.f), std::max(base_ior, 1.f));
  return vmin(vmax(rgb, Vec3f(0.f)), Vec3f(1.f));
}

Vec3f thin_film_fresnel(float cos_theta, float film_ior, float thickness_nm, Vec3f base_ior) {
  if (base_ior.x == base_ior.y && base_ior.y == base_ior.z) return thin_film_fresnel(cos_theta, film_ior, thickness_nm, base_ior.x);
  Vec3f out;
  for (int ch = 0; ch < 3; ++ch) out[ch] = thin_film_fresnel(cos_theta, film_ior, thickness_nm, base_ior[ch])[ch];
  return out;
}

}  // namespace relief
