// The Embree scene of an Accel: which BVH build a scene gets, its triangle geometries (sharing
// relief's vertex and index arrays where they carry Embree's padding) and, for instanced meshes,
// one child scene per mesh placed by instance geometries. Private to render/ (accel.cpp calls it).
#pragma once

#include <embree3/rtcore.h>

#include <cstdint>
#include <vector>

#include "relief/render/accel.h"
#include "relief/scene/scene.h"

namespace relief {

struct BvhBuild {
  RTCBuildQuality quality = RTC_BUILD_QUALITY_MEDIUM;
  bool compact = false;  // RTC_SCENE_FLAG_COMPACT
};

// Auto: below kCompactTriangles unique triangles, MEDIUM without COMPACT (the default that the
// renders and their timings were measured with); from there, MEDIUM with COMPACT; from
// kLowQualityTriangles, LOW (Embree's Morton builder) with COMPACT, which builds about 3× faster
// but holds more (relief_bench --part scale, 16 M triangles: MEDIUM 59 bytes/triangle peak and an
// 18 s build, LOW 81 bytes/triangle and 6 s; both within the 100 bytes/triangle goal, MEDIUM the
// better BVH). Low/Medium/High: that quality, COMPACT from kCompactTriangles as for Auto.
inline constexpr uint64_t kCompactTriangles = uint64_t(1) << 20;
inline constexpr uint64_t kLowQualityTriangles = uint64_t(1) << 25;
BvhBuild choose_bvh_build(const Scene& scene, BvhQuality quality);

class DisplacedGeometries;
class AlphaCoverage;

// Attaches the scene's geometry to `top` and commits it (and every child scene, kept in
// `children` for the caller to release). A mesh that `displaced` attaches (displaced at ray time,
// render/accel_displaced.h) is its user geometry instead of triangles; such meshes are never
// instanced (displace_scene flattens instanced displaced meshes first). Every triangle geometry,
// in the top scene or an instanced mesh's child, gets the alpha coverage filters `coverage` gives
// its mesh (render/alpha_coverage.h; none for opaque materials). Returns the geometry ID of
// Scene::instances[0] in `top`.
uint32_t build_embree_scene(RTCDevice device, RTCScene top, const Scene& scene, const BvhBuild& build,
                            const DisplacedGeometries* displaced, const AlphaCoverage* coverage,
                            std::vector<RTCScene>& children);

// Whether a mesh's positions can be handed to Embree without a copy: Embree reads each vertex
// with a 16-byte load, so the array needs 4 readable bytes past its last vertex
// (reserve_embree_padding leaves a whole zero vertex's worth in the vector's capacity).
bool positions_shareable(const Mesh& m);

}  // namespace relief
