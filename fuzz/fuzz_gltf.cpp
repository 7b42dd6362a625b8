// libFuzzer target: .gltf JSON text through relief's glTF loader (tinygltf + relief's checks, the
// KHR_mesh_quantization types, EXT_meshopt_compression views, KHR_draco_mesh_compression meshes and
// WebP images in data: URIs), from memory; external uris resolve inside a folder that does not exist.
#include <cstring>
#include <string>

#include "fuzz_common.h"
#include "relief/error.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  relief::fuzz::silence_warnings();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size >= 4 && std::memcmp(data, "glTF", 4) == 0) return -1;  // GLB: fuzz_glb's job
  try {
    relief::load_gltf_from_memory(data, size, std::string(relief::fuzz::kFuzzFolder) + "input.gltf",
                                  relief::fuzz::options());
  } catch (const relief::Error&) {
  }
  return 0;
}
