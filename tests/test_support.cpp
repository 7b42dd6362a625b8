#include "test_support.h"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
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

int line_count(const std::string& s) {
  int n = int(std::count(s.begin(), s.end(), '\n'));
  return n + (!s.empty() && s.back() != '\n' ? 1 : 0);
}

void expect_one_line_error(const CommandResult& r, std::initializer_list<std::string> fragments) {
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(line_count(r.output), 1) << r.output;
  for (const std::string& f : fragments) EXPECT_NE(r.output.find(f), std::string::npos) << "missing '" << f << "' in: " << r.output;
}

void write_text_file(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
}

std::string stderr_of(const std::function<void()>& f) {
  std::ostringstream captured;
  std::streambuf* old = std::cerr.rdbuf(captured.rdbuf());
  try {
    f();
  } catch (...) {
    std::cerr.rdbuf(old);
    throw;
  }
  std::cerr.rdbuf(old);
  return captured.str();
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

double normal_upper_quantile(double p) {
  double lo = -10, hi = 10;
  for (int i = 0; i < 200; ++i) {
    double mid = 0.5 * (lo + hi);
    double tail = 0.5 * std::erfc(mid / std::sqrt(2.0));
    (tail > p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double chi_square_critical(int dof, double significance) {
  const double k = dof, z = normal_upper_quantile(significance);
  const double c = 1.0 - 2.0 / (9.0 * k) + z * std::sqrt(2.0 / (9.0 * k));
  return k * c * c * c;
}

ChiSquare chi_square(const std::vector<double>& observed, const std::vector<double>& expected, double significance) {
  ChiSquare r;
  std::vector<double> obs, exp;
  double pool_o = 0, pool_e = 0;
  for (size_t i = 0; i < observed.size(); ++i) {
    if (expected[i] <= 0 && observed[i] > 0) r.sample_where_pdf_is_zero = true;
    if (expected[i] < 5) {
      pool_o += observed[i];
      pool_e += std::max(expected[i], 0.0);
    } else {
      obs.push_back(observed[i]);
      exp.push_back(expected[i]);
    }
  }
  if (pool_e >= 5) {
    obs.push_back(pool_o);
    exp.push_back(pool_e);
  } else if ((pool_e > 0 || pool_o > 0) && !exp.empty()) {
    size_t k = static_cast<size_t>(std::min_element(exp.begin(), exp.end()) - exp.begin());
    obs[k] += pool_o;
    exp[k] += pool_e;
  }
  for (size_t i = 0; i < obs.size(); ++i) r.statistic += (obs[i] - exp[i]) * (obs[i] - exp[i]) / exp[i];
  r.dof = std::max(1, static_cast<int>(obs.size()) - 1);
  r.critical = chi_square_critical(r.dof, significance);
  return r;
}

}  // namespace relief::test
