// Displacement benchmark: a displaced plane and a displaced sphere tessellated at --displacement-rate
// 4, 1, 0.5 and 0.25 px for a square image, and the same displaced directly (--displacement-method
// direct, which does not depend on the rate: one row per scene); for each: micro-triangles, tessellation time, Embree BVH
// build time, bytes (relief's mesh arrays and Embree's own allocations, counted exactly by an Embree
// memory monitor on a device built like relief::Accel's), bytes per micro-triangle against a plain
// triangle mesh (a regular grid) of the same triangle count, the process's peak RSS (VmHWM: it only
// grows, so the cases run from the smallest to the largest), and render samples/s (default sky,
// depth 3) at the image size through relief::render(), whose time includes building its Accel: the
// build is timed on its own just before ("accel s") and subtracted, so that samples/s is the
// tracing rate. (Only the public render() API is used, so the benchmark follows the renderer.)
// Direct rows: the bytes are the min-max pyramid + per-triangle data (the render log's figure) +
// Embree's allocations for the user geometry's BVH; "tess s" is displace_scene's time (the material
// copy), "accel s" the Accel build (pyramid + BVH over the base triangles).
// Then, at 0.25 px, images of both methods (--disp-compare-size, --disp-compare-spp): the RMSE of
// direct against tessellate next to each method's own noise (the RMSE between two seeds / √2), and
// for the sphere the largest difference of the silhouette's radius (px) over 64 directions, found
// by bisecting camera-ray coverage along lines from the sphere's centre in the image.
#include "displacement_bench.h"

#include <embree3/rtcore.h>
#include <tbb/global_control.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <string>

#include "relief/displacement/displacement.h"
#include "relief/render/accel.h"
#include "relief/render/accel_displaced.h"
#include "relief/render/renderer.h"
#include "relief/scene/mesh_shapes.h"
#include "relief/scene/surfaces_demo.h"

namespace {

using namespace relief;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

long option(int argc, char** argv, const char* name, const char* env, long fallback) {
  for (int i = 1; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], name) == 0) return std::atol(argv[i + 1]);
  if (const char* e = std::getenv(env)) return std::atol(e);
  return fallback;
}

// Peak resident set size of the process (VmHWM), in MiB.
double peak_rss_mib() {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::atof(line.c_str() + 6) / 1024.0;
  return 0;
}

// Bytes Embree holds for a triangle mesh built as relief::Accel builds it, and the build time.
std::atomic<int64_t> g_embree_bytes{0};
bool count_bytes(void*, ssize_t bytes, bool) {
  g_embree_bytes += bytes;
  return true;
}
struct EmbreeCost {
  int64_t bytes = 0;
  double seconds = 0;
};
// Builds an Embree scene on a device with a memory monitor, as relief::Accel builds it; `add`
// attaches the geometry.
template <typename F>
EmbreeCost embree_build(F&& add) {
  RTCDevice device = rtcNewDevice(nullptr);
  rtcSetDeviceMemoryMonitorFunction(device, count_bytes, nullptr);
  g_embree_bytes = 0;
  const auto t0 = Clock::now();
  RTCScene scene = rtcNewScene(device);
  rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_MEDIUM);  // as relief::Accel
  add(device, scene);
  rtcCommitScene(scene);
  EmbreeCost c;
  c.seconds = seconds_since(t0);
  c.bytes = g_embree_bytes.load();
  rtcReleaseScene(scene);
  rtcReleaseDevice(device);
  return c;
}

EmbreeCost embree_cost(const Mesh& m) {
  return embree_build([&](RTCDevice device, RTCScene scene) {
    RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                          3 * sizeof(float), m.positions.size() + 1));
    std::memcpy(v, m.positions.data(), m.positions.size() * sizeof(Vec3f));
    auto* idx = static_cast<uint32_t*>(
        rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t), m.triangle_count()));
    std::memcpy(idx, m.indices.data(), m.indices.size() * sizeof(uint32_t));
    rtcCommitGeometry(geom);
    rtcAttachGeometry(scene, geom);
    rtcReleaseGeometry(geom);
  });
}

