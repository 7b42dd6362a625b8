// Small file-level helpers shared by every writer and every reader that dispatches on a file's
// extension: one temporary-name-and-rename rule, so that no command leaves a half-written output
// under the requested name, and one way to read an extension whatever its case.
#pragma once

#include <string>

namespace relief {

// ".png" for "Out.PNG", "" for a name without an extension (std::filesystem's rule, lower-cased).
std::string lower_extension(const std::string& path);

// Writes through `path + ".partial"`, then renames it to `path`. `write(tmp)` must create tmp and
// throw on failure; a failed rename removes tmp and throws file_error(path, "cannot write file").
template <class WriteFn>
void write_atomically(const std::string& path, WriteFn&& write);

// write_atomically with the bytes as the whole file.
void write_file_atomically(const std::string& path, const std::string& bytes);

// The rename step of write_atomically, out of line (std::filesystem stays out of this header).
void commit_partial_file(const std::string& tmp, const std::string& path);

template <class WriteFn>
void write_atomically(const std::string& path, WriteFn&& write) {
  const std::string tmp = path + ".partial";
  write(tmp);
  commit_partial_file(tmp, path);
}

}  // namespace relief
