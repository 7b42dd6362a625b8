#include "relief/shading/surface_bsdf.h"

#include <cmath>

#include "relief/shading/layered_bsdf.h"
#include "relief/shading/matte_normal_mapping.h"
#include "relief/shading/shadow_terminator.h"

namespace relief {

namespace {

// flip + a shadowing term: chiang scales the diffuse lobe only, estevez the whole BSDF.
Vec3f shadowed_eval_pdf(const BsdfParams& p, const ShadingNormalModel& m, Vec3f wo, Vec3f wi, float* pdf) {
  if (m.mode == ShadingNormalMode::Chiang) {
    Vec3f diffuse;
    const Vec3f f = bsdf_eval_pdf_diffuse(p, wo, wi, pdf, &diffuse);
    if (is_black(diffuse)) return f;
    return f - diffuse * (1.f - chiang_shadowing(m.ng, wi));
  }
  return bsdf_eval_pdf(p, wo, wi, pdf) * estevez_shadowing(m.ng, wi);
}

}  // namespace

namespace {
const MicrofacetSurface kFlatSurface{};  // flip: the plain BSDF, as on a flat microsurface
}  // namespace

SurfaceBsdfView surface_bsdf_view(const BsdfParams& p, const ShadingNormalModel& m, Vec3f wo) {
  // Flip is the plain BSDF, as for a flat microsurface; chiang and estevez use wo only.
  const MicrofacetSurface& s = uses_microsurface(m.mode) ? m.micro : kFlatSurface;
  return {&p, &m, MicrofacetView(p, s, wo), p.layers.any()};
}

namespace {

// The base through the mode, inlined into both its callers (the plain path below and the layered
// BSDF's base_surface_bsdf_*), so that materials without layers pay no extra call.
[[gnu::always_inline]] inline Vec3f base_eval_pdf(const SurfaceBsdfView& b, Vec3f wi, float* pdf) {
  const BsdfParams& p = *b.p;
  const ShadingNormalModel& m = *b.m;
  switch (m.mode) {
    case ShadingNormalMode::Matte: return matte_eval_pdf(p, m.micro, b.v, wi, pdf);
    case ShadingNormalMode::Schussler: return microfacet_eval_pdf(p, m.micro, b.v, wi, pdf);
    case ShadingNormalMode::Flip: return bsdf_eval_pdf(p, b.v.l, b.v.o, bsdf_dir(b.v.l, wi), pdf);
    case ShadingNormalMode::Chiang:
    case ShadingNormalMode::Estevez: return shadowed_eval_pdf(p, m, b.v.wo, wi, pdf);
  }
  *pdf = 0.f;
  return Vec3f(0.f);
}

[[gnu::always_inline]] inline std::optional<BsdfSample> base_sample(const SurfaceBsdfView& b, Vec3f u, Vec2f u_walk) {
  const BsdfParams& p = *b.p;
  const ShadingNormalModel& m = *b.m;
  switch (m.mode) {
    case ShadingNormalMode::Matte: return matte_sample(p, m.micro, b.v, u, u_walk);
    case ShadingNormalMode::Schussler: return microfacet_sample(p, m.micro, b.v, u, u_walk);
    case ShadingNormalMode::Flip: return bsdf_sample(p, b.v.l, b.v.o, u);
    case ShadingNormalMode::Chiang:
    case ShadingNormalMode::Estevez: {
      const Vec3f wo = b.v.wo;
      std::optional<BsdfSample> s = bsdf_sample(p, wo, u);
      if (!s) return s;
      // Same direction and pdf; the value carries the shadowing term.
      float pdf = 0.f;
      const Vec3f f = shadowed_eval_pdf(p, m, wo, s->wi, &pdf);
      s->value = f * (s->wi.z / s->pdf);
      return s;
    }
  }
  return std::nullopt;
}

}  // namespace

Vec3f base_surface_bsdf_eval_pdf(const SurfaceBsdfView& b, Vec3f wi, float* pdf) { return base_eval_pdf(b, wi, pdf); }

std::optional<BsdfSample> base_surface_bsdf_sample(const SurfaceBsdfView& b, Vec3f u, Vec2f u_walk) {
  return base_sample(b, u, u_walk);
}

Vec3f surface_bsdf_eval_pdf(const SurfaceBsdfView& b, Vec3f wi, float* pdf) {
  if (b.layered) [[unlikely]] return layered_bsdf_eval_pdf(b, wi, pdf);
  return base_eval_pdf(b, wi, pdf);
}

std::optional<BsdfSample> surface_bsdf_sample(const SurfaceBsdfView& b, Vec3f u, Vec2f u_walk, float u_layer) {
  if (b.layered) [[unlikely]] return layered_bsdf_sample(b, u, u_walk, u_layer);
  return base_sample(b, u, u_walk);
}

Vec3f surface_bsdf_eval_pdf(const BsdfParams& p, const ShadingNormalModel& m, Vec3f wo, Vec3f wi, float* pdf) {
  return surface_bsdf_eval_pdf(surface_bsdf_view(p, m, wo), wi, pdf);
}

std::optional<BsdfSample> surface_bsdf_sample(const BsdfParams& p, const ShadingNormalModel& m, Vec3f wo, Vec3f u, Vec2f u_walk,
                                              float u_layer) {
  return surface_bsdf_sample(surface_bsdf_view(p, m, wo), u, u_walk, u_layer);
}

}  // namespace relief
