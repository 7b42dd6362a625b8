#include "relief/render/path_tracer.h"

#include <cmath>

#include "relief/render/ray_offset.h"
#include "relief/texture/ray_footprint.h"

namespace relief {

namespace {

float power_heuristic(float pdf_a, float pdf_b) {
  float a = pdf_a * pdf_a, b = pdf_b * pdf_b;
  return a + b > 0 ? a / (a + b) : 0.f;
}

bool finite_nonneg(Vec3f v) { return is_finite(v) && v.x >= 0 && v.y >= 0 && v.z >= 0; }

}  // namespace

Vec3f PathTracer::radiance(const Ray& camera_ray, Rng& rng, FirstHit* first, uint64_t* rays) const {
  Vec3f L(0.f), beta(1.f);
  Ray ray = camera_ray;
  float prev_bsdf_pdf = 0;   // solid-angle pdf of the BSDF sample that made `ray`
  bool prev_was_camera = true;
  Vec3f prev_p;              // the vertex `ray` left from
  RayCone cone{settings_.camera_footprint_width, settings_.camera_footprint_spread};

  for (int bounce = 0;; ++bounce) {
    RayHit rh = accel_.intersect(ray);
    ++*rays;
    if (!rh.hit) {
      // Environment seen by the camera or reached by a BSDF sample (weighted against light sampling).
      Vec3f le = lights_.environment().radiance(ray.dir);
      if (!is_black(le)) {
        float w = prev_was_camera ? 1.f : power_heuristic(prev_bsdf_pdf, lights_.pdf_environment(ray.dir));
        L += beta * le * w;
      }
      break;
    }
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
      if (!prev_was_camera) w = power_heuristic(prev_bsdf_pdf, lights_.pdf_emitter(rh.mesh, rh.triangle, prev_p, sp.p));
      L += beta * sp.emission * w;
    }
    if (bounce >= settings_.max_depth) break;

    const Vec3f wo_local = sp.frame.to_local(wo);
    // Offsets go along the geometric normal, to the side the new ray leaves toward.
    const Vec3f origin_front = offset_ray_origin(sp.p, sp.p_error, sp.ng);

    // --- Next-event estimation ---
    LightSample ls;
    float u_sel = rng.uniform();
    Vec2f u_light{rng.uniform(), rng.uniform()};
    if (lights_.sample(sp.p, u_sel, u_light, &ls) && !is_black(ls.radiance)) {
      // No light leaks: a direction below the geometric surface, on the side being shaded, carries
      // no light even when the shading normal says it would.
      if (dot(ls.wi, sp.ng) > 0) {
        Vec3f wi_local = sp.frame.to_local(ls.wi);
        Vec3f f = bsdf_eval(sp.bsdf, wo_local, wi_local);
        if (!is_black(f)) {
          Ray shadow{origin_front, ls.wi, std::isinf(ls.distance) ? INFINITY : ls.distance * (1.f - 1e-4f)};
          ++*rays;
          if (!accel_.occluded(shadow)) {
            float cos_i = std::fabs(wi_local.z);
            float w = ls.delta ? 1.f : power_heuristic(ls.pdf, bsdf_pdf(sp.bsdf, wo_local, wi_local));
            Vec3f contrib = beta * f * ls.radiance * (cos_i * w / ls.pdf);
            if (finite_nonneg(contrib)) L += contrib;
          }
        }
      }
    }

    // --- BSDF sampling for the next vertex ---
    Vec3f u_bsdf{rng.uniform(), rng.uniform(), rng.uniform()};
    std::optional<BsdfSample> bs = bsdf_sample(sp.bsdf, wo_local, u_bsdf);
    if (!bs || !(bs->pdf > 0)) break;
    Vec3f wi = sp.frame.to_world(bs->wi);
    if (dot(wi, sp.ng) <= 0) break;  // below the geometric surface: the path carries nothing
    beta *= bs->value;
    if (!finite_nonneg(beta) || is_black(beta)) break;
    prev_bsdf_pdf = bs->pdf;
    prev_was_camera = false;
    prev_p = sp.p;
    ray = Ray{origin_front, normalize(wi), INFINITY};
    cone = RayCone{footprint, cone.spread + ggx_alpha(sp.bsdf.roughness)};  // rough lobes spread the path

    // Russian roulette (after 3 bounces): survive with probability max(β), at most 0.95.
    if (bounce >= 3) {
      float q = std::min(0.95f, max_component(beta));
      if (rng.uniform() >= q) break;
      beta = beta / q;
    }
  }
  return L;
}

}  // namespace relief
