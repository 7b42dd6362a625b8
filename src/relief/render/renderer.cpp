#include "relief/render/renderer.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <vector>

#include "relief/error.h"
#include "relief/math/rng.h"
#include "relief/render/camera_rays.h"
#include "relief/sampling/independent_sampler.h"
#include "relief/render/progress.h"
#include "relief/sampling/zsobol_sampler.h"
#include "relief/texture/ray_footprint.h"

namespace relief {

namespace {

constexpr int kTile = 16;

struct Hasher {
  uint64_t h = 0x243f6a8885a308d3ull;
  void add(uint64_t v) { h = mix64(h ^ v); }
  void add(float f) { add(uint64_t(std::bit_cast<uint32_t>(f))); }
  void add(Vec3f v) { add(v.x), add(v.y), add(v.z); }
  void add(const std::string& s) {
    for (char c : s) add(uint64_t(uint8_t(c)));
    add(uint64_t(s.size()));
  }
};

struct PixelRect {
  int x0, y0, x1, y1;  // [x0, x1) × [y0, y1)
};

PixelRect tile_rect(int tile, int tiles_x, int width, int height) {
  const int x0 = (tile % tiles_x) * kTile, y0 = (tile / tiles_x) * kTile;
  return {x0, y0, std::min(x0 + kTile, width), std::min(y0 + kTile, height)};
}

// Copies the sums (radiance and every AOV) of the pixels in `r` from one accumulation to another of
// the same size.
void copy_tile(const Accumulation& from, Accumulation& to, PixelRect r) {
  auto copy_rows = [&](const auto& src, auto& dst, int channels) {
    for (int y = r.y0; y < r.y1; ++y) {
      const size_t begin = (size_t(y) * from.width + r.x0) * channels, count = size_t(r.x1 - r.x0) * channels;
      std::copy_n(src.begin() + begin, count, dst.begin() + begin);
    }
  };
  copy_rows(from.radiance, to.radiance, 3);
  for (size_t a = 0; a < from.aovs.size(); ++a) copy_rows(from.aovs[a], to.aovs[a], aov_channels(from.aov_kinds[a]));
  if (from.adaptive()) copy_rows(from.pixel_samples, to.pixel_samples, 1), copy_rows(from.odd_radiance, to.odd_radiance, 3);
}

// Adds one path's first-hit attributes to the AOV sums of its pixel.
void add_aovs(const RenderSettings& s, Accumulation& acc, uint64_t pixel, const FirstHit& hit) {
  for (size_t a = 0; a < s.aovs.size(); ++a) {
    Vec3f v;
    switch (s.aovs[a]) {
      case Aov::Normal: v = hit.normal; break;
      case Aov::GeometricNormal: v = hit.geometric_normal; break;
      case Aov::Tangent: v = hit.tangent; break;
      case Aov::Bitangent: v = hit.bitangent; break;
      case Aov::Albedo: v = hit.albedo; break;
      case Aov::Uv: v = {hit.uv.x, hit.uv.y, 0}; break;
      case Aov::Depth: v = Vec3f(hit.depth); break;
      case Aov::Spp: continue;  // the counts, not a sum (Accumulation::to_film)
    }
    const int channels = aov_channels(s.aovs[a]);
    float* dst = &acc.aovs[a][pixel * channels];
    for (int c = 0; c < channels; ++c) dst[c] += v[c];
  }
}

// The samplers one thread renders its tiles with, kept across tiles and passes: `started` is
// started on each tile's first pixel sample, and path[k] (one per packet lane) on each of its paths.
// A sampler's numbers depend only on what it was started on (its seed, budget, pixel and sample),
// never on what it drew before, so keeping them changes nothing but the work: a tile no longer
// copies kPacketSize samplers (1.4 KiB each for ZSobolSampler) nor refills their seed tables.
template <PixelSampler Sampler>
struct TileSamplers {
  std::optional<Sampler> started;
  std::vector<Sampler> path;
};

struct ThreadSamplers {
  TileSamplers<IndependentSampler> independent;
  TileSamplers<ZSobolSampler> sobol;
};

// Whether the path samplers must be copied from `started` to share what it caches (ZSobolSampler's
// per-block seed tables, which each would otherwise rebuild on its own).
bool needs_copy(const IndependentSampler&, const IndependentSampler&) { return false; }
bool needs_copy(const ZSobolSampler& started, const ZSobolSampler& path) { return !path.same_stream(started); }

// Adds the samples [first, last) of every pixel of one tile to the accumulation, with the numbers
// of `sampler` (this thread's kept copies, started on each (pixel, sample) in turn).
//
// Camera rays go to Embree in packets (Accel::intersect_packet): the same sample of up to
// kPacketSize neighbouring pixels of a row, whose rays are coherent enough to share one BVH walk.
// Each path then continues alone from its packet's hit, with a sampler of its own (started on its
// pixel sample before its camera ray was made), so that it draws the numbers a path traced
// alone would draw (IndependentSampler draws in call order). Each path's camera ray and hit are
// those of the path traced alone, and each pixel still adds its samples in increasing order, so
// the sums are those of a pixel-by-pixel loop.
//
// `active` (adaptive sampling; nullptr: every pixel): a packet holds only the active pixels of its
// kPacketSize-wide run of a row, in order, so with every pixel active it is the packet it always
// was. An adaptive accumulation also gets each odd sample in its half buffer and each pixel's count.
template <PixelSampler Sampler>
void render_tile_with(const Sampler& sampler, TileSamplers<Sampler>& kept, const PathTracer& tracer, const Accel& accel,
                      const CameraRays& camera_rays, const RenderSettings& s, Accumulation& acc, int tile, int tiles_x,
                      uint32_t first, uint32_t last, const uint8_t* active, uint64_t* rays) {
  constexpr int kPacket = Accel::kPacketSize;
  const PixelRect r = tile_rect(tile, tiles_x, s.width, s.height);
  const bool want_aovs = !s.aovs.empty();
  // Copies of a sampler already started in this tile share what it caches per block of pixels
  // (a tile lies inside one 256 × 256 block: 256 is a multiple of kTile).
  if (!kept.started) kept.started.emplace(sampler);
  kept.started->start_pixel_sample(r.x0, r.y0, uint64_t(first));
  if (kept.path.empty() || needs_copy(*kept.started, kept.path.front())) kept.path.assign(kPacket, *kept.started);
  std::vector<Sampler>& path_sampler = kept.path;
  Ray camera_ray[kPacket];
  RayHit camera_hit[kPacket];
  uint32_t coverage_key[kPacket] = {};
  int lane_x[kPacket];
  const bool adaptive = acc.adaptive();
  for (uint32_t i = first; i < last; ++i)
    for (int y = r.y0; y < r.y1; ++y)
      for (int xp = r.x0; xp < r.x1; xp += kPacket) {
        int count = 0;
        for (int x = xp; x < std::min(xp + kPacket, r.x1); ++x)
          if (!active || active[size_t(y) * s.width + x]) lane_x[count++] = x;
        if (count == 0) continue;
        for (int k = 0; k < count; ++k) {
          path_sampler[k].start_pixel_sample(lane_x[k], y, uint64_t(i));
          // Box filter: a uniform position inside the pixel.
          const Vec2f u = path_sampler[k].get_2d(sample_dim::kPixel);
          camera_ray[k] = camera_rays.generate(float(lane_x[k]) + u.x, float(y) + u.y);
          coverage_key[k] = draw_coverage_key(accel, path_sampler[k], sample_dim::coverage(0));
        }
        accel.intersect_packet(camera_ray, count, camera_hit, coverage_key);
        for (int k = 0; k < count; ++k) {
          const uint64_t pixel = uint64_t(y) * s.width + uint64_t(lane_x[k]);
          FirstHit hit;
          const Vec3f L =
              tracer.radiance(camera_ray[k], camera_hit[k], path_sampler[k], want_aovs ? &hit : nullptr, rays);
          float* sum = &acc.radiance[pixel * 3];
          sum[0] += L.x, sum[1] += L.y, sum[2] += L.z;
          if (want_aovs && hit.hit) add_aovs(s, acc, pixel, hit);
          if (adaptive) {
            if (i & 1) {
              float* odd = &acc.odd_radiance[pixel * 3];
              odd[0] += L.x, odd[1] += L.y, odd[2] += L.z;
            }
            acc.pixel_samples[pixel] = i + 1;
          }
        }
      }
}

// render_tile_with the sampler that settings.sampler names.
void render_tile(ThreadSamplers& kept, const PathTracer& tracer, const Accel& accel, const CameraRays& camera_rays,
                 const RenderSettings& s, Accumulation& acc, int tile, int tiles_x, uint32_t first, uint32_t last,
                 const uint8_t* active, uint64_t* rays) {
  switch (s.sampler) {
    case SamplerKind::Independent:
      return render_tile_with(IndependentSampler(s.seed, s.width), kept.independent, tracer, accel, camera_rays, s, acc,
                              tile, tiles_x, first, last, active, rays);
    case SamplerKind::Sobol:
      return render_tile_with(ZSobolSampler(s.seed, int(acc.sample_budget_log2)), kept.sobol, tracer, accel, camera_rays,
                              s, acc, tile, tiles_x, first, last, active, rays);
  }
}

}  // namespace

uint64_t render_settings_hash(const Scene& scene, const Camera& camera, const RenderSettings& s) {
  Hasher h;
  h.add(scene.source);
  h.add(uint64_t(scene.meshes.size()));
  for (const Mesh& m : scene.meshes) {
    h.add(uint64_t(m.triangle_count()));
    h.add(uint64_t(m.positions.size()));
    if (!m.positions.empty()) h.add(m.positions.front()), h.add(m.positions.back());
  }
  h.add(uint64_t(scene.instances.size()));
  for (const MeshInstance& inst : scene.instances) {
    h.add(uint64_t(inst.mesh));
    for (const auto& row : inst.object_to_world.m)
      for (float v : row) h.add(v);
  }
  h.add(uint64_t(scene.materials.size()));
  for (const Material& m : scene.materials) h.add(uint64_t(m.normal_map_y_down));
  h.add(uint64_t(scene.environment.kind));
  h.add(scene.environment.source);
  for (const auto& row : camera.camera_to_world.m)
    for (float v : row) h.add(v);
  h.add(uint64_t(camera.type));
  h.add(camera.yfov);
  h.add(uint64_t(s.width));
  h.add(uint64_t(s.height));
  h.add(s.seed);
  h.add(uint64_t(s.path.max_depth));
  h.add(uint64_t(s.path.shading.normal_maps));
  // The shading-normal mode (flip, the rule before modes existed, adds nothing: its checkpoints resume).
  if (s.path.terminator_offset) h.add(uint64_t(0x544f0001u));  // (renders before it existed had it off)
  if (s.path.shading.shading_normals != ShadingNormalMode::Flip)
    h.add(uint64_t(0x53480000u) | uint64_t(s.path.shading.shading_normals));
  // The sampler (Sobol's per-pixel budget is fixed by the first pass and travels in the
  // Accumulation). Independent adds nothing, so older checkpoints still resume with it.
  if (s.sampler == SamplerKind::Sobol) h.add(uint64_t(s.sampler) << 32);
  h.add(uint64_t(s.path.shading.normal_map_aa) | uint64_t(s.path.shading.mipmaps) << 1);
  for (Aov a : s.aovs) h.add(uint64_t(a));
  // Adaptive sampling decides which samples a pixel has (off adds nothing: older checkpoints resume).
  if (s.adaptive.enabled()) {
    h.add(uint64_t(0x41440000u));
    h.add(s.adaptive.noise_threshold);
    h.add(uint64_t(adaptive_min_samples(s.adaptive)));
  }
  return h.h;
}

bool render_progressive(const Scene& scene, const Camera& camera, const RenderSettings& s, Accumulation& acc,
                        const RenderControl& control, RenderStats* stats) {
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  if (acc.width != s.width || acc.height != s.height || acc.aov_kinds != s.aovs)
    throw Error("checkpoint: image size or AOVs differ from this render");
  std::unique_ptr<tbb::global_control> limit;
  if (s.threads > 0) limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, s.threads);

