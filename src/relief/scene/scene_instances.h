// Instanced meshes (Mesh::instanced + Scene::instances): placing an object-space mesh in world
// space, flattening instances back into world-space copies where a consumer needs world-space
// triangles (displacement, baking, emissive meshes for the light set), and the counts and bounds
// that see through instances.
#pragma once

#include <cstdint>
#include <functional>

#include "relief/scene/scene.h"

namespace relief {

// Transforms `m` in place to world space exactly as the glTF loader flattens a node's mesh
// (glTF 2.0 §3.7.4): positions by `world`, normals by its inverse transpose and tangents by it
// (both renormalised); a mirroring transform (determinant < 0) flips every tangent's bitangent
// sign and swaps two corners of every triangle so that counter-clockwise stays the front.
// Returns the index of the first vertex that became non-finite, or SIZE_MAX when none did.
size_t transform_mesh_to_world(Mesh& m, const Mat4& world);

MeshInstance make_instance(uint32_t mesh, const Mat4& object_to_world);

// Replaces every instanced mesh that `which` selects (all when `which` is empty) by world-space
// copies, one per instance: the first copy takes the mesh's own index, the others are appended
// in instance order, and the instances are removed. Mesh indices of the other meshes stay.
void flatten_instances(Scene& scene, const std::function<bool(const Mesh&)>& which = {});

// Leaves room for one more vertex in every mesh's positions (a zero vertex written there and
// popped): Embree reads each vertex with a 16-byte load, and render/accel_build shares a position
// array with Embree without a copy only when the 4 bytes past its last vertex are readable.
void reserve_vertex_padding(Mesh& m);
void reserve_vertex_padding(Scene& scene);

// Triangles stored (each instanced mesh once) and triangles drawn (each instance counted).
uint64_t unique_triangle_count(const Scene& scene);
uint64_t drawn_triangle_count(const Scene& scene);

// World-space bounds: non-instanced meshes' vertices, and for each instance the eight transformed
// corners of its mesh's object-space box (conservative for rotated instances, exact otherwise).
Bounds3f scene_bounds(const Scene& scene);

}  // namespace relief
