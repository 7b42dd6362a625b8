// `relief tangents`: MikkTSpace tangents for an asset's own faces, in the file's own order.
//   --dump   prints "face corner tx ty tz sign" per face corner (%.9g, the reference vectors' format)
//   --check  compares the file's TANGENT with recomputed MikkTSpace: angular error distribution and
//            the number of sign disagreements
//   -o OUT.glb writes the asset with TANGENT added to every primitive that lacks it
// Faces are the file's: OBJ faces in file order (quads as quads, texcoords as stored, v up),
// glTF triangles primitive by primitive in mesh order, with v flipped to v up.
#pragma once

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "relief/math/vec.h"
#include "relief/scene/load_scene.h"

namespace relief {

struct TangentToolOptions {
  std::string input;
  std::string output;  // .glb to write (glTF input only)
  bool dump = false;
  bool check = false;
  LoadOptions load;
};

// What `--dump` prints, as data (the Python module's relief.tangents): one entry per face corner,
// in the file's order. `face` counts faces over the whole file as --dump numbers them.
struct FileTangents {
  std::vector<uint32_t> face, corner;
  std::vector<int32_t> mesh, primitive;  // glTF mesh and primitive of the corner; -1 for OBJ
  std::vector<Vec4f> tangents;           // tangent xyz, w = sign (+1 or -1)
};
// Throws relief::Error("FILE: problem"); messages about the input go to `notes`.
FileTangents compute_file_tangents(const std::string& path, const LoadOptions& load, std::ostream& notes);

// What `--check` prints, as data (`relief view` reports it for the scene file): the angle between
// the file's TANGENT and MikkTSpace's per corner (degrees), and the corners whose signs differ.
// `corners` counts the corners compared: 0 when the file has no TANGENT.
struct TangentCheck {
  size_t corners = 0, without = 0, degenerate = 0, sign_disagreements = 0;
  double median_deg = 0, p90_deg = 0, p99_deg = 0, max_deg = 0;
  size_t over_1_deg = 0, over_5_deg = 0;
};
// Throws relief::Error("FILE: problem"); messages about the input go to `notes`.
TangentCheck check_file_tangents(const std::string& path, const LoadOptions& load, std::ostream& notes);

// Runs the tool; messages about the input (e.g. computed normals) go to `notes`. Throws relief::Error.
void run_tangent_tool(const TangentToolOptions& options, std::ostream& out, std::ostream& notes);

}  // namespace relief
