// Helpers for reading untrusted scene inputs (private to src/relief/scene/): files read whole
// under a size cap, and paths confined to an asset's folder.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace relief::scene_detail {

// The asset folder of a scene file: its parent folder, absolute, with symlinks resolved.
std::filesystem::path asset_folder(const std::string& scene_path);

// Whether `candidate` (relative paths against the current directory), once `..` and symlinks are
// resolved, lies inside `folder` (as returned by asset_folder).
bool path_inside(const std::filesystem::path& folder, const std::filesystem::path& candidate);

// " points outside the asset folder (use --allow-external-paths)"
const char* outside_folder_text();

// Reads a whole regular file, refusing one larger than max_bytes before reading anything. Throws
// relief::Error "LABEL: problem".
std::vector<unsigned char> read_file_capped(const std::string& path, uint64_t max_bytes, const std::string& label);

// The maximum nesting depth of JSON arrays/objects in `text` (strings skipped); stops counting
// once `limit` is exceeded and returns limit + 1.
int json_nesting_depth(const char* text, size_t size, int limit);

}  // namespace relief::scene_detail
