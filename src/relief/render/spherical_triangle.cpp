// Spherical triangle solid angle and uniform sampling; see spherical_triangle.h.
#include "relief/render/spherical_triangle.h"

#include <algorithm>
#include <cmath>

namespace relief {

namespace {

struct D3 {
  double x, y, z;
};
D3 to_d(Vec3f v) { return {v.x, v.y, v.z}; }
D3 sub(D3 a, D3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
D3 add(D3 a, D3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
D3 mul(D3 a, double s) { return {a.x * s, a.y * s, a.z * s}; }
double dotd(D3 a, D3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
D3 crossd(D3 a, D3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
double lend(D3 a) { return std::sqrt(dotd(a, a)); }
D3 normd(D3 a) {
  double l = lend(a);
  return l > 0 ? mul(a, 1.0 / l) : D3{0, 0, 0};
}
// The part of x orthogonal to the unit vector y, normalised (Arvo's "orth" operator).
D3 orth(D3 x, D3 y) { return normd(sub(x, mul(y, dotd(x, y)))); }
// Angle between two vectors, robust near 0 and π (atan2 rather than acos).
double angle_between(D3 a, D3 b) { return std::atan2(lend(crossd(a, b)), dotd(a, b)); }

double solid_angle_d(D3 a, D3 b, D3 c) {
  const double la = lend(a), lb = lend(b), lc = lend(c);
  const double num = std::fabs(dotd(a, crossd(b, c)));
  const double den = la * lb * lc + dotd(a, b) * lc + dotd(a, c) * lb + dotd(b, c) * la;
  const double omega = 2.0 * std::atan2(num, den);
  return std::isfinite(omega) ? std::max(omega, 0.0) : 0.0;
}

}  // namespace

float spherical_triangle_solid_angle(Vec3f p, Vec3f v0, Vec3f v1, Vec3f v2) {
  const D3 pd = to_d(p);
  return static_cast<float>(solid_angle_d(sub(to_d(v0), pd), sub(to_d(v1), pd), sub(to_d(v2), pd)));
}

bool sample_spherical_triangle(Vec3f p, Vec3f v0, Vec3f v1, Vec3f v2, Vec2f u, Vec3f* dir, float* solid_angle) {
  const D3 pd = to_d(p);
  const D3 a0 = sub(to_d(v0), pd), b0 = sub(to_d(v1), pd), c0 = sub(to_d(v2), pd);
  const float omega_f = static_cast<float>(solid_angle_d(a0, b0, c0));
  if (solid_angle) *solid_angle = omega_f;
  if (!(omega_f > 0)) return false;
  // The triangle's vertices projected onto the unit sphere around p.
  const D3 A = normd(a0), B = normd(b0), C = normd(c0);
  // Internal angles at A, B, C: between the great-circle arcs leaving each vertex, measured
  // between the arcs' tangent directions there.
  const double alpha = angle_between(orth(B, A), orth(C, A));
  const double beta = angle_between(orth(A, B), orth(C, B));
  const double gamma = angle_between(orth(A, C), orth(B, C));
  // Girard: area = α + β + γ − π. Arvo's inversion is exact for this area, so use it (in double it
  // agrees with the Van Oosterom–Strackee value to ~1e-12 sr for the triangles we sample).
  const double area = alpha + beta + gamma - M_PI;
  if (!(area > 0) || !std::isfinite(area)) return false;

  // Arvo 1995, fig. 2: pick the sub-triangle A B Ĉ of area u0·area (Ĉ on arc AC), then a point on
  // arc B Ĉ with cos(distance from B) uniform in [Ĉ·B, 1].
  const double area_hat = double(std::clamp(u.x, 0.f, 1.f)) * area;
  const double s = std::sin(area_hat - alpha), t = std::cos(area_hat - alpha);
  const double cos_alpha = std::cos(alpha), sin_alpha = std::sin(alpha);
  const double cos_c = dotd(A, B);  // c: the arc length of edge AB
  const double uu = t - cos_alpha;
  const double vv = s + sin_alpha * cos_c;
  const double den = (vv * s + uu * t) * sin_alpha;
  double q = den != 0 ? ((vv * t - uu * s) * cos_alpha - vv) / den : 1.0;
  q = std::clamp(q, -1.0, 1.0);
  const D3 C_hat = add(mul(A, q), mul(orth(C, A), std::sqrt(std::max(0.0, 1 - q * q))));
  const double z = 1 - double(std::clamp(u.y, 0.f, 1.f)) * (1 - dotd(C_hat, B));
  const D3 P = add(mul(B, z), mul(orth(C_hat, B), std::sqrt(std::max(0.0, 1 - z * z))));
  const D3 Pn = normd(P);
  if (!(lend(Pn) > 0.5)) return false;
  *dir = normalize(Vec3f(float(Pn.x), float(Pn.y), float(Pn.z)));
  return true;
}

}  // namespace relief
