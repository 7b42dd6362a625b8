#include "relief/shading/bump_map.h"

#include <cmath>

namespace relief {

namespace {

Vec2f texture_coordinates(const TextureRef& ref, Vec2f uv) { return ref.transform.identity() ? uv : ref.transform.apply(uv); }

}  // namespace

float sample_height(const Texture& tex, const TextureRef& ref, Vec2f uv) {
  return sample_texture(tex, texture_coordinates(ref, uv)).x;
}

Vec2f height_gradient(const Texture& tex, const TextureRef& ref, Vec2f uv) {
  const Vec2f st = texture_coordinates(ref, uv);
  const float ds = 1.f / float(std::max(tex.width(), 1)), dt = 1.f / float(std::max(tex.height(), 1));
  const float gs = (sample_texture(tex, {st.x + ds, st.y}).x - sample_texture(tex, {st.x - ds, st.y}).x) / (2 * ds);
  const float gt = (sample_texture(tex, {st.x, st.y + dt}).x - sample_texture(tex, {st.x, st.y - dt}).x) / (2 * dt);
  // Chain rule: st = M·uv + offset, so ∂h/∂uv_j = Σ_i ∂h/∂st_i · M_ij, M's columns = M·e_j.
  const Vec2f mu = ref.transform.identity() ? Vec2f(1, 0) : ref.transform.apply_vector({1, 0});
  const Vec2f mv = ref.transform.identity() ? Vec2f(0, 1) : ref.transform.apply_vector({0, 1});
  const float dh_du = gs * mu.x + gt * mu.y, dh_dv = gs * mv.x + gt * mv.y;
  return {dh_du, -dh_dv};
}

Vec2f uv_lengths(const Vec3f p[3], const Vec2f uv[3], Vec3f n) {
  const Vec3f dp1 = p[1] - p[0], dp2 = p[2] - p[0];
  const float du1 = uv[1].x - uv[0].x, du2 = uv[2].x - uv[0].x;
  const float dv1 = uv[1].y - uv[0].y, dv2 = uv[2].y - uv[0].y;
  const float det = du1 * dv2 - du2 * dv1;
  if (!(std::fabs(det) > 1e-20f)) return {0, 0};
  // Solve [dp1 dp2] = [∂p/∂u ∂p/∂v] [du1 du2; dv1 dv2].
  const float inv = 1.f / det;
  Vec3f pu = (dp1 * dv2 - dp2 * dv1) * inv, pv = (dp2 * du1 - dp1 * du2) * inv;
  pu = pu - n * dot(n, pu);
  pv = pv - n * dot(n, pv);
  const float lu = length(pu), lv = length(pv);
  if (!std::isfinite(lu) || !std::isfinite(lv)) return {0, 0};
  return {lu, lv};
}

Vec3f bump_tangent_space_normal(Vec2f g, Vec2f lengths, float scale) {
  if (!(lengths.x > 0) || !(lengths.y > 0)) return {0, 0, 1};
  Vec3f n = normalize(Vec3f(-scale * g.x / lengths.x, -scale * g.y / lengths.y, 1.f));
  return std::isfinite(n.x) && std::isfinite(n.y) ? n : Vec3f(0, 0, 1);
}

Vec3f apply_bump(const TangentFrame& f, Vec3f ns, Vec3f n_ts, float sign) {
  const TangentFrame around_ns = make_tangent_frame(ns, f.t, sign);
  return apply_tangent_space_normal(around_ns, n_ts);
}

}  // namespace relief