// Bytes Embree holds for the user geometry of a directly displaced scene (its BVH over base
// triangles), and the build time.
EmbreeCost embree_cost_direct(const Scene& s) {
  const DisplacedGeometries geoms(s);
  return embree_build([&](RTCDevice device, RTCScene scene) {
    for (unsigned i = 0; i < s.meshes.size(); ++i) geoms.attach(device, scene, i);
  });
}

// A plain triangle mesh with about `triangles` triangles: a regular grid with normals, tangents, UVs.
Mesh plain_grid(uint64_t triangles) {
  const int n = std::max(1, int(std::lround(std::sqrt(double(triangles) / 2))));
  return make_parametric_mesh([](float u, float v) { return Vec3f(u, 0.f, v); }, n, n);
}

// The surfaces demo's dome height map on a plane or a sphere, seen by a 40° camera.
Scene bench_scene(bool sphere) {
  Scene s;
  Image h(512, 512, 1);
  for (int y = 0; y < 512; ++y)
    for (int x = 0; x < 512; ++x) h.at(x, y, 0) = height_domes((x + 0.5f) / 512, (y + 0.5f) / 512, 8);
  s.textures.push_back(make_texture(h, TextureRole::Data, "domes"));
  Material m;
  m.base_color = {0.7f, 0.5f, 0.3f};
  m.metallic = 0;
  m.roughness = 0.5f;
  m.height_texture.texture = 0;
  m.height_midlevel = 0;
  m.height_mode = HeightMode::Displacement;
  s.materials.push_back(m);
  Camera cam;
  cam.yfov = 40.f * kPi / 180.f;
  if (sphere) {
    s.source = "displaced sphere";
    s.materials[0].displacement_scale = 0.1f;
    s.materials[0].height_texture.transform.scale = {1.f, 0.5f};
    s.meshes.push_back(make_uv_sphere({0, 0, 0}, 1.f, 64, 32));
    cam.camera_to_world = Mat4::look_at({0, 0.5f, 3.2f}, {0, 0, 0}, {0, 1, 0});
  } else {
    s.source = "displaced plane";
    s.materials[0].displacement_scale = 0.15f;
    s.meshes.push_back(make_parametric_mesh([](float u, float v) { return Vec3f(4 * u - 2, 0.f, 4 * v - 2); }, 8, 8));
    cam.camera_to_world = Mat4::look_at({0, 2.2f, 3.2f}, {0, 0, -0.3f}, {0, 1, 0});
  }
  s.cameras.push_back(cam);
  s.environment.kind = Environment::Kind::DefaultSky;
  s.environment.source = "default sky";
  return s;
}

// Samples per second of relief::render() at spp samples per pixel (max depth 3), its Accel build
// (accel_seconds, measured by the caller just before) taken out.
double samples_per_second(const Scene& scene, const Camera& cam, int size, int spp, double accel_seconds) {
  RenderSettings rs;
  rs.width = rs.height = size;
  rs.spp = spp;
  rs.progress = false;
  rs.path.max_depth = 3;
  RenderStats stats;
  render(scene, cam, rs, &stats);
  return double(stats.samples) / std::max(1e-3 * stats.seconds, stats.seconds - accel_seconds);
}

Scene displaced(bool sphere, DisplacementMethod method, float rate, int size, DisplacementStats* stats = nullptr,
                double* seconds = nullptr) {
  Scene scene = bench_scene(sphere);
  DisplacementSettings ds;
  ds.method = method;
  ds.rate = rate;
  ds.width = ds.height = size;
  ds.budget_bytes = ~uint64_t(0);
  const auto t0 = Clock::now();
  const DisplacementStats st = displace_scene(scene, scene.cameras[0], ds);
  if (seconds) *seconds = seconds_since(t0);
  if (stats) *stats = st;
  return scene;
}

double rmse(const Image& a, const Image& b) {
  double sum = 0;
  for (size_t i = 0; i < a.pixels.size(); ++i) sum += double(a.pixels[i] - b.pixels[i]) * double(a.pixels[i] - b.pixels[i]);
  return std::sqrt(sum / double(a.pixels.size()));
}

