#include "relief/render/renderer.h"

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <chrono>
#include <memory>

#include "relief/render/camera_rays.h"
#include "relief/render/progress.h"

namespace relief {

namespace {
constexpr int kTile = 16;
}

Film render(const Scene& scene, const Camera& camera, const RenderSettings& s, RenderStats* stats) {
  auto start = std::chrono::steady_clock::now();
  std::unique_ptr<tbb::global_control> limit;
  if (s.threads > 0) limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, s.threads);

  Accel accel(scene);
  LightSet lights(scene);
  PathTracer tracer(scene, accel, lights, s.path);
  CameraRays camera_rays(camera, s.width, s.height);
  Film film(s.width, s.height, s.aovs);
  Progress progress(uint64_t(s.width) * s.height * s.spp, s.progress);
  std::atomic<uint64_t> total_rays{0};

  const int tiles_x = (s.width + kTile - 1) / kTile, tiles_y = (s.height + kTile - 1) / kTile;
  tbb::parallel_for(tbb::blocked_range<int>(0, tiles_x * tiles_y, 1), [&](const tbb::blocked_range<int>& range) {
    uint64_t rays = 0;
    for (int tile = range.begin(); tile != range.end(); ++tile) {
      const int x0 = (tile % tiles_x) * kTile, y0 = (tile / tiles_x) * kTile;
      const int x1 = std::min(x0 + kTile, s.width), y1 = std::min(y0 + kTile, s.height);
      for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) {
          const uint64_t pixel = uint64_t(y) * s.width + x;
          Vec3f sum(0.f);
          FirstHit aov_sum;
          const bool want_aovs = !s.aovs.empty();
          for (int i = 0; i < s.spp; ++i) {
            Rng rng(s.seed, pixel, uint64_t(i));
            // Box filter: a uniform position inside the pixel.
            float fx = x + rng.uniform(), fy = y + rng.uniform();
            FirstHit first;
            Vec3f L = tracer.radiance(camera_rays.generate(fx, fy), rng, want_aovs ? &first : nullptr, &rays);
            sum += L;
            if (want_aovs && first.hit) {
              aov_sum.normal += first.normal;
              aov_sum.geometric_normal += first.geometric_normal;
              aov_sum.tangent += first.tangent;
              aov_sum.bitangent += first.bitangent;
              aov_sum.albedo += first.albedo;
              aov_sum.uv = aov_sum.uv + first.uv;
              aov_sum.depth += first.depth;
            }
          }
          const float inv = 1.f / float(s.spp);
          for (int c = 0; c < 3; ++c) film.radiance.at(x, y, c) = sum[c] * inv;
          for (size_t a = 0; a < s.aovs.size(); ++a) {
            Image& img = film.aovs[a];
            Vec3f v;
            switch (s.aovs[a]) {
              case Aov::Normal: v = aov_sum.normal * inv; break;
              case Aov::GeometricNormal: v = aov_sum.geometric_normal * inv; break;
              case Aov::Tangent: v = aov_sum.tangent * inv; break;
              case Aov::Bitangent: v = aov_sum.bitangent * inv; break;
              case Aov::Albedo: v = aov_sum.albedo * inv; break;
              case Aov::Uv: v = {aov_sum.uv.x * inv, aov_sum.uv.y * inv, 0}; break;
              case Aov::Depth: v = Vec3f(aov_sum.depth * inv); break;
            }
            for (int c = 0; c < img.channels; ++c) img.at(x, y, c) = v[c];
          }
        }
      progress.add(uint64_t(x1 - x0) * (y1 - y0) * s.spp);
    }
    total_rays += rays;
  });
  progress.finish();
  if (stats) {
    stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    stats->samples = uint64_t(s.width) * s.height * s.spp;
    stats->rays = total_rays.load();
  }
  return film;
}

}  // namespace relief
