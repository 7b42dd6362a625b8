// Camera ray generation for the scene's cameras, and the default camera that frames a scene.
#pragma once

#include "relief/render/accel.h"
#include "relief/scene/scene.h"

namespace relief {

// A default camera looking from +Z toward -Z at the scene bounds, far enough back that the bounding
// sphere fits the vertical field of view (and the horizontal one at `aspect`).
Camera default_camera(const Bounds3f& bounds, float aspect, float yfov = 0.6f);

class CameraRays {
 public:
  CameraRays(const Camera& camera, int width, int height);
  // (x, y): continuous film position in pixels, (0, 0) top-left.
  Ray generate(float x, float y) const;
  // The ray cone of one pixel (texture/ray_footprint.h): width at the camera (orthographic: the
  // pixel's size) and spread per unit distance (perspective: the pixel's angle at the centre).
  void pixel_cone(float* width, float* spread) const;

 private:
  Camera camera_;
  int width_, height_;
  float width_f_, height_f_;  // the same as floats (converted once, not per ray)
  float tan_half_y_, aspect_;
  Vec3f origin_;
  // camera_to_world's linear part, column by column (x, y, z, 0): generate's perspective rays
  // multiply by it inline, in SSE lanes, in Mat4::vector's order of operations per row
  // ((m0·x + m1·y) + m2·z): bit-identical directions, without the call per ray.
  alignas(16) float columns_[3][4];
};

}  // namespace relief