  const auto bvh_start = clock::now();
  Accel accel(scene, s.bvh_quality);
  const double bvh_seconds = std::chrono::duration<double>(clock::now() - bvh_start).count();
  LightSet lights(scene);
  CameraRays camera_rays(camera, s.width, s.height);
  // Texture footprints: half a pixel's cone (the samples of a pixel already integrate over it;
  // pbrt-v4 scales by max(1/8, 1/sqrt(spp)) instead, but a footprint that depended on spp would
  // make a checkpoint continued to more samples differ from an uninterrupted render).
  PathTracerSettings path = s.path;
  camera_rays.pixel_cone(&path.camera_footprint_width, &path.camera_footprint_spread);
  const float footprint_scale = kFootprintScale;
  path.camera_footprint_width *= footprint_scale;
  path.camera_footprint_spread *= footprint_scale;
  PathTracer tracer(scene, accel, lights, path);
  const uint32_t target = uint32_t(std::max(s.spp, 0));
  const uint32_t first_sample = acc.samples_done;
  // The Sobol' sampler lays a pixel's samples out for the planned count; a resumed render keeps
  // the budget it started with, so it continues exactly (sampling/zsobol_sampler.h). A render part
  // starting at sample FIRST (acc.first_sample) lays them out for the whole render's count too.
  if (acc.samples_done == acc.first_sample) acc.sample_budget_log2 = uint32_t(sample_budget_log2_for(target));
  const uint32_t last_sample = control.stop_at_samples ? std::min(target, control.stop_at_samples) : target;
  // Adaptive sampling: the per-pixel counts and half buffer start with the render (a checkpoint of
  // one carries them; the settings hash keeps a non-adaptive checkpoint from resuming adaptively).
  if (s.adaptive.enabled() && !acc.adaptive()) acc.start_adaptive();
  if (!s.adaptive.enabled() && acc.adaptive()) throw Error("checkpoint: made with adaptive sampling, this render has it off");
  // The bar counts samples: with adaptive sampling its total is, at each pass, the samples taken
  // so far plus those the active pixels would take up to the cap: an upper bound on the work that
  // falls as pixels stop, so the percentage is of the work that can still be needed, never of
  // samples that will not be taken, and it reaches 100% when the last pixel stops.
  Progress progress(uint64_t(s.width) * s.height * (last_sample > first_sample ? last_sample - first_sample : 0), s.progress);
  std::atomic<uint64_t> total_rays{0};
  const int tiles_x = (s.width + kTile - 1) / kTile, tiles_y = (s.height + kTile - 1) / kTile;
  auto last_checkpoint = clock::now();

