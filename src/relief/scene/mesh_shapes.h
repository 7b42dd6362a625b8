// Parametric meshes built in code (the demo scene, tests, benchmarks), with analytic normals and
// tangents: T = ∂P/∂u, bitangent toward -∂P/∂v (image up, since glTF's v runs down the image), sign +1.
#pragma once

#include <functional>

#include "relief/scene/scene.h"

namespace relief {

// P(u, v) for u, v in [0,1]; the mesh is a (nu × nv)-quad grid of it, two triangles per quad,
// wound counter-clockwise around N = normalize(cross(∂P/∂u, -∂P/∂v)).
Mesh make_parametric_mesh(const std::function<Vec3f(float, float)>& surface, int nu, int nv, Vec2f uv_scale = {1, 1});

Mesh make_uv_sphere(Vec3f center, float radius, int nu = 96, int nv = 48);
// Torus around the Y axis; `major` ring radius, `minor` tube radius.
Mesh make_torus(Vec3f center, float major, float minor, int nu = 96, int nv = 48);
// A square in the plane y = height, x and z in [-half, half], facing +Y; uv repeats `tiles` times.
Mesh make_floor(float half, float height, float tiles);
// A quad facing `normal` (unit), centred at `center`, with edge length `size`.
Mesh make_quad(Vec3f center, Vec3f normal, float size);

}  // namespace relief
