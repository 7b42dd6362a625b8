// CameraRays (src/relief/render/camera_rays.*): the per-pixel ray, as the camera model defines it.
#include "relief/render/camera_rays.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>

namespace relief {
namespace {

// A perspective ray leaves the camera position toward the film point (sx·tan(yfov/2)·aspect,
// sy·tan(yfov/2), -1) in camera space, turned to world space by camera_to_world. generate multiplies
// by its own copy of the matrix's linear part (no call per ray); the direction must be
// normalize(camera_to_world.vector(film point)) bit for bit, for a camera turned about all three
// axes (every matrix entry non-zero) and film points over the whole image.
TEST(CameraRays, PerspectiveDirectionIsTheCameraToWorldTransformBitForBit) {
  Camera cam;
  cam.yfov = 0.7f;
  cam.camera_to_world = Mat4::look_at({1.5f, -2.f, 3.25f}, {-0.3f, 0.4f, -0.1f}, normalize(Vec3f{0.2f, 1.f, 0.3f}));
  const int width = 40, height = 30;
  const CameraRays rays(cam, width, height);
  const float tan_half = std::tan(0.5f * cam.yfov), aspect = float(width) / float(height);
  const Vec3f origin = cam.camera_to_world.point(Vec3f(0.f));
  int checked = 0;
  for (float y = 0; y <= float(height); y += 0.37f)
    for (float x = 0; x <= float(width); x += 0.53f) {
      const float sx = 2.f * x / float(width) - 1.f, sy = 1.f - 2.f * y / float(height);
      const Vec3f expected = normalize(cam.camera_to_world.vector(Vec3f{sx * tan_half * aspect, sy * tan_half, -1}));
      const Ray r = rays.generate(x, y);
      ASSERT_EQ(std::bit_cast<uint32_t>(r.dir.x), std::bit_cast<uint32_t>(expected.x)) << x << " " << y;
      ASSERT_EQ(std::bit_cast<uint32_t>(r.dir.y), std::bit_cast<uint32_t>(expected.y)) << x << " " << y;
      ASSERT_EQ(std::bit_cast<uint32_t>(r.dir.z), std::bit_cast<uint32_t>(expected.z)) << x << " " << y;
      ASSERT_TRUE(r.origin == origin);
      ++checked;
    }
  EXPECT_GT(checked, 5000);
  // The image centre looks along the camera's -Z.
  const Vec3f forward = normalize(cam.camera_to_world.vector({0, 0, -1}));
  EXPECT_NEAR(dot(rays.generate(0.5f * width, 0.5f * height).dir, forward), 1.f, 1e-6f);
}

}  // namespace
}  // namespace relief
