#include "relief/tools/gltf_writer.h"

#include "relief/error.h"
#include "relief/image/file_io.h"

namespace relief {

void write_glb(tinygltf::Model& model, const std::string& path) {
  write_atomically(path, [&](const std::string& tmp) {
    tinygltf::TinyGLTF writer;
    if (!writer.WriteGltfSceneToFile(&model, tmp, true, true, false, true)) throw file_error(path, "cannot write GLB");
  });
}

}  // namespace relief
