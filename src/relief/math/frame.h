// Frame: an orthonormal basis (t, b, n) with conversions between world and local coordinates.
// Local z is n; BSDFs work in this local frame only.
#pragma once

#include <cmath>

#include "relief/math/vec.h"

namespace relief {

struct Frame {
  Vec3f t{1, 0, 0}, b{0, 1, 0}, n{0, 0, 1};

  Vec3f to_local(Vec3f v) const { return {dot(v, t), dot(v, b), dot(v, n)}; }
  Vec3f to_world(Vec3f v) const { return t * v.x + b * v.y + n * v.z; }

  // Any orthonormal frame around a unit n: Duff et al. 2017, "Building an Orthonormal Basis,
  // Revisited" (JCGT 6(1)), listing 3.
  static Frame from_normal(Vec3f n) {
    float sign = std::copysign(1.f, n.z);
    float a = -1.f / (sign + n.z);
    float b = n.x * n.y * a;
    Frame f;
    f.t = {1.f + sign * n.x * n.x * a, sign * b, -sign * n.x};
    f.b = {b, sign + n.y * n.y * a, -n.y};
    f.n = n;
    return f;
  }
};

}  // namespace relief
