// Accel::intersect_packet (camera rays in packets of 8) answers exactly what Accel::intersect
// answers ray by ray, and a path continued from a given camera hit is the path traced alone.
//
// Exact equality is what the renderer relies on for its images to be those of the single-ray loop
// (measured: every image bit-identical). Embree's packet kernels test each lane against a triangle
// with the same arithmetic as its single-ray kernels; what could in principle differ is which of
// two triangles wins an exact tie in t (a ray through a shared edge), because the packet walk
// visits nodes in another order. Random rays essentially never tie exactly, and none of the rays
// below does.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "relief/render/accel.h"
#include "relief/render/camera_rays.h"
#include "relief/sampling/independent_sampler.h"
#include "relief/lights/light_set.h"
#include "relief/render/path_tracer.h"
#include "relief/sampling/zsobol_sampler.h"
#include "relief/scene/demo_scene.h"
#include "test_support.h"

namespace relief {
namespace {

using test::UniformRng;

constexpr int kPacket = Accel::kPacketSize;

const Scene& demo() {
  static const Scene scene = make_demo_scene();
  return scene;
}

bool same_bits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Traces `rays` in packets whose sizes cycle through `counts` and expects each answer to equal
// Accel::intersect's bit for bit; lanes past a packet's count must be left alone. Returns the
// number of rays that hit, so that callers can check both hits and misses were exercised.
int expect_packets_match(const Accel& accel, const std::vector<Ray>& rays, const std::vector<int>& counts) {
  int hits = 0;
  size_t next = 0, packet = 0;
  while (next < rays.size()) {
    const int count = int(std::min<size_t>(size_t(counts[packet++ % counts.size()]), rays.size() - next));
    RayHit out[kPacket];
    for (RayHit& h : out) h = RayHit{true, -7.f, 999, 999, -7.f, -7.f};  // sentinel
    accel.intersect_packet(&rays[next], count, out);
    for (int k = 0; k < kPacket; ++k) {
      const RayHit& got = out[k];
      if (k >= count) {
        EXPECT_TRUE(got.hit && got.mesh == 999 && got.t == -7.f) << "lane " << k << " past count " << count << " written";
        continue;
      }
      const RayHit want = accel.intersect(rays[next + size_t(k)]);
      SCOPED_TRACE(::testing::Message() << "ray " << next + size_t(k) << " (lane " << k << " of " << count << ")");
      EXPECT_EQ(got.hit, want.hit);
      hits += want.hit;
      if (!want.hit || !got.hit) continue;
      EXPECT_EQ(got.mesh, want.mesh);
      EXPECT_EQ(got.triangle, want.triangle);
      EXPECT_TRUE(same_bits(got.t, want.t)) << got.t << " vs " << want.t;
      EXPECT_TRUE(same_bits(got.b1, want.b1)) << got.b1 << " vs " << want.b1;
      EXPECT_TRUE(same_bits(got.b2, want.b2)) << got.b2 << " vs " << want.b2;
    }
    next += size_t(count);
  }
  return hits;
}

// Camera rays of neighbouring pixels (the renderer's packets: one row, jittered inside each pixel),
// in full packets and in every partial size 1..7.
TEST(AccelPacket, CoherentCameraRaysMatchSingleRays) {
  const Scene& scene = demo();
  const Accel accel(scene);
  const int w = 96, h = 64;
  const CameraRays camera(scene.cameras.at(0), w, h);
  UniformRng rng(11);
  std::vector<Ray> rays;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const Vec2f u = rng.next2();
      rays.push_back(camera.generate(float(x) + u.x, float(y) + u.y));
    }
  for (const std::vector<int>& counts : {std::vector<int>{8}, std::vector<int>{1, 2, 3, 4, 5, 6, 7}}) {
    const int hits = expect_packets_match(accel, rays, counts);
    // The demo's camera sees both its objects and the sky.
    EXPECT_GT(hits, int(rays.size()) / 4);
    EXPECT_LT(hits, int(rays.size()));
  }
}

// Incoherent rays: origins anywhere in (and around) the scene's bounds, directions uniform on the
// sphere, a third of them with a finite tmax (some shorter than their hit, which must then miss).
TEST(AccelPacket, RandomRaysIncludingMissesAndShortRaysMatchSingleRays) {
  const Scene& scene = demo();
  const Accel accel(scene);
  const Bounds3f b = scene.bounds();
  const Vec3f lo = b.lo - b.diagonal() * 0.25f, size = b.diagonal() * 1.5f;
  UniformRng rng(23);
  std::vector<Ray> rays;
  int finite = 0;
  for (int i = 0; i < 6000; ++i) {
    const Vec3f a = rng.next3();
    const Vec2f u = rng.next2();
    const float z = 1 - 2 * u.x, r = std::sqrt(std::max(0.f, 1 - z * z)), phi = 2 * float(test::kPiD) * u.y;
    Ray ray{lo + Vec3f(a.x * size.x, a.y * size.y, a.z * size.z), normalize(Vec3f(r * std::cos(phi), r * std::sin(phi), z))};
    if (i % 3 == 0) ray.tmax = rng.next() * length(b.diagonal()), ++finite;
    rays.push_back(ray);
  }
  std::vector<int> counts;
  for (int i = 0; i < 64; ++i) counts.push_back(1 + int(rng.next() * kPacket));  // 1..8
  const int hits = expect_packets_match(accel, rays, counts);
  EXPECT_GT(hits, 500);
  EXPECT_LT(hits, int(rays.size()) - 500);
  EXPECT_GT(finite, 1000);
}

// PathTracer::radiance from a camera hit found elsewhere (the renderer's packets) is the path that
// PathTracer::radiance traces from the camera ray alone: the same radiance bit for bit, the same
// first-hit AOVs and the same ray count, for both samplers.
template <PixelSampler S>
void expect_radiance_from_hit_matches(S sampler) {
  const Scene& scene = demo();
  const Accel accel(scene);
  const LightSet lights(scene);
  PathTracerSettings settings;
  settings.max_depth = 5;
  const PathTracer tracer(scene, accel, lights, settings);
  const int w = 40, h = 30;
  const CameraRays camera(scene.cameras.at(0), w, h);
  int lit = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      sampler.start_pixel_sample(x, y, 3);
      const Vec2f u = sampler.get_2d(sample_dim::kPixel);
      const Ray ray = camera.generate(float(x) + u.x, float(y) + u.y);
      S alone = sampler, given = sampler;
      FirstHit first_alone, first_given;
      uint64_t rays_alone = 0, rays_given = 0;
      const Vec3f a = tracer.radiance(ray, alone, &first_alone, &rays_alone);
      const Vec3f g = tracer.radiance(ray, accel.intersect(ray), given, &first_given, &rays_given);
      for (int c = 0; c < 3; ++c) ASSERT_TRUE(same_bits(a[c], g[c])) << x << "," << y << " channel " << c;
      EXPECT_EQ(rays_alone, rays_given);
      EXPECT_EQ(first_alone.hit, first_given.hit);
      EXPECT_TRUE(same_bits(first_alone.depth, first_given.depth));
      EXPECT_EQ(first_alone.normal, first_given.normal);
      lit += a.x > 0;
    }
  EXPECT_GT(lit, w * h / 2);
}

TEST(CameraPacket, RadianceFromAGivenCameraHitIsThePathTracedAlone) {
  expect_radiance_from_hit_matches(IndependentSampler(5, 40));
  expect_radiance_from_hit_matches(ZSobolSampler(5, 4));
}

}  // namespace
}  // namespace relief
