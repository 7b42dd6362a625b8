// The clearcoat lobe of KHR_materials_clearcoat: a GGX dielectric coat (IOR 1.5, F0 = 0.04) with
// its own roughness and its own normal (clearcoatNormalTexture), in the local shading frame of
// bsdf.h. The lobe is the glTF specular_brdf without Fresnel, D G2 / (4 |wo·nc| |wi·nc|) (glTF 2.0
// Appendix B; the extension's "Clearcoat BRDF"), in the frame of the coat normal nc; the Fresnel
// weight that mixes it over the base is the layering's (layered_bsdf.cpp, clearcoat_fresnel).
//
// Valid reflection: as the flip mode does for the base, a direction below the coat normal's horizon
// (or below the local frame's) gets nothing: no value and no density.
#pragma once

#include <optional>

#include "relief/math/frame.h"
#include "relief/shading/bsdf.h"

namespace relief {

// Schlick's Fresnel of the coat at cos θ to its normal: 0.04 + (1 - 0.04) (1 - |cos θ|)^5, the
// extension's clearcoat_fresnel (cos θ outside [0, 1] is clamped).
float clearcoat_fresnel(float cos_theta);

// The coat seen from one wo: what evaluation and sampling share.
struct ClearcoatLobe {
  Frame frame;          // around nc, in local-frame coordinates
  Vec3f wo{0, 0, 1};    // wo in the coat frame
  float alpha = 1, alpha2 = 1;
  float smith_o = 1;    // ggx_smith_root(wo, α²)
  float g1_o = 0;       // GGX G1(wo)
  bool valid = false;   // wo above the coat's and the local frame's horizons
};
// c.normal must be unit with c.normal.z > 0 (shading_point lifts it).
ClearcoatLobe clearcoat_lobe(const ClearcoatParams& c, Vec3f wo);

// D G2 / (4 |wo·nc| |wi·nc|) (no Fresnel, no cosine) and, in *pdf, the density with which
// clearcoat_sample draws wi: GGX visible normals (Heitz 2018, eq. 17) times the reflection
// Jacobian 1 / (4 wo·h) (Walter et al. 2007, eq. 14).
float clearcoat_eval_pdf(const ClearcoatLobe& l, Vec3f wi, float* pdf);
// A direction by visible-normal sampling of the coat's GGX (Heitz 2018); none where the
// reflected direction falls below either horizon. u in [0, 1)².
std::optional<Vec3f> clearcoat_sample(const ClearcoatLobe& l, Vec2f u);

}  // namespace relief
