// The pixel inspector of `relief view` (docs/view_api.md, GET /api/inspect): for one pixel, the
// record of a ray through its centre, taken step by step from the renderer's own functions (the
// camera's CameraRays, Accel, make_surface_hit, make_shading_point with a ShadingTrace, texture_lod)
// so that what it shows is what the renderer computed, not a second implementation that could
// drift; and the pixel's accumulated radiance and AOVs, averaged exactly as Accumulation::to_film
// averages them, so they are the numbers `relief render --aov ...` writes to its EXR.
#pragma once

#include <cstdint>
#include <string>

#include "relief/film/accumulation.h"
#include "relief/render/accel.h"
#include "relief/render/shading_point.h"
#include "relief/scene/scene.h"

namespace relief {

struct PixelInspection {
  int x = 0, y = 0;  // full-resolution pixel, (0, 0) top left

  // --- The centre ray (valid when hit) ---
  bool hit = false;
  std::string mesh, primitive, material;  // names; primitive: the glTF primitive's index within its mesh
  uint32_t triangle = 0;
  Vec3f barycentrics;   // of the triangle's corners 0, 1, 2
  Vec3f position;
  bool front_face = true;
  Vec2f uv;             // in the UV set of the tangent frame (the normal map's)
  float uv_footprint = 0;  // the longer UV differential of the ray's footprint (0: none)
  float mip_level = 0;     // texture_lod of the normal map (else of the base colour texture; 0 without)
  Vec3f normal, tangent, bitangent;  // N (interpolated), T (Gram-Schmidt), B = sign·cross(N, T): front side
  float sign = 1;
  bool normal_map = false;
  Vec4f normal_texel;   // the filtered normal-map lookup
  Vec3f normal_decoded; // tangent space, convention and scale applied
  bool normal_y_down = false;
  float normal_scale = 1;
  Vec3f shading_normal;  // on the viewer's side (ShadingTrace::shading_normal)
  bool repaired = false;
  Vec3f geometric_normal;  // as the triangle is wound (front side)

  // --- The accumulation ---
  uint32_t samples = 0;
  Vec3f radiance;
  Vec3f aov_normal, aov_geometric_normal, aov_tangent, aov_bitangent, aov_albedo;
  Vec2f aov_uv;
  float aov_depth = 0;
};

// The centre-ray fields of pixel (x, y) of a width x height image seen by `camera`.
void trace_pixel_centre(const Scene& scene, const Accel& accel, const Camera& camera, int width, int height,
                        const ShadingOptions& options, PixelInspection& out);

// The accumulated fields from `acc`, which may be smaller than the full_width x full_height image
// (a preview): the pixel of `acc` that covers (x, y). `acc.aov_kinds` must hold every AOV.
void read_accumulated_pixel(const Accumulation& acc, int full_width, int full_height, PixelInspection& out);

// docs/view_api.md's inspect object (floats %.9g; centre-ray fields null on a miss).
std::string pixel_inspection_json(const PixelInspection& p);

}  // namespace relief
