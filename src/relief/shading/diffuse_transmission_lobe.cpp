#include "relief/shading/diffuse_transmission_lobe.h"

#include <cmath>

#include "relief/math/distribution.h"

namespace relief {

Vec3f diffuse_transmission_eval_pdf(Vec3f color, Vec3f wo, Vec3f wi, float* pdf) {
  // Opposite sides only: the Lambertian BTDF of KHR_materials_diffuse_transmission ("diffuse_btdf
  // = (1/π) diffuseTransmissionColor", evaluated with the cosine on wi's side).
  if (!(wo.z * wi.z < 0)) {
    *pdf = 0.f;
    return Vec3f(0.f);
  }
  *pdf = cosine_hemisphere_pdf(std::fabs(wi.z));
  return color * kInvPi;
}

std::optional<BsdfSample> diffuse_transmission_sample(Vec3f color, Vec3f wo, Vec2f u) {
  if (wo.z == 0.f || !std::isfinite(wo.z)) return std::nullopt;
  Vec3f wi = sample_cosine_hemisphere(sample_number(u.x), sample_number(u.y));
  if (wo.z > 0) wi.z = -wi.z;  // the side opposite wo
  BsdfSample s;
  s.wi = wi;
  s.pdf = cosine_hemisphere_pdf(std::fabs(wi.z));
  if (!(s.pdf > 0)) return std::nullopt;
  s.value = color;  // (color / π) |cos| / (|cos| / π)
  s.transmitted = true;
  return s;
}

}  // namespace relief
