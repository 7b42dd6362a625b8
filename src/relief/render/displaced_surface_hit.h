// The SurfaceHit of a mesh displaced at ray time (render/accel_displaced.*): the same record a
// tessellated micro-mesh gives, so that shading, light sampling, AOVs, mode Both and the
// terminator offset see no difference. p, its error bound and ng come from the micro-triangle hit
// (found again from the base barycentrics, DirectDisplacedMesh::locate); uv and the tangent are the
// base triangle's interpolated at the hit (tessellate interpolates the same attributes to its
// micro-vertices; without mesh tangents both use the base triangle's UV-derivative tangent); n is,
// in mode Displacement, the displaced surface's normal from the height gradient at the hit's UV
// (displaced_surface_normal: the normal tessellate gives its micro-vertices, here at the point
// itself), in mode Both the undisplaced interpolated normal (the material's bump adds the rest).
#pragma once

#include "relief/render/surface_hit.h"

namespace relief {

SurfaceHit make_displaced_surface_hit(const Scene& scene, const Ray& ray, const RayHit& hit);

}  // namespace relief
