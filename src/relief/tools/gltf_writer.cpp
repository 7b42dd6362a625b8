#include "relief/tools/gltf_writer.h"

#include <filesystem>

#include "relief/error.h"

namespace relief {

void write_glb(tinygltf::Model& model, const std::string& path) {
  const std::string tmp = path + ".partial";
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToFile(&model, tmp, true, true, false, true)) throw file_error(path, "cannot write GLB");
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw file_error(path, "cannot write GLB: " + ec.message());
}

}  // namespace relief
