// Accel: the Embree 3 scene built from relief's meshes; every ray query goes through it.
// One triangle geometry per mesh, geometry ID = mesh index; a mesh displaced at ray time is user
// geometry instead (render/accel_displaced.*), its RayHit's b1, b2 the base triangle's barycentrics.
#pragma once

#include <embree3/rtcore.h>

#include <atomic>
#include <cstdint>
#include <memory>

#include "relief/math/vec.h"
#include "relief/scene/scene.h"

namespace relief {

class DisplacedGeometries;  // render/accel_displaced.h

struct Ray {
  Vec3f origin;
  Vec3f dir;  // unit
  float tmax = INFINITY;
};

struct RayHit {
  bool hit = false;
  float t = 0;
  uint32_t mesh = 0, triangle = 0;
  float b1 = 0, b2 = 0;  // barycentrics of vertices 1 and 2 (Embree's u, v)
};

class Accel {
 public:
  explicit Accel(const Scene& scene);
  ~Accel();
  Accel(const Accel&) = delete;
  Accel& operator=(const Accel&) = delete;

  RayHit intersect(const Ray& ray) const;
  // The closest hits of up to kPacketSize rays at once (out[k] for rays[k], k < count; 1 <= count
  // <= kPacketSize), through Embree's 8-wide packet traversal: one walk of the BVH for the whole
  // packet, which is cheaper than `count` single-ray walks when the rays are coherent (neighbouring
  // camera rays). Each out[k] is what intersect(rays[k]) returns (tests/accel_packet_test.cpp).
  static constexpr int kPacketSize = 8;
  void intersect_packet(const Ray* rays, int count, RayHit* out) const;
  bool occluded(const Ray& ray) const;  // any hit in (0, tmax)

 private:
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
  std::unique_ptr<DisplacedGeometries> displaced_;  // meshes displaced at ray time (may be empty)
};

}  // namespace relief
