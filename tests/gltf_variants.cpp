#include "gltf_variants.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace relief::test {

namespace fs = std::filesystem;
using nlohmann::json;

std::string program_path(const std::string& name, const std::string& package) {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    if (dir.empty()) continue;
    const fs::path candidate = fs::path(dir) / name;
    std::error_code ec;
    if (fs::is_regular_file(candidate, ec) && access(candidate.c_str(), X_OK) == 0) return candidate.string();
  }
  ADD_FAILURE() << name << " is not on PATH: install the Debian package " << package << " (scripts/install-deps.sh does)";
  return {};
}

bool run_tool(const std::string& command) {
  std::string output;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) {
    ADD_FAILURE() << "cannot run: " << command;
    return false;
  }
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, pipe)) > 0) output.append(buf, n);
  const int status = pclose(pipe);
  if (status != 0) {
    ADD_FAILURE() << "command failed (" << status << "): " << command << "\n" << output;
    return false;
  }
  return true;
}

std::vector<uint8_t> read_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

void write_bytes(const std::string& path, const std::vector<uint8_t>& bytes) {
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

static uint32_t le32(const uint8_t* p) { return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24; }

GlbParts read_glb(const std::string& path) {
  const std::vector<uint8_t> b = read_bytes(path);
  GlbParts parts;
  if (b.size() < 20 || std::memcmp(b.data(), "glTF", 4) != 0) {
    ADD_FAILURE() << path << " is not a GLB";
    return parts;
  }
  const uint32_t json_length = le32(&b[12]);
  parts.doc = json::parse(b.begin() + 20, b.begin() + 20 + json_length);
  const size_t bin_at = 20 + json_length;
  if (bin_at + 8 <= b.size()) {
    const uint32_t bin_length = le32(&b[bin_at]);
    parts.bin.assign(b.begin() + long(bin_at + 8), b.begin() + long(bin_at + 8 + bin_length));
  }
  return parts;
}

void write_glb(const std::string& path, const json& doc, std::vector<uint8_t> bin) {
  std::string text = doc.dump();
  while (text.size() % 4) text += ' ';
  while (bin.size() % 4) bin.push_back(0);
  std::vector<uint8_t> out;
  auto u32 = [&](uint32_t v) {
    for (int i = 0; i < 4; ++i) out.push_back(uint8_t(v >> (8 * i)));
  };
  u32(0x46546C67);
  u32(2);
  u32(uint32_t(12 + 8 + text.size() + (bin.empty() ? 0 : 8 + bin.size())));
  u32(uint32_t(text.size()));
  u32(0x4E4F534A);
  out.insert(out.end(), text.begin(), text.end());
  if (!bin.empty()) {
    u32(uint32_t(bin.size()));
    u32(0x004E4942);
    out.insert(out.end(), bin.begin(), bin.end());
  }
  write_bytes(path, out);
}

json read_json(const std::string& path) {
  std::ifstream f(path);
  return json::parse(f);
}

void write_json(const std::string& path, const json& doc) {
  std::ofstream f(path);
  f << doc.dump(1);
}

std::string copy_mirror_test(const TempDir& dir) {
  const fs::path from = test_data("gltf/NormalTangentMirrorTest");
  for (const auto& e : fs::directory_iterator(from)) fs::copy_file(e.path(), dir.path / e.path().filename());
  return dir.file("NormalTangentMirrorTest.gltf");
}

std::string copy_normal_tangent_test(const TempDir& dir) {
  fs::copy_file(test_data("gltf/NormalTangentTest/NormalTangentTest.glb"), dir.path / "NormalTangentTest.glb");
  return dir.file("NormalTangentTest.glb");
}

static std::string quoted(const std::string& s) { return "'" + s + "'"; }

std::string gltfpack(const std::string& in, const std::string& out, const std::string& args) {
  const std::string tool = program_path("gltfpack", "gltfpack");
  if (tool.empty() || !run_tool(quoted(tool) + " -i " + quoted(in) + " -o " + quoted(out) + " " + args)) return {};
  return out;
}

std::string draco_transcoder(const std::string& in, const std::string& out, const std::string& args) {
  const std::string tool = program_path("draco_transcoder", "draco");
  if (tool.empty() || !run_tool(quoted(tool) + " -i " + quoted(in) + " -o " + quoted(out) + " " + args)) return {};
  return out;
}

// cwebp of one PNG file; the WebP bytes.
static std::vector<uint8_t> cwebp(const std::string& png, bool lossless) {
  const std::string tool = program_path("cwebp", "webp");
  const std::string webp = png + ".webp";
  // -exact: keep the RGB of transparent pixels; -z 0 / -m 0: the fastest effort (the tests time it).
  const std::string quality = lossless ? "-lossless -exact -z 0" : "-q 80 -m 0";
  if (tool.empty() || !run_tool(quoted(tool) + " -quiet " + quality + " " + quoted(png) + " -o " + quoted(webp))) return {};
  return read_bytes(webp);
}

std::string webp_variant(const std::string& in, const std::string& out, bool lossless, bool required) {
  const bool glb = fs::path(in).extension() == ".glb";
  const fs::path folder = fs::path(out).parent_path();
  GlbParts parts = glb ? read_glb(in) : GlbParts{read_json(in), {}};
  json& doc = parts.doc;
  const size_t image_count = doc["images"].size();
  std::vector<int> webp_of(image_count, -1);
  for (size_t i = 0; i < image_count; ++i) {
    const json image = doc["images"][i];
    std::vector<uint8_t> bytes;
    if (glb) {
      // Its buffer view's bytes, through a PNG file for cwebp; the WebP appended as a new view.
      const json& view = doc["bufferViews"][image["bufferView"].get<size_t>()];
      const size_t offset = view.value("byteOffset", size_t(0)), length = view["byteLength"].get<size_t>();
      const std::string png = (folder / ("image" + std::to_string(i) + ".png")).string();
      write_bytes(png, std::vector<uint8_t>(parts.bin.begin() + long(offset), parts.bin.begin() + long(offset + length)));
      bytes = cwebp(png, lossless);
      if (bytes.empty()) return {};
      while (parts.bin.size() % 4) parts.bin.push_back(0);
      doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", parts.bin.size()}, {"byteLength", bytes.size()}});
      parts.bin.insert(parts.bin.end(), bytes.begin(), bytes.end());
      doc["images"].push_back({{"bufferView", doc["bufferViews"].size() - 1}, {"mimeType", "image/webp"}});
    } else {
      const std::string uri = image["uri"].get<std::string>();
      bytes = cwebp((folder / uri).string(), lossless);
      if (bytes.empty()) return {};
      const std::string webp_uri = fs::path(uri).stem().string() + ".webp";
      write_bytes((folder / webp_uri).string(), bytes);
      doc["images"].push_back({{"uri", webp_uri}});
    }
    webp_of[i] = int(doc["images"].size()) - 1;
  }
  for (json& texture : doc["textures"]) {
    texture["extensions"]["EXT_texture_webp"]["source"] = webp_of[texture["source"].get<size_t>()];
    if (required) texture.erase("source");
  }
  doc["extensionsUsed"].push_back("EXT_texture_webp");
  if (required) doc["extensionsRequired"].push_back("EXT_texture_webp");
  if (glb) {
    doc["buffers"][0]["byteLength"] = parts.bin.size();
    write_glb(out, doc, parts.bin);
  } else {
    write_json(out, doc);
  }
  return out;
}

}  // namespace relief::test
