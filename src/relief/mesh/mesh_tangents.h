// Per-vertex tangents for a Mesh from MikkTSpace: the corner tangents are computed on the mesh's
// faces (OBJ quads as quads), then vertices are split wherever the corners sharing a vertex got
// different tangents, so that interpolating per vertex reproduces what the baker saw.
#pragma once

#include <string>
#include <vector>

#include "relief/mesh/mikktspace.h"
#include "relief/scene/scene.h"

namespace relief {

// Where per-vertex tangents come from (--tangents): the file's (MikkTSpace where absent), always
// MikkTSpace, or the per-triangle UV-derivative fallback of the shading code.
enum class TangentSource { File, MikkTSpace, UvDerivative };
TangentSource parse_tangent_source(const std::string& text);  // throws relief::Error

// The faces of `mesh` as MikkTSpace input: face_sizes (quads stored as (a,b,c),(a,c,d)) or
// triangles; per-corner normals (face normals where the mesh has none); texcoords of `uv_set`
// with v flipped to v-up, (u, 1 - v), since glTF and relief put v = 0 at the top of the image
// while bakers compute tangents with v up.
MikkTSpaceInput mikktspace_input(const Mesh& mesh, int uv_set);

// The prepare step for tangents, on the loaded (world-space) scene, for every mesh whose material
// has a normal map: File keeps supplied tangents and generates MikkTSpace ones where absent,
// MikkTSpace always regenerates, UvDerivative drops them (the shading code then uses the
// triangle's UV derivatives). Returns notes for the user (e.g. a normal-mapped mesh without UVs).
// World space equals the file's object space up to rounding for rigid and uniformly scaled nodes;
// under a non-uniform node scale MikkTSpace of the scaled mesh is what is computed.
std::vector<std::string> prepare_tangents(Scene& scene, TangentSource source);

// The vertex split for per-corner tangents: one output vertex per distinct (input vertex, tangent
// bits, sign), numbered in order of first use. Shared by the renderer's meshes and the GLB writer.
struct TangentVertexSplit {
  std::vector<uint32_t> source;         // output vertex -> input vertex
  std::vector<Vec4f> tangents;          // per output vertex: tangent, sign ±1
  std::vector<uint32_t> corner_output;  // per corner: its output vertex
};
TangentVertexSplit split_vertices_by_tangent(const std::vector<uint32_t>& corner_vertex,
                                             const std::vector<CornerTangent>& corners);

// Replaces mesh.tangents by MikkTSpace tangents of UV set `uv_set`, splitting vertices as needed.
// Returns false (mesh unchanged) when the mesh has no such UV set.
bool add_mikktspace_tangents(Mesh& mesh, int uv_set);

}  // namespace relief
