#include "relief/render/camera_rays.h"

#include <cmath>

#include "relief/math/vec3_lanes.h"

namespace relief {

Camera default_camera(const Bounds3f& bounds, float aspect, float yfov) {
  Camera cam;
  cam.name = "default";
  cam.yfov = yfov;
  Vec3f c = bounds.empty() ? Vec3f(0.f) : bounds.center();
  float radius = bounds.empty() ? 1.f : std::max(0.5f * length(bounds.diagonal()), 1e-4f);
  float half = 0.5f * yfov;
  if (aspect > 0 && aspect < 1) half = std::atan(std::tan(half) * aspect);  // narrower horizontally
  float dist = radius / std::sin(half) * 1.05f;
  cam.camera_to_world = Mat4::look_at(c + Vec3f(0, 0, dist), c, Vec3f(0, 1, 0));
  return cam;
}

CameraRays::CameraRays(const Camera& camera, int width, int height)
    : camera_(camera), width_(width), height_(height), width_f_(float(width)), height_f_(float(height)) {
  for (int c = 0; c < 3; ++c) {
    for (int r = 0; r < 3; ++r) columns_[c][r] = camera.camera_to_world.m[r][c];
    columns_[c][3] = 0.f;
  }
  tan_half_y_ = std::tan(0.5f * camera.yfov);
  aspect_ = float(width) / float(height);  // the image's aspect wins over the file's aspectRatio
  origin_ = camera.camera_to_world.point(Vec3f(0.f));
}

void CameraRays::pixel_cone(float* width, float* spread) const {
  if (camera_.type == Camera::Type::Orthographic) {
    *width = 2.f * camera_.ymag / float(height_);
    *spread = 0;
  } else {
    *width = 0;
    *spread = 2.f * tan_half_y_ / float(height_);
  }
}

Ray CameraRays::generate(float x, float y) const {
  // Normalised device coordinates in [-1, 1], +y up.
  float sx = 2.f * x / width_f_ - 1.f, sy = 1.f - 2.f * y / height_f_;
  Ray r;
  if (camera_.type == Camera::Type::Orthographic) {
    // glTF orthographic: xmag/ymag are half extents; keep the image aspect from ymag.
    Vec3f local{sx * camera_.ymag * aspect_, sy * camera_.ymag, 0};
    r.origin = camera_.camera_to_world.point(local);
    r.dir = normalize(camera_.camera_to_world.vector(Vec3f(0, 0, -1)));
  } else {
    Vec3f local{sx * tan_half_y_ * aspect_, sy * tan_half_y_, -1};
    r.origin = origin_;
    // = normalize(camera_to_world.vector(local)): per lane (row) (m_r0·x + m_r1·y) + m_r2·z.
    const __m128 d = _mm_add_ps(_mm_add_ps(_mm_mul_ps(_mm_load_ps(columns_[0]), _mm_set1_ps(local.x)),
                                           _mm_mul_ps(_mm_load_ps(columns_[1]), _mm_set1_ps(local.y))),
                                _mm_mul_ps(_mm_load_ps(columns_[2]), _mm_set1_ps(local.z)));
    r.dir = lanes::vec3_of(lanes::normalize3(d));
  }
  return r;
}

}  // namespace relief
