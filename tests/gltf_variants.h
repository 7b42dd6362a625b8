// Compressed, quantized and WebP variants of the Khronos models in tests/data/gltf, made while the
// tests run by Debian's own tools (scripts/install-deps.sh installs them): gltfpack (package
// gltfpack: KHR_mesh_quantization with -vp/-vt/-vn bits, EXT_meshopt_compression with -c/-cc/-cf),
// draco_transcoder (package draco: KHR_draco_mesh_compression) and cwebp (package webp:
// EXT_texture_webp). A missing tool is a test failure naming its package, never a skip.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "test_support.h"

namespace relief::test {

// `name` found on PATH, or "" (and a test failure naming `package`).
std::string program_path(const std::string& name, const std::string& package);

// Runs a shell command; a test failure with its output when it exits non-zero. True on success.
bool run_tool(const std::string& command);

// A GLB split into its JSON and BIN chunk (glTF 2.0 §4.4), and back.
struct GlbParts {
  nlohmann::json doc;
  std::vector<uint8_t> bin;
};
GlbParts read_glb(const std::string& path);
void write_glb(const std::string& path, const nlohmann::json& doc, std::vector<uint8_t> bin);
nlohmann::json read_json(const std::string& path);
void write_json(const std::string& path, const nlohmann::json& doc);
std::vector<uint8_t> read_bytes(const std::string& path);
void write_bytes(const std::string& path, const std::vector<uint8_t>& bytes);

// The Khronos models copied into `dir` (the tools write their outputs beside the images they name).
std::string copy_mirror_test(const TempDir& dir);         // dir/NormalTangentMirrorTest.gltf, .bin, 3 PNG
std::string copy_normal_tangent_test(const TempDir& dir);  // dir/NormalTangentTest.glb (images embedded)

// `gltfpack -i IN -o OUT ARGS`; returns OUT ("" on failure).
std::string gltfpack(const std::string& in, const std::string& out, const std::string& args);
// `draco_transcoder -i IN -o OUT ARGS` (-qp/-qt/-qn/-qtg bits); returns OUT.
std::string draco_transcoder(const std::string& in, const std::string& out, const std::string& args);
// Every PNG image of IN (.gltf with image files, or .glb with images in buffer views) also as WebP
// (cwebp -lossless -exact, or -q 80), named by each texture's EXT_texture_webp source; the PNG stays
// the texture's own source unless `required` (then EXT_texture_webp is in extensionsRequired and
// the textures have no other source). Returns OUT.
std::string webp_variant(const std::string& in, const std::string& out, bool lossless, bool required);

}  // namespace relief::test
