// Error: the one exception type relief throws at its edges (loaders, CLI parsing, writers).
// Its message is a complete, one-line user-facing sentence of the form "FILE: problem".
#pragma once

#include <stdexcept>
#include <string>

namespace relief {

struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

inline Error file_error(const std::string& file, const std::string& problem) { return Error(file + ": " + problem); }

}  // namespace relief
