// libFuzzer target: OBJ + MTL through tinyobjloader and relief's conversion, from memory. The
// input is OBJ text, optionally followed by a NUL byte and the text every mtllib resolves to.
#include <cstring>
#include <string>
#include <string_view>

#include "fuzz_common.h"
#include "relief/error.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  relief::fuzz::silence_warnings();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string_view all(reinterpret_cast<const char*>(data), size);
  const size_t split = all.find('\0');
  std::string_view obj = all.substr(0, split);
  std::string mtl = split == std::string_view::npos ? std::string() : std::string(all.substr(split + 1));
  try {
    relief::load_obj_from_memory(obj, std::string(relief::fuzz::kFuzzFolder) + "input.obj", relief::fuzz::options(),
                                 [&](const std::string&, std::string* text) {
                                   if (split == std::string_view::npos) return false;
                                   *text = mtl;
                                   return true;
                                 });
  } catch (const relief::Error&) {
  }
  return 0;
}
