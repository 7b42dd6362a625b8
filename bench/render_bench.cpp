// relief_bench: end-to-end render throughput of the built-in demo scene, next to the raw Embree
// ray rates (through relief::Accel) on the same scene, so the renderer's shading/sampling overhead
// per ray can be read off directly.
//
// Plain main() with std::chrono timing (Google Benchmark is linked but not used: one table is
// printed). Every timed part is repeated (see --reps); the table reports the BEST (minimum) time of the
// repetitions, and the median in a second column.
//
// Options (command line, or environment variables RELIEF_BENCH_<NAME> in upper case, e.g.
// RELIEF_BENCH_SPP=64; the command line wins):
//   --width W --height H   image size (default 512x512)
//   --spp N                samples per pixel of the renders (default 16)
//   --depth N              PathTracerSettings::max_depth (default 5)
//   --threads N            worker threads for everything (default 0 = all cores)
//   --reps N               repetitions of each render (default 3; Embree passes: max(N, 7))
//   --ray-spp N            camera rays per pixel for the raw Embree measurements (default 4)
//   --seed N               seed of the renders and of the ray sets (default 0)
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "relief/math/distribution.h"
#include "relief/math/frame.h"
#include "relief/math/rng.h"
#include "relief/render/accel.h"
#include "relief/render/camera_rays.h"
#include "relief/render/ray_offset.h"
#include "relief/render/renderer.h"
#include "relief/render/surface_hit.h"
#include "relief/scene/demo_scene.h"
#include "relief/scene/mesh_shapes.h"
#include "mikktspace_bench.h"
#include "texture_bench.h"

#include <CLI/CLI.hpp>

namespace {

using namespace relief;
using Clock = std::chrono::steady_clock;

struct Options {
  int width = 512, height = 512, spp = 16, depth = 5, threads = 0, reps = 3, ray_spp = 4;
  uint64_t seed = 0;
  std::string scene = "demo";
  std::string part = "all";
};

// A unit sphere with the demo's wave normal map under the default sky: the scene of the project's
// comparison bar (Cycles renders a 512x512, 64 spp, depth-5 normal-mapped sphere at 3.3-4.5 M samples/s).
Scene make_sphere_scene() {
  Scene s;
  s.source = "normal-mapped sphere";
  s.textures.push_back(make_texture(normal_map_from_height(512, height_waves, 1.f), TextureRole::Normal, "procedural waves"));
  Material m;
  m.name = "wavy plastic";
  m.base_color = {0.8f, 0.3f, 0.2f};
  m.metallic = 0;
  m.roughness = 0.4f;
  m.normal_texture.texture = 0;
  s.materials.push_back(m);
  s.meshes.push_back(make_uv_sphere({0, 0, 0}, 1.f, 128, 64));
  s.environment.kind = Environment::Kind::DefaultSky;
  Camera cam;
  cam.name = "front";
  cam.yfov = 40.f * kPi / 180.f;
  cam.camera_to_world = Mat4::look_at({0, 0, 3.5f}, {0, 0, 0}, {0, 1, 0});
  s.cameras.push_back(cam);
  return s;
}

Options parse_options(int argc, char** argv) {
  Options o;
  long width = o.width, height = o.height, spp = o.spp, depth = o.depth, threads = o.threads, reps = o.reps,
       ray_spp = o.ray_spp, seed = 0;
  CLI::App app{"relief_bench: render throughput next to raw Embree rates on the same scene"};
  app.add_option("--scene", o.scene, "demo (the built-in demo) or sphere (a normal-mapped sphere)")
      ->check(CLI::IsMember({"demo", "sphere"}))->envname("RELIEF_BENCH_SCENE")->capture_default_str();
  app.add_option("--width", width)->envname("RELIEF_BENCH_WIDTH")->capture_default_str();
  app.add_option("--height", height)->envname("RELIEF_BENCH_HEIGHT")->capture_default_str();
  app.add_option("--spp", spp)->envname("RELIEF_BENCH_SPP")->capture_default_str();
  app.add_option("--depth", depth, "max path depth")->envname("RELIEF_BENCH_DEPTH")->capture_default_str();
  app.add_option("--threads", threads, "0 = all cores")->envname("RELIEF_BENCH_THREADS")->capture_default_str();
  app.add_option("--reps", reps, "repetitions per timed part")->envname("RELIEF_BENCH_REPS")->capture_default_str();
  app.add_option("--ray-spp", ray_spp, "camera rays per pixel for the Embree passes")->envname("RELIEF_BENCH_RAY_SPP")->capture_default_str();
  app.add_option("--seed", seed)->envname("RELIEF_BENCH_SEED")->capture_default_str();
  app.add_option("--part", o.part, "render, mikktspace, texture or all")
      ->check(CLI::IsMember({"render", "mikktspace", "texture", "all"}))->envname("RELIEF_BENCH_PART")->capture_default_str();
  app.allow_extras();  // --mikk-* belong to the MikkTSpace part, --tex-* to the texture part
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    std::exit(app.exit(e));
  }
  o.width = int(std::max(1L, width));
  o.height = int(std::max(1L, height));
  o.spp = int(std::max(1L, spp));
  o.depth = int(depth);
  o.threads = int(threads);
  o.reps = int(std::max(1L, reps));
  o.ray_spp = int(std::max(1L, ray_spp));
  o.seed = uint64_t(seed);
  return o;
}

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

