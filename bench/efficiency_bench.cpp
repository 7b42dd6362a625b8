// relief_bench --part efficiency: equal-quality speed. For each scene, a reference at high spp is
// rendered once and cached as an EXR; then each sampler renders the scene at a few sample counts,
// and the table gives the RMSE against the reference and the time, plus the time-to-equal-RMSE
// ratio sobol ÷ independent (RMSE against time interpolated on log-log axes).
//
// Scenes (--eff-scenes, comma-separated):
//   lambert   a Lambert sphere on a Lambert floor under one small quad light, no environment
//   demo      the built-in demo (normal maps, GGX, area light, default sky)
//   sphere    the normal-mapped sphere under the default sky (relief_bench --scene sphere)
//   emitters  a floor and two spheres lit by a 24x24 grid of small emissive quads (1152 emissive
//             triangles), no environment
//   bumpsphere, textured   noise per shading-normal mode at equal spp instead of the sampler curves
//             (shading_mode_noise.h: a Lambert sphere with a steep hemispherical-bump normal map
//             under a small quad light; the texture bench's five-texture asset under a white sky)
//
// Options (command line; the RELIEF_BENCH_EFF_* environment variables in upper case also work):
//   --eff-width W --eff-height H   image size (default 128x128; the issue's 512x512 with --eff-width 512
//                                  --eff-height 512, about 16x the time)
//   --eff-spp LIST                 sample counts to measure (default 16,64,256)
//   --eff-ref-spp N                reference samples per pixel (default 2048; Sobol sampler, a seed of
//                                  its own so that its samples are not the measured renders' samples)
//   --eff-depth N                  max path depth (default 5)
//   --eff-threads N                worker threads (default 0 = all cores)
//   --eff-seed N                   seed of the measured renders (default 0)
//   --eff-scenes LIST              which scenes (default lambert,demo,sphere,emitters,bumpsphere,textured)
//   --eff-mode-spp N               samples per pixel of the per-mode noise scenes (default 64)
//   --eff-mode-png DIR             also write each mode's seed-0 render of those scenes to DIR
//   --eff-cache DIR                reference cache (default $RELIEF_BENCH_CACHE, else bench/.cache next to
//                                  this source file); files are keyed by scene, size, depth, reference spp
//                                  and render_settings_hash
//   --eff-refresh                  re-render the references even when cached
//   --eff-ref-sampler S            sobol (default) or independent: the reference's sampler (independent
//                                  checks that a Sobol' reference does not favour the Sobol' renders)
//
// Times are process CPU seconds of render() (all threads; robust against other load on a shared
// machine), wall seconds in brackets. The reference's own noise adds to every RMSE in quadrature
// (RMSE² grows by about spp / ref_spp of itself: 12% at 256 of 2048, so RMSE by 6%); the table
// prints an estimate of that floor per scene.
#include "efficiency_bench.h"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "bench_common.h"
#include "shading_mode_noise.h"
#include "relief/image/image.h"
#include "relief/render/renderer.h"
#include "relief/scene/demo_scene.h"
#include "relief/scene/mesh_shapes.h"

#include <CLI/CLI.hpp>

