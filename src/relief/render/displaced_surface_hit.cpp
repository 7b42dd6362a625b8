#include "relief/render/displaced_surface_hit.h"

#include "relief/displacement/direct_displacement.h"
#include "relief/displacement/displacement.h"
#include "relief/mesh/uv_derivative_tangent.h"
#include "relief/shading/bump_map.h"

namespace relief {

SurfaceHit make_displaced_surface_hit(const Scene& scene, const Ray& ray, const RayHit& hit) {
  SurfaceHit s;
  const Mesh& m = scene.meshes[hit.mesh];
  const DirectDisplacement& d = scene.materials[m.material].direct_displacement;
  const Texture& tex = scene.textures[d.texture.texture];
  s.mesh = &m;
  s.triangle = hit.triangle;
  s.t = hit.t;
  const uint32_t i0 = m.indices[3 * size_t(hit.triangle)], i1 = m.indices[3 * size_t(hit.triangle) + 1],
                 i2 = m.indices[3 * size_t(hit.triangle) + 2];
  const float b1 = hit.b1, b2 = hit.b2, b0 = 1 - b1 - b2;
  const Vec3f base_ng = m.geometric_normal(hit.triangle);

  MicroTriangle micro;
  Vec3f w;
  if (DirectDisplacedMesh::locate(m, hit.triangle, d, tex, b1, b2, micro, w)) {
    s.p = micro.p[0] * w.x + micro.p[1] * w.y + micro.p[2] * w.z;
    s.p_error = hit_point_error(micro.p[0], micro.p[1], micro.p[2], w.x, w.y, w.z);
    const Vec3f ng = normalize(cross(micro.p[1] - micro.p[0], micro.p[2] - micro.p[0]));
    s.ng = std::isfinite(ng.x) && !is_black(ng) ? ng : base_ng;
  } else {
    s.p = ray.origin + ray.dir * hit.t;
    s.p_error = vabs(s.p) * kHitPointErrorGamma;
    s.ng = base_ng;
  }
  s.front_face = dot(s.ng, ray.dir) < 0;
  for (int set = 0; set < 2; ++set) {
    const auto& uv = set == 1 ? m.uv1 : m.uv0;
    if (!uv.empty()) s.uv[set] = uv[i0] * b0 + uv[i1] * b1 + uv[i2] * b2;
  }
  if (!m.colors.empty()) s.color = vertex_color_at(m, hit.triangle, b1, b2);
  const int set = d.texture.texcoord == 1 ? 1 : 0;
  if (!m.tangents.empty()) {
    const Vec4f t0 = m.tangents[i0], t1 = m.tangents[i1], t2 = m.tangents[i2];
    s.tangent = {t0.xyz() * b0 + t1.xyz() * b1 + t2.xyz() * b2, (t0.w + t1.w + t2.w) < 0 ? -1.f : 1.f};
  } else {
    s.tangent = uv_derivative_tangent(m, hit.triangle, set, base_ng);  // as tessellate's micro-vertices
  }
  Vec3f n = m.normals.empty() ? base_ng : normalize(m.normals[i0] * b0 + m.normals[i1] * b1 + m.normals[i2] * b2);
  if (is_black(n) || !std::isfinite(n.x)) n = base_ng;
  if (d.displaced_normals) {
    const Vec3f pos[3] = {m.positions[i0], m.positions[i1], m.positions[i2]};
    const auto& uvs = set == 1 ? m.uv1 : m.uv0;
    const Vec2f tri_uv[3] = {uvs[i0], uvs[i1], uvs[i2]};
    const Vec3f nd = displaced_surface_normal(tex, d.texture, s.uv[set], n, s.tangent.xyz(), s.tangent.w,
                                              uv_lengths(pos, tri_uv, base_ng), d.scale);
    if (std::isfinite(nd.x) && !is_black(nd)) n = normalize(nd);
  }
  s.n = n;
  return s;
}

}  // namespace relief
