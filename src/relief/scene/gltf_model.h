// Raw access to a glTF file for tools that must keep the file's own structure (relief tangents):
// the tinygltf model, read with the same confinement and caps as load_gltf, and accessor reads
// with the loader's own bounds, stride, sparse and finiteness checks. Private to relief.
#pragma once

#include <tiny_gltf.h>

#include <memory>
#include <string>
#include <vector>

#include "relief/scene/load_scene.h"

namespace relief::scene_detail {

class GltfFile {
 public:
  // Parses the file (buffers and images loaded, images checked) or throws relief::Error.
  GltfFile(const std::string& path, const LoadOptions& options);
  ~GltfFile();
  const tinygltf::Model& model() const;
  // Accessor values as stored (integers not normalised), components() per element.
  std::vector<float> values(int accessor, const std::string& what) const;
  // Accessor values with normalisation applied (glTF 2.0 §3.11 "normalized" integers).
  std::vector<float> floats(int accessor, const std::string& what) const;
  // An index accessor (unsigned byte/short/int).
  std::vector<uint32_t> indices(int accessor, const std::string& what) const;
  // The encoded bytes of image `image` when it came from a data: URI (tinygltf keeps no uri for
  // those), else nullptr.
  const std::vector<unsigned char>* data_uri_image_bytes(int image) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace relief::scene_detail