Image render_image(const Scene& scene, int size, int spp, uint64_t seed) {
  RenderSettings rs;
  rs.width = rs.height = size;
  rs.spp = spp;
  rs.seed = seed;
  rs.progress = false;
  rs.path.max_depth = 3;
  return render(scene, scene.cameras[0], rs).radiance;
}

// The silhouette radius (px from the projected centre) of a scene's object along image direction
// phi, for a size × size image of its camera: bisection of camera-ray coverage.
float silhouette_px(const Accel& accel, const Camera& cam, int size, float phi) {
  const float tan_y = std::tan(0.5f * cam.yfov), focal = 0.5f * float(size) / tan_y;
  const Vec3f origin = cam.camera_to_world.point(Vec3f(0.f));
  const Vec3f centre = cam.camera_to_world.inverse().point(Vec3f(0.f));  // the sphere's centre (0, 0, 0)
  const float cx = focal * centre.x / -centre.z, cy = focal * centre.y / -centre.z;
  auto covered = [&](float r) {
    const float x = cx + r * std::cos(phi), y = cy + r * std::sin(phi);
    const Vec3f d = normalize(cam.camera_to_world.vector({x / focal, y / focal, -1}));
    return accel.intersect({origin, d}).hit;
  };
  float lo = 0, hi = float(size);
  for (int i = 0; i < 30; ++i) (covered(0.5f * (lo + hi)) ? lo : hi) = 0.5f * (lo + hi);
  return lo;
}

}  // namespace

