// The layered glTF BSDF: the metallic-roughness base (through the shading-normal mode,
// surface_bsdf.h) under a sheen and a clearcoat, with the dielectric base's transmission lobes,
// for shading points whose BsdfParams::layers has any layer (bsdf_layers.h). surface_bsdf_* call
// these instead of the plain base when p.layers.any(); a material without layers never gets here.
//
// Layering follows the glTF material structure (glTF 2.0 Appendix B and the KHR_materials_* texts:
// clearcoat over sheen over base, each upper layer attenuating what lies under it by its
// directional albedo or Fresnel).
#pragma once

#include <optional>

#include "relief/shading/surface_bsdf.h"

namespace relief {

// f(wo, wi) (no cosine) and the solid-angle pdf of layered_bsdf_sample; wi may lie below the
// shading horizon where the material transmits.
Vec3f layered_bsdf_eval_pdf(const SurfaceBsdfView& b, Vec3f wi, float* pdf);
// u, u_walk: as surface_bsdf_sample; u_layer: one more number in [0, 1) that chooses the layer
// (the path tracer draws it from sample_dim::bsdf_lobe only at layered shading points).
std::optional<BsdfSample> layered_bsdf_sample(const SurfaceBsdfView& b, Vec3f u, Vec2f u_walk, float u_layer);

// The base alone (the plain BSDF through the shading-normal mode), for the layers to build on.
Vec3f base_surface_bsdf_eval_pdf(const SurfaceBsdfView& b, Vec3f wi, float* pdf);
std::optional<BsdfSample> base_surface_bsdf_sample(const SurfaceBsdfView& b, Vec3f u, Vec2f u_walk);

}  // namespace relief
