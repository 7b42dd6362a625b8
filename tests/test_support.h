// Helpers shared by the tests: temporary folders, running the CLI, the test data location (tests/data).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace relief::test {

// A fresh empty folder under the system temp dir, removed when the object dies.
struct TempDir {
  std::filesystem::path path;
  TempDir();
  ~TempDir();
  std::string file(const std::string& name) const { return (path / name).string(); }
};

// The project's test data (tests/data, see tests/data/SOURCES.md): the folder, and a file in it.
std::string test_data_dir();
std::string test_data(const std::string& relative);

// A test whose data is missing fails with a message naming the file; it never skips.
#define ASSERT_TEST_DATA(path)                                                                        \
  ASSERT_TRUE(std::filesystem::exists(path)) << "test data missing: " << (path)                      \
                                             << " (tests/data ships with the repository; see tests/data/SOURCES.md)"

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};
// Runs the relief CLI with the given argument string (shell syntax), capturing its output.
CommandResult run_cli(const std::string& args);

void write_text_file(const std::string& path, const std::string& text);

// Base64 (for data: URIs), by tinygltf's own encoder.
std::string base64(const std::vector<unsigned char>& bytes);

// The relief::Error message of load_scene(path) (a test failure if it loads, or if the message is
// not one line). RELIEF_TEST_SHOW_ERRORS=1 prints each message.
std::string load_error(const std::string& path);

#define EXPECT_CONTAINS(haystack, needle) \
  EXPECT_NE(std::string(haystack).find(needle), std::string::npos) << "'" << (haystack) << "' lacks '" << (needle) << "'"

}  // namespace relief::test
