// MikkTSpace throughput: two generated 1M-triangle meshes (a smooth wavy grid, and the same grid cut into
// uv islands of 8x8 quads with every other island mirrored, so many corners are duplicated along seams),
// timed single-threaded and with TBB limited to N threads. Prints the best and median time of the
// repetitions, triangles per second, the least process CPU time, the extra peak memory of one call, and (RELIEF_MIKK_PHASES=1) the
// per-phase split of the best run.
#include "mikktspace_bench.h"

#include <sys/resource.h>
#include <tbb/global_control.h>

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "relief/mesh/mikktspace.h"

namespace {

using relief::MikkTSpaceInput;
using relief::Vec2f;
using relief::Vec3f;

// n x n quads over [0,1]^2 as triangles, with a wavy height and its analytic normal.
// island = 0: one uv chart; otherwise charts of island x island quads, every other one mirrored in u.
MikkTSpaceInput make_grid(int n, int island) {
  MikkTSpaceInput m;
  const size_t corners = size_t(n) * n * 6;
  m.face_sizes.assign(size_t(n) * n * 2, 3);
  m.positions.reserve(corners);
  m.normals.reserve(corners);
  m.texcoords.reserve(corners);
  auto corner = [&](int qi, int qj, int i, int j) {
    const float x = float(i) / n, y = float(j) / n;
    const float h = 0.05f * std::sin(20.0f * x) * std::cos(17.0f * y);
    const float hx = 0.05f * 20.0f * std::cos(20.0f * x) * std::cos(17.0f * y);
    const float hy = -0.05f * 17.0f * std::sin(20.0f * x) * std::sin(17.0f * y);
    const float l = std::sqrt(hx * hx + hy * hy + 1.0f);
    m.positions.emplace_back(x, y, h);
    m.normals.emplace_back(-hx / l, -hy / l, 1.0f / l);
    if (island <= 0) {
      m.texcoords.emplace_back(x, y);
    } else {
      const int ci = qi / island, cj = qj / island;
      float lu = float(i - ci * island) / island, lv = float(j - cj * island) / island;
      if ((ci + cj) & 1) lu = 1.0f - lu;
      const int charts = (n + island - 1) / island;
      m.texcoords.emplace_back((ci + 0.05f + 0.9f * lu) / charts, (cj + 0.05f + 0.9f * lv) / charts);
    }
  };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      corner(i, j, i, j), corner(i, j, i + 1, j), corner(i, j, i + 1, j + 1);
      corner(i, j, i, j), corner(i, j, i + 1, j + 1), corner(i, j, i, j + 1);
    }
  return m;
}

long env_or(const char* name, long def) {
  const char* v = std::getenv(name);
  return v && *v ? std::strtol(v, nullptr, 10) : def;
}

// Peak resident set (kB) since the last reset; Linux lets a process reset it through clear_refs.
bool reset_peak_rss() {
  std::ofstream f("/proc/self/clear_refs");
  if (!f) return false;
  f << "5";
  return static_cast<bool>(f);
}
long peak_rss_kb() {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::strtol(line.c_str() + 6, nullptr, 10);
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return ru.ru_maxrss;
}
long current_rss_kb() {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::strtol(line.c_str() + 6, nullptr, 10);
  return 0;
}

// CPU time of the whole process (all threads), to read timings on a busy machine.
double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + ts.tv_nsec * 1e-9;
}

void run_case(const char* name, const MikkTSpaceInput& mesh, int threads, int reps, bool phases) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(threads));
  std::vector<double> secs, cpu_secs;
  relief::MikkTSpacePhaseTimes best_phases;
  long extra_kb = -1;
  for (int r = 0; r < reps; ++r) {
    const bool measure_mem = r == 0;
    long base = 0;
    if (measure_mem) {
      base = current_rss_kb();
      if (!reset_peak_rss()) base = peak_rss_kb();
    }
    relief::MikkTSpacePhaseTimes pt;
    const double c0 = cpu_seconds();
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<relief::CornerTangent> out = relief::compute_mikktspace(mesh, &pt);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    cpu_secs.push_back(cpu_seconds() - c0);
    if (measure_mem) extra_kb = peak_rss_kb() - base;
    if (secs.empty() || s < *std::min_element(secs.begin(), secs.end())) best_phases = pt;
    secs.push_back(s);
    volatile float sink = out[out.size() / 2].tangent.x;
    (void)sink;
  }
  std::vector<double> sorted = secs;
  std::sort(sorted.begin(), sorted.end());
  std::sort(cpu_secs.begin(), cpu_secs.end());
  const double tris = static_cast<double>(mesh.face_sizes.size());
  std::printf("%-7s %.2fM tris  threads %d  best %.3f s  median %.3f s  %5.2f Mtris/s  cpu %.3f s  peak +%.0f MiB\n",
              name, tris / 1e6, threads, sorted.front(), sorted[sorted.size() / 2], tris / sorted.front() / 1e6,
              cpu_secs.front(), extra_kb / 1024.0);
  if (phases) {
    const auto& p = best_phases;
    std::printf("           phases: setup %.3f  weld %.3f  triangles %.3f  neighbors %.3f  groups %.3f  "
                "spaces %.3f  output %.3f\n",
                p.setup, p.weld, p.triangles, p.neighbors, p.groups, p.spaces, p.output);
  }
}

}  // namespace

void run_mikktspace_bench(int argc, char** argv) {
  int size = static_cast<int>(env_or("RELIEF_MIKK_SIZE", 708));
  int reps = static_cast<int>(env_or("RELIEF_MIKK_REPS", 3));
  int threads = static_cast<int>(env_or("RELIEF_MIKK_THREADS", 2));
  const bool phases = env_or("RELIEF_MIKK_PHASES", 0) != 0;
  for (int i = 1; i + 1 < argc; ++i) {
    if (!std::strcmp(argv[i], "--mikk-size")) size = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--mikk-reps")) reps = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--mikk-threads")) threads = std::atoi(argv[++i]);
  }
  size = std::max(size, 1);
  reps = std::max(reps, 1);
  threads = std::max(threads, 1);
  std::printf("MikkTSpace (relief::compute_mikktspace), %dx%d quad grid as triangles, %d reps\n", size, size, reps);
  for (int island : {0, 8}) {
    const MikkTSpaceInput mesh = make_grid(size, island);
    const char* name = island ? "seams8" : "smooth";
    run_case(name, mesh, 1, reps, phases);
    if (threads > 1) run_case(name, mesh, threads, reps, phases);
  }
}

#ifdef RELIEF_MIKKTSPACE_BENCH_MAIN
int main(int argc, char** argv) {
  run_mikktspace_bench(argc, argv);
  return 0;
}
#endif