struct Timing {
  double best = 0, median = 0;
};
Timing summarize(std::vector<double> t) {
  std::sort(t.begin(), t.end());
  Timing r;
  r.best = t.front();
  r.median = t.size() % 2 ? t[t.size() / 2] : 0.5 * (t[t.size() / 2 - 1] + t[t.size() / 2]);
  return r;
}

// Uniform direction on the hemisphere around unit n.
Vec3f uniform_hemisphere(Vec3f n, Vec2f u) {
  Vec3f d = sample_uniform_sphere(u);
  return dot(d, n) < 0 ? -d : d;
}

struct RaySetResult {
  Timing t;
  uint64_t hits = 0;
};

// Times `reps` passes of accel.intersect() (or occluded()) over `rays`, in parallel.
RaySetResult time_rays(const Accel& accel, const std::vector<Ray>& rays, int reps, bool occlusion) {
  std::vector<double> times;
  uint64_t hits = 0;
  for (int r = 0; r < reps; ++r) {
    std::atomic<uint64_t> count{0};
    auto t0 = Clock::now();
    tbb::parallel_for(tbb::blocked_range<size_t>(0, rays.size(), 4096), [&](const tbb::blocked_range<size_t>& range) {
      uint64_t local = 0;
      if (occlusion) {
        for (size_t i = range.begin(); i != range.end(); ++i) local += accel.occluded(rays[i]);
      } else {
        for (size_t i = range.begin(); i != range.end(); ++i) local += accel.intersect(rays[i]).hit;
      }
      count += local;
    });
    times.push_back(seconds_since(t0));
    hits = count.load();
  }
  return {summarize(times), hits};
}

void rule() {
  std::printf("-------------------------------------------------------------------------------------------\n");
}

}  // namespace

int run_render_bench(const Options& opt);

int main(int argc, char** argv) {
  const Options opt = parse_options(argc, argv);
  int rc = 0;
  // The texture part forks a process per scene case: it runs before anything starts TBB threads.
  if (opt.part == "texture" || opt.part == "all") {
    run_texture_bench(argc, argv);
    std::printf("\n");
    std::fflush(stdout);
  }
  if (opt.part == "texture") return 0;
  if (opt.part != "mikktspace") rc = run_render_bench(opt);
  if (opt.part != "render") {
    std::printf("\n");
    std::fflush(stdout);
    run_mikktspace_bench(argc, argv);
  }
  return rc;
}

