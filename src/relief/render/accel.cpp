#include "relief/render/accel.h"

#include <cmath>
#include <cstring>
#include <string>

#include "relief/error.h"
#include "relief/render/accel_build.h"
#include "relief/render/accel_displaced.h"
#include "relief/render/alpha_coverage.h"

namespace relief {

namespace {

// A closest-hit answer of Embree (one ray or one lane of a packet) as relief's RayHit. The child
// scene of an instanced mesh holds its geometry under the mesh's index too, so geom_id is always
// the mesh; inst_id is the instance geometry's ID in the top-level scene.
RayHit ray_hit_from(unsigned geom_id, unsigned inst_id, unsigned prim_id, float tfar, float u, float v,
                    uint32_t instance_base) {
  RayHit out;
  if (geom_id == RTC_INVALID_GEOMETRY_ID) return out;
  out.hit = true;
  out.t = tfar;
  out.mesh = geom_id;
  out.triangle = prim_id;
  out.b1 = u;
  out.b2 = v;
  if (inst_id != RTC_INVALID_GEOMETRY_ID) out.instance = inst_id - instance_base;
  return out;
}

}  // namespace

Accel::Accel(const Scene& scene, BvhQuality quality) {
  device_ = rtcNewDevice(nullptr);
  if (!device_) throw Error("embree: cannot create device (error " + std::to_string(rtcGetDeviceError(nullptr)) + ")");
  scene_ = rtcNewScene(device_);
  displaced_ = std::make_unique<DisplacedGeometries>(scene);
  coverage_ = std::make_unique<AlphaCoverage>(scene);
  stochastic_coverage_ = coverage_->stochastic();
  has_coverage_ = coverage_->any();
  instance_base_ = build_embree_scene(device_, scene_, scene, choose_bvh_build(scene, quality), displaced_.get(),
                                      coverage_.get(), children_);
  if (rtcGetDeviceError(device_) != RTC_ERROR_NONE) throw Error("embree: scene build failed");
}

Accel::~Accel() {
  if (scene_) rtcReleaseScene(scene_);
  for (RTCScene child : children_) rtcReleaseScene(child);
  if (device_) rtcReleaseDevice(device_);
  displaced_.reset();  // after the scene that calls into it
  coverage_.reset();
}

RayHit Accel::intersect(const Ray& ray, uint32_t coverage_key) const {
  CoverageContext ctx;
  rtcInitIntersectContext(&ctx.embree);
  ctx.keys[0] = coverage_key;
  RTCRayHit rh;
  rh.ray.org_x = ray.origin.x;
  rh.ray.org_y = ray.origin.y;
  rh.ray.org_z = ray.origin.z;
  rh.ray.dir_x = ray.dir.x;
  rh.ray.dir_y = ray.dir.y;
  rh.ray.dir_z = ray.dir.z;
  rh.ray.tnear = 0;
  rh.ray.tfar = ray.tmax;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.time = 0;
  rh.ray.flags = 0;
  rh.ray.id = 0;  // the index of its coverage key
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(scene_, &ctx.embree, &rh);
  return ray_hit_from(rh.hit.geomID, rh.hit.instID[0], rh.hit.primID, rh.ray.tfar, rh.hit.u, rh.hit.v, instance_base_);
}

void Accel::intersect_packet(const Ray* rays, int count, RayHit* out, const uint32_t* coverage_keys) const {
  static_assert(kPacketSize == 8, "intersect_packet fills an RTCRayHit8");
  CoverageContext ctx;
  rtcInitIntersectContext(&ctx.embree);
  if (coverage_keys)
    for (int k = 0; k < count; ++k) ctx.keys[k] = coverage_keys[k];
  // Embree wants the packet and its valid mask aligned to the packet's width (32 bytes for 8).
  alignas(32) int valid[kPacketSize];
  alignas(32) RTCRayHit8 rh;
  for (int k = 0; k < kPacketSize; ++k) {
    // Lanes past `count` are masked off; they copy ray 0 with tfar = -inf (Embree's mark of an
    // inactive ray) all the same, so that no lane of the SIMD code ever holds garbage.
    const bool on = k < count;
    const Ray& ray = rays[on ? k : 0];
    valid[k] = on ? -1 : 0;
    rh.ray.org_x[k] = ray.origin.x;
    rh.ray.org_y[k] = ray.origin.y;
    rh.ray.org_z[k] = ray.origin.z;
    rh.ray.dir_x[k] = ray.dir.x;
    rh.ray.dir_y[k] = ray.dir.y;
    rh.ray.dir_z[k] = ray.dir.z;
    rh.ray.tnear[k] = 0;
    rh.ray.tfar[k] = on ? ray.tmax : -INFINITY;
    rh.ray.mask[k] = 0xFFFFFFFFu;
    rh.ray.time[k] = 0;
    rh.ray.flags[k] = 0;
    rh.ray.id[k] = unsigned(k);  // also the index of its coverage key
    rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
  }
  rtcIntersect8(valid, scene_, &ctx.embree, &rh);
  for (int k = 0; k < count; ++k)
    out[k] = ray_hit_from(rh.hit.geomID[k], rh.hit.instID[0][k], rh.hit.primID[k], rh.ray.tfar[k], rh.hit.u[k],
                          rh.hit.v[k], instance_base_);
}

bool Accel::occluded(const Ray& ray, uint32_t coverage_key) const {
  CoverageContext ctx;
  rtcInitIntersectContext(&ctx.embree);
  ctx.keys[0] = coverage_key;
  RTCRay r;
  r.org_x = ray.origin.x;
  r.org_y = ray.origin.y;
  r.org_z = ray.origin.z;
  r.dir_x = ray.dir.x;
  r.dir_y = ray.dir.y;
  r.dir_z = ray.dir.z;
  r.tnear = 0;
  r.tfar = ray.tmax;
  r.mask = 0xFFFFFFFFu;
  r.time = 0;
  r.flags = 0;
  r.id = 0;
  rtcOccluded1(scene_, &ctx.embree, &r);
  return r.tfar < 0;  // Embree sets tfar to -inf on a hit
}

}  // namespace relief
