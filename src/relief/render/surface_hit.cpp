#include "relief/render/surface_hit.h"

#include <cmath>

#include "relief/math/vec3_lanes.h"
#include "relief/mesh/uv_derivative_tangent.h"
#include "relief/render/displaced_surface_hit.h"

namespace relief {

namespace {

const std::vector<Vec2f>& uv_array(const Mesh& m, int set) { return set == 1 ? m.uv1 : m.uv0; }

// A hit on an instanced mesh, computed in object space, carried to world space: p by the
// transform, its error bound as pbrt (Pharr, Jakob, Humphreys, 3rd ed., §3.9.3 "Transforming
// points") bounds a transformed point's error, normals by the inverse transpose (Mat4::normal),
// the tangent by the transform with its bitangent sign flipped for a mirroring transform (what
// transform_mesh_to_world does to a flattened copy's tangents). The geometric normal needs no
// winding fix: the flattened copy's swapped corners cancel the cofactor's sign.
void place_in_world(SurfaceHit& s, const MeshInstance& inst, const Ray& ray) {
  const Mat4& M = inst.object_to_world;
  const Vec3f p = s.p, e = s.p_error;
  // γ_3 of pbrt's bound, taken as kHitPointErrorGamma: the same margin for rounding not controlled here.
  constexpr float g3 = kHitPointErrorGamma;
  Vec3f err;
  for (int r = 0; r < 3; ++r) {
    const auto& row = M.m[r];
    const float rounding = std::fabs(row[0] * p.x) + std::fabs(row[1] * p.y) + std::fabs(row[2] * p.z) + std::fabs(row[3]);
    const float carried = std::fabs(row[0]) * e.x + std::fabs(row[1]) * e.y + std::fabs(row[2]) * e.z;
    err[r] = (g3 + 1) * carried + g3 * rounding;
  }
  s.p = M.point(p);
  s.p_error = err;
  s.instance = &inst;
  s.ng = normalize(M.normal(s.ng));
  const Vec3f n = normalize(M.normal(s.n));
  s.n = is_black(n) ? s.ng : n;
  s.tangent = {M.vector(s.tangent.xyz()), inst.mirrored ? -s.tangent.w : s.tangent.w};
  s.front_face = dot(s.ng, ray.dir) < 0;
}

}  // namespace

void hit_corner_normals(const SurfaceHit& hit, Vec3f out[3]) {
  const Mesh& m = *hit.mesh;
  for (int k = 0; k < 3; ++k) {
    const Vec3f n = m.normals[m.indices[3 * size_t(hit.triangle) + k]];
    out[k] = hit.instance ? normalize(hit.instance->object_to_world.normal(n)) : n;
  }
}

Vec4f instanced_uv_derivative_tangent(const SurfaceHit& hit, int uv_set) {
  const Mesh& m = *hit.mesh;
  const auto& uvs = uv_set == 1 ? m.uv1 : m.uv0;
  if (uvs.empty()) return {0, 0, 0, 1};
  Vec3f p[3];
  hit_corners(hit, p);
  const uint32_t* idx = &m.indices[3 * size_t(hit.triangle)];
  const Vec2f uv[3] = {uvs[idx[0]], uvs[idx[1]], uvs[idx[2]]};
  return uv_derivative_tangent(p, uv, hit.n);
}

void hit_corners(const SurfaceHit& hit, Vec3f out[3]) {
  const Mesh& m = *hit.mesh;
  for (int k = 0; k < 3; ++k) {
    const Vec3f p = m.positions[m.indices[3 * size_t(hit.triangle) + k]];
    out[k] = hit.instance ? hit.instance->object_to_world.point(p) : p;
  }
}

Vec4f vertex_color_at(const Mesh& m, uint32_t triangle, float b1, float b2) {
  if (m.colors.empty()) return {1, 1, 1, 1};
  const uint32_t* idx = &m.indices[3 * size_t(triangle)];
  const Vec4f c0 = m.colors[idx[0]], c1 = m.colors[idx[1]], c2 = m.colors[idx[2]];
  const float b0 = 1 - b1 - b2;
  return {c0.x * b0 + c1.x * b1 + c2.x * b2, c0.y * b0 + c1.y * b1 + c2.y * b2, c0.z * b0 + c1.z * b1 + c2.z * b2,
          c0.w * b0 + c1.w * b1 + c2.w * b2};
}

namespace {

// A hit on a plain triangle mesh.
SurfaceHit make_triangle_surface_hit(const Scene& scene, const Ray& ray, const RayHit& hit);

}  // namespace

SurfaceHit make_surface_hit(const Scene& scene, const Ray& ray, const RayHit& hit) {
  const Mesh& m = scene.meshes[hit.mesh];
  if (m.material >= 0 && size_t(m.material) < scene.materials.size() &&
      scene.materials[m.material].direct_displacement.valid())
    return make_displaced_surface_hit(scene, ray, hit);
  return make_triangle_surface_hit(scene, ray, hit);
}

namespace {

#if defined(__SSE2__)
// (The vertex arrays are read once each and the per-hit vectors built in SSE registers; this is the
// scalar version below, operation for operation.)
SurfaceHit make_triangle_surface_hit(const Scene& scene, const Ray& ray, const RayHit& hit) {
  using namespace lanes;
  SurfaceHit s;
  const Mesh& m = scene.meshes[hit.mesh];
  s.mesh = &m;
  s.triangle = hit.triangle;
  s.t = hit.t;
  const uint32_t* idx = &m.indices[3 * size_t(hit.triangle)];
  const uint32_t i0 = idx[0], i1 = idx[1], i2 = idx[2];
  const float b1 = hit.b1, b2 = hit.b2, b0 = 1 - b1 - b2;
  const __m128 w0 = _mm_set1_ps(b0), w1 = _mm_set1_ps(b1), w2 = _mm_set1_ps(b2);
  const Vec3f* pos = m.positions.data();
  const __m128 p0 = load3(pos[i0]), p1 = load3(pos[i1]), p2 = load3(pos[i2]);
  s.p = vec3_of(interpolate(p0, w0, p1, w1, p2, w2));
  // hit_point_error (ray_offset.h)
  const __m128 abs_mask = _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff));
  const __m128 e = interpolate(_mm_and_ps(p0, abs_mask), _mm_and_ps(w0, abs_mask), _mm_and_ps(p1, abs_mask),
                               _mm_and_ps(w1, abs_mask), _mm_and_ps(p2, abs_mask), _mm_and_ps(w2, abs_mask));
  s.p_error = vec3_of(_mm_mul_ps(e, _mm_set1_ps(kHitPointErrorGamma)));
  // Mesh::geometric_normal, from the corners already loaded
  const __m128 ng = normalize3(cross3(_mm_sub_ps(p1, p0), _mm_sub_ps(p2, p0)));
  s.ng = vec3_of(ng);
  s.front_face = dot3(ng, load3(ray.dir)) < 0;
  if (!m.normals.empty()) {
    const Vec3f* nrm = m.normals.data();
    const __m128 n = normalize3(interpolate(load3(nrm[i0]), w0, load3(nrm[i1]), w1, load3(nrm[i2]), w2));
    s.n = is_zero3(n) ? s.ng : vec3_of(n);
  } else {
    s.n = s.ng;
  }
  if (!m.tangents.empty()) {
    const Vec4f &t0 = m.tangents[i0], &t1 = m.tangents[i1], &t2 = m.tangents[i2];
    const Vec3f t = vec3_of(interpolate(_mm_loadu_ps(&t0.x), w0, _mm_loadu_ps(&t1.x), w1, _mm_loadu_ps(&t2.x), w2));
    // The sign is constant over a triangle in well-formed data; take the majority if not.
    const float sign = (t0.w + t1.w + t2.w) < 0 ? -1.f : 1.f;
    s.tangent = {t, sign};
  } else {
    s.tangent = {0, 0, 0, 1};
  }
  for (int set = 0; set < 2; ++set) {
    const auto& uv = uv_array(m, set);
    if (!uv.empty()) _mm_storel_pi(reinterpret_cast<__m64*>(&s.uv[set].x), interpolate(load2(uv[i0]), w0, load2(uv[i1]), w1, load2(uv[i2]), w2));
  }
  if (!m.colors.empty()) s.color = vertex_color_at(m, hit.triangle, hit.b1, hit.b2);
  if (hit.instance != kNoInstance) place_in_world(s, scene.instances[hit.instance], ray);
  return s;
}
#else
SurfaceHit make_triangle_surface_hit(const Scene& scene, const Ray& ray, const RayHit& hit) {
  SurfaceHit s;
  const Mesh& m = scene.meshes[hit.mesh];
  s.mesh = &m;
  s.triangle = hit.triangle;
  s.t = hit.t;
  const uint32_t i0 = m.indices[3 * hit.triangle], i1 = m.indices[3 * hit.triangle + 1],
                 i2 = m.indices[3 * hit.triangle + 2];
  const float b1 = hit.b1, b2 = hit.b2, b0 = 1 - b1 - b2;
  const Vec3f p0 = m.positions[i0], p1 = m.positions[i1], p2 = m.positions[i2];
  s.p = p0 * b0 + p1 * b1 + p2 * b2;
  s.p_error = hit_point_error(p0, p1, p2, b0, b1, b2);
  s.ng = m.geometric_normal(hit.triangle);
  s.front_face = dot(s.ng, ray.dir) < 0;
  if (!m.normals.empty()) {
    Vec3f n = normalize(m.normals[i0] * b0 + m.normals[i1] * b1 + m.normals[i2] * b2);
    s.n = is_black(n) ? s.ng : n;
  } else {
    s.n = s.ng;
  }
  if (!m.tangents.empty()) {
    const Vec4f t0 = m.tangents[i0], t1 = m.tangents[i1], t2 = m.tangents[i2];
    Vec3f t = t0.xyz() * b0 + t1.xyz() * b1 + t2.xyz() * b2;
    // The sign is constant over a triangle in well-formed data; take the majority if not.
    float sign = (t0.w + t1.w + t2.w) < 0 ? -1.f : 1.f;
    s.tangent = {t, sign};
  } else {
    s.tangent = {0, 0, 0, 1};
  }
  for (int set = 0; set < 2; ++set) {
    const auto& uv = uv_array(m, set);
    if (!uv.empty()) s.uv[set] = uv[i0] * b0 + uv[i1] * b1 + uv[i2] * b2;
  }
  if (!m.colors.empty()) s.color = vertex_color_at(m, hit.triangle, hit.b1, hit.b2);
  if (hit.instance != kNoInstance) place_in_world(s, scene.instances[hit.instance], ray);
  return s;
}

#endif

}  // namespace

}  // namespace relief
