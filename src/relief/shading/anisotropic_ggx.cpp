// Anisotropic GGX; the formulas and their sources are in the header. Written from the papers; no
// code taken from other renderers.
#include "relief/shading/anisotropic_ggx.h"

#include <algorithm>
#include <cmath>

#include "relief/shading/bsdf.h"

namespace relief {

AnisotropicGgx anisotropic_ggx(float alpha, const AnisotropyParams& a) {
  AnisotropicGgx g{};
  const float s = std::clamp(a.strength, 0.f, 1.f);
  g.alpha_b = alpha;
  g.alpha_t = alpha + (1.f - alpha) * (s * s);  // mix(α, 1, strength²)
  const float len = std::sqrt(a.direction.x * a.direction.x + a.direction.y * a.direction.y);
  const bool usable = len > 0 && std::isfinite(len);
  g.dir_x = usable ? a.direction.x / len : 1.f;
  g.dir_y = usable ? a.direction.y / len : 0.f;
  return g;
}

float anisotropic_ggx_smith_root(const AnisotropicGgx& g, Vec3f w) {
  const Vec3f a = to_anisotropy_frame(g, w);
  const float x = g.alpha_t * a.x, y = g.alpha_b * a.y;
  return std::sqrt(x * x + y * y + a.z * a.z);
}

float anisotropic_ggx_d(const AnisotropicGgx& g, Vec3f m) {
  if (!(m.z > 0)) return 0.f;
  const Vec3f a = to_anisotropy_frame(g, m);
  const float x = a.x / g.alpha_t, y = a.y / g.alpha_b;
  // For unit m: 1 / (π α_t α_b (x²/α_t² + y²/α_b² + z²)²); dividing the bracket by |m|² makes it
  // homogeneous of degree 0 in m.
  const float t = (x * x + y * y + a.z * a.z) / dot(m, m);
  return 1.f / (kPi * g.alpha_t * g.alpha_b * t * t);
}

float anisotropic_ggx_g1(const AnisotropicGgx& g, Vec3f w) {
  return w.z > 0 ? 2.f * w.z / (w.z + anisotropic_ggx_smith_root(g, w)) : 0.f;
}

float anisotropic_ggx_vndf_pdf(const AnisotropicGgx& g, Vec3f wo, Vec3f m) {
  if (!(wo.z > 0)) return 0.f;
  const float o_dot_m = dot(wo, m);
  if (!(o_dot_m > 0)) return 0.f;
  return anisotropic_ggx_g1(g, wo) * o_dot_m * anisotropic_ggx_d(g, m) / wo.z;
}

Vec3f anisotropic_ggx_sample_vndf(const AnisotropicGgx& g, Vec3f wo, float u1, float u2) {
  // In the anisotropy frame the distribution's axes are x and y, where Heitz's stretch applies.
  const Vec3f m = ggx_sample_vndf(to_anisotropy_frame(g, wo), g.alpha_t, g.alpha_b, u1, u2);
  return from_anisotropy_frame(g, m);
}

Vec2f anisotropy_direction_on_facet(Vec2f d, const Frame& facet) {
  const Vec3f d3(d.x, d.y, 0.f);
  const Vec3f on_plane = d3 - facet.n * dot(d3, facet.n);
  const float x = dot(on_plane, facet.t), y = dot(on_plane, facet.b);
  const float len = std::sqrt(x * x + y * y);
  return len > 1e-6f ? Vec2f(x / len, y / len) : Vec2f(1.f, 0.f);
}

}  // namespace relief
