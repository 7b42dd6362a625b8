// Alpha coverage (glTF 2.0 §3.9.4 "Alpha Coverage") as Embree 3 intersection and occlusion filter
// functions: where a MASK or BLEND surface is absent, a ray goes on through it as if it were not
// there, for every ray the path tracer traces (camera, bounce and shadow rays alike), decided at
// the hit before Embree accepts it. Geometries of opaque materials get no filter, so opaque scenes
// trace exactly as before.
//
//   alpha = baseColorFactor.a × baseColorTexture.a × COLOR_0.a
//
// The texture's alpha is read at mip level 0 (bilinear, the texture's wrap modes and
// KHR_texture_transform): the filter has no ray footprint, and level 0 keeps the coverage that
// pixel sampling averages exactly (a prefiltered alpha under a MASK cutoff shrinks cut-outs with
// distance; the shading's base colour is still mip-filtered as before).
//
// MASK: the surface is present where alpha >= alphaCutoff, absent elsewhere.
// BLEND: stochastic transparency (Enderton, Sintorn, Shirley & Luebke 2010, "Stochastic
// Transparency", I3D: a surface of opacity α covers a sample with probability α); the ray passes
// a hit with probability 1 − α, so on average it carries (1 − α) of what lies behind and α of the
// surface, glTF's "over" blend. The number
// compared with α is a hash of the ray's coverage key (a sampler dimension of its own per ray,
// sampling/sampler.h: sample_dim::coverage, drawn only in scenes with BLEND surfaces, so it is
// deterministic per (seed, pixel, sample) and other scenes' layouts are untouched) and of the
// hit's identity (geometry, instance, primitive, barycentrics' bits). Hashing the hit, rather than
// using the key alone, makes each surface a ray crosses an independent trial (two α = 0.5 layers
// pass 25 %, not 50 %), and the same hit met twice in one walk (Embree may test a primitive in two
// leaves) gets the same answer. Shadow rays are decided the same way, with a key of their own, not
// weighted by 1 − α: an occlusion query stops at its first kept hit (Embree's any-hit walk), so it
// costs no more than an opaque one and needs no change to the path tracer; the weighted form would
// have to visit every hit along the segment.
#pragma once

#include <embree3/rtcore.h>

#include <bit>
#include <cstdint>
#include <vector>

#include "relief/lights/light_set.h"
#include "relief/render/accel.h"
#include "relief/sampling/sampler.h"
#include "relief/scene/scene.h"

namespace relief {

// The surface's alpha at barycentrics (b1, b2) of a triangle of mesh m (object space for an
// instanced mesh, which is where its UVs and colours live).
float surface_alpha(const Scene& scene, const Mesh& m, const Material& mat, uint32_t triangle, float b1, float b2);

// Whether a mesh needs the coverage filter: MASK or BLEND, and an alpha that can make the surface
// absent somewhere (a constant alpha at or above the cutoff, MASK, or of 1, BLEND, cannot).
bool needs_coverage_filter(const Scene& scene, const Mesh& m, const Material& mat);

// The coverage of the point a light sample chose on an emissive triangle (ls.mesh >= 0), seen from
// shading point p: MASK 0 or 1, BLEND its alpha in [0, 1], otherwise 1. The light set samples
// emitters without regard to coverage, while rays that reach them are filtered; next-event
// estimation weights its sample by this so that both estimate the same covered emission (BLEND:
// in expectation, the filter's pass probability being 1 − alpha).
float light_sample_coverage(const Scene& scene, const LightSample& ls, Vec3f p);

// BLEND's uniform number in [0, 1) for one hit of one ray.
float blend_coverage_number(uint32_t key, unsigned geom, unsigned inst, unsigned prim, float u, float v);

// Embree's intersect context with each ray's coverage key (index: the ray's RTCRay id, which Accel
// sets to the ray's lane in a packet, 0 for a single ray). Embree hands the filter the pointer it
// was given, so the keys travel with the query.
struct CoverageContext {
  RTCIntersectContext embree;  // first: &embree is a CoverageContext*
  uint32_t keys[Accel::kPacketSize] = {};
};

// The filters of one Accel: per mesh, what the filter reads (its user data pointer).
class AlphaCoverage {
 public:
  explicit AlphaCoverage(const Scene& scene);
  // Installs the filters on mesh `index`'s triangle geometry when it needs them (before commit).
  void attach(RTCGeometry geom, unsigned index) const;
  bool any() const { return any_; }  // some mesh is filtered
  bool stochastic() const { return stochastic_; }  // some filtered surface is BLEND: keys matter

  struct Surface {
    const Scene* scene = nullptr;
    const Mesh* mesh = nullptr;
    const Material* material = nullptr;  // null: no filter
  };

 private:
  std::vector<Surface> surfaces_;  // by mesh index
  bool any_ = false, stochastic_ = false;
};

// The coverage key of one ray, from sampler dimension `dim` (sample_dim::coverage or
// shadow_coverage): the number's bits. Drawn only when the scene has BLEND surfaces (0 otherwise).
template <PixelSampler S>
uint32_t draw_coverage_key(const Accel& accel, S& sampler, uint32_t dim) {
  return accel.stochastic_coverage() ? std::bit_cast<uint32_t>(sampler.get_1d(dim)) : 0u;
}

}  // namespace relief
