#include "relief/render/accel_build.h"

#include <cstring>

#include "relief/error.h"
#include "relief/render/accel_displaced.h"
#include "relief/render/alpha_coverage.h"
#include "relief/scene/scene_instances.h"

namespace relief {

namespace {

void apply_build(RTCScene s, const BvhBuild& build) {
  rtcSetSceneBuildQuality(s, build.quality);
  if (build.compact) rtcSetSceneFlags(s, RTC_SCENE_FLAG_COMPACT);
}

// One triangle geometry over mesh m, attached to `target` under ID `id`.
void attach_triangles(RTCDevice device, RTCScene target, const Mesh& m, unsigned id, const BvhBuild& build,
                      const AlphaCoverage* coverage) {
  RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  rtcSetGeometryBuildQuality(geom, build.quality);
  if (positions_shareable(m)) {
    // Shared: Embree reads relief's own arrays (no second copy of the vertices and indices).
    rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, m.positions.data(), 0,
                               sizeof(Vec3f), m.positions.size());
  } else {
    // Embree reads 16 bytes per vertex (SSE loads), so the copy gets one float of padding.
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                          3 * sizeof(float), m.positions.size() + 1));
    std::memcpy(v, m.positions.data(), m.positions.size() * sizeof(Vec3f));
    v[3 * m.positions.size()] = 0;
  }
  rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, m.indices.data(), 0,
                             3 * sizeof(uint32_t), m.triangle_count());
  if (coverage) coverage->attach(geom, id);
  rtcCommitGeometry(geom);
  rtcAttachGeometryByID(target, geom, id);
  rtcReleaseGeometry(geom);
}

}  // namespace

BvhBuild choose_bvh_build(const Scene& scene, BvhQuality quality) {
  const uint64_t triangles = unique_triangle_count(scene);
  BvhBuild b;
  b.compact = triangles >= kCompactTriangles;
  switch (quality) {
    case BvhQuality::Low: b.quality = RTC_BUILD_QUALITY_LOW; break;
    case BvhQuality::Medium: b.quality = RTC_BUILD_QUALITY_MEDIUM; break;
    case BvhQuality::High: b.quality = RTC_BUILD_QUALITY_HIGH; break;
    case BvhQuality::Auto:
      // Medium quality: Embree's SAH build without the spatial splits that HIGH adds. Measured with
      // callgrind (nmsphere 128², 8 spp; demo 128², 4 spp): the build took 7.5× and 6.8× fewer
      // instructions, 255 M → 34 M and 275 M → 41 M, while traversal grew by 0.09 % and 0.03 %.
      b.quality = triangles >= kLowQualityTriangles ? RTC_BUILD_QUALITY_LOW : RTC_BUILD_QUALITY_MEDIUM;
      break;
  }
  return b;
}

BvhQuality parse_bvh_quality(const std::string& text) {
  if (text == "auto") return BvhQuality::Auto;
  if (text == "low") return BvhQuality::Low;
  if (text == "medium") return BvhQuality::Medium;
  if (text == "high") return BvhQuality::High;
  throw Error("--bvh-quality: expected auto, low, medium or high, got '" + text + "'");
}

bool positions_shareable(const Mesh& m) { return m.positions.capacity() > m.positions.size(); }

uint32_t build_embree_scene(RTCDevice device, RTCScene top, const Scene& scene, const BvhBuild& build,
                            const DisplacedGeometries* displaced, const AlphaCoverage* coverage,
                            std::vector<RTCScene>& children) {
  apply_build(top, build);
  std::vector<RTCScene> child_of(scene.meshes.size(), nullptr);
  for (size_t i = 0; i < scene.meshes.size(); ++i) {
    const Mesh& m = scene.meshes[i];
    if (!m.instanced) {
      if (!(displaced && displaced->attach(device, top, unsigned(i))))
        attach_triangles(device, top, m, unsigned(i), build, coverage);
      continue;
    }
    // The child holds the mesh under its own index, so a hit's geomID names the mesh either way.
    RTCScene child = rtcNewScene(device);
    apply_build(child, build);
    attach_triangles(device, child, m, unsigned(i), build, coverage);
    rtcCommitScene(child);
    children.push_back(child);
    child_of[i] = child;
  }
  const uint32_t base = uint32_t(scene.meshes.size());
  for (size_t k = 0; k < scene.instances.size(); ++k) {
    const MeshInstance& inst = scene.instances[k];
    RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(geom, child_of[inst.mesh]);
    rtcSetGeometryTimeStepCount(geom, 1);
    // Mat4 is row-major with the translation in column 3: Embree's FLOAT3X4_ROW_MAJOR is its first 3 rows.
    rtcSetGeometryTransform(geom, 0, RTC_FORMAT_FLOAT3X4_ROW_MAJOR, &inst.object_to_world.m[0][0]);
    rtcCommitGeometry(geom);
    rtcAttachGeometryByID(top, geom, base + unsigned(k));
    rtcReleaseGeometry(geom);
  }
  rtcCommitScene(top);
  return base;
}

}  // namespace relief
