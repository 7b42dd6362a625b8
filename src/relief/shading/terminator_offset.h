// Shadow-ray origins for coarse meshes with smooth vertex normals: Hanika 2021, "Hacking the Shadow
// Terminator" (Ray Tracing Gems II, ch. 4).
//
// A flat triangle that stands for a curved surface shadows itself and its neighbours where the
// smooth normals say the light still arrives, and the terminator comes out faceted. Hanika moves
// the shadow-ray origin onto the curved surface that the vertex normals suggest: the hit point p is
// projected onto the tangent plane of each vertex (position p_i, normal n_i), but only where it
// lies below that plane, q_i = p - min(0, <p - p_i, n_i>) n_i, and the projections are blended with
// the barycentrics, p' = Σ b_i q_i. On a flat triangle with flat normals p' = p; at a vertex p' = p.
// The usual ray offset (render/ray_offset.h) is then applied at p'.
#pragma once

#include <cstdint>

#include "relief/math/vec.h"

namespace relief {

// p' for the point with barycentrics (b0, b1, b2) of the triangle (p0, p1, p2) with unit normals
// (n0, n1, n2) on the side being shaded.
Vec3f terminator_offset_point(Vec3f p, const Vec3f pos[3], const Vec3f nrm[3], float b0, float b1, float b2);

// The same for a triangle of an indexed mesh hit at barycentrics (b1, b2) (Embree's u, v): `corner`
// holds its three vertex indices into the vertex arrays `positions` and `normals` (plain arrays, so
// that shading needs no scene type); `front_face` says which side is shaded (the normals are
// negated for the back). The caller checks that the mesh has vertex normals.
Vec3f terminator_offset_point(const Vec3f* positions, const Vec3f* normals, const uint32_t corner[3], float b1, float b2,
                              Vec3f p, bool front_face);

}  // namespace relief
