// The glTF BSDF together with the shading-normal mode that decides how the shading normal acts on
// it (shading_normal_mode.h): ShadingNormalModel is what a shading point knows about its normals. The one interface the path tracer uses for evaluation,
// pdf and sampling; it dispatches on the mode with a switch (no virtual calls).
//
// Frames: for matte and schussler, the local frame is that of the unperturbed (interpolated, repaired)
// surface normal and `micro` holds the perturbed normal in it; for flip, chiang and estevez it is
// the frame of the repaired shading normal, and `ng` is the geometric normal in it.
#pragma once

#include <optional>

#include "relief/shading/bsdf.h"
#include "relief/shading/microfacet_normal_mapping.h"
#include "relief/shading/shading_normal_mode.h"

namespace relief {

struct ShadingNormalModel {
  ShadingNormalMode mode = kDefaultShadingNormalMode;
  MicrofacetSurface micro;  // matte and schussler modes (uses_microsurface)
  Vec3f ng{0, 0, 1};        // chiang, estevez: unit geometric normal (viewer's side) in the local frame
};

// f(wo, wi) (no cosine) and the solid-angle density with which surface_bsdf_sample draws wi's
// continuous part.
Vec3f surface_bsdf_eval_pdf(const BsdfParams& p, const ShadingNormalModel& m, Vec3f wo, Vec3f wi, float* pdf);
// u: lobe + direction numbers; u_walk: the microfacet walk's two numbers (unused by other modes);
// u_layer: the layer choice of a layered material (layered_bsdf.h; unused without layers).
std::optional<BsdfSample> surface_bsdf_sample(const BsdfParams& p, const ShadingNormalModel& m, Vec3f wo, Vec3f u, Vec2f u_walk,
                                              float u_layer = 0.f);

// The surface BSDF seen from one wo: what the two calls above compute from (p, m, wo) alone (the
// material's lobes, wo's view, the microfacet walk's branches), made once for a vertex where the
// path tracer both evaluates (the light sample) and samples. p and m must outlive it. The two
// calls below give the results of the two above, bit for bit.
struct SurfaceBsdfView {
  const BsdfParams* p;
  const ShadingNormalModel* m;
  MicrofacetView v;  // matte, schussler and flip (flip: as for a flat microsurface, the plain BSDF)
  bool layered = false;  // p->layers.any(), decided once per view (layered_bsdf.h)
};
SurfaceBsdfView surface_bsdf_view(const BsdfParams& p, const ShadingNormalModel& m, Vec3f wo);
Vec3f surface_bsdf_eval_pdf(const SurfaceBsdfView& b, Vec3f wi, float* pdf);
std::optional<BsdfSample> surface_bsdf_sample(const SurfaceBsdfView& b, Vec3f u, Vec2f u_walk, float u_layer = 0.f);

}  // namespace relief
