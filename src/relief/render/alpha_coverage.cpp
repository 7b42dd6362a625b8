#include "relief/render/alpha_coverage.h"

#include <algorithm>
#include <cmath>

#include "relief/math/rng.h"
#include "relief/render/surface_hit.h"
#include "relief/texture/texture.h"

namespace relief {

namespace {

// Whether lookups of a texture return an alpha of their own (a grey + alpha or an RGBA image);
// otherwise its alpha is 1 everywhere.
bool texture_has_alpha(const Texture& tex) { return tex.channels() == 2 || tex.channels() == 4; }

// The intersection and occlusion filter of a MASK or BLEND geometry (Embree 3, "rtcSetGeometry-
// IntersectFilterFunction"): a hit where the surface is absent is made invalid, and Embree goes on
// looking for the next one. Called for one ray or for the active lanes of a packet.
void coverage_filter(const RTCFilterFunctionNArguments* args) {
  const auto& s = *static_cast<const AlphaCoverage::Surface*>(args->geometryUserPtr);
  const auto* ctx = reinterpret_cast<const CoverageContext*>(args->context);
  const Material& mat = *s.material;
  const unsigned n = args->N;
  for (unsigned i = 0; i < n; ++i) {
    if (args->valid[i] != -1) continue;
    const unsigned prim = RTCHitN_primID(args->hit, n, i);
    const float u = RTCHitN_u(args->hit, n, i), v = RTCHitN_v(args->hit, n, i);
    const float alpha = surface_alpha(*s.scene, *s.mesh, mat, prim, u, v);
    bool present;
    if (mat.alpha_mode == AlphaMode::Mask) {
      present = alpha >= mat.alpha_cutoff;
    } else {
      const uint32_t key = ctx->keys[RTCRayN_id(args->ray, n, i) % Accel::kPacketSize];
      present = blend_coverage_number(key, RTCHitN_geomID(args->hit, n, i), RTCHitN_instID(args->hit, n, i, 0), prim,
                                      u, v) < alpha;
    }
    if (!present) args->valid[i] = 0;
  }
}

}  // namespace

float surface_alpha(const Scene& scene, const Mesh& m, const Material& mat, uint32_t triangle, float b1, float b2) {
  float alpha = mat.alpha;
  if (const TextureRef& ref = mat.base_color_texture; ref.valid()) {
    const std::vector<Vec2f>& uvs = ref.texcoord == 1 ? m.uv1 : m.uv0;
    Vec2f st{0, 0};  // as SurfaceHit's uv of a mesh without the set
    if (!uvs.empty()) {
      const uint32_t* idx = &m.indices[3 * size_t(triangle)];
      st = uvs[idx[0]] * (1 - b1 - b2) + uvs[idx[1]] * b1 + uvs[idx[2]] * b2;
    }
    if (!ref.transform.identity()) st = ref.transform.apply(st);
    alpha *= sample_texture(scene.textures[ref.texture], st).w;
  }
  if (!m.colors.empty()) alpha *= vertex_color_at(m, triangle, b1, b2).w;
  return alpha;
}

bool needs_coverage_filter(const Scene& scene, const Mesh& m, const Material& mat) {
  if (mat.alpha_mode == AlphaMode::Opaque) return false;
  // A mesh displaced at ray time is user geometry, which these filters do not reach (the
  // displacement step warns that it is drawn opaque).
  if (mat.direct_displacement.valid()) return false;
  // The least alpha anywhere on the mesh, or a bound below it: the factor times the least vertex
  // alpha, times 0 for a texture with an alpha channel (its texels are not scanned).
  float least = mat.alpha;
  for (const Vec4f& c : m.colors) least = std::min(least, mat.alpha * c.w);
  if (mat.base_color_texture.valid() && texture_has_alpha(scene.textures[mat.base_color_texture.texture])) least = 0;
  return mat.alpha_mode == AlphaMode::Mask ? !(least >= mat.alpha_cutoff) : !(least >= 1);
}

float light_sample_coverage(const Scene& scene, const LightSample& ls, Vec3f p) {
  if (ls.mesh < 0 || std::isinf(ls.distance)) return 1;
  const Mesh& m = scene.meshes[size_t(ls.mesh)];
  const Material& mat = scene.materials[size_t(m.material)];
  // (Not needs_coverage_filter, which scans the vertex colours: per light sample only what is cheap;
  // an alpha that cannot cut out comes out as coverage 1 below anyway.)
  if (m.instanced || mat.alpha_mode == AlphaMode::Opaque || mat.direct_displacement.valid()) return 1;
  // The light point's barycentrics in its (world-space) triangle, by the normal equations of
  // q - p0 = b1 (p1 - p0) + b2 (p2 - p0).
  const Vec3f p0 = m.vertex(ls.triangle, 0), e1 = m.vertex(ls.triangle, 1) - p0, e2 = m.vertex(ls.triangle, 2) - p0;
  const Vec3f q = p + ls.wi * ls.distance - p0;
  const float d11 = dot(e1, e1), d12 = dot(e1, e2), d22 = dot(e2, e2), det = d11 * d22 - d12 * d12;
  if (!(det > 0)) return 1;
  const float q1 = dot(q, e1), q2 = dot(q, e2);
  const float b1 = std::clamp((d22 * q1 - d12 * q2) / det, 0.f, 1.f);
  const float b2 = std::clamp((d11 * q2 - d12 * q1) / det, 0.f, 1.f - b1);
  const float alpha = surface_alpha(scene, m, mat, ls.triangle, b1, b2);
  if (mat.alpha_mode == AlphaMode::Mask) return alpha >= mat.alpha_cutoff ? 1.f : 0.f;
  return std::clamp(alpha, 0.f, 1.f);
}

float blend_coverage_number(uint32_t key, unsigned geom, unsigned inst, unsigned prim, float u, float v) {
  uint64_t h = mix64(uint64_t(key) << 32 | geom);
  h = mix64(h ^ (uint64_t(inst) << 32 | prim));
  h = mix64(h ^ (uint64_t(std::bit_cast<uint32_t>(u)) << 32 | std::bit_cast<uint32_t>(v)));
  return float(h >> 40) * 0x1p-24f;  // the top 24 bits: exactly representable, never 1
}

AlphaCoverage::AlphaCoverage(const Scene& scene) : surfaces_(scene.meshes.size()) {
  for (size_t i = 0; i < scene.meshes.size(); ++i) {
    const Mesh& m = scene.meshes[i];
    if (m.material < 0 || size_t(m.material) >= scene.materials.size()) continue;
    const Material& mat = scene.materials[m.material];
    if (!needs_coverage_filter(scene, m, mat)) continue;
    surfaces_[i] = {&scene, &m, &mat};
    any_ = true;
    stochastic_ = stochastic_ || mat.alpha_mode == AlphaMode::Blend;
  }
}

void AlphaCoverage::attach(RTCGeometry geom, unsigned index) const {
  if (index >= surfaces_.size() || !surfaces_[index].material) return;
  // Embree only reads the pointer's target, through the filter's geometryUserPtr.
  rtcSetGeometryUserData(geom, const_cast<Surface*>(&surfaces_[index]));
  rtcSetGeometryIntersectFilterFunction(geom, coverage_filter);
  rtcSetGeometryOccludedFilterFunction(geom, coverage_filter);
}

}  // namespace relief
