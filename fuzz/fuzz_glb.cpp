// libFuzzer target: GLB containers (header, JSON chunk, BIN chunk) through relief's glTF loader
// (tinygltf's LoadBinaryFromMemory after relief's container checks; the compressed views, Draco
// meshes and WebP images in the BIN chunk decoded), from memory.
#include <string>

#include "fuzz_common.h"
#include "relief/error.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  relief::fuzz::silence_warnings();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    relief::load_gltf_from_memory(data, size, std::string(relief::fuzz::kFuzzFolder) + "input.glb",
                                  relief::fuzz::options());
  } catch (const relief::Error&) {
  }
  return 0;
}
