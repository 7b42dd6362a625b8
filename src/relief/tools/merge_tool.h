// `relief merge PART.exr... -o OUT.{exr,png}`: the image of a frame rendered in parts
// (film/render_parts.h): reads the part EXRs, checks they come from the same render and that
// their pass ranges do not overlap, adds their sums and writes the image as `relief render` would.
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace relief {

struct MergeOptions {
  std::vector<std::string> parts;  // part EXR files, any order
  std::string output;              // .exr (linear, relief:spp = passes present) or .png (+ AOV PNGs)
  // Missing passes (no part covers them) are an error naming them, unless this is set: then a
  // warning, and the image of the passes present.
  bool allow_missing = false;
  float exposure = 0;              // PNG display transform, as for render
  std::string tonemap = "clamp";
  bool quiet = false;
};

// Throws relief::Error ("FILE: problem") on a bad part, a mismatch, an overlap or missing passes;
// writes warnings and "wrote FILE" lines to `log`.
void run_merge(const MergeOptions& options, std::ostream& log);

}  // namespace relief
