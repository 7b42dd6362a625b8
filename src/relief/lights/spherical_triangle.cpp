// Spherical triangle solid angle and uniform sampling; see spherical_triangle.h.
#include "relief/lights/spherical_triangle.h"

#include <algorithm>
#include <cmath>

#include <emmintrin.h>

namespace relief {

namespace {

using D3 = SphericalTriangle::D3;
D3 to_d(Vec3f v) { return {v.x, v.y, v.z}; }
D3 sub(D3 a, D3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
double dotd(D3 a, D3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
D3 crossd(D3 a, D3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
double lend(D3 a) { return std::sqrt(dotd(a, a)); }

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

// The D3 arithmetic above in SSE2 lanes: (x, y) in one register, z in the low lane of another.
// Each lane does the scalar operation (IEEE double add, sub, mul, div, sqrt are exact per lane),
// and dot products add in dotd's order ((x + y) + z), so the sampling below gives the scalar
// code's numbers bit for bit (tests/spherical_triangle_test.cpp keeps that code as its reference)
// in fewer instructions: it runs once per light sample on an emissive triangle.
namespace {
struct L3 {
  __m128d xy, z;  // z in the low lane
};
L3 load(const D3& a) { return {_mm_loadu_pd(&a.x), _mm_load_sd(&a.z)}; }
L3 lmul(L3 a, __m128d s) { return {_mm_mul_pd(a.xy, s), _mm_mul_sd(a.z, s)}; }  // s broadcast
L3 ladd(L3 a, L3 b) { return {_mm_add_pd(a.xy, b.xy), _mm_add_sd(a.z, b.z)}; }
L3 lsub(L3 a, L3 b) { return {_mm_sub_pd(a.xy, b.xy), _mm_sub_sd(a.z, b.z)}; }
__m128d ldot(L3 a, L3 b) {  // in the low lane
  const __m128d m = _mm_mul_pd(a.xy, b.xy);
  return _mm_add_sd(_mm_add_sd(m, _mm_unpackhi_pd(m, m)), _mm_mul_sd(a.z, b.z));
}
L3 lcross(L3 a, L3 b) {
  // (a.y b.z − a.z b.y, a.z b.x − a.x b.z) and a.x b.y − a.y b.x.
  const __m128d a_yz = _mm_shuffle_pd(a.xy, a.z, 1), b_yz = _mm_shuffle_pd(b.xy, b.z, 1);
  const __m128d a_zx = _mm_unpacklo_pd(a.z, a.xy), b_zx = _mm_unpacklo_pd(b.z, b.xy);
  const __m128d xy = _mm_sub_pd(_mm_mul_pd(a_yz, b_zx), _mm_mul_pd(a_zx, b_yz));
  const __m128d p = _mm_mul_pd(a.xy, _mm_shuffle_pd(b.xy, b.xy, 1));  // (a.x b.y, a.y b.x)
  return {xy, _mm_sub_sd(p, _mm_unpackhi_pd(p, p))};
}
double lo(__m128d v) { return _mm_cvtsd_f64(v); }
__m128d bcast(double v) { return _mm_set1_pd(v); }
L3 lunit(L3 a, double la) { return la > 0 ? lmul(a, bcast(1.0 / la)) : L3{_mm_setzero_pd(), _mm_setzero_pd()}; }
// Arvo's "orth" operator: the part of x orthogonal to the unit vector y, normalised.
L3 lnorm(L3 a) { return lunit(a, std::sqrt(lo(ldot(a, a)))); }
L3 lorth(L3 x, L3 y) { return lnorm(lsub(x, lmul(y, bcast(lo(ldot(x, y)))))); }
}  // namespace

bool SphericalTriangle::sample(Vec2f u, Vec3f* dir) const {
  if (!(solid_angle() > 0)) return false;
  // The triangle's vertices projected onto the unit sphere around p.
  const L3 A = lunit(load(a_), la_), B = lunit(load(b_), lb_), C = lunit(load(c_), lc_);
  // The internal angle α at A is the dihedral angle between the planes of the arcs AB and AC, i.e.
  // between their normals A×B and A×C. Since (A×B)×(A×C) = (A·(B×C)) A for unit A,
  //   cos α = (A×B)·(A×C) / (|A×B| |A×C|),  sin α = |A·(B×C)| / (|A×B| |A×C|),
  // with no trigonometry (and no angle at B or C: the area is the solid angle Ω, by Van Oosterom &
  // Strackee, which in double agrees with Girard's α + β + γ − π to ~1e-12 sr).
  const L3 ab = lcross(A, B), ac = lcross(A, C);
  const double norm = std::sqrt(lo(ldot(ab, ab)) * lo(ldot(ac, ac)));
  if (!(norm > 0)) return false;
  const double cos_alpha = lo(ldot(ab, ac)) / norm, sin_alpha = std::fabs(lo(ldot(A, lcross(B, C)))) / norm;

  // Arvo 1995, fig. 2: pick the sub-triangle A B Ĉ of area u0·area (Ĉ on arc AC), then a point on
  // arc B Ĉ with cos(distance from B) uniform in [Ĉ·B, 1]. sin and cos of (area_hat − α) by the
  // angle-difference identities.
  const double area_hat = double(std::clamp(u.x, 0.f, 1.f)) * area_;
  const double sin_hat = std::sin(area_hat), cos_hat = std::cos(area_hat);
  const double s = sin_hat * cos_alpha - cos_hat * sin_alpha, t = cos_hat * cos_alpha + sin_hat * sin_alpha;
  const double cos_c = lo(ldot(A, B));  // c: the arc length of edge AB
  const double uu = t - cos_alpha;
  const double vv = s + sin_alpha * cos_c;
  const double den = (vv * s + uu * t) * sin_alpha;
  double q = den != 0 ? ((vv * t - uu * s) * cos_alpha - vv) / den : 1.0;
  q = std::clamp(q, -1.0, 1.0);
  const L3 C_hat = ladd(lmul(A, bcast(q)), lmul(lorth(C, A), bcast(std::sqrt(std::max(0.0, 1 - q * q)))));
  const double z = 1 - double(std::clamp(u.y, 0.f, 1.f)) * (1 - lo(ldot(C_hat, B)));
  const L3 P = ladd(lmul(B, bcast(z)), lmul(lorth(C_hat, B), bcast(std::sqrt(std::max(0.0, 1 - z * z)))));
  // normd(P), refusing what would not be a unit vector (a zero, infinite or NaN length).
  const double lp = std::sqrt(lo(ldot(P, P)));
  if (!(lp > 0 && lp < INFINITY)) return false;
  const L3 Pn = lmul(P, bcast(1.0 / lp));
  alignas(16) double xy[2];
  _mm_store_pd(xy, Pn.xy);
  *dir = normalize(Vec3f(float(xy[0]), float(xy[1]), float(lo(Pn.z))));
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
