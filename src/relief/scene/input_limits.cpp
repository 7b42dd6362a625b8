#include "relief/scene/input_limits.h"

#include <fstream>

#include "relief/error.h"

namespace relief::scene_detail {

namespace fs = std::filesystem;

fs::path asset_folder(const std::string& scene_path) {
  std::error_code ec;
  fs::path parent = fs::path(scene_path).parent_path();
  if (parent.empty()) parent = ".";
  fs::path abs = fs::absolute(parent, ec);
  if (ec) return parent.lexically_normal();
  fs::path canon = fs::weakly_canonical(abs, ec);
  return ec ? abs.lexically_normal() : canon;
}

bool path_inside(const fs::path& folder, const fs::path& candidate) {
  std::error_code ec;
  fs::path abs = fs::absolute(candidate, ec);
  if (ec) return false;
  fs::path canon = fs::weakly_canonical(abs, ec);
  if (ec) return false;
  canon = canon.lexically_normal();
  fs::path base = folder.lexically_normal();
  // Component-wise prefix test ("/a/b" is not inside "/a/bc"); a trailing empty component of
  // "/a/b/" is ignored.
  auto b = base.begin(), c = canon.begin();
  for (; b != base.end(); ++b) {
    if (b->empty()) continue;
    if (c == canon.end() || *b != *c) return false;
    ++c;
  }
  return c != canon.end();  // strictly inside: the folder itself is not a file in it
}

const char* outside_folder_text() { return " points outside the asset folder (use --allow-external-paths)"; }

std::vector<unsigned char> read_file_capped(const std::string& path, uint64_t max_bytes, const std::string& label) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw file_error(label, "no such file");
  if (!fs::is_regular_file(path, ec)) throw file_error(label, "not a regular file");
  const uintmax_t size = fs::file_size(path, ec);
  if (ec) throw file_error(label, "cannot read the file size");
  if (size > max_bytes)
    throw file_error(label, "file is " + std::to_string(size) + " bytes, larger than the limit of " +
                                std::to_string(max_bytes) + " bytes");
  std::ifstream f(path, std::ios::binary);
  if (!f) throw file_error(label, "cannot open file");
  std::vector<unsigned char> bytes(static_cast<size_t>(size));
  if (size > 0) f.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(size));
  if (size_t(f.gcount()) != bytes.size()) throw file_error(label, "cannot read file");
  return bytes;
}

int json_nesting_depth(const char* text, size_t size, int limit) {
  int depth = 0, deepest = 0;
  bool in_string = false;
  for (size_t i = 0; i < size; ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') ++i;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > deepest) deepest = depth;
      if (deepest > limit) return limit + 1;
    } else if (c == ']' || c == '}') {
      if (depth > 0) --depth;
    }
  }
  return deepest;
}

}  // namespace relief::scene_detail
