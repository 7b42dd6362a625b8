#include "relief/render/accel.h"

#include <cmath>
#include <cstring>
#include <string>

#include "relief/error.h"
#include "relief/render/accel_displaced.h"

namespace relief {

namespace {

// A closest-hit answer of Embree (one ray or one lane of a packet) as relief's RayHit.
RayHit ray_hit_from(unsigned geom_id, unsigned prim_id, float tfar, float u, float v) {
  RayHit out;
  if (geom_id == RTC_INVALID_GEOMETRY_ID) return out;
  out.hit = true;
  out.t = tfar;
  out.mesh = geom_id;
  out.triangle = prim_id;
  out.b1 = u;
  out.b2 = v;
  return out;
}

}  // namespace

Accel::Accel(const Scene& scene) {
  device_ = rtcNewDevice(nullptr);
  if (!device_) throw Error("embree: cannot create device (error " + std::to_string(rtcGetDeviceError(nullptr)) + ")");
  scene_ = rtcNewScene(device_);
  // Medium quality: Embree's SAH build without the spatial splits that HIGH adds. Measured with
  // callgrind (nmsphere 128², 8 spp; demo 128², 4 spp): the build took 7.5× and 6.8× fewer
  // instructions, 255 M → 34 M and 275 M → 41 M, while traversal grew by 0.09 % and 0.03 %. The
  // build is in every render's time (and a whole render of a small image).
  rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_MEDIUM);
  displaced_ = std::make_unique<DisplacedGeometries>(scene);
  for (size_t i = 0; i < scene.meshes.size(); ++i) {
    const Mesh& m = scene.meshes[i];
    if (displaced_->attach(device_, scene_, unsigned(i))) continue;
    RTCGeometry geom = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
    // Embree reads 16 bytes per vertex (SSE loads), so the buffer gets one float of padding.
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                          3 * sizeof(float), m.positions.size() + 1));
    std::memcpy(v, m.positions.data(), m.positions.size() * sizeof(Vec3f));
    v[3 * m.positions.size()] = 0;
    auto* idx = static_cast<uint32_t*>(
        rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t), m.triangle_count()));
    std::memcpy(idx, m.indices.data(), m.indices.size() * sizeof(uint32_t));
    rtcCommitGeometry(geom);
    rtcAttachGeometryByID(scene_, geom, static_cast<unsigned>(i));
    rtcReleaseGeometry(geom);
  }
  rtcCommitScene(scene_);
  if (rtcGetDeviceError(device_) != RTC_ERROR_NONE) throw Error("embree: scene build failed");
}

Accel::~Accel() {
  if (scene_) rtcReleaseScene(scene_);
  if (device_) rtcReleaseDevice(device_);
  displaced_.reset();  // after the scene that calls into it
}

RayHit Accel::intersect(const Ray& ray) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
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
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(scene_, &ctx, &rh);
  return ray_hit_from(rh.hit.geomID, rh.hit.primID, rh.ray.tfar, rh.hit.u, rh.hit.v);
}

void Accel::intersect_packet(const Ray* rays, int count, RayHit* out) const {
  static_assert(kPacketSize == 8, "intersect_packet fills an RTCRayHit8");
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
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
    rh.ray.id[k] = unsigned(k);
    rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
  }
  rtcIntersect8(valid, scene_, &ctx, &rh);
  for (int k = 0; k < count; ++k)
    out[k] = ray_hit_from(rh.hit.geomID[k], rh.hit.primID[k], rh.ray.tfar[k], rh.hit.u[k], rh.hit.v[k]);
}

bool Accel::occluded(const Ray& ray) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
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
  rtcOccluded1(scene_, &ctx, &r);
  return r.tfar < 0;  // Embree sets tfar to -inf on a hit
}

}  // namespace relief
