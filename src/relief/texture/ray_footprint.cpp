#include "relief/texture/ray_footprint.h"

#include <cmath>

#include "relief/math/frame.h"

namespace relief {

UvFootprint uv_footprint(Vec3f dir, Vec3f n, float width, Vec3f dpdu, Vec3f dpdv) {
  UvFootprint fp;
  const float dn = dot(dir, n);
  if (!(width > 0) || !(std::fabs(dn) > 1e-4f)) return fp;
  // Two offsets perpendicular to the ray, carried along it onto the tangent plane.
  const Frame f = Frame::from_normal(dir);
  const Vec3f ex = f.t * width, ey = f.b * width;
  const Vec3f dpdx = ex - dir * (dot(ex, n) / dn), dpdy = ey - dir * (dot(ey, n) / dn);
  // Least squares: [dpdu dpdv] (du, dv) = dp.
  const float a00 = dot(dpdu, dpdu), a01 = dot(dpdu, dpdv), a11 = dot(dpdv, dpdv);
  const float det = a00 * a11 - a01 * a01;
  if (!(std::fabs(det) > 1e-30f) || !std::isfinite(det)) return fp;
  const float inv = 1.f / det;
  auto solve = [&](Vec3f dp) {
    const float b0 = dot(dpdu, dp), b1 = dot(dpdv, dp);
    return Vec2f{(a11 * b0 - a01 * b1) * inv, (a00 * b1 - a01 * b0) * inv};
  };
  fp.duvdx = solve(dpdx);
  fp.duvdy = solve(dpdy);
  fp.valid = std::isfinite(fp.duvdx.x) && std::isfinite(fp.duvdx.y) && std::isfinite(fp.duvdy.x) && std::isfinite(fp.duvdy.y);
  return fp;
}

float texture_lod(const Texture& tex, const UvFootprint& fp, const TextureTransform& transform) {
  if (!fp.valid || tex.empty()) return 0;
  Vec2f dx = fp.duvdx, dy = fp.duvdy;
  if (!transform.identity()) dx = transform.apply_vector(dx), dy = transform.apply_vector(dy);
  const float w = float(tex.width()), h = float(tex.height());
  const float lx = std::sqrt(dx.x * dx.x * w * w + dx.y * dx.y * h * h), ly = std::sqrt(dy.x * dy.x * w * w + dy.y * dy.y * h * h);
  const float width = std::max(lx, ly);
  return width > 1 ? std::log2(width) : 0.f;
}

}  // namespace relief
