// The layers of docs/architecture.md ("Layers"), checked on the sources: every #include of a
// relief header points to the file's own folder or to a folder of a lower layer, so data and
// dependencies flow one way (scene → prepare → accel → render → film) and the BSDF never sees a
// file format. A new folder under src/relief/ must be given a layer here and on that page.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <string>

namespace {

namespace fs = std::filesystem;

// Lower numbers are lower layers; folders of one layer do not include each other.
const std::map<std::string, int>& layer_of_folder() {
  static const std::map<std::string, int> layers = {
      {"math", 0},                                                   // vectors, transforms, distributions
      {"image", 1},        {"sampling", 1},                          // pixels and files; random numbers
      {"texture", 2},      {"film", 2},                              // texels and mips; sums, AOVs, parts
      {"scene", 3},                                                  // the scene as loaded
      {"mesh", 4},         {"shading", 4}, {"lights", 4}, {"options", 4},  // tangents; BSDFs; emitters; user values
      {"displacement", 5},                                           // prepare: micro-meshes
      {"render", 6},                                                 // accel + integrator
      {"tools", 7},                                                  // render job, merge, furnace, ...
      {"cli", 8},                                                    // the command line
  };
  return layers;
}

const fs::path kSourceRoot = fs::path(RELIEF_TEST_DATA) / ".." / ".." / "src" / "relief";

TEST(Layering, EveryFolderHasALayer) {
  int folders = 0;
  for (const fs::directory_entry& e : fs::directory_iterator(kSourceRoot)) {
    if (!e.is_directory()) continue;
    ++folders;
    EXPECT_TRUE(layer_of_folder().count(e.path().filename().string()))
        << e.path().filename() << " has no layer: add it here and to docs/architecture.md";
  }
  EXPECT_GE(folders, int(layer_of_folder().size()));
}

TEST(Layering, IncludesPointDownTheStack) {
  const std::regex include_line(R"(^\s*#\s*include\s*"relief/([^/"]+)/)");
  int checked = 0;
  for (const fs::directory_entry& e : fs::recursive_directory_iterator(kSourceRoot)) {
    if (!e.is_regular_file()) continue;
    const std::string folder = fs::relative(e.path(), kSourceRoot).begin()->string();
    if (!layer_of_folder().count(folder)) continue;  // reported by EveryFolderHasALayer
    const int layer = layer_of_folder().at(folder);
    std::ifstream in(e.path());
    std::string line;
    for (int number = 1; std::getline(in, line); ++number) {
      std::smatch m;
      if (!std::regex_search(line, m, include_line)) continue;
      const std::string target = m[1];
      if (target == folder) continue;
      ++checked;
      auto it = layer_of_folder().find(target);
      ASSERT_NE(it, layer_of_folder().end()) << e.path() << ":" << number << " includes unknown folder " << target;
      EXPECT_LT(it->second, layer) << e.path() << ":" << number << " (" << folder << ", layer " << layer
                                   << ") includes " << target << " (layer " << it->second << "): an include up the stack";
    }
  }
  EXPECT_GT(checked, 50);  // the walk saw the sources
}

}  // namespace
