// Shared by the libFuzzer targets: the limits every target loads under (small, so that nothing a
// mutated header claims can allocate much), and silenced loader warnings.
#pragma once

#include <cstdint>
#include <iostream>

#include "relief/scene/load_scene.h"

namespace relief::fuzz {

// A folder that does not exist: external uris resolve to nothing (and are confined to it anyway).
inline const char* kFuzzFolder = "/nonexistent-relief-fuzz/";

inline LoadOptions options() {
  LoadOptions o;
  o.max_image_dimension = 2048;
  o.max_image_pixels = uint64_t(1) << 20;
  o.max_buffer_bytes = uint64_t(1) << 24;
  o.max_accessor_count = uint64_t(1) << 18;
  o.max_triangles = uint64_t(1) << 18;
  o.allow_external_paths = false;
  o.keep_instances = true;  // the instancing path, as relief render loads
  return o;
}

// relief::scene_detail::warn writes to std::cerr; libFuzzer reports through C stdio, untouched.
inline void silence_warnings() { std::cerr.rdbuf(nullptr); }

}  // namespace relief::fuzz
