#include "relief/shading/layered_bsdf.h"

#include "relief/shading/dielectric_btdf.h"

namespace relief {

// SKELETON (this session's merge point): the layers are added by the lobes' own files.
Vec3f layered_bsdf_eval_pdf(const SurfaceBsdfView& b, Vec3f wi, float* pdf) {
  // --- D: transmission (KHR_materials_transmission, _diffuse_transmission): the dielectric base
  // with its lobes below the surface, in place of the plain base (dielectric_btdf.h) ---
  if (bsdf_transmits(*b.p)) return dielectric_base_eval_pdf(b, wi, pdf);
  // --- end D ---
  return base_surface_bsdf_eval_pdf(b, wi, pdf);
}

std::optional<BsdfSample> layered_bsdf_sample(const SurfaceBsdfView& b, Vec3f u, Vec2f u_walk, float u_layer) {
  // --- D: transmission (as above; u_layer, rescaled by the composite once it has layers above
  // the base, chooses among base, btdf and diffuse transmission) ---
  if (bsdf_transmits(*b.p)) return dielectric_base_sample(b, u, u_walk, u_layer);
  // --- end D ---
  return base_surface_bsdf_sample(b, u, u_walk);
}

}  // namespace relief
