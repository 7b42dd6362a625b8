// MikkTSpace tangent frames (Mikkelsen 2008, "Simulation of Wrinkled Surfaces Revisited"), computed so
// that the result is bit-identical to the reference implementation mikktspace.c driven through
// genTangSpaceDefault() (angular threshold 180 degrees), with its welding by exact float ==, its
// quad handling and its special cases. See mikktspace.cpp for how each phase mirrors the reference.
#pragma once

#include <cstdint>
#include <vector>

#include "relief/math/vec.h"

namespace relief {

// One mesh as MikkTSpace sees it: faces of 3 or 4 corners, attributes per corner (faces consecutive).
struct MikkTSpaceInput {
  std::vector<uint8_t> face_sizes;  // 3 or 4 per face
  std::vector<Vec3f> positions;     // one per corner, sum(face_sizes) entries
  std::vector<Vec3f> normals;       // one per corner
  std::vector<Vec2f> texcoords;     // one per corner, as the baker saw them (v up)
};

struct CornerTangent {
  Vec3f tangent;
  float sign;  // bitangent = sign * cross(normal, tangent)
};

// Wall-clock seconds spent in each phase of one compute_mikktspace() call (for benchmarks).
struct MikkTSpacePhaseTimes {
  double setup = 0;      // validation, triangle list, quad diagonal choice
  double weld = 0;       // welding identical (position, normal, uv) corners
  double triangles = 0;  // degenerate triangles, per-triangle derivatives, quad orientation
  double neighbors = 0;  // edge adjacency
  double groups = 0;     // grouping of triangle corners around each welded vertex
  double spaces = 0;     // averaged tangent space per group
  double output = 0;     // writing corners, degenerate triangle epilogue
};

// Per corner, same order as the input. Throws relief::Error on faces with other than 3/4 corners or
// size mismatches. Runs parallel (TBB) where that cannot change the result; the result does not depend on
// the number of threads.
std::vector<CornerTangent> compute_mikktspace(const MikkTSpaceInput& mesh);
std::vector<CornerTangent> compute_mikktspace(const MikkTSpaceInput& mesh, MikkTSpacePhaseTimes* times);

}  // namespace relief