  // A stop request is honoured between tiles, so a large image answers within a tile's time, not a
  // pass's. The sums of the tiles already done in the stopped pass are put back from `before` (a
  // copy taken just before each tile adds its sample): the partial pass is dropped and the image,
  // checkpoint and resume all see whole passes only.
  const bool can_stop = control.cancel != nullptr;
  Accumulation before = can_stop ? Accumulation(acc.width, acc.height, acc.aov_kinds, acc.settings_hash) : Accumulation();
  if (can_stop && acc.adaptive()) before.start_adaptive();
  std::vector<char> tile_ran(size_t(tiles_x) * tiles_y);
  // Adaptive sampling: the pixels that take the pass's sample, and how many of them each tile has.
  std::vector<uint8_t> active;
  std::vector<uint32_t> tile_active(size_t(tiles_x) * tiles_y);
  bool converged = false;  // every pixel has stopped
  uint64_t taken = 0;      // samples of the finished passes
  auto cancelled = [&] { return can_stop && control.cancel->load(std::memory_order_relaxed); };
  // Each thread's samplers, kept for the whole render (TileSamplers).
  tbb::enumerable_thread_specific<ThreadSamplers> thread_samplers;

  // One sample per pixel per pass: the granularity at which a render can checkpoint (adaptive
  // sampling: per check, every kAdaptiveCheckStep passes).
  while (acc.samples_done < target && (control.stop_at_samples == 0 || acc.samples_done < control.stop_at_samples)) {
    if (cancelled()) break;
    const uint32_t pass = acc.samples_done;
    // Passes [pass, pass_end) run as one parallel_for: one pass, or with adaptive sampling every
    // pass up to the next check (the active pixels cannot change before it). Each pixel still adds
    // its samples in order, so the sums are the same; what changes is that the threads meet once per
    // check instead of once per pass, which matters once few pixels are left.
    const uint32_t pass_end =
        acc.adaptive() ? std::min((pass / kAdaptiveCheckStep + 1) * kAdaptiveCheckStep, last_sample) : pass + 1;
    uint64_t pass_samples = uint64_t(s.width) * s.height;  // per pass
    if (acc.adaptive()) {
      pass_samples = select_active_pixels(acc, s.adaptive, pass, active);
      if (pass_samples == 0) {
        converged = true;
        break;
      }
      std::fill(tile_active.begin(), tile_active.end(), 0u);
      for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x)
          tile_active[size_t(y / kTile) * tiles_x + x / kTile] += active[size_t(y) * s.width + x];
      progress.set_total(progress.done() + pass_samples * (last_sample - pass));
    }
    std::atomic<bool> stopped_in_pass{false};
    std::fill(tile_ran.begin(), tile_ran.end(), char(0));
    tbb::parallel_for(tbb::blocked_range<int>(0, tiles_x * tiles_y, 1), [&](const tbb::blocked_range<int>& range) {
      uint64_t rays = 0;
      ThreadSamplers& kept = thread_samplers.local();
      for (int tile = range.begin(); tile != range.end(); ++tile) {
        if (stopped_in_pass.load(std::memory_order_relaxed) || cancelled()) {
          stopped_in_pass = true;
          break;
        }
        if (acc.adaptive() && tile_active[tile] == 0) continue;
        if (can_stop) {
          copy_tile(acc, before, tile_rect(tile, tiles_x, s.width, s.height));
          tile_ran[tile] = 1;  // one writer per tile; read after the parallel_for joins
        }
        render_tile(kept, tracer, accel, camera_rays, s, acc, tile, tiles_x, pass, pass_end,
                    acc.adaptive() ? active.data() : nullptr, &rays);
        const int tx = tile % tiles_x, ty = tile / tiles_x;
        progress.add(acc.adaptive() ? uint64_t(tile_active[tile]) * (pass_end - pass)
                                    : uint64_t(std::min(kTile, s.width - tx * kTile)) * std::min(kTile, s.height - ty * kTile));
      }
      total_rays += rays;
    });
    if (stopped_in_pass) {
      for (int tile = 0; tile < tiles_x * tiles_y; ++tile)
        if (tile_ran[tile]) copy_tile(before, acc, tile_rect(tile, tiles_x, s.width, s.height));
      break;
    }
    acc.samples_done = pass_end;
    taken += pass_samples * (pass_end - pass);
    if (control.on_pass) control.on_pass(acc.samples_done, target);
    if (!control.checkpoint_path.empty() && control.checkpoint_every > 0 &&
        std::chrono::duration<double>(clock::now() - last_checkpoint).count() >= control.checkpoint_every) {
      save_checkpoint(control.checkpoint_path, acc);
      last_checkpoint = clock::now();
    }
  }
  if (converged) progress.set_total(progress.done());
  progress.finish();
  const bool complete = acc.samples_done >= target || converged;
  if (!complete && !control.checkpoint_path.empty()) save_checkpoint(control.checkpoint_path, acc);
  if (stats) {
    stats->seconds = std::chrono::duration<double>(clock::now() - start).count();
    stats->samples = taken;
    stats->rays = total_rays.load();
    stats->bvh_seconds = bvh_seconds;
  }
  return complete;
}

Film render(const Scene& scene, const Camera& camera, const RenderSettings& s, RenderStats* stats) {
  Accumulation acc(s.width, s.height, s.aovs, render_settings_hash(scene, camera, s));
  render_progressive(scene, camera, s, acc, RenderControl{}, stats);
  return acc.to_film();
}

}  // namespace relief
