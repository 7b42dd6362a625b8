// Shadow-terminator terms; formulas re-derived from the two papers cited in the header.
#include "relief/shading/shadow_terminator.h"

#include <algorithm>
#include <cmath>

namespace relief {

float chiang_shadowing(Vec3f ng, Vec3f wi) {
  const float ng_wi = dot(ng, wi), ns_wi = wi.z, ns_ng = ng.z;
  if (!(ng_wi > 0) || !(ns_wi > 0) || !(ns_ng > 0)) return 0.f;
  // G = <ng,wi> / (<ns,wi> <ns,ng>): the projected area of the tilted facet that the light sees,
  // relative to what the shading normal alone claims it sees.
  const float g = std::min(1.f, ng_wi / (ns_wi * ns_ng));
  return g * (1.f + g * (1.f - g));  // -g³ + g² + g
}

float estevez_shadowing(Vec3f ng, Vec3f wi) {
  const float cos_d = std::min(std::fabs(ng.z), 1.f);
  if (!(cos_d > 0)) return 0.f;
  const float tan2_d = (1.f - cos_d * cos_d) / (cos_d * cos_d);
  const float alpha2 = std::clamp(0.125f * tan2_d, 0.f, 1.f);
  const float cos_i = std::max(std::fabs(wi.z), 1e-6f);
  const float tan2_i = (1.f - cos_i * cos_i) / (cos_i * cos_i);
  return 2.f / (1.f + std::sqrt(1.f + alpha2 * tan2_i));
}

}  // namespace relief
