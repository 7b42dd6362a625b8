// The per-triangle tangent from UV derivatives: the fallback tangent frame when a mesh has no
// TANGENT (and --tangents uv-derivative). Both the shading point (render/) and the displacement
// tessellator (displacement/) build frames from it, so it lives with the other tangent code.
#pragma once

#include <cstdint>

#include "relief/math/vec.h"
#include "relief/scene/scene.h"

namespace relief {

// Tangent and sign from the triangle's UV derivatives for UV set `uv_set` (the fallback when the
// file has no TANGENT): T = ∂P/∂u, B = ∂P/∂v_up with v_up = 1 - v, because glTF puts v = 0 at the
// top of the image while normal-map green points up it. sign = +1 when cross(N, T) agrees with B,
// -1 for mirrored UVs. Returns xyz = 0 when the triangle has no UV area.
Vec4f uv_derivative_tangent(const Mesh& mesh, uint32_t triangle, int uv_set, Vec3f n);
// The same from the triangle's corners and their UVs (an instanced mesh's corners in world space).
Vec4f uv_derivative_tangent(const Vec3f p[3], const Vec2f uv[3], Vec3f n);

}  // namespace relief
