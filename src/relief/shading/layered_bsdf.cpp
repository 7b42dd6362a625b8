#include "relief/shading/layered_bsdf.h"

namespace relief {

// SKELETON (this session's merge point): the layers are added by the lobes' own files.
Vec3f layered_bsdf_eval_pdf(const SurfaceBsdfView& b, Vec3f wi, float* pdf) { return base_surface_bsdf_eval_pdf(b, wi, pdf); }

std::optional<BsdfSample> layered_bsdf_sample(const SurfaceBsdfView& b, Vec3f u, Vec2f u_walk, float /*u_layer*/) {
  return base_surface_bsdf_sample(b, u, u_walk);
}

}  // namespace relief
