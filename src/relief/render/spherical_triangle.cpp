// Spherical triangle solid angle and uniform sampling; see spherical_triangle.h.
#include "relief/render/spherical_triangle.h"

#include <algorithm>
#include <cmath>

namespace relief {

namespace {

using D3 = SphericalTriangle::D3;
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

// a / la for la = lend(a): normd(a) without recomputing the length.
D3 unit(D3 a, double la) { return la > 0 ? mul(a, 1.0 / la) : D3{0, 0, 0}; }

double solid_angle_d(D3 a, D3 b, D3 c, double la, double lb, double lc) {
  const double num = std::fabs(dotd(a, crossd(b, c)));
  const double den = la * lb * lc + dotd(a, b) * lc + dotd(a, c) * lb + dotd(b, c) * la;
  const double omega = 2.0 * std::atan2(num, den);
  return std::isfinite(omega) ? std::max(omega, 0.0) : 0.0;
}

}  // namespace

SphericalTriangle::SphericalTriangle(Vec3f p, Vec3f v0, Vec3f v1, Vec3f v2) {
  const D3 pd = to_d(p);
  a_ = sub(to_d(v0), pd);
  b_ = sub(to_d(v1), pd);
  c_ = sub(to_d(v2), pd);
  la_ = lend(a_), lb_ = lend(b_), lc_ = lend(c_);
  area_ = solid_angle_d(a_, b_, c_, la_, lb_, lc_);
}

bool SphericalTriangle::sample(Vec2f u, Vec3f* dir) const {
  if (!(solid_angle() > 0)) return false;
  // The triangle's vertices projected onto the unit sphere around p.
  const D3 A = unit(a_, la_), B = unit(b_, lb_), C = unit(c_, lc_);
  // The internal angle α at A is the dihedral angle between the planes of the arcs AB and AC, i.e.
  // between their normals A×B and A×C. Since (A×B)×(A×C) = (A·(B×C)) A for unit A,
  //   cos α = (A×B)·(A×C) / (|A×B| |A×C|),  sin α = |A·(B×C)| / (|A×B| |A×C|),
  // with no trigonometry (and no angle at B or C: the area is the solid angle Ω, by Van Oosterom &
  // Strackee, which in double agrees with Girard's α + β + γ − π to ~1e-12 sr).
  const D3 ab = crossd(A, B), ac = crossd(A, C);
  const double norm = std::sqrt(dotd(ab, ab) * dotd(ac, ac));
  if (!(norm > 0)) return false;
  const double cos_alpha = dotd(ab, ac) / norm, sin_alpha = std::fabs(dotd(A, crossd(B, C))) / norm;

  // Arvo 1995, fig. 2: pick the sub-triangle A B Ĉ of area u0·area (Ĉ on arc AC), then a point on
  // arc B Ĉ with cos(distance from B) uniform in [Ĉ·B, 1]. sin and cos of (area_hat − α) by the
  // angle-difference identities.
  const double area_hat = double(std::clamp(u.x, 0.f, 1.f)) * area_;
  const double sin_hat = std::sin(area_hat), cos_hat = std::cos(area_hat);
  const double s = sin_hat * cos_alpha - cos_hat * sin_alpha, t = cos_hat * cos_alpha + sin_hat * sin_alpha;
  const double cos_c = dotd(A, B);  // c: the arc length of edge AB
  const double uu = t - cos_alpha;
  const double vv = s + sin_alpha * cos_c;
  const double den = (vv * s + uu * t) * sin_alpha;
  double q = den != 0 ? ((vv * t - uu * s) * cos_alpha - vv) / den : 1.0;
  q = std::clamp(q, -1.0, 1.0);
  const D3 C_hat = add(mul(A, q), mul(orth(C, A), std::sqrt(std::max(0.0, 1 - q * q))));
  const double z = 1 - double(std::clamp(u.y, 0.f, 1.f)) * (1 - dotd(C_hat, B));
  const D3 P = add(mul(B, z), mul(orth(C_hat, B), std::sqrt(std::max(0.0, 1 - z * z))));
  // normd(P), refusing what would not be a unit vector (a zero, infinite or NaN length).
  const double lp = lend(P);
  if (!(lp > 0 && lp < INFINITY)) return false;
  const D3 Pn = mul(P, 1.0 / lp);
  *dir = normalize(Vec3f(float(Pn.x), float(Pn.y), float(Pn.z)));
  return true;
}

float spherical_triangle_solid_angle(Vec3f p, Vec3f v0, Vec3f v1, Vec3f v2) {
  return SphericalTriangle(p, v0, v1, v2).solid_angle();
}

bool sample_spherical_triangle(Vec3f p, Vec3f v0, Vec3f v1, Vec3f v2, Vec2f u, Vec3f* dir, float* solid_angle) {
  const SphericalTriangle tri(p, v0, v1, v2);
  if (solid_angle) *solid_angle = tri.solid_angle();
  return tri.sample(u, dir);
}

}  // namespace relief
