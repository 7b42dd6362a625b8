// `relief bake HIGH LOW -o OUT.png`: the baker (tools/bake/bake.h) with files around it. Each map
// MAP of --maps goes to OUT's stem + ".MAP" + OUT's extension (crate.png → crate.normal.png,
// crate.height.png, crate.object_normal.png, and crate.miss.png when some texels found no HIGH):
// .png is 8-bit (--bits 16: 16-bit); .dds writes the tangent-space normal map as BC5 (two
// channels, z rebuilt by the renderer) and the other maps as 16-bit PNG beside it.
#pragma once

#include <cmath>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "relief/scene/load_scene.h"
#include "relief/tools/bake/bake.h"
#include "relief/tools/bake/baked_asset.h"

namespace relief {

struct BakeToolOptions {
  std::string high, low, cage, output, output_asset;
  std::string maps = "normal";       // normal,height,object-normal
  std::string convention = "opengl";  // opengl|directx (the normal map's green axis)
  std::string asset_detail;          // normal|displacement; empty: normal when the normal map is baked
  int bits = 8;
  // --max-front / --max-back as given (absent: automatic); checked finite and >= 0, so that NaN
  // is refused rather than taken for "automatic".
  std::optional<double> max_front, max_back;
  bake::BakeSettings settings;  // the rest of the bake's settings (its max_front/max_back are set from the above)
  LoadOptions load;
  bool quiet = false;
};

struct BakeToolResult {
  bake::BakeMaps maps;
  bake::HeightEncoding height;
  std::vector<std::string> files;  // written, in order
};

// Loads HIGH, LOW (and the cage), bakes, writes the maps and the asset, and prints the summary to
// `log` (the scale and midlevel of the height map among it); warnings (misses, overlapping UVs)
// go to `log` as "relief: warning: ..." lines. Throws relief::Error on bad input.
BakeToolResult run_bake_tool(const BakeToolOptions& options, std::ostream& log);

// The same without files: the maps in memory (for relief.bake in Python).
BakeToolResult bake_in_memory(const BakeToolOptions& options, std::ostream& log);

}  // namespace relief
