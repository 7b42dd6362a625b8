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
//   --reps N               repetitions (default 3): each runs both renders, then each Embree pass set
//                          for about --embree-seconds, so that both see the same machine load
//   --ray-spp N            camera rays per pixel for the raw Embree measurements (default 4)
//   --seed N               seed of the renders and of the ray sets (default 0)
//   --sampler S            independent or sobol (RenderSettings::sampler; default sobol)
//   --embree-seconds S     how long each Embree pass set runs per repetition (default 0.5)
//   --part P               render, efficiency, mikktspace, displacement, texture, scale (scale_bench.h)
//                          or all (all = render + mikktspace + texture; the
//                          efficiency part renders references and takes minutes, see
//                          efficiency_bench.cpp for its own options)
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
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
#include "relief/tools/material_furnace.h"
#include "bench_common.h"
#include "efficiency_bench.h"
#include "displacement_bench.h"
#include "scale_bench.h"
#include "mikktspace_bench.h"
#include "path_skeleton.h"
#include "texture_bench.h"

#include <CLI/CLI.hpp>

namespace {

using namespace relief;
using Clock = std::chrono::steady_clock;

struct Options {
  int width = 512, height = 512, spp = 16, depth = 5, threads = 0, reps = 3, ray_spp = 4;
  uint64_t seed = 0;
  double embree_seconds = 0.5;
  std::string scene = "demo";
  std::string part = "all";
  std::string sampler = "sobol";
};

// Process CPU time (all threads, user + system).
double cpu_seconds() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return double(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) + 1e-6 * double(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

}  // namespace

// A unit sphere with the demo's wave normal map under the default sky: the scene of the project's
// comparison bar (Cycles renders a 512x512, 64 spp, depth-5 normal-mapped sphere at 3.3-4.5 M samples/s).
Scene relief_bench::make_sphere_scene() {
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

namespace {

using relief_bench::make_sphere_scene;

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
  app.add_option("--sampler", o.sampler, "independent or sobol")
      ->check(CLI::IsMember({"independent", "sobol"}))->envname("RELIEF_BENCH_SAMPLER")->capture_default_str();
  app.add_option("--embree-seconds", o.embree_seconds, "seconds of Embree passes per set and repetition")
      ->envname("RELIEF_BENCH_EMBREE_SECONDS")->capture_default_str();
  app.add_option("--part", o.part, "render, efficiency, mikktspace, displacement, texture, scale, material-furnace or all (render + mikktspace + texture)")
      ->check(CLI::IsMember({"render", "efficiency", "mikktspace", "displacement", "texture", "scale", "material-furnace", "all"}))
      ->envname("RELIEF_BENCH_PART")->capture_default_str();
  app.allow_extras();  // --mikk-*, --eff-*, --disp-*, --tex-* belong to those parts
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

// How a ray set goes to Embree: closest hits one ray at a time, in packets of consecutive rays
// (Accel::intersect_packet, as the renderer traces its camera rays), or any-hit shadow queries.
enum class RayQuery { Intersect, IntersectPacket, Occluded };

// Times `reps` passes of `query` over `rays`, in parallel.
RaySetResult time_rays(const Accel& accel, const std::vector<Ray>& rays, int reps, RayQuery query) {
  std::vector<double> times;
  uint64_t hits = 0;
  for (int r = 0; r < reps; ++r) {
    std::atomic<uint64_t> count{0};
    auto t0 = Clock::now();
    tbb::parallel_for(tbb::blocked_range<size_t>(0, rays.size(), 4096), [&](const tbb::blocked_range<size_t>& range) {
      uint64_t local = 0;
      switch (query) {
        case RayQuery::Intersect:
          for (size_t i = range.begin(); i != range.end(); ++i) local += accel.intersect(rays[i]).hit;
          break;
        case RayQuery::IntersectPacket:
          for (size_t i = range.begin(); i < range.end(); i += Accel::kPacketSize) {
            const int n = int(std::min<size_t>(Accel::kPacketSize, range.end() - i));
            RayHit hits[Accel::kPacketSize];
            accel.intersect_packet(&rays[i], n, hits);
            for (int k = 0; k < n; ++k) local += hits[k].hit;
          }
          break;
        case RayQuery::Occluded:
          for (size_t i = range.begin(); i != range.end(); ++i) local += accel.occluded(rays[i]);
          break;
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
  if (opt.part == "efficiency") return relief_bench::run_efficiency_bench(argc, argv);
  int rc = 0;
  if (opt.part == "displacement") return run_displacement_bench(argc, argv);
  // The furnace per material extension (tools/material_furnace.h): BSDF-level, no scene.
  if (opt.part == "material-furnace") {
    relief::print_material_furnace(relief::MaterialFurnaceOptions{}, std::cout);
    return 0;
  }
  // The scale part forks a process per case (fresh peak RSS): before anything starts TBB threads.
  if (opt.part == "scale") return run_scale_bench(argc, argv);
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
  std::printf("times: best of the repetitions (median in brackets); rates use the best time, except\n"
              "       M rays/cpu-s: rays per second of process CPU time (all threads), median\n");
  std::fflush(stdout);

  // --- Ray sets for the raw Embree passes -----------------------------------------------------
  std::vector<double> build_times;
  for (int r = 0; r < opt.reps; ++r) {
    auto t0 = Clock::now();
    Accel a(scene);
    build_times.push_back(seconds_since(t0));
  }
  const Timing build = summarize(build_times);
  const Accel accel(scene);

  // (a) primary rays: jittered camera rays, ray_spp per pixel, in pixel order (as the renderer).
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

  // --- Interleaved repetitions ---------------------------------------------------------------
  // This machine is shared: a long render and a millisecond Embree pass measured minutes apart see
  // different loads (a best-of-7 of 50 ms passes catches a quiet moment that a 2 s render never
  // gets), which made the ratio read low. So every repetition runs both renders and then the three
  // Embree passes, each Embree pass repeated until it has run about as long as a render
  // (--embree-seconds), and the ratio is taken within each repetition, from wall time and from
  // process CPU time (which does not count time the threads spent descheduled).
  struct RenderRow {
    std::string name;
    bool normal_maps;
    std::vector<double> wall, cpu;
    uint64_t samples = 0, rays = 0;
  };
  std::vector<RenderRow> renders = {{"render, normal maps on", true, {}, {}}, {"render, normal maps off", false, {}, {}}};
  struct EmbreeRow {
    const char* name;
    const std::vector<Ray>* rays;
    RayQuery query;
    std::vector<double> wall, cpu;  // per ray set (one pass)
    uint64_t hits = 0;
    int passes = 1;
  };
  // The packet row traces the primary set in packets of 8 consecutive rays (ray_spp rays of one
  // pixel, then the next pixel's), as coherent as the renderer's 8 neighbouring pixels of a row.
  EmbreeRow embree[] = {{"embree intersect, primary", &primary, RayQuery::Intersect, {}, {}},
                        {"embree intersect8, primary", &primary, RayQuery::IntersectPacket, {}, {}},
                        {"embree intersect, incoherent", &incoherent, RayQuery::Intersect, {}, {}},
                        {"embree occluded, incoherent", &incoherent, RayQuery::Occluded, {}, {}}};
  const EmbreeRow& inc = embree[2];  // the reference of the ratio lines
  auto render_settings = [&](bool normal_maps) {
    RenderSettings s;
    s.width = opt.width;
    s.height = opt.height;
    s.spp = opt.spp;
    s.seed = opt.seed;
    s.threads = opt.threads;
    s.path.max_depth = opt.depth;
    s.path.shading.normal_maps = normal_maps;
    s.progress = false;
#if RELIEF_BENCH_HAS_SAMPLER
    s.sampler = opt.sampler == "independent" ? SamplerKind::Independent : SamplerKind::Sobol;
#endif
    return s;
  };
  // Calibrate the number of Embree passes per repetition from one pass of each set.
  for (EmbreeRow& e : embree) {
    const RaySetResult one = time_rays(accel, *e.rays, 1, e.query);
    e.passes = std::max(1, int(std::lround(opt.embree_seconds / std::max(one.t.best, 1e-6))));
  }
  std::vector<double> ratio_wall[2], ratio_cpu[2];
  // The path skeleton (path_skeleton.h): the renderer's ray structure without its shading, timed in
  // the same repetitions, so its ratio is the ceiling that cutting shading cost alone could reach.
  std::vector<double> skeleton_wall, skeleton_cpu, skeleton_ratio_cpu;
  relief_bench::SkeletonCounts skeleton;
  for (int r = 0; r < opt.reps; ++r) {
    {
      const double c0 = cpu_seconds();
      const auto t0 = Clock::now();
      skeleton = relief_bench::trace_path_skeleton(scene, accel, camera, opt.width, opt.height, opt.spp, opt.depth,
                                                   opt.seed);
      skeleton_wall.push_back(seconds_since(t0));
      skeleton_cpu.push_back(cpu_seconds() - c0);
    }
    for (RenderRow& row : renders) {
      RenderStats stats;
      const double c0 = cpu_seconds();
      Film film = render(scene, camera, render_settings(row.normal_maps), &stats);
      (void)film;
      row.cpu.push_back(cpu_seconds() - c0);
      row.wall.push_back(stats.seconds);
      row.samples = stats.samples;
      row.rays = stats.rays;  // deterministic: the same for every repetition
    }
    for (EmbreeRow& e : embree) {
      const double c0 = cpu_seconds();
      const RaySetResult res = time_rays(accel, *e.rays, e.passes, e.query);
      e.cpu.push_back((cpu_seconds() - c0) / e.passes);
      // The median pass of this repetition (the best would favour Embree over the renders).
      e.wall.push_back(res.t.median);
      e.hits = res.hits;
    }
    skeleton_ratio_cpu.push_back((skeleton.rays / skeleton_cpu.back()) / (double(inc.rays->size()) / inc.cpu.back()));
    for (int k = 0; k < 2; ++k) {
      const RenderRow& row = renders[size_t(k)];
      const double n_inc = double(inc.rays->size());
      ratio_wall[k].push_back((row.rays / row.wall.back()) / (n_inc / inc.wall.back()));
      ratio_cpu[k].push_back((row.rays / row.cpu.back()) / (n_inc / inc.cpu.back()));
    }
  }

  // --- Table ---------------------------------------------------------------------------------
  rule();
  std::printf("%-30s %16s %11s %10s %12s %9s\n", "part", "seconds [median]", "M samples/s", "M rays/s",
              "M rays/cpu-s", "rays");
  rule();
  for (const RenderRow& r : renders) {
    const Timing t = summarize(r.wall), c = summarize(r.cpu);
    char secs[64];
    std::snprintf(secs, sizeof secs, "%.3f [%.3f]", t.best, t.median);
    std::printf("%-30s %16s %11.3f %10.3f %12.3f %8.3gM\n", r.name.c_str(), secs, r.samples / t.best * 1e-6,
                r.rays / t.best * 1e-6, r.rays / c.median * 1e-6, r.rays * 1e-6);
  }
  {
    const Timing t = summarize(skeleton_wall), c = summarize(skeleton_cpu);
    char secs[64];
    std::snprintf(secs, sizeof secs, "%.3f [%.3f]", t.best, t.median);
    std::printf("%-30s %16s %11.3f %10.3f %12.3f %8.3gM\n", "path skeleton (no shading)", secs,
                skeleton.samples / t.best * 1e-6, skeleton.rays / t.best * 1e-6, skeleton.rays / c.median * 1e-6,
                skeleton.rays * 1e-6);
  }
  for (const EmbreeRow& e : embree) {
    const Timing t = summarize(e.wall), c = summarize(e.cpu);
    char secs[64];
    std::snprintf(secs, sizeof secs, "%.4f [%.4f]", t.best, t.median);
    const double n = double(e.rays->size());
    std::printf("%-30s %16s %11s %10.3f %12.3f %8.3gM\n", e.name, secs, "-", n / t.best * 1e-6, n / c.median * 1e-6,
                n * 1e-6);
  }
  rule();
  const double inc_n = double(incoherent.size());
  const Timing inc_t = summarize(inc.wall);
  for (int k = 0; k < 2; ++k) {
    const RenderRow& r = renders[size_t(k)];
    const Timing t = summarize(r.wall);
    std::printf("%-30s renderer rays/s / embree incoherent intersect rays/s:\n", r.name.c_str());
    std::printf("    %.3f (best / best), %.3f (median of per-repetition wall ratios), %.3f (median, CPU time)\n",
                (r.rays / t.best) / (inc_n / inc_t.best), summarize(ratio_wall[k]).median,
                summarize(ratio_cpu[k]).median);
  }
  std::printf("%-30s %.3f (median, CPU time): the ceiling for the renderers above if their shading\n"
              "    cost nothing (path_skeleton.h: camera ray, make_surface_hit, one shadow ray, one cosine bounce)\n",
              "path skeleton (no shading)", summarize(skeleton_ratio_cpu).median);
  // The old goal of 0.6 for the renderer's ratio is withdrawn (issue 18): the bare path structure
  // itself reaches only about 0.75-0.8, so the ratio says where time goes, not what users feel.
  std::printf("    (no target for these ratios: the measure that counts is error at equal time, --part efficiency\n"
              "    and bench/compare_cycles.py)\n");
  rule();
  std::printf("renderer: %.2f rays per sample (normal maps on), %.2f (off); sampler %s; times include render()'s\n",
              double(renders[0].rays) / renders[0].samples, double(renders[1].rays) / renders[1].samples,
              opt.sampler.c_str());
  std::printf("          own Accel build, light set and film setup; Accel build alone: %.4f s best [%.4f median]\n",
              build.best, build.median);
  std::printf("embree:   %d camera ray(s)/pixel; primary hit %.1f%%; incoherent set = primary hits, offset by\n",
              opt.ray_spp, 100.0 * embree[0].hits / primary.size());
  std::printf("          offset_ray_origin along ng, uniform hemisphere dirs; they hit %.1f%% (intersect), %.1f%% "
              "(occluded)\n",
              100.0 * inc.hits / std::max<size_t>(1, incoherent.size()),
              100.0 * embree[3].hits / std::max<size_t>(1, incoherent.size()));
  std::printf("          intersect8: the primary set in packets of 8 consecutive rays (Accel::intersect_packet);\n"
              "          primary hit %.1f%% (must equal intersect's)\n",
              100.0 * embree[1].hits / primary.size());
  std::printf("          %d/%d/%d/%d passes per repetition (about %.2f s each, --embree-seconds); seconds = one pass,\n"
              "          best [median] over repetitions of each repetition's median pass\n",
              embree[0].passes, embree[1].passes, embree[2].passes, embree[3].passes, opt.embree_seconds);
  return 0;
}
