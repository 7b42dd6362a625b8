// KHR_materials_diffuse_transmission's lobe: Lambertian transmission to the other side of the
// surface, f = color / π for wo and wi on opposite sides (0 on the same side), sampled by the
// cosine on wi's side. Reciprocal (f(wo, wi) = f(wi, wo)) and of albedo color (≤ 1 for color ≤ 1).
// The dielectric base weighs it by (1 - t) dt (1 - F) (dielectric_btdf.h); in the local frame of
// bsdf.h (z = the normal it acts on).
#pragma once

#include <optional>

#include "relief/shading/bsdf.h"

namespace relief {

Vec3f diffuse_transmission_eval_pdf(Vec3f color, Vec3f wo, Vec3f wi, float* pdf);
// u: two numbers in [0, 1). transmitted is set on the sample.
std::optional<BsdfSample> diffuse_transmission_sample(Vec3f color, Vec3f wo, Vec2f u);

}  // namespace relief
