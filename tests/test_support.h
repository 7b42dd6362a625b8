// Helpers shared by the tests: temporary folders, running the CLI, the test data location (tests/data).
#pragma once

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <initializer_list>
#include <random>
#include <string>
#include <vector>

#include "relief/math/vec.h"
#include "relief/scene/scene.h"

namespace relief::test {

constexpr double kPiD = 3.14159265358979323846;

// The unit vector at polar angle theta (from +z) and azimuth phi.
inline Vec3f spherical(double theta, double phi) {
  return {float(std::sin(theta) * std::cos(phi)), float(std::sin(theta) * std::sin(phi)), float(std::cos(theta))};
}

// ∫ f(ω) dω over the upper hemisphere (z > 0) by the midpoint rule on n_theta × n_phi (θ, φ) cells.
template <typename F>
double integrate_hemisphere(F f, int n_theta, int n_phi) {
  const double dt = 0.5 * kPiD / n_theta, dp = 2 * kPiD / n_phi;
  double sum = 0;
  for (int i = 0; i < n_theta; ++i) {
    const double t = (i + 0.5) * dt, st = std::sin(t);
    double row = 0;
    for (int j = 0; j < n_phi; ++j) row += f(spherical(t, (j + 0.5) * dp));
    sum += row * st;
  }
  return sum * dt * dp;
}

// An orthographic camera at `from` looking at `at`, half-height `half` (xmag = ymag).
inline Camera ortho_camera(Vec3f from, Vec3f at, Vec3f up, float half) {
  Camera c;
  c.type = Camera::Type::Orthographic;
  c.camera_to_world = Mat4::look_at(from, at, up);
  c.xmag = c.ymag = half;
  return c;
}

// A pure Lambertian material (KHR_materials_specular 0, not metallic): radiance = albedo/π · E.
inline Material diffuse_material(Vec3f albedo) {
  Material m;
  m.base_color = albedo;
  m.metallic = 0;
  m.roughness = 1;
  m.specular = 0;
  return m;
}

// An emitter of radiance `le`, black otherwise (single-sided unless the caller says so).
inline Material emitter_material(Vec3f le) {
  Material m;
  m.base_color = Vec3f(0);
  m.emissive = le;
  return m;
}

// Deterministic uniform floats in [0, 1) for the sampling tests (never exactly 1, as samplers
// promise their callers).
struct UniformRng {
  std::mt19937 gen;
  std::uniform_real_distribution<float> dist{0.f, 1.f};
  explicit UniformRng(unsigned seed) : gen(seed) {}
  float next() { return std::min(dist(gen), 0x1.fffffep-1f); }
  Vec2f next2() {
    float a = next(), b = next();
    return {a, b};
  }
  Vec3f next3() {
    float a = next(), b = next(), c = next();
    return {a, b, c};
  }
};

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
// Lines in `s` (a last line without '\n' counts).
int line_count(const std::string& s);
// Expects a failed run with exactly one line of output that contains every fragment.
void expect_one_line_error(const CommandResult& r, std::initializer_list<std::string> fragments);

void write_text_file(const std::string& path, const std::string& text);

// Base64 (for data: URIs), by tinygltf's own encoder.
std::string base64(const std::vector<unsigned char>& bytes);

// The relief::Error message of load_scene(path) (a test failure if it loads, or if the message is
// not one line). RELIEF_TEST_SHOW_ERRORS=1 prints each message.
std::string load_error(const std::string& path);

// What `f` printed on std::cerr (the loaders' warnings) while it ran; an exception passes through.
std::string stderr_of(const std::function<void()>& f);

// --- Chi-square goodness of fit (the sampling tests of BSDFs, distributions, normal mapping) ---

// Upper-tail standard normal quantile z with P(Z > z) = p, by bisection on erfc.
double normal_upper_quantile(double p);
// Critical value of chi-square with `dof` degrees of freedom at `significance`, by Wilson &
// Hilferty 1931: (X/k)^(1/3) is approximately normal with mean 1 - 2/(9k), variance 2/(9k).
double chi_square_critical(int dof, double significance);

struct ChiSquare {
  double statistic = 0;
  int dof = 0;
  double critical = 0;
  bool sample_where_pdf_is_zero = false;
};
// Pearson's chi-square; cells with expected count < 5 are pooled (and the pool, if still below 5,
// is merged into the smallest remaining cell).
ChiSquare chi_square(const std::vector<double>& observed, const std::vector<double>& expected, double significance);

#define EXPECT_CONTAINS(haystack, needle) \
  EXPECT_NE(std::string(haystack).find(needle), std::string::npos) << "'" << (haystack) << "' lacks '" << (needle) << "'"

}  // namespace relief::test
