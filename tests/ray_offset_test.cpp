// Tests of offset_ray_origin (src/relief/render/ray_offset.h) against the real Embree traversal:
// rays leaving hit points on triangles placed 1e-3 ... 1e5 from the origin must never re-hit their
// own triangle, on either side, down to grazing directions (cos θ = 1e-3). A control without the
// offset shows that the same rays do re-hit, so the test can fail.
#include "relief/render/ray_offset.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "relief/math/distribution.h"
#include "relief/math/frame.h"
#include "relief/math/rng.h"
#include "relief/render/accel.h"
#include "relief/render/surface_hit.h"

namespace relief {
namespace {

constexpr int kDecadeLo = -3, kDecadeHi = 5;  // distances 1e-3 ... 1e5
constexpr int kPointsPerTriangle = 48;
constexpr int kDirsPerPoint = 12;  // per side
constexpr int kPrimariesPerSide = 24;

// A fixed-seed random stream (relief's own PCG32, so the numbers don't depend on the C++ library).
struct Random {
  Rng rng;
  explicit Random(uint64_t stream) : rng(0x0ff5e7, stream, 0) {}
  float operator()() { return rng.uniform(); }
  Vec2f vec2() {
    float a = rng.uniform();
    return {a, rng.uniform()};
  }
};

Vec3f random_unit(Random& r) { return sample_uniform_sphere(r.vec2()); }

enum class Kind { Proportional, FixedUnit, FixedSmall, Sliver };
const char* kind_name(Kind k) {
  switch (k) {
    case Kind::Proportional: return "size 0.3*d";
    case Kind::FixedUnit: return "size 1";
    case Kind::FixedSmall: return "size 0.01";
    case Kind::Sliver: return "sliver 0.3*d";
  }
  return "?";
}

// One scene: a single mesh of triangles all at distance ~d from the origin, in 18 directions (the 6
// axes, the 8 cube diagonals, 4 random), each with an axis-aligned or random orientation.
Scene make_triangle_scene(double d, Kind kind, uint64_t seed) {
  Random r(seed);
  std::vector<Vec3f> centers;
  for (int a = 0; a < 3; ++a)
    for (float sgn : {1.f, -1.f}) {
      Vec3f c(0.f);
      c[a] = sgn;
      centers.push_back(c);
    }
  for (int i = 0; i < 8; ++i)
    centers.push_back(normalize(Vec3f(i & 1 ? 1.f : -1.f, i & 2 ? 1.f : -1.f, i & 4 ? 1.f : -1.f)));
  for (int i = 0; i < 4; ++i) centers.push_back(random_unit(r));

  Mesh mesh;
  mesh.name = "triangles";
  for (size_t k = 0; k < centers.size(); ++k) {
    const Vec3f c = centers[k] * float(d);
    float size = 1.f;
    switch (kind) {
      case Kind::Proportional:
      case Kind::Sliver: size = float(0.3 * d); break;
      case Kind::FixedUnit: size = 1.f; break;
      case Kind::FixedSmall: size = 0.01f; break;
    }
    Vec3f n;
    if (k % 3 == 0) {
      n = Vec3f(0.f);
      n[int(k / 3) % 3] = (k / 9) % 2 ? -1.f : 1.f;  // axis-aligned planes
    } else {
      n = random_unit(r);
    }
    const Frame f = Frame::from_normal(n);
    Vec3f v[3];
    if (kind == Kind::Sliver) {
      v[0] = c + f.t * size;
      v[1] = c - f.t * size;
      v[2] = c + f.b * (size * 0.01f);
    } else {
      const float a0 = 2 * kPi * r();
      for (int i = 0; i < 3; ++i) {
        const float a = a0 + 2 * kPi * (i + 0.3f * (r() - 0.5f)) / 3;
        const float rad = size * (0.5f + 0.5f * r());
        v[i] = c + (f.t * std::cos(a) + f.b * std::sin(a)) * rad;
      }
    }
    if (length(cross(v[1] - v[0], v[2] - v[0])) == 0) continue;  // collapsed by float rounding
    const uint32_t base = uint32_t(mesh.positions.size());
    for (const Vec3f& p : v) mesh.positions.push_back(p);
    for (uint32_t i = 0; i < 3; ++i) mesh.indices.push_back(base + i);
  }
  Scene scene;
  scene.source = "ray_offset_test";
  scene.meshes.push_back(std::move(mesh));
  scene.materials.push_back(Material{});
  return scene;
}

// A direction in the hemisphere around unit n. Even j: uniform cos θ; odd j: cos θ log-uniform in
// [1e-3, 1] (grazing), with j == 1 exactly 1e-3.
Vec3f hemisphere_dir(Vec3f n, Random& r, int j) {
  float cos_t;
  if (j % 2 == 0) cos_t = std::max(1e-3f, r());
  else cos_t = j == 1 ? 1e-3f : std::pow(10.f, -3.f * r());
  const float sin_t = std::sqrt(std::max(0.f, 1 - cos_t * cos_t));
  const float phi = 2 * kPi * r();
  const Frame f = Frame::from_normal(n);
  return normalize(f.n * cos_t + (f.t * std::cos(phi) + f.b * std::sin(phi)) * sin_t);
}

struct Counts {
  uint64_t rays = 0, self_hits = 0;           // offset origin, random barycentric points
  uint64_t real_rays = 0, real_self_hits = 0;  // offset origin, points from Embree primary hits
  uint64_t primaries = 0, primary_hits = 0, primary_on_target = 0;
  uint64_t control_rays = 0, control_self_hits = 0;  // origin = p, no offset
  std::vector<std::string> failures;                  // the first few, for the message
};

void note_failure(Counts& c, const char* what, Vec3f p, Vec3f n, Vec3f o, Vec3f dir, const RayHit& h) {
  if (c.failures.size() >= 5) return;
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "%s: p=(%.9g %.9g %.9g) n=(%.6f %.6f %.6f) origin=(%.9g %.9g %.9g) dir=(%.6f %.6f %.6f) "
                "cos=%.3g t=%.3g",
                what, p.x, p.y, p.z, n.x, n.y, n.z, o.x, o.y, o.z, dir.x, dir.y, dir.z, dot(dir, n), h.t);
  c.failures.emplace_back(buf);
}

bool self_hit(const Accel& accel, Vec3f origin, Vec3f dir, uint32_t tri, RayHit* out) {
  Ray ray;
  ray.origin = origin;
  ray.dir = dir;
  *out = accel.intersect(ray);
  return out->hit && out->mesh == 0 && out->triangle == tri;
}

void run_scene(const Scene& scene, uint64_t seed, Counts& c) {
  const Accel accel(scene);
  const Mesh& m = scene.meshes[0];
  Random r(seed ^ 0xabcdef);
  RayHit h;
  for (uint32_t tri = 0; tri < m.triangle_count(); ++tri) {
    const Vec3f p0 = m.positions[3 * tri], p1 = m.positions[3 * tri + 1], p2 = m.positions[3 * tri + 2];
    const Vec3f ng = normalize(cross(p1 - p0, p2 - p0));  // as make_surface_hit computes it

    // 1) Random barycentric points, p interpolated like make_surface_hit; some hug an edge or corner.
    for (int i = 0; i < kPointsPerTriangle; ++i) {
      Vec2f b = sample_uniform_triangle(r.vec2());
      if (i % 8 == 1) b = {b.x * 1e-4f, b.y};  // near edge p0-p2
      if (i % 8 == 2) b = {1 - 1e-4f * r(), 0};  // near corner p1 on edge p0-p1
      const float b1 = b.x, b2 = b.y, b0 = 1 - b1 - b2;
      const Vec3f p = p0 * b0 + p1 * b1 + p2 * b2;
      for (float side : {1.f, -1.f}) {
        const Vec3f n = ng * side;
        const Vec3f o = offset_ray_origin(p, hit_point_error(p0, p1, p2, b0, b1, b2), n);
        for (int j = 0; j < kDirsPerPoint; ++j) {
          const Vec3f dir = hemisphere_dir(n, r, j);
          ++c.rays;
          if (self_hit(accel, o, dir, tri, &h)) {
            ++c.self_hits;
            note_failure(c, "offset", p, n, o, dir, h);
          }
          ++c.control_rays;
          if (self_hit(accel, p, dir, tri, &h)) ++c.control_self_hits;
        }
      }
    }

    // 2) "For real": a primary ray from off the surface at a random point, its Embree hit turned
    // into a SurfaceHit, continuation rays both back out (reflection) and through (transmission).
    for (float side : {1.f, -1.f}) {
      for (int i = 0; i < kPrimariesPerSide; ++i) {
        const Vec2f b = sample_uniform_triangle(r.vec2());
        const Vec3f q = p0 * (1 - b.x - b.y) + p1 * b.x + p2 * b.y;
        const float extent = std::max({length(p1 - p0), length(p2 - p0), length(p2 - p1)});
        const Vec3f w = hemisphere_dir(ng * side, r, i % 2 == 0 ? 2 : 3);  // some grazing
        const float dist = extent * (0.5f + 4 * r());
        Ray primary;
        primary.origin = q + w * dist;
        primary.dir = normalize(q - primary.origin);
        ++c.primaries;
        const RayHit ph = accel.intersect(primary);
        if (!ph.hit) continue;
        ++c.primary_hits;
        if (ph.triangle == tri) ++c.primary_on_target;
        const SurfaceHit sh = make_surface_hit(scene, primary, ph);
        const Vec3f n_out = sh.front_face ? sh.ng : -sh.ng;
        for (float dir_side : {1.f, -1.f}) {
          const Vec3f n = n_out * dir_side;
          const Vec3f o = offset_ray_origin(sh.p, sh.p_error, n);
          for (int j = 0; j < kDirsPerPoint; ++j) {
            const Vec3f dir = hemisphere_dir(n, r, j);
            ++c.real_rays;
            if (self_hit(accel, o, dir, ph.triangle, &h)) {
              ++c.real_self_hits;
              note_failure(c, "real hit", sh.p, n, o, dir, h);
            }
          }
        }
      }
    }
  }
}

namespace {
// offset_ray_origin as ray_offset.h defines it, written the plain way (std::ceil, one component at
// a time): the reference its lane code must match bit for bit.
Vec3f offset_definition(Vec3f p, Vec3f p_error, Vec3f n) {
  const Vec3f q = p + n * std::max(p_error.x, std::max(p_error.y, p_error.z));
  Vec3f out;
  for (int i = 0; i < 3; ++i) {
    int32_t of = static_cast<int32_t>(std::ceil(256.f * std::fabs(n[i])));
    if (n[i] < 0) of = -of;
    // In unsigned arithmetic: for q = -0 (bits INT_MIN) the signed sum would overflow; the moved
    // point is not used there (|q| < 1/32), and the wrapped bits are the lane code's.
    const uint32_t bits = std::bit_cast<uint32_t>(q[i]);
    const float moved = std::bit_cast<float>(bits + uint32_t(q[i] < 0 ? -of : of));
    out[i] = std::fabs(q[i]) < 1.f / 32.f ? q[i] + n[i] / 65536.f : moved;
  }
  return out;
}
bool bits_equal3(Vec3f a, Vec3f b) {
  return std::bit_cast<uint32_t>(a.x) == std::bit_cast<uint32_t>(b.x) &&
         std::bit_cast<uint32_t>(a.y) == std::bit_cast<uint32_t>(b.y) &&
         std::bit_cast<uint32_t>(a.z) == std::bit_cast<uint32_t>(b.z);
}
}  // namespace

// The ULP step is ceil(256 |n_i|) units in the last place, away from zero along n_i (Wächter &
// Binder 2019). offset_ray_origin computes the ceiling by truncation plus a carry; the moved point
// must be the one std::ceil gives, bit for bit: normal components at every multiple of 1/256
// (where the ceiling is the value itself) and just beside them, and random unit normals, at points
// near and far from the origin.
TEST(RayOffset, UlpStepIsTheCeilingOfTheScaledNormal) {
  auto reference = [](Vec3f p, Vec3f n) { return offset_definition(p, Vec3f(0.f), n); };
  Rng rng(5, 0, 0);
  int checked = 0;
  for (int k = 0; k <= 256; ++k)
    for (float c : {float(k) / 256.f, std::nextafter(float(k) / 256.f, 0.f), std::nextafter(float(k) / 256.f, 2.f)}) {
      if (c > 1.f) continue;
      const float rest = std::sqrt(std::max(0.f, 1.f - c * c));
      for (Vec3f n : {Vec3f(c, rest, 0.f), Vec3f(-rest, 0.f, -c), Vec3f(0.f, -c, rest)})
        for (Vec3f p : {Vec3f(1.5f, -2.25f, 300.f), Vec3f(-7e4f, 0.5f, -0.75f)}) {
          ASSERT_TRUE(bits_equal3(offset_ray_origin(p, Vec3f(0.f), n), reference(p, n))) << c;
          ++checked;
        }
    }
  for (int i = 0; i < 100000; ++i) {
    const Vec3f n = sample_uniform_sphere(Vec2f(rng.uniform(), rng.uniform()));
    const float scale = std::exp2(rng.uniform() * 40.f - 20.f);
    const Vec3f p = (Vec3f(rng.uniform(), rng.uniform(), rng.uniform()) * 2.f - Vec3f(1.f)) * scale;
    ASSERT_TRUE(bits_equal3(offset_ray_origin(p, Vec3f(0.f), n), reference(p, n))) << i;
    ++checked;
  }
  EXPECT_GT(checked, 100000);
}

// The lane code with an error bound (q = p + n·max(p_error) before the step): bit for bit the
// definition, for points of every sign and scale, on both sides of the 1/32 switch to the absolute
// step (and exactly on it), at ±0, with normals that have zero and negative components.
TEST(RayOffset, LaneCodeIsTheDefinitionWithAnErrorBound) {
  Rng rng(17, 0, 0);
  int checked = 0;
  const float specials[] = {0.f, -0.f, 1.f / 32.f, -1.f / 32.f, std::nextafter(1.f / 32.f, 0.f), 1e-30f, -3e5f, 7.f};
  for (float a : specials)
    for (float b : specials)
      for (Vec3f n : {Vec3f(0.f, 0.f, 1.f), Vec3f(0.f, -1.f, 0.f), Vec3f(-0.f, 0.6f, -0.8f), Vec3f(-0.48f, -0.6f, 0.64f)})
        for (Vec3f err : {Vec3f(0.f), Vec3f(1e-7f, 3e-6f, 0.f), Vec3f(0.f, 0.f, 2e-3f)}) {
          const Vec3f p(a, b, -a);
          ASSERT_TRUE(bits_equal3(offset_ray_origin(p, err, n), offset_definition(p, err, n))) << a << " " << b;
          ++checked;
        }
  for (int i = 0; i < 200000; ++i) {
    const Vec3f n = sample_uniform_sphere(Vec2f(rng.uniform(), rng.uniform()));
    const float scale = std::exp2(rng.uniform() * 40.f - 24.f);
    const Vec3f p = (Vec3f(rng.uniform(), rng.uniform(), rng.uniform()) * 2.f - Vec3f(1.f)) * scale;
    const Vec3f err = Vec3f(rng.uniform(), rng.uniform(), rng.uniform()) * (scale * 1e-5f);
    ASSERT_TRUE(bits_equal3(offset_ray_origin(p, err, n), offset_definition(p, err, n))) << i;
    ++checked;
  }
  EXPECT_EQ(checked, 8 * 8 * 4 * 3 + 200000);
}

TEST(RayOffset, NoSelfIntersectionFrom1em3To1e5) {
  std::printf("%8s %-13s %8s %5s %9s %5s %9s %6s %9s %15s\n", "distance", "triangles", "rays", "self",
              "real rays", "self", "primaries", "hit", "on target", "no-offset self");
  uint64_t control_far = 0, control_far_rays = 0, total_rays = 0, total_self = 0;
  for (int e = kDecadeLo; e <= kDecadeHi; ++e) {
    const double d = std::pow(10.0, e);
    for (Kind kind : {Kind::Proportional, Kind::Sliver, Kind::FixedUnit, Kind::FixedSmall}) {
      const uint64_t seed = uint64_t(e + 10) * 16 + uint64_t(kind);
      const Scene scene = make_triangle_scene(d, kind, seed);
      Counts c;
      run_scene(scene, seed, c);
      std::printf("%8.0e %-13s %8llu %5llu %9llu %5llu %9llu %6llu %9llu %9llu/%llu\n", d, kind_name(kind),
                  (unsigned long long)c.rays, (unsigned long long)c.self_hits, (unsigned long long)c.real_rays,
                  (unsigned long long)c.real_self_hits, (unsigned long long)c.primaries,
                  (unsigned long long)c.primary_hits, (unsigned long long)c.primary_on_target, (unsigned long long)c.control_self_hits,
                  (unsigned long long)c.control_rays);
      std::string detail;
      for (const std::string& f : c.failures) detail += "\n  " + f;
      EXPECT_EQ(c.self_hits, 0u) << "distance " << d << ", " << kind_name(kind) << detail;
      EXPECT_EQ(c.real_self_hits, 0u) << "distance " << d << ", " << kind_name(kind) << detail;
      // The primaries aim at the triangle and must mostly land on it where the triangles are apart
      // (the fixed-size ones overlap near the origin, and size 0.01 is a few ULPs wide at 1e5).
      if (kind == Kind::Proportional || kind == Kind::Sliver)
        EXPECT_GT(c.primary_on_target, c.primaries * 9 / 10) << "distance " << d << ", " << kind_name(kind);
      total_rays += c.rays + c.real_rays;
      total_self += c.self_hits + c.real_self_hits;
      if (e >= 3) {
        control_far += c.control_self_hits;
        control_far_rays += c.control_rays;
      }
    }
  }
  std::printf("total: %llu offset rays, %llu self-hits; without the offset at distance >= 1e3: %llu of %llu rays "
              "self-hit\n",
              (unsigned long long)total_rays, (unsigned long long)total_self, (unsigned long long)control_far,
              (unsigned long long)control_far_rays);
  // The control: the same rays from the un-offset point do re-hit their triangle far from the origin,
  // so a broken offset would make this test fail.
  EXPECT_GT(control_far, 0u);
}

// The case the sweep above found (distance 1e4, "sliver"): a large triangle far out along +Y whose
// plane nearly contains the Y axis, hit near x = z = 0. There |p.x|, |p.z| are tiny, so the per-
// component ULP step (and the 1/65536 absolute step below 1/32) is ~1e-6..1e-5, and n.y = -0.001
// truncates to 0 ULPs, while p interpolated from vertices with coordinates ~2650 is off the plane by
// up to ~ulp(2650) = 2.4e-4. Counts origins that land on or behind the exact plane (in double) and
// Embree re-hits.
TEST(RayOffset, LargeTriangleHitNearCoordinateAxis) {
  Mesh mesh;
  mesh.positions = {{2649.52f, 9999.22f, -1407.15f}, {-2649.52f, 10000.8f, 1407.15f}, {-0.00778759f, 10030.f, -0.0312662f}};
  mesh.indices = {0, 1, 2};
  Scene scene;
  scene.meshes.push_back(mesh);
  scene.materials.push_back(Material{});
  const Accel accel(scene);
  const Vec3f p0 = mesh.positions[0], p1 = mesh.positions[1], p2 = mesh.positions[2];
  const Vec3f ng = normalize(cross(p1 - p0, p2 - p0));
  // The exact plane of the float vertices, in double.
  const double a[3] = {p0.x, p0.y, p0.z};
  const double u[3] = {double(p1.x) - a[0], double(p1.y) - a[1], double(p1.z) - a[2]};
  const double v[3] = {double(p2.x) - a[0], double(p2.y) - a[1], double(p2.z) - a[2]};
  double N[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
  const double len = std::sqrt(N[0] * N[0] + N[1] * N[1] + N[2] * N[2]);
  for (double& x : N) x /= len;
  auto plane_dist = [&](Vec3f q) { return (q.x - a[0]) * N[0] + (q.y - a[1]) * N[1] + (q.z - a[2]) * N[2]; };

  Random r(12345);
  uint64_t origins = 0, behind = 0, rays = 0, self_hits = 0;
  double worst = 0;
  RayHit h;
  for (int i = 0; i < 20000; ++i) {
    // Points in the band |x| < 0.1 (the band around the axis where the step is smallest).
    Vec2f b = sample_uniform_triangle(r.vec2());
    b = {0.5f - 0.5f * b.y + (b.x - 0.5f) * 4e-5f, b.y};  // b1 ≈ b0, so x ≈ z ≈ 0 (up to ±0.1)
    const float b1 = b.x, b2 = b.y, b0 = 1 - b1 - b2;
    const Vec3f p = p0 * b0 + p1 * b1 + p2 * b2;
    for (float side : {1.f, -1.f}) {
      const Vec3f n = ng * side;
      const Vec3f o = offset_ray_origin(p, hit_point_error(p0, p1, p2, b0, b1, b2), n);
      const double dist = plane_dist(o) * side;
      ++origins;
      if (dist <= 0) ++behind;
      worst = std::min(worst, dist);
      for (int j = 0; j < 4; ++j) {
        const Vec3f dir = hemisphere_dir(n, r, j);
        ++rays;
        if (self_hit(accel, o, dir, 0, &h)) ++self_hits;
      }
    }
  }
  std::printf("near-axis case: %llu of %llu offset origins on/behind the exact plane (worst %.3g); %llu of %llu "
              "rays re-hit\n",
              (unsigned long long)behind, (unsigned long long)origins, worst, (unsigned long long)self_hits,
              (unsigned long long)rays);
  EXPECT_EQ(behind, 0u);
  EXPECT_EQ(self_hits, 0u);
}

// A scene-like version of the same failure: a tilted ground quad (plane y = 0.2 x) of half-size 100,
// seen by a camera near the origin. Hit points have coordinates ~1..5, so the offset is 256 ULPs of
// those (~1e-4 at most), while p interpolated from vertices at ±100 carries errors ~ulp(100) = 7.6e-6
// per product and Embree works with the vertices relative to the origin at the same precision.
TEST(RayOffset, LargeTiltedGroundQuadSeenFromNearOrigin) {
  const float half = 100.f, tilt = 0.2f;
  Mesh mesh;
  mesh.positions = {{-half, -tilt * half, -half}, {half, tilt * half, -half}, {half, tilt * half, half}, {-half, -tilt * half, half}};
  mesh.indices = {0, 2, 1, 0, 3, 2};
  Scene scene;
  scene.meshes.push_back(mesh);
  scene.materials.push_back(Material{});
  const Accel accel(scene);
  Random r(7);
  uint64_t primaries = 0, rays = 0, self_hits = 0;
  RayHit h;
  for (int i = 0; i < 5000; ++i) {
    Vec3f target{10 * r() - 5, 0, 10 * r() - 5};
    target.y = tilt * target.x;
    Ray primary;
    primary.origin = {0.3f, 2.f, 8.f};
    primary.dir = normalize(target - primary.origin);
    const RayHit ph = accel.intersect(primary);
    if (!ph.hit) continue;
    ++primaries;
    const SurfaceHit sh = make_surface_hit(scene, primary, ph);
    const Vec3f n_out = sh.front_face ? sh.ng : -sh.ng;
    for (float side : {1.f, -1.f}) {
      const Vec3f n = n_out * side;
      const Vec3f o = offset_ray_origin(sh.p, sh.p_error, n);
      for (int j = 0; j < 4; ++j) {
        const Vec3f dir = hemisphere_dir(n, r, j);
        ++rays;
        if (self_hit(accel, o, dir, ph.triangle, &h)) ++self_hits;
      }
    }
  }
  std::printf("tilted ground quad (half-size %g): %llu primary hits, %llu of %llu continuation rays re-hit\n", half,
              (unsigned long long)primaries, (unsigned long long)self_hits, (unsigned long long)rays);
  EXPECT_EQ(primaries, 5000u);
  EXPECT_EQ(self_hits, 0u);
}

}  // namespace
}  // namespace relief