namespace relief_bench {

namespace {

using namespace relief;

double cpu_now() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return double(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) + 1e-6 * double(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

void append_mesh(Mesh& dst, const Mesh& src) {
  const uint32_t base = uint32_t(dst.positions.size());
  dst.positions.insert(dst.positions.end(), src.positions.begin(), src.positions.end());
  dst.normals.insert(dst.normals.end(), src.normals.begin(), src.normals.end());
  dst.tangents.insert(dst.tangents.end(), src.tangents.begin(), src.tangents.end());
  dst.uv0.insert(dst.uv0.end(), src.uv0.begin(), src.uv0.end());
  for (uint32_t i : src.indices) dst.indices.push_back(base + i);
}

Material lambert(Vec3f color) {
  Material m;
  m.base_color = color;
  m.metallic = 0;
  m.roughness = 1;
  m.specular = 0;  // KHR_materials_specular 0: exactly base_color / π
  return m;
}

int add_mesh(Scene& s, Mesh mesh, Material mat, const std::string& name) {
  mat.name = name;
  mesh.material = int(s.materials.size());
  s.materials.push_back(std::move(mat));
  s.meshes.push_back(std::move(mesh));
  return int(s.meshes.size()) - 1;
}

// A Lambert sphere on a Lambert floor under one small quad light; no environment.
Scene make_lambert_quad_scene() {
  Scene s;
  s.source = "bench: lambert sphere, quad light";
  add_mesh(s, make_floor(3.f, 0.f, 1.f), lambert({0.6f, 0.6f, 0.6f}), "floor");
  add_mesh(s, make_uv_sphere({0, 0.8f, 0}, 0.8f, 96, 48), lambert({0.75f, 0.3f, 0.2f}), "sphere");
  Material lamp = lambert({0, 0, 0});
  lamp.emissive = {40.f, 38.f, 34.f};
  add_mesh(s, make_quad({0.6f, 2.8f, 0.4f}, {0, -1, 0}, 0.4f), lamp, "light");
  s.environment.kind = Environment::Kind::None;
  Camera cam;
  cam.name = "front";
  cam.yfov = 40.f * kPi / 180.f;
  cam.camera_to_world = Mat4::look_at({0, 1.6f, 4.6f}, {0, 0.7f, 0}, {0, 1, 0});
  s.cameras.push_back(cam);
  return s;
}

// A floor and two spheres under a 24x24 grid of small emissive quads (1152 triangles).
Scene make_many_emitters_scene() {
  Scene s;
  s.source = "bench: 1152 emissive triangles";
  add_mesh(s, make_floor(4.f, 0.f, 1.f), lambert({0.5f, 0.5f, 0.5f}), "floor");
  Material glossy;
  glossy.base_color = {0.2f, 0.4f, 0.8f};
  glossy.metallic = 0;
  glossy.roughness = 0.3f;
  add_mesh(s, make_uv_sphere({-0.9f, 0.7f, 0}, 0.7f, 96, 48), glossy, "glossy sphere");
  add_mesh(s, make_uv_sphere({0.9f, 0.6f, 0.3f}, 0.6f, 96, 48), lambert({0.8f, 0.7f, 0.3f}), "diffuse sphere");
  Mesh lamps;
  const int n = 24;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const float x = -3.f + 6.f * (i + 0.5f) / n, z = -3.f + 6.f * (j + 0.5f) / n;
      append_mesh(lamps, make_quad({x, 3.f, z}, {0, -1, 0}, 0.08f));
    }
  lamps.name = "lamp grid";
  Material lamp = lambert({0, 0, 0});
  lamp.emissive = {30.f, 28.f, 25.f};
  add_mesh(s, std::move(lamps), lamp, "lamps");
  s.environment.kind = Environment::Kind::None;
  Camera cam;
  cam.name = "front";
  cam.yfov = 45.f * kPi / 180.f;
  cam.camera_to_world = Mat4::look_at({0, 1.8f, 5.f}, {0, 0.6f, 0}, {0, 1, 0});
  s.cameras.push_back(cam);
  return s;
}

struct EffOptions {
  int width = 128, height = 128, ref_spp = 2048, depth = 5, threads = 0;
  uint64_t seed = 0;
  std::vector<int> spps = {16, 64, 256};
  std::vector<std::string> scenes = {"lambert", "demo", "sphere", "emitters", "bumpsphere", "textured"};
  int mode_spp = 64;
  std::string mode_png;
  std::string cache;
  std::string ref_sampler = "sobol";
  bool refresh = false;
};

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

EffOptions parse(int argc, char** argv) {
  EffOptions o;
  std::string spps = "16,64,256", scenes = "lambert,demo,sphere,emitters,bumpsphere,textured";
  long seed = 0;
  CLI::App app{"relief_bench --part efficiency"};
  app.add_option("--eff-width", o.width)->envname("RELIEF_BENCH_EFF_WIDTH");
  app.add_option("--eff-height", o.height)->envname("RELIEF_BENCH_EFF_HEIGHT");
  app.add_option("--eff-spp", spps)->envname("RELIEF_BENCH_EFF_SPP");
  app.add_option("--eff-ref-spp", o.ref_spp)->envname("RELIEF_BENCH_EFF_REF_SPP");
  app.add_option("--eff-depth", o.depth)->envname("RELIEF_BENCH_EFF_DEPTH");
  app.add_option("--eff-threads", o.threads)->envname("RELIEF_BENCH_EFF_THREADS");
  app.add_option("--eff-seed", seed)->envname("RELIEF_BENCH_EFF_SEED");
  app.add_option("--eff-scenes", scenes)->envname("RELIEF_BENCH_EFF_SCENES");
  app.add_option("--eff-cache", o.cache)->envname("RELIEF_BENCH_CACHE");
  app.add_flag("--eff-refresh", o.refresh);
  app.add_option("--eff-mode-spp", o.mode_spp)->envname("RELIEF_BENCH_EFF_MODE_SPP");
  app.add_option("--eff-mode-png", o.mode_png);
  app.add_option("--eff-ref-sampler", o.ref_sampler)->check(CLI::IsMember({"sobol", "independent"}));
  app.allow_extras();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    std::exit(app.exit(e));
  }
  o.spps.clear();
  for (const std::string& t : split(spps)) o.spps.push_back(std::max(1, std::atoi(t.c_str())));
  std::sort(o.spps.begin(), o.spps.end());
  o.scenes = split(scenes);
  o.seed = uint64_t(seed);
  o.width = std::max(1, o.width);
  o.height = std::max(1, o.height);
  o.ref_spp = std::max(1, o.ref_spp);
  if (o.cache.empty()) o.cache = (std::filesystem::path(__FILE__).parent_path() / ".cache").string();
  return o;
}

// The radiance of an EXR written by write_exr, as 32-bit floats (Image is 3 channels).
bool read_exr_rgb(const std::string& path, int w, int h, Image* out) {
  try {
    Imf::InputFile file(path.c_str());
    const Imath::Box2i dw = file.header().dataWindow();
    if (dw.max.x - dw.min.x + 1 != w || dw.max.y - dw.min.y + 1 != h) return false;
    Image img(w, h, 3);
    Imf::FrameBuffer fb;
    const size_t xs = 3 * sizeof(float), ys = xs * size_t(w);
    char* base = reinterpret_cast<char*>(img.pixels.data()) - (dw.min.x * xs + size_t(dw.min.y) * ys);
    fb.insert("R", Imf::Slice(Imf::FLOAT, base, xs, ys));
    fb.insert("G", Imf::Slice(Imf::FLOAT, base + sizeof(float), xs, ys));
    fb.insert("B", Imf::Slice(Imf::FLOAT, base + 2 * sizeof(float), xs, ys));
    file.setFrameBuffer(fb);
    file.readPixels(dw.min.y, dw.max.y);
    *out = std::move(img);
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

double rmse(const Image& a, const Image& b) {
  double sum = 0;
  const size_t n = a.pixels.size();
  for (size_t i = 0; i < n; ++i) {
    const double d = double(a.pixels[i]) - double(b.pixels[i]);
    sum += d * d;
  }
  return std::sqrt(sum / double(std::max<size_t>(n, 1)));
}

double mean_value(const Image& a) {
  double sum = 0;
  for (float v : a.pixels) sum += v;
  return sum / double(std::max<size_t>(a.pixels.size(), 1));
}

struct Point {
  int spp;
  double cpu, wall, rmse;
};

// Time at which a sampler's RMSE-vs-time curve reaches `target`, interpolated linearly in
// (log t, log rmse); beyond the measured range, the nearest segment is extended (`extrapolated`).
double time_for_rmse(const std::vector<Point>& pts, double target, bool* extrapolated) {
  *extrapolated = false;
  if (pts.size() == 1) {
    *extrapolated = true;
    return pts[0].cpu * std::pow(pts[0].rmse / target, 2.0);  // Monte Carlo slope: rmse ∝ t^-1/2
  }
  const double lt = std::log(target);
  for (size_t i = 0; i + 1 < pts.size(); ++i) {
    const double e0 = std::log(pts[i].rmse), e1 = std::log(pts[i + 1].rmse);
    if ((lt <= e0 && lt >= e1) || (lt >= e0 && lt <= e1)) {
      const double f = e1 == e0 ? 0 : (lt - e0) / (e1 - e0);
      return std::exp(std::log(pts[i].cpu) + f * (std::log(pts[i + 1].cpu) - std::log(pts[i].cpu)));
    }
  }
  *extrapolated = true;
  const bool above = lt > std::log(pts.front().rmse);  // target worse than the cheapest render
  const Point& a = above ? pts[0] : pts[pts.size() - 2];
  const Point& b = above ? pts[1] : pts.back();
  double slope = (std::log(b.rmse) - std::log(a.rmse)) / (std::log(b.cpu) - std::log(a.cpu));
  if (!(slope < -0.05)) slope = -0.5;  // flat or rising segment: fall back to the Monte Carlo rate
  const Point& from = above ? a : b;
  return std::exp(std::log(from.cpu) + (lt - std::log(from.rmse)) / slope);
}

}  // namespace

int run_efficiency_bench(int argc, char** argv) {
  const EffOptions o = parse(argc, argv);
  std::filesystem::create_directories(o.cache);
#if RELIEF_BENCH_HAS_SAMPLER
  const std::vector<std::pair<const char*, SamplerKind>> samplers = {{"independent", SamplerKind::Independent},
                                                                     {"sobol", SamplerKind::Sobol}};
#else
  const std::vector<std::pair<const char*, int>> samplers = {{"independent", 0}};
#endif
  std::printf("relief_bench efficiency: %dx%d, spp", o.width, o.height);
  for (int s : o.spps) std::printf(" %d", s);
  std::printf(", max depth %d, reference %d spp, %s sampler (cache %s)\n", o.depth, o.ref_spp, o.ref_sampler.c_str(),
              o.cache.c_str());
  std::printf("time = CPU seconds of render() (all threads) [wall seconds]; RMSE of linear RGB radiance\n");
  std::printf("------------------------------------------------------------------------------------------\n");
  std::printf("%-9s %-12s %6s %20s %12s %10s\n", "scene", "sampler", "spp", "time [wall]", "RMSE", "RMSE·√t");
  std::printf("------------------------------------------------------------------------------------------\n");
  std::fflush(stdout);
  std::vector<std::string> summary;
  for (const std::string& name : o.scenes) {
    if (run_mode_noise(name, {std::max(1, o.mode_spp), o.depth, o.threads, o.mode_png})) continue;
    Scene scene;
    if (name == "lambert") scene = make_lambert_quad_scene();
    else if (name == "demo") scene = make_demo_scene();
    else if (name == "sphere") scene = make_sphere_scene();
    else if (name == "emitters") scene = make_many_emitters_scene();
    else {
      std::fprintf(stderr, "relief_bench: unknown --eff-scenes entry '%s'\n", name.c_str());
      return 2;
    }
    const Camera& camera = scene.cameras.at(0);
    auto settings = [&](int spp, uint64_t seed) {
      RenderSettings s;
      s.width = o.width;
      s.height = o.height;
      s.spp = spp;
      s.seed = seed;
      s.threads = o.threads;
      s.path.max_depth = o.depth;
      s.progress = false;
      return s;
    };
    // The reference: Sobol where available, with a seed that no measured render uses.
    RenderSettings ref = settings(o.ref_spp, o.seed ^ 0x7265666572656e63ull);
#if RELIEF_BENCH_HAS_SAMPLER
    ref.sampler = o.ref_sampler == "independent" ? SamplerKind::Independent : SamplerKind::Sobol;
#endif
    char key[64];
    std::snprintf(key, sizeof key, "%016llx", (unsigned long long)render_settings_hash(scene, camera, ref));
    const std::string path = o.cache + "/eff_" + name + "_" + std::to_string(o.width) + "x" +
                             std::to_string(o.height) + "_d" + std::to_string(o.depth) + "_" +
                             std::to_string(o.ref_spp) + "spp_" + o.ref_sampler + "_" + key + ".exr";
    Image reference;
    if (o.refresh || !read_exr_rgb(path, o.width, o.height, &reference)) {
      std::printf("%-9s rendering the %d-spp reference -> %s\n", name.c_str(), o.ref_spp, path.c_str());
      std::fflush(stdout);
      RenderStats st;
      Film film = render(scene, camera, ref, &st);
      write_exr(path, {{"", &film.radiance}}, uint64_t(o.ref_spp));
      reference = film.radiance;
      std::printf("%-9s   reference took %.1f s\n", name.c_str(), st.seconds);
    }
    const double mean = mean_value(reference);
    std::vector<std::vector<Point>> curves;
    for (const auto& [sname, kind] : samplers) {
      std::vector<Point> pts;
      for (int spp : o.spps) {
        RenderSettings s = settings(spp, o.seed);
#if RELIEF_BENCH_HAS_SAMPLER
        s.sampler = kind;
#else
        (void)kind;
#endif
        RenderStats st;
        const double c0 = cpu_now();
        Film film = render(scene, camera, s, &st);
        const double cpu = cpu_now() - c0;
        const double e = rmse(film.radiance, reference);
        pts.push_back({spp, cpu, st.seconds, e});
        char t[64];
        std::snprintf(t, sizeof t, "%.3f [%.3f]", cpu, st.seconds);
        std::printf("%-9s %-12s %6d %20s %12.5f %10.5f\n", name.c_str(), sname, spp, t, e, e * std::sqrt(cpu));
        std::fflush(stdout);
      }
      curves.push_back(std::move(pts));
    }
    // Reference noise floor: RMSE falls as spp^-1/2 for independent samples, so the reference's own
    // error is about RMSE(independent, largest spp) * sqrt(spp / ref_spp).
    const Point& last = curves[0].back();
    std::printf("%-9s mean radiance %.4f; reference noise floor about %.5f RMSE\n", name.c_str(), mean,
                last.rmse * std::sqrt(double(last.spp) / o.ref_spp));
    if (curves.size() == 2) {
      std::string line = name + ":";
      for (const Point& p : curves[0]) {
        bool extrapolated = false;
        const double t_sobol = time_for_rmse(curves[1], p.rmse, &extrapolated);
        char buf[96];
        std::snprintf(buf, sizeof buf, "  %.3f%s (at independent's %d-spp RMSE %.5f)", t_sobol / p.cpu,
                      extrapolated ? "*" : "", p.spp, p.rmse);
        line += buf;
      }
      summary.push_back(line);
    }
  }
  if (!summary.empty()) {
    std::printf("------------------------------------------------------------------------------------------\n");
    std::printf("time to equal RMSE, sobol / independent (< 1: sobol is faster; * = extrapolated on log-log):\n");
    for (const std::string& l : summary) std::printf("  %s\n", l.c_str());
  }
  return 0;
}

}  // namespace relief_bench
