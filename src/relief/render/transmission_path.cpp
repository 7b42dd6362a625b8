#include "relief/render/transmission_path.h"

#include <algorithm>
#include <cmath>

namespace relief {

Vec3f volume_absorption(const VolumeMaterial& v) {
  if (!(v.attenuation_distance > 0) || !std::isfinite(v.attenuation_distance)) return Vec3f(0.f);
  Vec3f sigma;
  for (int i = 0; i < 3; ++i) {
    const float c = std::clamp(v.attenuation_color[i], 0.f, 1.f);
    sigma[i] = c > 0 ? -std::log(c) / v.attenuation_distance : INFINITY;
  }
  return sigma;
}

Vec3f medium_transmittance(const PathMedium& m, float t) {
  Vec3f tr;
  for (int i = 0; i < 3; ++i) tr[i] = m.sigma[i] > 0 ? std::exp(-m.sigma[i] * t) : 1.f;  // (σ = 0: no 0·∞)
  return tr;
}

PathMedium medium_after_crossing(const PathMedium& m, const Material& mat, bool front_face) {
  if (!mat.volume.present()) return m;  // thin-walled: no volume behind the surface
  if (front_face) return {true, volume_absorption(mat.volume)};
  return {};  // leaving through a back face
}

}  // namespace relief