int run_displacement_bench(int argc, char** argv) {
  const int size = int(std::max(16L, option(argc, argv, "--disp-size", "RELIEF_DISP_SIZE", 512)));
  const int spp = int(std::max(1L, option(argc, argv, "--disp-spp", "RELIEF_DISP_SPP", 16)));
  const int threads = int(std::max(0L, option(argc, argv, "--disp-threads", "RELIEF_DISP_THREADS", 0)));
  std::unique_ptr<tbb::global_control> limit;
  if (threads > 0) limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads);

  std::printf("relief_bench displacement: %dx%d image, %d spp (depth 3) per render, %s thread(s); budget off\n", size,
              size, spp, threads > 0 ? std::to_string(threads).c_str() : "all");
  std::printf("bytes: relief's micro-mesh arrays + Embree's allocations (memory monitor, build quality medium as relief::Accel)\n");
  std::printf("%-16s %5s %10s %8s %8s %8s %8s %8s %8s %9s %8s\n", "scene", "rate", "micro-tris", "tess s", "accel s",
              "MiB", "B/tri", "Embr B/t", "grid B/t", "peak MiB", "M smp/s");
  for (bool sphere : {false, true}) {
    {
      // The reference: the same height as a bump on the undisplaced mesh.
      Scene scene = bench_scene(sphere);
      scene.materials[0].height_mode = HeightMode::Bump;
      scene.materials[0].bump_scale = scene.materials[0].displacement_scale;
      const auto t_accel = Clock::now();
      { const Accel accel(scene); }
      const double accel_seconds = seconds_since(t_accel);
      std::printf("%-16s %5s %10zu %8s %8.3f %8s %8s %8s %8s %9.0f %8.3f\n", scene.source.c_str(), "bump",
                  scene.meshes[0].triangle_count(), "-", accel_seconds, "-", "-", "-", "-", peak_rss_mib(),
                  samples_per_second(scene, scene.cameras[0], size, spp, accel_seconds) * 1e-6);
    }
    for (float rate : {4.f, 1.f, 0.5f, 0.25f}) {
      Scene scene = bench_scene(sphere);
      const Camera cam = scene.cameras[0];
      DisplacementSettings ds;
      ds.rate = rate;
      ds.width = ds.height = size;
      ds.budget_bytes = ~uint64_t(0);
      const auto t0 = Clock::now();
      const DisplacementStats stats = displace_scene(scene, cam, ds);
      const double tess = seconds_since(t0);
      const Mesh& micro = scene.meshes[0];
      const EmbreeCost ec = embree_cost(micro);
      const double bytes = double(mesh_bytes(micro)) + double(ec.bytes);
      // A plain mesh of the same triangle count (same attributes: normals, tangents, uv0).
      const Mesh grid = plain_grid(stats.micro_triangles);
      const EmbreeCost gc = embree_cost(grid);
      const double grid_per_tri = (double(mesh_bytes(grid)) + double(gc.bytes)) / double(grid.triangle_count());

      const auto t_accel = Clock::now();
      { const Accel accel(scene); }
      const double accel_seconds = seconds_since(t_accel);
      const double rate_samples = samples_per_second(scene, cam, size, spp, accel_seconds);
      std::printf("%-16s %5.2g %10llu %8.3f %8.3f %8.1f %8.1f %8.1f %8.1f %9.0f %8.3f\n", scene.source.c_str(), rate,
                  (unsigned long long)stats.micro_triangles, tess, accel_seconds, bytes / 1048576.0,
                  bytes / double(stats.micro_triangles), double(ec.bytes) / double(stats.micro_triangles), grid_per_tri,
                  peak_rss_mib(), rate_samples * 1e-6);
      std::fflush(stdout);
    }
    {
      DisplacementStats stats;
      double tess = 0;
      const Scene scene = displaced(sphere, DisplacementMethod::Direct, 1, size, &stats, &tess);
      const EmbreeCost ec = embree_cost_direct(scene);
      const double bytes = double(stats.direct_bytes) + double(ec.bytes);
      const auto t_accel = Clock::now();
      { const Accel accel(scene); }
      const double accel_seconds = seconds_since(t_accel);
      std::printf("%-16s %5s %10s %8.3f %8.3f %8.2f %8s %8s %8s %9.0f %8.3f\n", (scene.source + " direct").c_str(), "any",
                  "-", tess, accel_seconds, bytes / 1048576.0, "-", "-", "-", peak_rss_mib(),
                  samples_per_second(scene, scene.cameras[0], size, spp, accel_seconds) * 1e-6);
      std::fflush(stdout);
    }
  }

  // Images at 0.25 px.
  const int csize = int(std::max(16L, option(argc, argv, "--disp-compare-size", "RELIEF_DISP_COMPARE_SIZE", 128)));
  const int cspp = int(std::max(1L, option(argc, argv, "--disp-compare-spp", "RELIEF_DISP_COMPARE_SPP", 1024)));
  std::printf("\nimages at 0.25 px, %dx%d, %d spp (depth 3): RMSE of direct vs tessellate, and each one's noise "
              "(RMSE of seeds 0 and 1 / sqrt 2)\n", csize, csize, cspp);
  for (bool sphere : {false, true}) {
    const Scene tess = displaced(sphere, DisplacementMethod::Tessellate, 0.25f, csize);
    const Scene direct = displaced(sphere, DisplacementMethod::Direct, 0.25f, csize);
    const Image t0 = render_image(tess, csize, cspp, 0), t1 = render_image(tess, csize, cspp, 1);
    const Image d0 = render_image(direct, csize, cspp, 0), d1 = render_image(direct, csize, cspp, 1);
    std::printf("%-16s RMSE direct-tessellate %.5f, noise tessellate %.5f, noise direct %.5f\n", tess.source.c_str(),
                rmse(d0, t0), rmse(t0, t1) / std::sqrt(2.0), rmse(d0, d1) / std::sqrt(2.0));
    if (sphere) {
      const Accel at(tess), ad(direct);
      float worst = 0, mean = 0;
      for (int k = 0; k < 64; ++k) {
        const float phi = 2 * kPi * (k + 0.5f) / 64;
        const float diff = std::abs(silhouette_px(at, tess.cameras[0], csize, phi) - silhouette_px(ad, direct.cameras[0], csize, phi));
        worst = std::max(worst, diff), mean += diff / 64;
      }
      std::printf("%-16s silhouette radius difference: max %.3f px, mean %.3f px (64 directions)\n", tess.source.c_str(),
                  worst, mean);
    }
    std::fflush(stdout);
  }
  std::printf("(relief's budget estimate uses %llu B/tri for Embree; the 'B/tri' column is the measured total)\n",
              (unsigned long long)kEmbreeBytesPerTriangle);
  return 0;
}
