#include "relief/render/accel_displaced.h"

#include <cmath>

namespace relief {

namespace {

void bounds_callback(const RTCBoundsFunctionArguments* args) {
  const auto* m = static_cast<const DirectDisplacedMesh*>(args->geometryUserPtr);
  const Bounds3f b = m->bounds(args->primID);
  args->bounds_o->lower_x = b.lo.x, args->bounds_o->lower_y = b.lo.y, args->bounds_o->lower_z = b.lo.z;
  args->bounds_o->upper_x = b.hi.x, args->bounds_o->upper_y = b.hi.y, args->bounds_o->upper_z = b.hi.z;
}

void intersect_callback(const RTCIntersectFunctionNArguments* args) {
  const auto* m = static_cast<const DirectDisplacedMesh*>(args->geometryUserPtr);
  const unsigned N = args->N;
  RTCRayN* ray = RTCRayHitN_RayN(args->rayhit, N);
  RTCHitN* hit = RTCRayHitN_HitN(args->rayhit, N);
  for (unsigned i = 0; i < N; ++i) {
    if (args->valid[i] != -1) continue;
    const Vec3f o{RTCRayN_org_x(ray, N, i), RTCRayN_org_y(ray, N, i), RTCRayN_org_z(ray, N, i)};
    const Vec3f d{RTCRayN_dir_x(ray, N, i), RTCRayN_dir_y(ray, N, i), RTCRayN_dir_z(ray, N, i)};
    DirectHit h;
    if (!m->intersect(args->primID, o, d, RTCRayN_tnear(ray, N, i), RTCRayN_tfar(ray, N, i), h)) continue;
    RTCRayN_tfar(ray, N, i) = h.t;
    RTCHitN_Ng_x(hit, N, i) = h.ng.x, RTCHitN_Ng_y(hit, N, i) = h.ng.y, RTCHitN_Ng_z(hit, N, i) = h.ng.z;
    RTCHitN_u(hit, N, i) = h.b1, RTCHitN_v(hit, N, i) = h.b2;
    RTCHitN_primID(hit, N, i) = args->primID;
    RTCHitN_geomID(hit, N, i) = args->geomID;
    RTCHitN_instID(hit, N, i, 0) = args->context->instID[0];
  }
}

void occluded_callback(const RTCOccludedFunctionNArguments* args) {
  const auto* m = static_cast<const DirectDisplacedMesh*>(args->geometryUserPtr);
  const unsigned N = args->N;
  RTCRayN* ray = args->ray;
  for (unsigned i = 0; i < N; ++i) {
    if (args->valid[i] != -1) continue;
    const Vec3f o{RTCRayN_org_x(ray, N, i), RTCRayN_org_y(ray, N, i), RTCRayN_org_z(ray, N, i)};
    const Vec3f d{RTCRayN_dir_x(ray, N, i), RTCRayN_dir_y(ray, N, i), RTCRayN_dir_z(ray, N, i)};
    DirectHit h;
    if (m->intersect(args->primID, o, d, RTCRayN_tnear(ray, N, i), RTCRayN_tfar(ray, N, i), h, true))
      RTCRayN_tfar(ray, N, i) = -INFINITY;  // Embree's mark of an occluded ray
  }
}

}  // namespace

bool displaced_at_ray_time(const Scene& scene, const Mesh& mesh) {
  if (mesh.material < 0 || size_t(mesh.material) >= scene.materials.size()) return false;
  const DirectDisplacement& d = scene.materials[mesh.material].direct_displacement;
  return d.valid() && size_t(d.texture.texture) < scene.textures.size() && !scene.textures[d.texture.texture].empty() &&
         mesh.triangle_count() > 0;
}

DisplacedGeometries::DisplacedGeometries(const Scene& scene) {
  for (size_t i = 0; i < scene.meshes.size(); ++i) {
    const Mesh& m = scene.meshes[i];
    if (!displaced_at_ray_time(scene, m)) continue;
    const DirectDisplacement& d = scene.materials[m.material].direct_displacement;
    const Texture& tex = scene.textures[d.texture.texture];
    auto& pyr = pyramids_[d.texture.texture];
    if (!pyr) pyr = std::make_unique<HeightMinMaxPyramid>(tex);
    meshes_[unsigned(i)] = std::make_unique<DirectDisplacedMesh>(m, d, tex, pyr.get());
  }
}

bool DisplacedGeometries::attach(RTCDevice device, RTCScene scene, unsigned index) const {
  auto it = meshes_.find(index);
  if (it == meshes_.end()) return false;
  const DirectDisplacedMesh& m = *it->second;
  RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_USER);
  rtcSetGeometryUserPrimitiveCount(geom, unsigned(m.triangle_count()));
  rtcSetGeometryUserData(geom, const_cast<DirectDisplacedMesh*>(&m));
  rtcSetGeometryBoundsFunction(geom, bounds_callback, nullptr);
  rtcSetGeometryIntersectFunction(geom, intersect_callback);
  rtcSetGeometryOccludedFunction(geom, occluded_callback);
  rtcCommitGeometry(geom);
  rtcAttachGeometryByID(scene, geom, index);
  rtcReleaseGeometry(geom);
  return true;
}

uint64_t DisplacedGeometries::bytes() const {
  uint64_t b = 0;
  for (const auto& [tex, p] : pyramids_) b += p->bytes();
  for (const auto& [i, m] : meshes_) b += m->triangle_count() * sizeof(DirectDisplacedMesh::Triangle);
  return b;
}

}  // namespace relief
