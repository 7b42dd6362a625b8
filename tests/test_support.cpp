#include "test_support.h"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <random>

#include "relief/error.h"
#include "relief/scene/load_scene.h"

// tinygltf's encoder: exported by libtinygltf, but its header declares it only in the implementation part.
namespace tinygltf {
std::string base64_encode(unsigned char const* bytes, unsigned int length);
}

namespace relief::test {

std::string base64(const std::vector<unsigned char>& bytes) {
  return tinygltf::base64_encode(bytes.data(), unsigned(bytes.size()));
}

TempDir::TempDir() {
  std::random_device rd;
  for (;;) {
    path = std::filesystem::temp_directory_path() / ("relief_test_" + std::to_string(getpid()) + "_" + std::to_string(rd()));
    if (std::filesystem::create_directory(path)) break;
  }
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path, ec);
}

std::string test_data_dir() { return RELIEF_TEST_DATA; }

std::string test_data(const std::string& relative) { return (std::filesystem::path(RELIEF_TEST_DATA) / relative).string(); }

CommandResult run_cli(const std::string& args) {
  CommandResult r;
  std::string cmd = std::string("'") + RELIEF_CLI_PATH + "' " + args + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.output.append(buf.data(), n);
  int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  return r;
}

void write_text_file(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
}

std::string load_error(const std::string& path) {
  try {
    load_scene(path);
  } catch (const Error& e) {
    std::string m = e.what();
    if (std::getenv("RELIEF_TEST_SHOW_ERRORS")) std::printf("  error: %s\n", m.c_str());
    EXPECT_EQ(m.find('\n'), std::string::npos) << "message is not one line: " << m;
    return m;
  }
  ADD_FAILURE() << "no error for " << path;
  return {};
}

}  // namespace relief::test
