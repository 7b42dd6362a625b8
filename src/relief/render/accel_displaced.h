// Meshes displaced at ray time (--displacement-method direct) as Embree user geometry: one
// primitive per base triangle, bounded by the shell of its displaced heights and intersected by
// displacement/direct_displacement.* (Thonat et al. 2021, "Tessellation-Free Displacement Mapping
// for Ray Tracing", ACM TOG 40(6): the base mesh in the top-level BVH, the displacement-specific
// structure mapped on each base triangle).
// A min-max pyramid is built once per height texture and shared by the meshes that use it.
#pragma once

#include <embree3/rtcore.h>

#include <map>
#include <memory>
#include <vector>

#include "relief/displacement/direct_displacement.h"
#include "relief/scene/scene.h"

namespace relief {

class DisplacedGeometries {
 public:
  // Prepares every mesh whose material has a direct_displacement (pyramids, per-triangle data).
  explicit DisplacedGeometries(const Scene& scene);
  bool empty() const { return meshes_.empty(); }
  // Attaches mesh `index` as user geometry with geometry ID `index`; false if it is not displaced
  // at ray time (the caller attaches it as triangles).
  bool attach(RTCDevice device, RTCScene scene, unsigned index) const;
  // Bytes of the pyramids and the per-triangle data (the render log's figure).
  uint64_t bytes() const;

 private:
  std::map<int, std::unique_ptr<HeightMinMaxPyramid>> pyramids_;  // by texture index
  std::map<unsigned, std::unique_ptr<DirectDisplacedMesh>> meshes_;
};

// True when a mesh of this scene is displaced at ray time.
bool displaced_at_ray_time(const Scene& scene, const Mesh& mesh);

}  // namespace relief
