// Polynomial atan2 and acos for the direction-to-map conversion of environment lookups
// (equirect_uv), which otherwise spends most of its time in libm's atan2f and acosf.
//
// Both are minimax polynomials after a classical range reduction (see Muller, "Elementary
// Functions", 3rd ed. 2016, §11: reduction of atan by atan(t) = π/4 + atan((t−1)/(t+1)) and
// atan(t) = π/2 − atan(1/t); Abramowitz & Stegun 4.4.45-46 for acos(a) = sqrt(1−a)·Q(a)).
// The coefficients are our own fit, by Remez's algorithm in scripts/fit_inverse_trig.py:
//   atan(z) ≈ z·P(z²) on |z| ≤ tan(π/8), 5 terms: 3.5e-9 rad;
//   acos(a) ≈ sqrt(1−a)·Q(a) on a ∈ [0, 1], 8 terms: 1.3e-8 rad;
// in float arithmetic the results are within 4e-7 rad of the exact value (measured worst: atan2
// 2.7e-7, acos 3.5e-7, where libm's correctly rounded float acos is off by up to 2.1e-7 from
// rounding its result alone; tests/fast_inverse_trig_test.cpp sweeps the domains and asserts the
// bound). For an equirectangular map that is 6e-8 in u and 1.3e-7 in v: a thousandth of a texel
// of a 16384 × 8192 map. Plain float operations, no tables, so the result is the same on every
// thread.
#pragma once

#include <cmath>

namespace relief {

// π − r for r in [0, π], with π as float plus its remainder (float(π) is 8.7e-8 above π).
inline float pi_minus(float r) {
  constexpr float kPiHi = 3.14159274f, kPiLo = -8.74227766e-8f;
  return (kPiHi - r) + kPiLo;
}

// atan2(y, x) in [−π, π], with atan2's results for signed zeros (atan2(±0, −0) = ±π, atan2(±0, +0)
// = ±0) and on the axes; NaN in, NaN out.
inline float fast_atan2(float y, float x) {
  constexpr float kTanPi8 = 0.414213562f, kTan3Pi8 = 2.414213562f;
  constexpr float kPi2 = 1.57079632679490f, kPi4 = 0.785398163397448f;
  const float ax = std::fabs(x), ay = std::fabs(y);
  // atan(ay / ax) = base + atan(num / den) with |num / den| <= tan(π/8).
  float num = ay, den = ax, base = 0.f;
  if (ay > kTan3Pi8 * ax) {
    num = -ax, den = ay, base = kPi2;
  } else if (ay > kTanPi8 * ax) {
    num = ay - ax, den = ay + ax, base = kPi4;
  }
  const float z = den > 0 ? num / den : num * den;  // den = 0 only at the origin (z = 0); NaN stays NaN
  const float s = z * z;
  const float p = 0.9999999f + s * (-0.33332205f + s * (0.19961967f + s * (-0.13754813f + s * 0.07734561f)));
  float r = base + z * p;
  if (std::signbit(x)) r = pi_minus(r);
  return std::copysign(r, y);
}

// acos(x) for x in [−1, 1] (callers clamp); NaN in, NaN out.
inline float fast_acos(float x) {
  const float a = std::fabs(x);
  const float q = 1.5707964f +
                  a * (-0.21459989f +
                       a * (0.088999264f +
                            a * (-0.050312784f +
                                 a * (0.031335473f + a * (-0.017808987f + a * (0.0072454507f + a * -0.0014414807f))))));
  const float r = std::sqrt(std::fmax(0.f, 1.f - a)) * q;
  return x < 0 ? pi_minus(r) : r;
}

}  // namespace relief
