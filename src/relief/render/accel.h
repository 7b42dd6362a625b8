// Accel: the Embree 3 scene built from relief's meshes; every ray query goes through it.
// One triangle geometry per mesh placed in world space, geometry ID = mesh index; an instanced
// mesh (Mesh::instanced) is one triangle geometry in a child scene of its own, placed by one
// Embree instance geometry per Scene::instances entry (render/accel_build.*). A mesh displaced at
// ray time is user geometry instead (render/accel_displaced.*), its RayHit's b1, b2 the base
// triangle's barycentrics. Meshes of MASK and BLEND materials carry Embree filter functions that
// let rays through where the surface is absent (render/alpha_coverage.*); every query takes the
// ray's coverage key, which only BLEND surfaces read.
#pragma once

#include <embree3/rtcore.h>

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "relief/math/vec.h"
#include "relief/scene/scene.h"

namespace relief {

class DisplacedGeometries;  // render/accel_displaced.h
class AlphaCoverage;        // render/alpha_coverage.h

struct Ray {
  Vec3f origin;
  Vec3f dir;  // unit
  float tmax = INFINITY;
};

inline constexpr uint32_t kNoInstance = 0xFFFFFFFFu;

// How much work Embree's BVH build spends (RTC_BUILD_QUALITY_*), and whether the scene is built
// with RTC_SCENE_FLAG_COMPACT. Auto chooses by the scene's size (choose_bvh_build, accel_build.h).
enum class BvhQuality : uint8_t { Auto, Low, Medium, High };

// "auto", "low", "medium", "high" (--bvh-quality); anything else is an error naming the flag.
BvhQuality parse_bvh_quality(const std::string& text);

struct RayHit {
  bool hit = false;
  float t = 0;
  uint32_t mesh = 0, triangle = 0;
  float b1 = 0, b2 = 0;  // barycentrics of vertices 1 and 2 (Embree's u, v)
  uint32_t instance = kNoInstance;  // index into Scene::instances, or kNoInstance for a world-space mesh
};

class Accel {
 public:
  explicit Accel(const Scene& scene, BvhQuality quality = BvhQuality::Auto);
  ~Accel();
  Accel(const Accel&) = delete;
  Accel& operator=(const Accel&) = delete;

  // coverage_key: which sample the ray belongs to, for BLEND surfaces (draw_coverage_key,
  // render/alpha_coverage.h); any value where stochastic_coverage() is false.
  RayHit intersect(const Ray& ray, uint32_t coverage_key = 0) const;
  // The closest hits of up to kPacketSize rays at once (out[k] for rays[k], k < count; 1 <= count
  // <= kPacketSize), through Embree's 8-wide packet traversal: one walk of the BVH for the whole
  // packet, which is cheaper than `count` single-ray walks when the rays are coherent (neighbouring
  // camera rays). Each out[k] is what intersect(rays[k], coverage_keys[k]) returns
  // (tests/accel_packet_test.cpp); coverage_keys null: all 0.
  static constexpr int kPacketSize = 8;
  void intersect_packet(const Ray* rays, int count, RayHit* out, const uint32_t* coverage_keys = nullptr) const;
  bool occluded(const Ray& ray, uint32_t coverage_key = 0) const;  // any hit in (0, tmax)
  // Whether some surface is BLEND, so that the coverage keys decide hits (and are worth drawing).
  bool stochastic_coverage() const { return stochastic_coverage_; }
  bool has_coverage() const { return has_coverage_; }  // some mesh has alpha coverage filters

 private:
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
  std::vector<RTCScene> children_;  // one per instanced mesh
  uint32_t instance_base_ = 0;      // geometry ID of Scene::instances[0] in scene_
  std::unique_ptr<DisplacedGeometries> displaced_;  // meshes displaced at ray time (may be empty)
  std::unique_ptr<AlphaCoverage> coverage_;         // the MASK / BLEND filters' data
  bool stochastic_coverage_ = false, has_coverage_ = false;
};

}  // namespace relief
