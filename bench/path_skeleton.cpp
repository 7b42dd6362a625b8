#include "path_skeleton.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <cmath>

#include "relief/math/distribution.h"
#include "relief/math/frame.h"
#include "relief/math/rng.h"
#include "relief/render/camera_rays.h"
#include "relief/render/ray_offset.h"
#include "relief/render/surface_hit.h"

namespace relief_bench {

using namespace relief;

namespace {

// Where the shadow rays go: the area-weighted centroid of the emissive triangles.
bool emitter_centroid(const Scene& scene, Vec3f* out) {
  Vec3f sum(0.f);
  float area = 0;
  for (const Mesh& m : scene.meshes) {
    if (m.material < 0 || !scene.materials[size_t(m.material)].emits()) continue;
    for (uint32_t t = 0; t < m.triangle_count(); ++t) {
      const Vec3f a = m.positions[m.indices[3 * t]], b = m.positions[m.indices[3 * t + 1]],
                  c = m.positions[m.indices[3 * t + 2]];
      const float w = 0.5f * length(cross(b - a, c - a));
      sum += (a + b + c) * (w / 3.f);
      area += w;
    }
  }
  if (!(area > 0)) return false;
  *out = sum / area;
  return true;
}

}  // namespace

SkeletonCounts trace_path_skeleton(const Scene& scene, const Accel& accel, const Camera& camera, int width, int height,
                                   int spp, int max_depth, uint64_t seed) {
  const CameraRays camera_rays(camera, width, height);
  Vec3f light(0.f);
  const bool has_light = emitter_centroid(scene, &light);
  std::atomic<uint64_t> total_rays{0};
  tbb::parallel_for(tbb::blocked_range<int>(0, height), [&](const tbb::blocked_range<int>& rows) {
    uint64_t rays = 0;
    for (int y = rows.begin(); y != rows.end(); ++y)
      for (int x = 0; x < width; ++x)
        for (int s = 0; s < spp; ++s) {
          Rng rng(seed, uint64_t(y) * uint64_t(width) + uint64_t(x), uint64_t(s));
          const float fx = x + rng.uniform(), fy = y + rng.uniform();
          Ray ray = camera_rays.generate(fx, fy);
          for (int depth = 0;; ++depth) {
            const RayHit h = accel.intersect(ray);
            ++rays;
            if (!h.hit) break;
            const SurfaceHit sh = make_surface_hit(scene, ray, h);
            const Vec3f n = sh.front_face ? sh.ng : -sh.ng;
            const Vec3f origin = offset_ray_origin(sh.p, sh.p_error, n);
            if (depth >= max_depth) break;
            const Vec3f to_light = has_light ? light - origin : Vec3f(0, 1, 0);
            const float len = length(to_light);
            const Vec3f wl = to_light / len;
            if (dot(wl, n) > 0) {
              ++rays;
              (void)accel.occluded(Ray{origin, wl, has_light ? len * (1.f - 1e-4f) : INFINITY});
            }
            const Vec2f u{rng.uniform(), rng.uniform()};
            ray = Ray{origin, normalize(Frame::from_normal(n).to_world(sample_cosine_hemisphere(u))), INFINITY};
          }
        }
    total_rays.fetch_add(rays, std::memory_order_relaxed);
  });
  SkeletonCounts c;
  c.samples = uint64_t(width) * uint64_t(height) * uint64_t(spp);
  c.rays = total_rays.load();
  return c;
}

}  // namespace relief_bench
