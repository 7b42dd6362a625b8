#include "relief/lights/light_set.h"

#include <algorithm>
#include <cmath>

#include "relief/math/distribution.h"
#include "relief/scene/material_lookup.h"
#include "relief/lights/spherical_triangle.h"

namespace relief {

namespace {

// Cap on one light's φ, so that sums over any number of lights stay finite in the tree.
constexpr float kMaxPhi = 1e20f;

bool sample_by_solid_angle(float omega) {
  return omega >= kMinSphericalSolidAngle && omega <= kMaxSphericalSolidAngle;
}

}  // namespace

LightSet::LightSet(const Scene& scene, LightSelection selection)
    : scene_(scene), environment_(scene.environment), selection_(selection) {
  // Finite lights and their bounds for the tree. The intensity scale φ is each light's peak
  // luminous intensity (cd): I for point and spot lights, Le·A for a triangle (its intensity along
  // the normal), so that a single light's importance φ·cos/d² is its irradiance bound at a
  // distance. (Flux would rank an isotropic point light 4× below a triangle of the same intensity.)
  std::vector<LightBounds> bounds;
  emitter_index_offset_.assign(scene.meshes.size(), -1);
  for (uint32_t mi = 0; mi < scene.meshes.size(); ++mi) {
    const Mesh& m = scene.meshes[mi];
    const Material& mat = scene.materials[m.material];
    // (The glTF loader flattens emissive meshes: an instanced mesh is never sampled as a light,
    // and its emission, if any, is found by BSDF sampling alone, with MIS weight 1.)
    if (!mat.emits() || m.instanced) continue;
    emitter_index_offset_[mi] = static_cast<int>(finite_.size());
    const float le = luminance(mat.emissive);
    // As material_emission (scene/material_lookup.cpp) decides: only a texture makes the emission
    // vary over the triangle, and only then does sample_triangle need the point's barycentrics.
    const bool textured = mat.emissive_texture.valid() && !is_black(mat.emissive);
    for (uint32_t t = 0; t < m.triangle_count(); ++t) {
      Vec3f p0 = m.vertex(t, 0), p1 = m.vertex(t, 1), p2 = m.vertex(t, 2);
      Vec3f c = cross(p1 - p0, p2 - p0);
      float area = 0.5f * length(c);
      const Vec3f centroid = (p0 + p1 + p2) * (1.f / 3.f);
      const float radius2 = std::max({dot(p0 - centroid, p0 - centroid), dot(p1 - centroid, p1 - centroid), dot(p2 - centroid, p2 - centroid)});
      finite_.push_back({int32_t(mi), t, area, m.geometric_normal(t), textured, centroid, radius2});
      LightBounds b;
      b.box.extend(p0);
      b.box.extend(p1);
      b.box.extend(p2);
      b.axis = normalize(c);
      b.theta_o = mat.double_sided ? kPi : 0.f;  // emits from the front (or both) faces ...
      b.theta_e = 0.5f * kPi;                    // ... with a cosine falloff to the plane
      b.phi = area > 0 ? std::min(le * area, kMaxPhi) : 0.f;
      bounds.push_back(b);
      ++emissive_count_;
    }
  }
  for (uint32_t li = 0; li < scene.lights.size(); ++li) {
    const PunctualLight& l = scene.lights[li];
    if (l.type == PunctualLight::Type::Directional) {
      directional_.push_back(li);
      continue;
    }
    finite_.push_back({-1, li, 0.f, Vec3f(0.f), false, Vec3f(0.f), 0.f});
    LightBounds b;
    b.box.extend(l.position);
    b.phi = std::min(l.intensity * luminance(l.color), kMaxPhi);
    if (l.type == PunctualLight::Type::Spot && length(l.direction) > 0) {
      // Full intensity inside the inner cone, smooth falloff to zero at the outer cone: θ_o = inner,
      // θ_e = outer − inner, widened by 1e-3 rad so that rounding never culls a lit direction.
      float inner = std::clamp(std::min(l.inner_cone, l.outer_cone), 0.f, kPi);
      b.axis = normalize(l.direction);
      b.theta_o = inner;
      b.theta_e = std::min(std::max(l.outer_cone - inner, 0.f) + 1e-3f, 0.5f * kPi);
    } else {
      b.theta_o = kPi;  // every direction
      b.theta_e = 0.5f * kPi;
    }
    bounds.push_back(b);
  }
  std::vector<float> power;
  if (selection_ == LightSelection::Power) {
    power.resize(bounds.size());
    for (size_t i = 0; i < bounds.size(); ++i) power[i] = bounds[i].phi;
  }
  tree_ = LightTree(std::move(bounds));  // the tree frees the bounds once it has its own copy
  has_finite_ = !tree_.empty();
  if (selection_ == LightSelection::Power && has_finite_) power_distribution_ = Distribution1D(std::move(power));
  infinite_count_ = (environment_.present() ? 1 : 0) + int(directional_.size());
  environment_weight_ = !environment_.present() ? 0.f : environment_.constant() ? kConstantEnvironmentWeight : 1.f;
  infinite_weight_ = environment_weight_ + float(directional_.size());
  if (infinite_count_ > 0) {
    infinite_share_ = has_finite_ ? infinite_weight_ / (infinite_weight_ + 1.f) : 1.f;
    environment_pick_ = infinite_share_ * environment_weight_ / infinite_weight_;
    directional_pick_ = infinite_share_ / infinite_weight_;
  }
  finite_share_ = has_finite_ ? 1.f - infinite_share_ : 0.f;
}

bool LightSet::samples_by_solid_angle(uint32_t mesh, uint32_t triangle, Vec3f p) const {
  const int i = finite_light_of_triangle(mesh, triangle);
  if (i < 0) return false;
  const FiniteLight& fl = finite_[size_t(i)];
  if (far_for_area_sampling(fl, p)) return false;
  const Mesh& m = scene_.meshes[mesh];
  return sample_by_solid_angle(spherical_triangle_solid_angle(p, m.vertex(triangle, 0), m.vertex(triangle, 1), m.vertex(triangle, 2)));
}

int LightSet::finite_light_of_triangle(uint32_t mesh, uint32_t triangle) const {
  if (mesh >= emitter_index_offset_.size() || emitter_index_offset_[mesh] < 0) return -1;
  return emitter_index_offset_[mesh] + int(triangle);
}

float LightSet::finite_selection_pmf(int finite_light, Vec3f p, Vec3f n) const {
  if (!has_finite_) return 0;
  if (selection_ == LightSelection::Power) return power_distribution_.pdf(finite_light);
  return tree_.pmf(finite_light, p, n);
}

int LightSet::select_finite(Vec3f p, Vec3f n, float u, float* pmf, float* u_remapped) const {
  if (selection_ == LightSelection::Power) return power_distribution_.sample(u, pmf, u_remapped);
  return tree_.sample(p, n, u, pmf, u_remapped);
}

bool LightSet::sample(Vec3f p, Vec3f n, Vec2f u, LightSample* out, bool bsdf_exact, const Vec3f* lit_below) const {
  if (empty()) return false;
  out->mesh = -1;
  out->triangle = 0;
  const float u_select = sample_number(u.x);
  if (infinite_count_ > 0 && (!has_finite_ || u_select < infinite_share_)) {
    // Stage 1 chose the infinite lights: one of them by weight (the environment's interval first).
    const float v = has_finite_ ? u_select / infinite_share_ : u_select;
    const float x = v * infinite_weight_;
    if (environment_weight_ > 0 && x < environment_weight_) {
      // What is left of u.x inside the environment's interval places its sample.
      u.x = clamp_below_one(x / environment_weight_);
      float pdf;
      Vec3f radiance;
      out->wi = environment_.sample(u, n, bsdf_exact, &radiance, &pdf, lit_below);
      if (!(pdf > 0)) return false;
      out->distance = INFINITY;
      out->radiance = radiance;
      out->pdf = pdf * environment_pick_;
      out->delta = false;
      return true;
    }
    const int k = std::clamp(int(x - environment_weight_), 0, int(directional_.size()) - 1);
    const PunctualLight& l = scene_.lights[directional_[size_t(k)]];  // KHR_lights_punctual: lux
    out->delta = true;
    out->pdf = directional_pick_;
    out->wi = -l.direction;
    out->distance = INFINITY;
    out->radiance = l.color * l.intensity;
    return true;
  }
  // Stage 2: a finite light, u_select rescaled to [0,1) within the finite lights' share.
  const float v = infinite_count_ > 0 ? clamp_below_one((u_select - infinite_share_) / finite_share_)
                                      : u_select;
  float pmf = 0;
  const int i = select_finite(p, n, v, &pmf, &u.x);
  if (i < 0 || !(pmf > 0)) return false;
  const float sel = finite_share_ * pmf;
  const FiniteLight& fl = finite_[size_t(i)];
  if (fl.mesh < 0) return sample_punctual(scene_.lights[fl.index], p, sel, out);
  return sample_triangle(fl, p, sel, u, out);
}

bool LightSet::sample_punctual(const PunctualLight& l, Vec3f p, float sel, LightSample* out) const {
  // KHR_lights_punctual: point and spot intensity in candela (lm/sr).
  out->delta = true;
  out->pdf = sel;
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

bool LightSet::sample_triangle(const FiniteLight& fl, Vec3f p, float sel, Vec2f u, LightSample* out) const {
  const Mesh& m = scene_.meshes[size_t(fl.mesh)];
  const uint32_t t = fl.index;
  const uint32_t i0 = m.indices[3 * t], i1 = m.indices[3 * t + 1], i2 = m.indices[3 * t + 2];
  const Vec3f p0 = m.positions[i0], p1 = m.positions[i1], p2 = m.positions[i2];
  const Material& mat = scene_.materials[m.material];
  const Vec3f ng = fl.ng;
  if (!(fl.area > 0)) return false;
  float b0 = 0, b1 = 0, b2 = 0, dist, pdf;
  Vec3f wi;
  bool by_area = far_for_area_sampling(fl, p);
  if (!by_area) {
    const SphericalTriangle spherical(p, p0, p1, p2);
    const float omega = spherical.solid_angle();
    by_area = !sample_by_solid_angle(omega);
    if (!by_area) {
      // Uniform in the solid angle the triangle subtends; then where that direction meets it.
      if (!spherical.sample(u, &wi)) return false;
      const float denom = dot(ng, wi);
      dist = dot(p0 - p, ng) / denom;
      if (!(dist > 0) || !std::isfinite(dist)) return false;
      if (dot(ng, -wi) <= 0 && !mat.double_sided) return false;  // the light's back faces p
      if (fl.textured) {  // the point's barycentrics, for the emission's texture coordinates
        const Vec3f q = p + wi * dist;
        const Vec3f e1 = p1 - p0, e2 = p2 - p0, nn = cross(e1, e2);
        const float inv = 1.f / dot(nn, nn);
        b1 = std::clamp(dot(cross(q - p0, e2), nn) * inv, 0.f, 1.f);
        b2 = std::clamp(dot(cross(e1, q - p0), nn) * inv, 0.f, 1.f - b1);
        b0 = 1 - b1 - b2;
      }
      pdf = sel * spherical_triangle_pdf(omega);
    }
  }
  if (by_area) {
    // Uniform by area, converted to solid angle.
    Vec2f b = sample_uniform_triangle(u);
    b0 = b.x, b1 = b.y, b2 = 1 - b.x - b.y;
    const Vec3f q = p0 * b0 + p1 * b1 + p2 * b2;
    Vec3f d = q - p;
    float d2 = dot(d, d);
    if (!(d2 > 0)) return false;
    dist = std::sqrt(d2);
    wi = d / dist;
    float cos_l = dot(ng, -wi);
    if (cos_l <= 0 && !mat.double_sided) return false;  // the light's back faces p
    cos_l = std::fabs(cos_l);
    if (cos_l < 1e-7f) return false;
    pdf = sel / fl.area * d2 / cos_l;  // area density → solid angle
  }
  out->wi = wi;
  out->distance = dist;
  Vec2f uv[2];  // material_emission reads them only for a texture
  if (fl.textured) {
    if (!m.uv0.empty()) uv[0] = m.uv0[i0] * b0 + m.uv0[i1] * b1 + m.uv0[i2] * b2;
    if (!m.uv1.empty()) uv[1] = m.uv1[i0] * b0 + m.uv1[i1] * b1 + m.uv1[i2] * b2;
  }
  out->radiance = material_emission(scene_, mat, uv);
  out->pdf = pdf;
  out->delta = false;
  out->mesh = fl.mesh;
  out->triangle = t;
  return true;
}

float LightSet::pdf_emitter(uint32_t mesh, uint32_t triangle, Vec3f p, Vec3f n, Vec3f hit_p) const {
  const int i = finite_light_of_triangle(mesh, triangle);
  if (i < 0 || !has_finite_) return 0;
  const FiniteLight& fl = finite_[size_t(i)];
  if (!(fl.area > 0)) return 0;
  const float pmf = finite_selection_pmf(i, p, n);
  if (!(pmf > 0)) return 0;
  const float sel = finite_share_ * pmf;  // as in sample()
  if (!far_for_area_sampling(fl, p)) {  // as sample_triangle decides
    const Mesh& m = scene_.meshes[mesh];
    const float omega = spherical_triangle_solid_angle(p, m.vertex(triangle, 0), m.vertex(triangle, 1), m.vertex(triangle, 2));
    if (sample_by_solid_angle(omega)) return sel * spherical_triangle_pdf(omega);
  }
  const Vec3f ng = fl.ng;
  Vec3f d = hit_p - p;
  float d2 = dot(d, d);
  float cos_l = std::fabs(dot(ng, normalize(d)));
  if (!(cos_l > 1e-7f)) return 0;
  return sel / fl.area * d2 / cos_l;
}

// (The path tracer asks on every escaped ray; for a constant colour, EnvironmentLight's inline
// radiance() and pdf() make the answer a few instructions. Out of line itself: inlined into the
// path tracer, it cost the path tracer's own code more than the call.)
Vec3f LightSet::environment_radiance(Vec3f dir, Vec3f n, bool bsdf_exact, float* pdf) const {
  if (!pdf) return environment_.radiance(dir);
  if (!environment_.present() || environment_.constant()) {
    *pdf = pdf_environment(dir, n, bsdf_exact);
    return environment_.radiance(dir);
  }
  float p = 0;
  const Vec3f le = environment_.radiance(dir, &p);  // a map's pdf does not depend on n
  *pdf = environment_pick_ * p;
  return le;
}

}  // namespace relief