int run_render_bench(const Options& opt) {
  std::unique_ptr<tbb::global_control> limit;
  if (opt.threads > 0)
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, opt.threads);
  const int threads = opt.threads > 0 ? opt.threads : tbb::this_task_arena::max_concurrency();

  auto t_scene = Clock::now();
  const Scene scene = opt.scene == "sphere" ? make_sphere_scene() : make_demo_scene();
  const double scene_seconds = seconds_since(t_scene);
  const Camera& camera = scene.cameras.at(0);
  size_t triangles = 0;
  for (const Mesh& m : scene.meshes) triangles += m.triangle_count();

  std::printf("relief_bench: %s scene (%zu meshes, %zu triangles; built in %.3f s), camera '%s'\n",
              opt.scene.c_str(), scene.meshes.size(), triangles, scene_seconds, camera.name.c_str());
  std::printf("image %dx%d, %d spp, max depth %d, %d thread(s), %d repetition(s) per timed part, seed %llu\n",
              opt.width, opt.height, opt.spp, opt.depth, threads, opt.reps, (unsigned long long)opt.seed);
  std::printf("times: best of the repetitions (median in brackets); rates use the best time; the Embree\n"
              "       passes are repeated max(reps, 7) times\n");
  std::fflush(stdout);

  // --- Renders -------------------------------------------------------------------------------
  struct RenderRow {
    const char* name;
    Timing t;
    uint64_t samples = 0, rays = 0;
  };
  std::vector<RenderRow> renders;
  for (bool normal_maps : {true, false}) {
    RenderSettings s;
    s.width = opt.width;
    s.height = opt.height;
    s.spp = opt.spp;
    s.seed = opt.seed;
    s.threads = opt.threads;
    s.path.max_depth = opt.depth;
    s.path.shading.normal_maps = normal_maps;
    s.progress = false;
    RenderRow row{normal_maps ? "render, normal maps on" : "render, normal maps off"};
    std::vector<double> times;
    for (int r = 0; r < opt.reps; ++r) {
      RenderStats stats;
      Film film = render(scene, camera, s, &stats);
      (void)film;
      times.push_back(stats.seconds);
      row.samples = stats.samples;
      row.rays = stats.rays;  // deterministic: the same for every repetition
    }
    row.t = summarize(times);
    renders.push_back(row);
  }

  // --- Raw Embree ----------------------------------------------------------------------------
  std::vector<double> build_times;
  for (int r = 0; r < opt.reps; ++r) {
    auto t0 = Clock::now();
    Accel a(scene);
    build_times.push_back(seconds_since(t0));
  }
  const Timing build = summarize(build_times);
  const Accel accel(scene);

  // (a) primary rays: the renderer's own jittered camera rays (same per-sample RNG streams).
  const CameraRays camera_rays(camera, opt.width, opt.height);
  const size_t npix = size_t(opt.width) * opt.height;
  std::vector<Ray> primary(npix * opt.ray_spp);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, npix), [&](const tbb::blocked_range<size_t>& range) {
    for (size_t pixel = range.begin(); pixel != range.end(); ++pixel) {
      const int x = int(pixel % opt.width), y = int(pixel / opt.width);
      for (int i = 0; i < opt.ray_spp; ++i) {
        Rng rng(opt.seed, pixel, uint64_t(i));
        float fx = x + rng.uniform(), fy = y + rng.uniform();
        primary[pixel * opt.ray_spp + i] = camera_rays.generate(fx, fy);
      }
    }
  });

  // (b) incoherent rays: from every primary hit point, offset off the surface on the side the
  // camera ray arrived from, uniform over that hemisphere of the geometric normal.
  std::vector<Ray> incoherent(primary.size());
  std::vector<uint8_t> valid(primary.size(), 0);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, primary.size()), [&](const tbb::blocked_range<size_t>& range) {
    for (size_t i = range.begin(); i != range.end(); ++i) {
      RayHit h = accel.intersect(primary[i]);
      if (!h.hit) continue;
      SurfaceHit sh = make_surface_hit(scene, primary[i], h);
      const Vec3f n = sh.front_face ? sh.ng : -sh.ng;
      Rng rng(opt.seed ^ 0x5eed, i, 7);
      Vec2f u{rng.uniform(), rng.uniform()};
      Ray r;
      r.origin = offset_ray_origin(sh.p, sh.p_error, n);
      r.dir = uniform_hemisphere(n, u);
      incoherent[i] = r;
      valid[i] = 1;
    }
  });
  {
    size_t k = 0;
    for (size_t i = 0; i < incoherent.size(); ++i)
      if (valid[i]) incoherent[k++] = incoherent[i];
    incoherent.resize(k);
  }

  // The Embree passes take milliseconds, so they get a few more repetitions than the renders.
  const int embree_reps = std::max(opt.reps, 7);
  const RaySetResult prim = time_rays(accel, primary, embree_reps, false);
  const RaySetResult inc = time_rays(accel, incoherent, embree_reps, false);
  const RaySetResult occ = time_rays(accel, incoherent, embree_reps, true);

  // --- Table ---------------------------------------------------------------------------------
  rule();
  std::printf("%-34s %18s %12s %12s %10s\n", "part", "seconds [median]", "M samples/s", "M rays/s", "rays");
  rule();
  for (const RenderRow& r : renders) {
    char secs[64];
    std::snprintf(secs, sizeof secs, "%.3f [%.3f]", r.t.best, r.t.median);
    std::printf("%-34s %18s %12.3f %12.3f %10.3gM\n", r.name, secs, r.samples / r.t.best * 1e-6,
                r.rays / r.t.best * 1e-6, r.rays * 1e-6);
  }
  struct EmbreeRow {
    const char* name;
    const RaySetResult* res;
    size_t n;
  };
  const EmbreeRow rows[] = {{"embree intersect, primary", &prim, primary.size()},
                            {"embree intersect, incoherent", &inc, incoherent.size()},
                            {"embree occluded, incoherent", &occ, incoherent.size()}};
  for (const EmbreeRow& r : rows) {
    char secs[64];
    std::snprintf(secs, sizeof secs, "%.4f [%.4f]", r.res->t.best, r.res->t.median);
    std::printf("%-34s %18s %12s %12.3f %10.3gM\n", r.name, secs, "-", r.n / r.res->t.best * 1e-6, r.n * 1e-6);
  }
  rule();
  const double inc_rate = incoherent.size() / inc.t.best;
  for (const RenderRow& r : renders)
    std::printf("%-34s renderer rays/s / embree incoherent intersect rays/s = %.3f\n", r.name,
                (r.rays / r.t.best) / inc_rate);
  rule();
  std::printf("renderer: %.2f rays per sample (normal maps on), %.2f (off); times include render()'s own Accel\n",
              double(renders[0].rays) / renders[0].samples, double(renders[1].rays) / renders[1].samples);
  std::printf("          build, light set and film setup; Accel build alone: %.4f s best [%.4f median]\n", build.best,
              build.median);
  std::printf("embree:   %d camera ray(s)/pixel; primary hit %.1f%%; incoherent set = primary hits, offset by\n",
              opt.ray_spp, 100.0 * prim.hits / primary.size());
  std::printf("          offset_ray_origin along ng, uniform hemisphere dirs; they hit %.1f%% (intersect), %.1f%% "
              "(occluded)\n",
              100.0 * inc.hits / std::max<size_t>(1, incoherent.size()),
              100.0 * occ.hits / std::max<size_t>(1, incoherent.size()));
  return 0;
}
