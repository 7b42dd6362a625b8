// `relief tangents`: MikkTSpace tangents for an asset's own faces, in the file's own order.
//   --dump   prints "face corner tx ty tz sign" per face corner (%.9g, the reference vectors' format)
//   --check  compares the file's TANGENT with recomputed MikkTSpace: angular error distribution and
//            the number of sign disagreements
//   -o OUT.glb writes the asset with TANGENT added to every primitive that lacks it
// Faces are the file's: OBJ faces in file order (quads as quads, texcoords as stored, v up),
// glTF triangles primitive by primitive in mesh order, with v flipped to v up.
#pragma once

#include <ostream>
#include <string>

#include "relief/scene/load_scene.h"

namespace relief {

struct TangentToolOptions {
  std::string input;
  std::string output;  // .glb to write (glTF input only)
  bool dump = false;
  bool check = false;
  LoadOptions load;
};

// Runs the tool; messages about the input (e.g. computed normals) go to `notes`. Throws relief::Error.
void run_tangent_tool(const TangentToolOptions& options, std::ostream& out, std::ostream& notes);

}  // namespace relief
