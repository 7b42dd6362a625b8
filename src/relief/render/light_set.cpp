#include "relief/render/light_set.h"

#include <cmath>

#include "relief/render/shading_point.h"

namespace relief {

LightSet::LightSet(const Scene& scene) : scene_(scene), environment_(scene.environment) {
  std::vector<float> weights;
  emitter_index_offset_.assign(scene.meshes.size(), -1);
  for (uint32_t mi = 0; mi < scene.meshes.size(); ++mi) {
    const Mesh& m = scene.meshes[mi];
    const Material& mat = scene.materials[m.material];
    if (!mat.emits()) continue;
    emitter_index_offset_[mi] = static_cast<int>(emitters_.size());
    for (uint32_t t = 0; t < m.triangle_count(); ++t) {
      Vec3f p0 = m.positions[m.indices[3 * t]], p1 = m.positions[m.indices[3 * t + 1]],
            p2 = m.positions[m.indices[3 * t + 2]];
      float area = 0.5f * length(cross(p1 - p0, p2 - p0));
      emitters_.push_back({mi, t, area});
      weights.push_back(area * luminance(mat.emissive));
    }
  }
  if (!emitters_.empty()) emitter_distribution_ = Distribution1D(weights);
  source_count_ = (environment_.present() ? 1 : 0) + int(scene.lights.size()) + (emitters_.empty() ? 0 : 1);
}

bool LightSet::sample(Vec3f p, float u_select, Vec2f u, LightSample* out) const {
  if (source_count_ == 0) return false;
  int source = std::min(int(u_select * source_count_), source_count_ - 1);
  const float sel = selection_pdf();
  // Order of sources: environment, punctual lights, emissive triangles.
  if (environment_.present()) {
    if (source == 0) {
      float pdf;
      Vec3f radiance;
      out->wi = environment_.sample(u, &radiance, &pdf);
      if (!(pdf > 0)) return false;
      out->distance = INFINITY;
      out->radiance = radiance;
      out->pdf = pdf * sel;
      out->delta = false;
      return true;
    }
    --source;
  }
  if (source < int(scene_.lights.size())) {
    // KHR_lights_punctual: point and spot intensity in candela (lm/sr), directional in lux (lm/m²).
    const PunctualLight& l = scene_.lights[source];
    out->delta = true;
    out->pdf = sel;
    if (l.type == PunctualLight::Type::Directional) {
      out->wi = -l.direction;
      out->distance = INFINITY;
      out->radiance = l.color * l.intensity;
      return true;
    }
    Vec3f d = l.position - p;
    float d2 = dot(d, d);
    if (!(d2 > 0)) return false;
    float dist = std::sqrt(d2);
    out->wi = d / dist;
    out->distance = dist;
    float falloff = 1.f / d2;
    if (l.range > 0) {
      // The extension's recommended window: clamp(1 - (d / range)^4, 0, 1) / d².
      float r = dist / l.range;
      falloff *= std::clamp(1.f - r * r * r * r, 0.f, 1.f);
    }
    if (l.type == PunctualLight::Type::Spot) {
      // Extension spec, "Spot": smooth angular attenuation between the outer and inner cone.
      float cos_outer = std::cos(l.outer_cone), cos_inner = std::cos(l.inner_cone);
      float cd = dot(l.direction, -out->wi);
      float t = std::clamp((cd - cos_outer) / std::max(cos_inner - cos_outer, 1e-4f), 0.f, 1.f);
      falloff *= t * t;
    }
    out->radiance = l.color * (l.intensity * falloff);
    return falloff > 0;
  }
  // Emissive triangle: pick by power, then a uniform point on it.
  float mass;
  int e = emitter_distribution_.sample(u_select * source_count_ - std::floor(u_select * source_count_), &mass);
  if (e < 0) return false;
  const Emitter& em = emitters_[e];
  const Mesh& m = scene_.meshes[em.mesh];
  const uint32_t i0 = m.indices[3 * em.triangle], i1 = m.indices[3 * em.triangle + 1], i2 = m.indices[3 * em.triangle + 2];
  Vec2f b = sample_uniform_triangle(u);
  float b0 = b.x, b1 = b.y, b2 = 1 - b.x - b.y;
  Vec3f q = m.positions[i0] * b0 + m.positions[i1] * b1 + m.positions[i2] * b2;
  const Vec3f ng = m.geometric_normal(em.triangle);
  Vec3f d = q - p;
  float d2 = dot(d, d);
  if (!(d2 > 0) || !(em.area > 0)) return false;
  float dist = std::sqrt(d2);
  Vec3f wi = d / dist;
  const Material& mat = scene_.materials[m.material];
  float cos_l = dot(ng, -wi);
  if (cos_l <= 0 && !mat.double_sided) return false;  // the light's back faces p
  cos_l = std::fabs(cos_l);
  if (cos_l < 1e-7f) return false;
  Vec2f uv[2];
  if (!m.uv0.empty()) uv[0] = m.uv0[i0] * b0 + m.uv0[i1] * b1 + m.uv0[i2] * b2;
  if (!m.uv1.empty()) uv[1] = m.uv1[i0] * b0 + m.uv1[i1] * b1 + m.uv1[i2] * b2;
  out->wi = wi;
  out->distance = dist;
  out->radiance = material_emission(scene_, mat, uv);
  out->pdf = sel * mass / em.area * d2 / cos_l;  // area density → solid angle
  out->delta = false;
  return true;
}

float LightSet::pdf_emitter(uint32_t mesh, uint32_t triangle, Vec3f p, Vec3f hit_p) const {
  if (emitters_.empty() || emitter_index_offset_[mesh] < 0) return 0;
  int e = emitter_index_offset_[mesh] + int(triangle);
  const Emitter& em = emitters_[e];
  const Mesh& m = scene_.meshes[mesh];
  const Vec3f ng = m.geometric_normal(triangle);
  Vec3f d = hit_p - p;
  float d2 = dot(d, d);
  float cos_l = std::fabs(dot(ng, normalize(d)));
  if (!(cos_l > 1e-7f) || !(em.area > 0)) return 0;
  return selection_pdf() * emitter_distribution_.pdf(e) / em.area * d2 / cos_l;
}

float LightSet::pdf_environment(Vec3f dir) const {
  if (!environment_.present()) return 0;
  return selection_pdf() * environment_.pdf(dir);
}

}  // namespace relief
