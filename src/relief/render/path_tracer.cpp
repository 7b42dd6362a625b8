#include "relief/render/path_tracer.h"

#include <cmath>

#include "relief/sampling/independent_sampler.h"
#include "relief/render/ray_offset.h"
#include "relief/render/transmission_path.h"
#include "relief/sampling/zsobol_sampler.h"
#include "relief/shading/dielectric_btdf.h"
#include "relief/shading/terminator_offset.h"
#include "relief/texture/ray_footprint.h"

namespace relief {

namespace {

float power_heuristic(float pdf_a, float pdf_b) {
  float a = pdf_a * pdf_a, b = pdf_b * pdf_b;
  return a + b > 0 ? a / (a + b) : 0.f;
}

bool finite_nonneg(Vec3f v) { return is_finite(v) && v.x >= 0 && v.y >= 0 && v.z >= 0; }

// The shadow ray from `origin`, a point moved off the shading point p (the terminator offset lifts
// it by up to ~1e-3 of a triangle's size), to the light point p + wi·distance: re-aimed at that
// point and ending 1e-4 of the way short of it. Keeping wi and the distance from p instead would
// let the segment overshoot by the lift's component along wi (often ten times the 1e-4 margin) and
// hit the emitter itself, which then counts as its own occluder: smooth meshes went dark under
// area lights. Infinite lights (distance ∞) keep wi: there is nothing to overshoot.
Ray shadow_ray_to_light(Vec3f origin, Vec3f p, const LightSample& ls) {
  if (std::isinf(ls.distance)) return Ray{origin, ls.wi, INFINITY};
  const Vec3f d = p + ls.wi * ls.distance - origin;
  const float len = length(d);
  if (!(len > 0)) return Ray{origin, ls.wi, 0.f};
  return Ray{origin, d / len, len * (1.f - 1e-4f)};
}

// terminator_offset_point for a hit on an instanced mesh: the triangle's corners and vertex normals
// in world space (the normals negated for the back, as the indexed version does).
Vec3f instanced_terminator_point(const SurfaceHit& hit, const RayHit& rh, Vec3f p) {
  Vec3f pos[3], nrm[3];
  hit_corners(hit, pos);
  hit_corner_normals(hit, nrm);
  if (!hit.front_face)
    for (Vec3f& n : nrm) n = -n;
  return terminator_offset_point(p, pos, nrm, 1.f - rh.b1 - rh.b2, rh.b1, rh.b2);
}

}  // namespace

template <PixelSampler S>
Vec3f PathTracer::radiance(const Ray& camera_ray, const RayHit& camera_hit, S& sampler, FirstHit* first,
                           uint64_t* rays) const {
  Vec3f L(0.f), beta(1.f);
  Ray ray = camera_ray;
  float prev_bsdf_pdf = 0;   // solid-angle pdf of the BSDF sample that made `ray`
  bool prev_was_camera = true;
  Vec3f prev_p;              // the vertex `ray` left from
  Vec3f prev_ng;             // its oriented geometric normal (the light tree's receiver normal)
  bool prev_bsdf_exact = true;  // its BSDF was sampled nearly exactly (LightSet::sample's bsdf_exact)
  RayCone cone{settings_.camera_footprint_width, settings_.camera_footprint_spread};
  PathMedium medium;         // inside a closed transmissive volume (render/transmission_path.h)

  for (int bounce = 0;; ++bounce) {
    const RayHit rh =
        bounce == 0 ? camera_hit : accel_.intersect(ray, draw_coverage_key(accel_, sampler, sample_dim::coverage(bounce)));
    ++*rays;
    if (!rh.hit) {
      // Environment seen by the camera or reached by a BSDF sample (weighted against light sampling).
      float env_pdf = 0;
      const Vec3f le = lights_.environment_radiance(ray.dir, prev_ng, prev_bsdf_exact, prev_was_camera ? nullptr : &env_pdf);
      if (!is_black(le)) {
        float w = prev_was_camera ? 1.f : power_heuristic(prev_bsdf_pdf, env_pdf);
        L += beta * le * w;
      }
      break;
    }
    if (medium.inside) beta *= medium_transmittance(medium, rh.t);  // Beer–Lambert along the segment
    const SurfaceHit hit = make_surface_hit(scene_, ray, rh);
    const Vec3f wo = -ray.dir;
    const float footprint = cone.width_at(rh.t);
    const ShadingPoint sp = make_shading_point(scene_, hit, wo, settings_.shading, footprint, bounce == 0);
    if (first && bounce == 0) {
      first->hit = true;
      first->normal = sp.normal_aov;
      first->geometric_normal = sp.ng;
      first->tangent = sp.tangent_aov;
      first->bitangent = sp.bitangent_aov;
      first->albedo = sp.bsdf.base_color;
      first->uv = sp.uv0;
      first->depth = rh.t;
    }

    // Emission reached by the camera or a BSDF sample.
    if (!is_black(sp.emission)) {
      float w = 1;
      if (!prev_was_camera) w = power_heuristic(prev_bsdf_pdf, lights_.pdf_emitter(rh.mesh, rh.triangle, prev_p, prev_ng, sp.p));
      L += beta * sp.emission * w;
    }
    if (bounce >= settings_.max_depth) break;

    const Vec3f wo_local = sp.frame.to_local(wo);
    // The BSDF seen from wo, shared by the light sample's evaluation and the BSDF sample below.
    const SurfaceBsdfView bsdf = surface_bsdf_view(sp.bsdf, sp.normals, wo_local);
    // Offsets go along the geometric normal, to the side the new ray leaves toward.
    const Vec3f origin_front = offset_ray_origin(sp.p, sp.p_error, sp.ng);

    // --- Next-event estimation ---
    LightSample ls;
    // One 2D point both chooses the light and places the sample on it (LightSet::sample).
    const Vec2f u_light = sampler.get_2d(sample_dim::light_point(bounce));
    // The microsurface modes (matte, schussler) sample their BSDF nearly in proportion to f·cos (the walk's density is
    // closed form; measured on nmsphere, its BSDF samples alone carry a constant sky with less
    // noise than with light samples added); the other modes' f has factors (shadowing, the flip
    // repair) that their sampling ignores, and they keep light samples above the horizon.
    const bool bsdf_exact = uses_microsurface(sp.normals.mode);
    // No light leaks: a direction below the geometric surface, on the side being shaded, carries
    // no light even when the shading normal says it would. With the terminator offset, a smooth
    // mesh's surface is the one its vertex normals describe: the light counts above the
    // interpolated normal's horizon too, and the shadow ray (from the lifted point) decides.
    // (The light set is told where below the horizon light counts, so that a constant environment
    // sampled below the horizon only does not make directions this test refuses.)
    const bool smooth = settings_.terminator_offset && !hit.mesh->normals.empty();
    const Vec3f n_smooth = hit.front_face ? hit.n : -hit.n;
    const Vec3f lit_below = smooth ? n_smooth : Vec3f(0.f);
    // A transmitting material is lit from both sides: its light set sees no receiver normal.
    const bool transmits = bsdf_transmits(sp.bsdf);
    const Vec3f receiver_n = transmits ? Vec3f(0.f) : sp.ng;
    if (lights_.sample(sp.p, receiver_n, u_light, &ls, bsdf_exact, &lit_below) && !is_black(ls.radiance)) {
      if (ls.mesh >= 0 && accel_.has_coverage()) ls.radiance *= light_sample_coverage(scene_, ls, sp.p);
      const bool lit_above = dot(ls.wi, sp.ng) > 0 || (smooth && dot(ls.wi, n_smooth) > 0);
      // Through the surface: light below the geometric surface, where the BSDF transmits.
      const bool through = !lit_above && transmits && dot(ls.wi, sp.ng) < 0;
      if (lit_above || through) {
        Vec3f wi_local = sp.frame.to_local(ls.wi);
        float f_pdf = 0;  // bsdf_pdf(wo, wi), computed with f (bit-identical, shares the work)
        Vec3f f = surface_bsdf_eval_pdf(bsdf, wi_local, &f_pdf);
        if (!is_black(f)) {
          const Mesh& m = *hit.mesh;
          const Vec3f origin_shadow =
              smooth ? offset_ray_origin(hit.instance ? instanced_terminator_point(hit, rh, sp.p)
                                                      : terminator_offset_point(m.positions.data(), m.normals.data(),
                                                                                &m.indices[3 * size_t(hit.triangle)],
                                                                                rh.b1, rh.b2, sp.p, hit.front_face),
                                         sp.p_error, sp.ng)
                     : origin_front;
          const Ray shadow = through  ? shadow_ray_to_light(offset_ray_origin(sp.p, sp.p_error, -sp.ng), sp.p, ls)
                             : smooth ? shadow_ray_to_light(origin_shadow, sp.p, ls)
                                      : Ray{origin_shadow, ls.wi, std::isinf(ls.distance) ? INFINITY : ls.distance * (1.f - 1e-4f)};
          ++*rays;
          if (!accel_.occluded(shadow, draw_coverage_key(accel_, sampler, sample_dim::shadow_coverage(bounce)))) {
            float cos_i = std::fabs(wi_local.z);
            // A direction below the geometric surface (lit through the terminator offset) is one
            // BSDF sampling never produces (such BSDF samples end the path): MIS weight 1 where
            // the BSDF is sampled exactly. The other modes keep the power heuristic there: their
            // frame is the mapped normal's, whose cosine can be large in that sliver, and weight 1
            // on a light pdf that is small there made fireflies (flip: noise RMSE x1.9); the
            // weight < 1 loses a sliver's worth of light (0.05 % on nmsphere), as it always did.
            const bool bsdf_reaches = dot(ls.wi, sp.ng) > 0 || through;
            float w = ls.delta || (bsdf_exact && !bsdf_reaches) ? 1.f : power_heuristic(ls.pdf, f_pdf);
            Vec3f contrib = beta * f * ls.radiance * (cos_i * w / ls.pdf);
            // The shadow segment's absorption, in the medium on the light's side.
            if (medium.inside || through) {
              const PathMedium seg = through ? medium_after_crossing(medium, scene_.materials[m.material], hit.front_face) : medium;
              if (seg.inside) contrib *= medium_transmittance(seg, ls.distance);
            }
            if (finite_nonneg(contrib)) L += contrib;
          }
        }
      }
    }

    // --- BSDF sampling for the next vertex ---
    // One 2D point both chooses the lobe and samples the direction (bsdf_sample).
    const Vec2f u_dir = sampler.get_2d(sample_dim::bsdf_direction(bounce));
    const Vec3f u_bsdf{0.f, u_dir.x, u_dir.y};
    // The microfacet walk's numbers are only drawn in the microsurface modes (the other modes' layout is unchanged).
    const Vec2f u_walk = uses_microsurface(sp.normals.mode) && !sp.normals.micro.flat
                             ? sampler.get_2d(sample_dim::shading_walk(bounce))
                             : Vec2f(0.f, 0.f);
    // The layer choice is drawn only where the material has layers (the default layout is unchanged).
    const float u_layer = bsdf.layered ? sampler.get_1d(sample_dim::bsdf_lobe(bounce)) : 0.f;
    std::optional<BsdfSample> bs = surface_bsdf_sample(bsdf, u_bsdf, u_walk, u_layer);
    if (!bs || !(bs->delta || bs->pdf > 0)) break;
    Vec3f wi = sp.frame.to_world(bs->wi);
    // Below the geometric surface for a reflection, above it for a transmission: the path carries
    // nothing (the crossing rule, render/transmission_path.h).
    if (!sample_on_lobe_side(bs->transmitted, dot(wi, sp.ng))) break;
    beta *= bs->value;
    if (!finite_nonneg(beta) || is_black(beta)) break;
    prev_bsdf_pdf = bs->pdf;
    prev_was_camera = bs->delta;  // after a Dirac event, as after the camera, no MIS: weight 1
    prev_p = sp.p;
    prev_ng = receiver_n;
    prev_bsdf_exact = bsdf_exact;
    if (bs->transmitted) {
      // Through the surface: leave from its far side, into the medium behind it.
      medium = medium_after_crossing(medium, scene_.materials[hit.mesh->material], hit.front_face);
      ray = Ray{offset_ray_origin(sp.p, sp.p_error, -sp.ng), normalize(wi), INFINITY};
    } else {
      ray = Ray{origin_front, normalize(wi), INFINITY};
    }
    cone = RayCone{footprint, cone.spread + ggx_alpha(sp.bsdf.roughness)};  // rough lobes spread the path

    // Russian roulette (after 3 bounces): survive with probability max(β), at most 0.95.
    if (bounce >= 3) {
      float q = std::min(0.95f, max_component(beta));
      if (sampler.get_1d(sample_dim::roulette(bounce)) >= q) break;
      beta = beta / q;
    }
  }
  return L;
}

template Vec3f PathTracer::radiance<IndependentSampler>(const Ray&, const RayHit&, IndependentSampler&, FirstHit*,
                                                       uint64_t*) const;
template Vec3f PathTracer::radiance<ZSobolSampler>(const Ray&, const RayHit&, ZSobolSampler&, FirstHit*, uint64_t*) const;

}  // namespace relief
