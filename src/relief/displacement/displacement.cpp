#include "relief/displacement/displacement.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "relief/displacement/direct_displacement.h"
#include "relief/error.h"
#include "relief/mesh/uv_derivative_tangent.h"
#include "relief/scene/scene_instances.h"
#include "relief/shading/bump_map.h"

namespace relief {

namespace {

// ---- Edge levels and the snapped barycentric grid of one triangle ----------------------------

struct Levels {
  int n[3];  // edge e runs from corner e to corner (e + 1) % 3
  int N;     // interior grid: max of the three
};

// Nearest of the n + 1 edge points to grid point m of N (round half up, integers only).
inline int snap(int m, int N, int n) { return int((2 * int64_t(m) * n + N) / (2 * int64_t(N))); }

// Local vertex ids: 0..2 corners, then the inner points of edges 0, 1, 2, then the interior grid.
struct LocalIds {
  Levels L;
  int edge_base[3];
  int interior_base;
  int count;
  explicit LocalIds(const Levels& lv) : L(lv) {
    edge_base[0] = 3;
    edge_base[1] = edge_base[0] + L.n[0] - 1;
    edge_base[2] = edge_base[1] + L.n[1] - 1;
    interior_base = edge_base[2] + L.n[2] - 1;
    count = interior_base + (L.N - 1) * (L.N - 2) / 2;
  }
  int edge_point(int e, int k) const {
    if (k == 0) return e;
    if (k == L.n[e]) return (e + 1) % 3;
    return edge_base[e] + k - 1;
  }
  // Grid point (i, j): barycentric weights (N - i - j, i, j) / N.
  int id(int i, int j) const {
    const int N = L.N;
    if (j == 0) return edge_point(0, snap(i, N, L.n[0]));
    if (i + j == N) return edge_point(1, snap(j, N, L.n[1]));
    if (i == 0) return edge_point(2, snap(N - j, N, L.n[2]));
    const int row = (j - 1) * (N - 1) - (j - 1) * j / 2;
    return interior_base + row + (i - 1);
  }
  // Calls f(a, b, c) for every grid triangle that does not collapse, wound like (v0, v1, v2).
  template <typename F>
  void for_each_triangle(F&& f) const {
    const int N = L.N;
    for (int j = 0; j < N; ++j)
      for (int i = 0; i + j < N; ++i) {
        int a = id(i, j), b = id(i + 1, j), c = id(i, j + 1);
        if (a != b && b != c && a != c) f(a, b, c);
        if (i + j < N - 1) {
          a = id(i + 1, j), b = id(i + 1, j + 1), c = id(i, j + 1);
          if (a != b && b != c && a != c) f(a, b, c);
        }
      }
  }
};

// Canonical order of an edge's endpoints: by position (lexicographic), then by index.
bool canonical_first(Vec3f pa, uint32_t ia, Vec3f pb, uint32_t ib) {
  if (pa.x != pb.x) return pa.x < pb.x;
  if (pa.y != pb.y) return pa.y < pb.y;
  if (pa.z != pb.z) return pa.z < pb.z;
  return ia <= ib;
}

Levels triangle_levels(const Mesh& m, uint32_t tri, const EdgeMetric& metric, float rate, int max_level) {
  Levels L;
  for (int e = 0; e < 3; ++e) {
    const uint32_t ia = m.indices[3 * tri + e], ib = m.indices[3 * tri + (e + 1) % 3];
    Vec3f a = m.positions[ia], b = m.positions[ib];
    if (!canonical_first(a, ia, b, ib)) std::swap(a, b);
    L.n[e] = metric.level(a, b, rate, max_level);
  }
  L.N = std::max({L.n[0], L.n[1], L.n[2]});
  return L;
}

uint64_t count_triangles(const LocalIds& ids) {
  uint64_t n = 0;
  ids.for_each_triangle([&](int, int, int) { ++n; });
  return n;
}

// Which micro-vertices input triangles share: an input vertex, and the inner points of an input
// edge (same two vertex indices), exist once, written by their owner, the lowest-numbered triangle
// that uses them (so the result does not depend on the thread count). Edges that only share
// positions (a UV or normal seam) are separate edges, with bit-identical positions all the same.
struct Topology {
  std::vector<uint32_t> vertex_owner;  // per input vertex: owning triangle (UINT32_MAX: unused)
  std::vector<uint32_t> edge_of;       // per triangle edge 3t + e: its unique edge
  std::vector<uint32_t> edge_owner;    // per unique edge: the triangle edge 3t + e that owns it
  explicit Topology(const Mesh& m) {
    const size_t n = m.triangle_count();
    vertex_owner.assign(m.positions.size(), UINT32_MAX);
    for (size_t t = 0; t < n; ++t)
      for (int c = 0; c < 3; ++c) {
        uint32_t& o = vertex_owner[m.indices[3 * t + c]];
        if (o == UINT32_MAX) o = uint32_t(t);
      }
    std::vector<std::pair<uint64_t, uint32_t>> keyed(3 * n);
    for (size_t t = 0; t < n; ++t)
      for (int e = 0; e < 3; ++e) {
        const uint64_t a = m.indices[3 * t + e], b = m.indices[3 * t + (e + 1) % 3];
        keyed[3 * t + e] = {std::min(a, b) << 32 | std::max(a, b), uint32_t(3 * t + e)};
      }
    std::sort(keyed.begin(), keyed.end());
    edge_of.resize(3 * n);
    for (size_t i = 0; i < keyed.size(); ++i) {
      if (i == 0 || keyed[i].first != keyed[i - 1].first) edge_owner.push_back(keyed[i].second);
      edge_of[keyed[i].second] = uint32_t(edge_owner.size() - 1);
    }
  }
  bool owns_edge(size_t slot) const { return edge_owner[edge_of[slot]] == slot; }
};

// ---- Vertex attributes ------------------------------------------------------------------------

struct BaseVertex {
  Vec3f p, n, t;
  Vec2f uv0, uv1;
  Vec4f color;  // COLOR_0 (linear, interpolated like the other attributes)
};

// w0·a + w1·b + w2·c per component (vec.h has no Vec4f arithmetic).
Vec4f weighted4(Vec4f a, float w0, Vec4f b, float w1, Vec4f c = {}, float w2 = 0) {
  return {a.x * w0 + b.x * w1 + c.x * w2, a.y * w0 + b.y * w1 + c.y * w2, a.z * w0 + b.z * w1 + c.z * w2,
          a.w * w0 + b.w * w1 + c.w * w2};
}

BaseVertex lerp2(const BaseVertex& a, const BaseVertex& b, float s) {
  return {a.p * (1 - s) + b.p * s, a.n * (1 - s) + b.n * s, a.t * (1 - s) + b.t * s, a.uv0 * (1 - s) + b.uv0 * s,
          a.uv1 * (1 - s) + b.uv1 * s, weighted4(a.color, 1 - s, b.color, s)};
}

BaseVertex bary3(const BaseVertex v[3], float w0, float w1, float w2) {
  return {v[0].p * w0 + v[1].p * w1 + v[2].p * w2, v[0].n * w0 + v[1].n * w1 + v[2].n * w2,
          v[0].t * w0 + v[1].t * w1 + v[2].t * w2, v[0].uv0 * w0 + v[1].uv0 * w1 + v[2].uv0 * w2,
          v[0].uv1 * w0 + v[1].uv1 * w1 + v[2].uv1 * w2, weighted4(v[0].color, w0, v[1].color, w1, v[2].color, w2)};
}

// The largest displacement distance of a material's height map; throws on the bad input that both
// methods reject (non-finite texels, a non-finite distance).
float max_abs_displacement(const Material& mat, const Texture& tex) {
  float lo = INFINITY, hi = -INFINITY;
  for (int y = 0; y < tex.height(); ++y)
    for (int x = 0; x < tex.width(); ++x) {
      const float h = tex.texel(x, y).x;
      if (!std::isfinite(h))
        throw Error("displacement: height texture '" + tex.name + "' has a non-finite texel at (" + std::to_string(x) +
                    ", " + std::to_string(y) + ")");
      lo = std::min(lo, h), hi = std::max(hi, h);
    }
  if (!(lo <= hi)) return 0;
  const float d = std::abs(mat.displacement_scale) * std::max(std::abs(lo - mat.height_midlevel), std::abs(hi - mat.height_midlevel));
  if (!std::isfinite(d))
  {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%g", mat.displacement_scale);
    throw Error("displacement: material '" + mat.name + "': displacement scale " + buf +
                " moves the surface by a non-finite distance");
  }
  return d;
}

bool displaces(const Scene& scene, const Mesh& m) {
  const Material& mat = scene.materials[m.material];
  if (!mat.height_texture.valid() || mat.height_mode == HeightMode::Bump || mat.displacement_scale == 0) return false;
  const auto& uv = mat.height_texture.texcoord == 1 ? m.uv1 : m.uv0;
  return !uv.empty() && m.triangle_count() > 0 && !scene.textures[mat.height_texture.texture].empty();
}

}  // namespace

// ---- EdgeMetric -------------------------------------------------------------------------------

EdgeMetric::EdgeMetric(const Camera& camera, int width, int height, float pad) : pad_(pad) {
  world_to_camera_ = camera.camera_to_world.inverse();
  origin_ = camera.camera_to_world.point(Vec3f(0.f));
  ortho_ = camera.type == Camera::Type::Orthographic;
  const float aspect = camera.aspect > 0 ? camera.aspect : float(width) / float(std::max(height, 1));
  tan_y_ = std::tan(0.5f * camera.yfov);
  tan_x_ = tan_y_ * aspect;
  ymag_ = camera.ymag;
  xmag_ = camera.xmag > 0 ? camera.xmag : camera.ymag * aspect;
  pixels_per_unit_ = ortho_ ? 0.5f * float(height) / std::max(ymag_, 1e-12f) : 0.5f * float(height) / std::max(tan_y_, 1e-12f);
}

float EdgeMetric::pixels(Vec3f a, Vec3f b) const {
  const Vec3f mid = (a + b) * 0.5f;
  const float len = length(b - a);
  float px;
  if (ortho_) {
    px = len * pixels_per_unit_;
  } else {
    const float d = std::max(length(mid - origin_), 1e-6f);
    px = len * pixels_per_unit_ / d;
  }
  // Outside the view frustum (bounding sphere test in camera space, camera looking down -Z).
  const Vec3f c = world_to_camera_.point(mid);
  const float r = 0.5f * len + pad_;
  bool inside;
  if (ortho_) {
    inside = std::abs(c.x) <= xmag_ + r && std::abs(c.y) <= ymag_ + r && c.z <= r;
  } else {
    const float z = -c.z;
    inside = z + r > 0 && std::abs(c.x) <= z * tan_x_ + r * std::sqrt(1 + tan_x_ * tan_x_) &&
             std::abs(c.y) <= z * tan_y_ + r * std::sqrt(1 + tan_y_ * tan_y_);
  }
  return inside ? px : px / kOutsideFrustumFactor;
}

int EdgeMetric::level(Vec3f a, Vec3f b, float rate, int max_level) const {
  const float n = std::ceil(pixels(a, b) / rate);
  if (!(n >= 1)) return 1;  // also NaN
  return int(std::min(n, float(max_level)));
}

Vec3f displaced_surface_normal(const Texture& tex, const TextureRef& ref, Vec2f uv, Vec3f n, Vec3f tangent, float sign,
                               Vec2f lengths, float scale) {
  const TangentFrame f = make_tangent_frame(n, tangent, sign);
  return apply_tangent_space_normal(f, bump_tangent_space_normal(height_gradient(tex, ref, uv), lengths, scale));
}

// ---- Meshes -----------------------------------------------------------------------------------

uint64_t mesh_bytes(const Mesh& m) {
  return m.positions.size() * sizeof(Vec3f) + m.normals.size() * sizeof(Vec3f) + m.tangents.size() * sizeof(Vec4f) +
         (m.uv0.size() + m.uv1.size()) * sizeof(Vec2f) + m.colors.size() * sizeof(Vec4f) +
         m.indices.size() * sizeof(uint32_t) + m.face_sizes.size();
}

namespace {

// The material of a displaced mesh, whichever the method: mode Displacement keeps no bump (the
// geometry carries the height), mode Both keeps the per-pixel bump at the displacement scale.
Material material_after_displacement(const Material& mat, const char* name_suffix) {
  Material copy = mat;
  if (copy.height_mode == HeightMode::Displacement) {
    copy.height_texture = TextureRef{};
  } else {
    copy.height_mode = HeightMode::Bump;
    copy.bump_scale = copy.displacement_scale;
  }
  copy.name = mat.name + name_suffix;
  return copy;
}

// Micro-vertices a triangle adds: the inner points of the edges it owns, and its interior.
uint64_t owned_vertices(const Topology& topo, size_t t, const Levels& L) {
  uint64_t v = uint64_t(L.N - 1) * uint64_t(std::max(L.N - 2, 0)) / 2;
  for (int e = 0; e < 3; ++e)
    if (topo.owns_edge(3 * t + e)) v += uint64_t(L.n[e] - 1);
  return v;
}

}  // namespace

void count_displaced(const Mesh& m, const EdgeMetric& metric, float rate, int max_level, uint64_t& triangles,
                     uint64_t& vertices) {
  const size_t n = m.triangle_count();
  const Topology topo(m);
  std::vector<uint64_t> tris(n), verts(n);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 64), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t t = r.begin(); t != r.end(); ++t) {
      const Levels L = triangle_levels(m, uint32_t(t), metric, rate, max_level);
      tris[t] = count_triangles(LocalIds(L));
      verts[t] = owned_vertices(topo, t, L);
    }
  });
  triangles = 0;
  vertices = m.positions.size();
  for (size_t t = 0; t < n; ++t) triangles += tris[t], vertices += verts[t];
}

Mesh displace_mesh(const Mesh& m, const Material& mat, const Texture& tex, const EdgeMetric& metric, float rate,
                   int max_level) {
  const size_t n = m.triangle_count();
  const TextureRef& ref = mat.height_texture;
  const int set = ref.texcoord == 1 ? 1 : 0;
  const bool has_uv0 = !m.uv0.empty(), has_uv1 = !m.uv1.empty(), has_colors = !m.colors.empty();
  const bool normal_of_displaced = mat.height_mode == HeightMode::Displacement;
  const float scale = mat.displacement_scale, mid = mat.height_midlevel;

  // Pass 1: levels and exact counts per triangle. Micro-vertices are laid out as: the input
  // vertices (slots 0..V-1), then per triangle the inner points of the edges it owns (in the
  // edges' canonical order) and its interior; prefix sums give every triangle its own range.
  const Topology topo(m);
  std::vector<Levels> levels(n);
  std::vector<uint64_t> vert_at(n + 1, 0), tri_at(n + 1, 0);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 64), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t t = r.begin(); t != r.end(); ++t) {
      levels[t] = triangle_levels(m, uint32_t(t), metric, rate, max_level);
      vert_at[t + 1] = owned_vertices(topo, t, levels[t]);
      tri_at[t + 1] = count_triangles(LocalIds(levels[t]));
    }
  });
  vert_at[0] = m.positions.size();
  for (size_t t = 0; t < n; ++t) vert_at[t + 1] += vert_at[t], tri_at[t + 1] += tri_at[t];
  // Where each unique edge's inner points start (in its owner's range).
  std::vector<uint64_t> edge_at(topo.edge_owner.size());
  for (size_t t = 0; t < n; ++t) {
    uint64_t at = vert_at[t];
    for (int e = 0; e < 3; ++e)
      if (topo.owns_edge(3 * t + e)) {
        edge_at[topo.edge_of[3 * t + e]] = at;
        at += uint64_t(levels[t].n[e] - 1);
      }
  }

  Mesh out;
  out.name = m.name + " (displaced)";
  out.material = m.material;
  out.tangents_generated = m.tangents_generated;
  const size_t nv = vert_at[n];
  out.positions.resize(nv);
  out.normals.resize(nv);
  out.tangents.resize(nv);
  if (has_uv0) out.uv0.resize(nv);
  if (has_uv1) out.uv1.resize(nv);
  if (has_colors) out.colors.resize(nv);
  out.indices.resize(3 * tri_at[n]);
  // Input vertices no triangle uses keep their undisplaced data (nothing refers to them).
  for (size_t v = 0; v < m.positions.size(); ++v)
    if (topo.vertex_owner[v] == UINT32_MAX) {
      out.positions[v] = m.positions[v];
      out.normals[v] = m.normals.empty() ? Vec3f(0, 0, 1) : m.normals[v];
      if (has_uv0) out.uv0[v] = m.uv0[v];
      if (has_uv1) out.uv1[v] = m.uv1[v];
      if (has_colors) out.colors[v] = m.colors[v];
    }

  // Pass 2: the micro-vertices and micro-triangles of each input triangle.
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 16), [&](const tbb::blocked_range<size_t>& r) {
    std::vector<BaseVertex> local;
    std::vector<uint64_t> slots;
    for (size_t t = r.begin(); t != r.end(); ++t) {
      const uint32_t* idx = &m.indices[3 * t];
      const Vec3f ng = m.geometric_normal(uint32_t(t));
      // Tangent and sign: the file's (or MikkTSpace's), else from this triangle's UV derivatives.
      Vec4f tri_tangent = m.tangents.empty() ? uv_derivative_tangent(m, uint32_t(t), set, ng) : Vec4f{};
      float sign = tri_tangent.w;
      BaseVertex corner[3];
      for (int c = 0; c < 3; ++c) {
        const uint32_t i = idx[c];
        corner[c].p = m.positions[i];
        corner[c].n = m.normals.empty() ? ng : m.normals[i];
        if (!m.tangents.empty()) {
          corner[c].t = m.tangents[i].xyz();
          sign = m.tangents[i].w;
        } else {
          corner[c].t = tri_tangent.xyz();
        }
        if (has_uv0) corner[c].uv0 = m.uv0[i];
        if (has_uv1) corner[c].uv1 = m.uv1[i];
        if (has_colors) corner[c].color = m.colors[i];
      }
      // Lengths of ∂p/∂u, ∂p/∂v of the undisplaced triangle, for the displaced surface's normal.
      const Vec3f pos[3] = {corner[0].p, corner[1].p, corner[2].p};
      const Vec2f uvs[3] = {set ? corner[0].uv1 : corner[0].uv0, set ? corner[1].uv1 : corner[1].uv0,
                            set ? corner[2].uv1 : corner[2].uv0};
      const Vec2f lengths = uv_lengths(pos, uvs, ng);

      const LocalIds ids(levels[t]);
      const Levels& L = ids.L;
      local.resize(size_t(ids.count));
      for (int c = 0; c < 3; ++c) local[c] = corner[c];
      for (int e = 0; e < 3; ++e) {
        const int a = e, b = (e + 1) % 3;
        const bool forward = canonical_first(corner[a].p, idx[a], corner[b].p, idx[b]);
        for (int k = 1; k < L.n[e]; ++k) {
          // In the canonical order, so that the neighbour computes the same bits.
          local[ids.edge_point(e, k)] = forward ? lerp2(corner[a], corner[b], float(k) / float(L.n[e]))
                                                : lerp2(corner[b], corner[a], float(L.n[e] - k) / float(L.n[e]));
        }
      }
      const float invN = 1.f / float(L.N);
      for (int j = 1; j < L.N; ++j)
        for (int i = 1; i + j < L.N; ++i)
          local[ids.id(i, j)] = bary3(corner, float(L.N - i - j) * invN, float(i) * invN, float(j) * invN);

      // Global slots of the local vertices: corners at their input vertex, edge points at their
      // unique edge (canonical order), the interior after this triangle's owned edge points.
      std::vector<uint64_t>& slot = slots;
      slot.resize(size_t(ids.count));
      bool owned[3] = {};
      for (int c = 0; c < 3; ++c) slot[c] = idx[c];
      uint64_t interior_at = vert_at[t];
      for (int e = 0; e < 3; ++e) {
        const int a = e, b = (e + 1) % 3;
        const bool forward = canonical_first(corner[a].p, idx[a], corner[b].p, idx[b]);
        const uint64_t at = edge_at[topo.edge_of[3 * t + e]];
        owned[e] = topo.owns_edge(3 * t + e);
        if (owned[e]) interior_at += uint64_t(L.n[e] - 1);
        for (int k = 1; k < L.n[e]; ++k) slot[ids.edge_point(e, k)] = at + uint64_t(forward ? k : L.n[e] - k) - 1;
      }
      for (int k = ids.interior_base; k < ids.count; ++k) slot[k] = interior_at + uint64_t(k - ids.interior_base);
      auto writes = [&](int k) {
        if (k < 3) return topo.vertex_owner[idx[k]] == uint32_t(t);
        if (k < ids.interior_base) {
          const int e = k < ids.edge_base[1] ? 0 : k < ids.edge_base[2] ? 1 : 2;
          return owned[e];
        }
        return true;
      };

      // Displace and write the vertices this triangle owns.
      for (int k = 0; k < ids.count; ++k) {
        if (!writes(k)) continue;
        const BaseVertex& bv = local[k];
        Vec3f nrm = normalize(bv.n);
        if (is_black(nrm) || !std::isfinite(nrm.x)) nrm = ng;
        const Vec2f uv = set ? bv.uv1 : bv.uv0;
        const float h = sample_height(tex, ref, uv);
        const size_t o = size_t(slot[k]);
        out.positions[o] = bv.p + nrm * ((h - mid) * scale);
        const Vec3f shading = normal_of_displaced ? displaced_surface_normal(tex, ref, uv, nrm, bv.t, sign, lengths, scale) : nrm;
        out.normals[o] = shading;
        out.tangents[o] = {bv.t, sign};
        if (has_uv0) out.uv0[o] = bv.uv0;
        if (has_uv1) out.uv1[o] = bv.uv1;
        if (has_colors) out.colors[o] = bv.color;
      }
      uint32_t* tri_out = &out.indices[3 * tri_at[t]];
      ids.for_each_triangle([&](int a, int b, int c) {
        *tri_out++ = uint32_t(slot[a]);
        *tri_out++ = uint32_t(slot[b]);
        *tri_out++ = uint32_t(slot[c]);
      });
    }
  });
  return out;
}

std::string DisplacementStats::summary() const {
  char buf[512];
  if (direct_meshes == meshes) {
    std::snprintf(buf, sizeof buf,
                  "displacement: %zu mesh(es), %llu triangles displaced directly, %.2f MiB (min-max pyramids + base "
                  "triangles)",
                  meshes, (unsigned long long)base_triangles, direct_bytes / 1048576.0);
    return buf;
  }
  std::snprintf(buf, sizeof buf,
                "displacement: %zu mesh(es), %llu triangles -> %llu micro-triangles, %llu micro-vertices, %.1f MiB "
                "(%.1f MiB meshes + Embree estimate), rate %.3g px",
                meshes - direct_meshes, (unsigned long long)base_triangles, (unsigned long long)micro_triangles,
                (unsigned long long)micro_vertices, (bytes - direct_bytes) / 1048576.0, mesh_bytes / 1048576.0, rate);
  std::string out = buf;
  if (direct_meshes > 0) {
    std::snprintf(buf, sizeof buf, "; %zu mesh(es) displaced directly, %.2f MiB (min-max pyramids + base triangles)",
                  direct_meshes, direct_bytes / 1048576.0);
    out += buf;
  }
  return out;
}

DisplacementMethod parse_displacement_method(const std::string& text) {
  if (text == "tessellate") return DisplacementMethod::Tessellate;
  if (text == "direct") return DisplacementMethod::Direct;
  if (text == "auto") return DisplacementMethod::Auto;
  throw Error("--displacement-method: expected tessellate, direct or auto, got '" + text + "'");
}

const char* displacement_method_name(DisplacementMethod m) {
  return m == DisplacementMethod::Tessellate ? "tessellate" : m == DisplacementMethod::Direct ? "direct" : "auto";
}

uint64_t direct_triangle_bytes(const Mesh& m) { return m.triangle_count() * sizeof(DirectDisplacedMesh::Triangle); }

DisplacementStats displace_scene(Scene& scene, const Camera& camera, const DisplacementSettings& s) {
  DisplacementStats stats;
  stats.rate = s.rate;
  std::vector<size_t> todo;
  float pad = 0;
  // Micro-meshes are made per placement (the edge metric is the camera's, in world space): an
  // instanced mesh with a displacing material becomes world-space copies first.
  flatten_instances(scene, [&](const Mesh& m) {
    const Material& mat = scene.materials[m.material];
    return mat.height_texture.valid() && mat.height_mode != HeightMode::Bump;
  });
  for (size_t i = 0; i < scene.meshes.size(); ++i) {
    const Mesh& m = scene.meshes[i];
    const Material& mat = scene.materials[m.material];
    if (!mat.height_texture.valid() || mat.height_mode == HeightMode::Bump) continue;
    if (!displaces(scene, m)) {
      if (mat.displacement_scale != 0 && m.triangle_count() > 0)
        stats.warnings.push_back("displacement: mesh '" + m.name + "' has no TEXCOORD_" +
                                 std::to_string(mat.height_texture.texcoord) + " for its height map; not displaced");
      continue;
    }
    todo.push_back(i);
    pad = std::max(pad, max_abs_displacement(mat, scene.textures[mat.height_texture.texture]));
  }
  if (todo.empty()) return stats;
  const EdgeMetric metric(camera, s.width, s.height, pad);

  // Predicted bytes of one mesh's micro-mesh at a rate: the exact counts, times the bytes per vertex
  // and per triangle.
  auto predict_mesh = [&](size_t i, float rate, uint64_t& t, uint64_t& v) {
    const Mesh& m = scene.meshes[i];
    t = v = 0;
    count_displaced(m, metric, rate, s.max_level, t, v);
    const uint64_t per_vertex = 2 * sizeof(Vec3f) + sizeof(Vec4f) + (m.uv0.empty() ? 0 : 8) + (m.uv1.empty() ? 0 : 8) +
                                (m.colors.empty() ? 0 : sizeof(Vec4f));
    return v * per_vertex + t * (3 * sizeof(uint32_t) + kEmbreeBytesPerTriangle);
  };
  // Which meshes go direct (see DisplacementMethod).
  std::vector<size_t> tess, direct;
  if (s.method == DisplacementMethod::Direct) direct = todo;
  else tess = todo;
  if (s.method == DisplacementMethod::Auto) {
    struct Sized {
      uint64_t bytes, vertices;
      size_t mesh;
    };
    std::vector<Sized> sized;
    uint64_t total = 0, total_vertices = 0;
    for (size_t i : todo) {
      uint64_t t = 0, v = 0;
      sized.push_back({predict_mesh(i, std::max(s.rate, 1e-3f), t, v), v, i});
      total += sized.back().bytes, total_vertices += v;
    }
    auto fits = [&] { return total <= s.budget_bytes && total_vertices < (uint64_t(1) << 32); };
    if (!fits()) {
      std::stable_sort(sized.begin(), sized.end(), [](const Sized& x, const Sized& y) { return x.bytes > y.bytes; });
      for (const Sized& z : sized) {
        if (fits()) break;
        direct.push_back(z.mesh);
        total -= z.bytes, total_vertices -= z.vertices;
      }
      tess.clear();
      for (size_t i : todo)
        if (std::find(direct.begin(), direct.end(), i) == direct.end()) tess.push_back(i);
      char buf[256];
      std::snprintf(buf, sizeof buf,
                    "displacement: tessellation at --displacement-rate %.3g px exceeds --displacement-budget %.1f MiB; "
                    "%zu of %zu mesh(es) displaced directly (--displacement-method auto)",
                    s.rate, s.budget_bytes / 1048576.0, direct.size(), todo.size());
      stats.warnings.push_back(buf);
    }
  }
  // An emitting mesh stays tessellated: the light set samples a mesh's triangles, and a directly
  // displaced mesh has only its base triangles, which are not the surface the rays hit.
  for (auto it = direct.begin(); it != direct.end();) {
    const Mesh& m = scene.meshes[*it];
    if (m.material >= 0 && size_t(m.material) < scene.materials.size() && scene.materials[m.material].emits()) {
      stats.warnings.push_back("displacement: mesh '" + m.name +
                               "' emits light, so it is tessellated (light sampling needs its displaced triangles), "
                               "not displaced directly");
      tess.push_back(*it);
      it = direct.erase(it);
    } else {
      ++it;
    }
  }
  std::sort(tess.begin(), tess.end());
  auto predict = [&](float rate, uint64_t& tris, uint64_t& verts) {
    tris = verts = 0;
    uint64_t bytes = 0;
    for (size_t i : tess) {
      uint64_t t = 0, v = 0;
      bytes += predict_mesh(i, rate, t, v);
      tris += t, verts += v;
    }
    return bytes;
  };
  uint64_t tris = 0, verts = 0;
  float rate = std::max(s.rate, 1e-3f);
  uint64_t bytes = tess.empty() ? 0 : predict(rate, tris, verts);
  // 32-bit vertex indices: a mesh of 2^32 or more micro-vertices counts as over any budget.
  auto over = [&] { return bytes > s.budget_bytes || verts >= (uint64_t(1) << 32); };
  if (!tess.empty() && over()) {
    const uint64_t wanted = bytes;
    uint64_t base_triangles = 0;
    for (size_t i : tess) base_triangles += scene.meshes[i].triangle_count();
    for (int iter = 0; iter < 40 && over() && tris > base_triangles; ++iter) {
      // Triangles go with 1/rate²: step by the square root of the excess, at least 10%.
      rate *= std::max(1.1f, float(std::sqrt(double(bytes) / double(s.budget_bytes))));
      bytes = predict(rate, tris, verts);
    }
    char buf[320];
    if (rate == std::max(s.rate, 1e-3f))
      std::snprintf(buf, sizeof buf,
                    "displacement: %.1f MiB at --displacement-rate %.3g px exceeds --displacement-budget %.1f MiB, "
                    "but every edge is already at one segment: not coarsened",
                    wanted / 1048576.0, s.rate, s.budget_bytes / 1048576.0);
    else
      std::snprintf(buf, sizeof buf,
                    "displacement: %.1f MiB at --displacement-rate %.3g px exceeds --displacement-budget %.1f MiB; "
                    "coarsened to %.3g px (%.1f MiB)%s",
                    wanted / 1048576.0, s.rate, s.budget_bytes / 1048576.0, rate, bytes / 1048576.0,
                    bytes > s.budget_bytes ? ", still over: every edge is at one segment" : "");
    stats.warnings.push_back(buf);
  }
  stats.rate = rate;

  // Materials for the micro-meshes: Displacement without bump, Both with the per-pixel bump at
  // the displacement scale (see the file comment).
  std::map<int, int> displaced_material;
  for (size_t i : tess) {
    Mesh& m = scene.meshes[i];
    const Material& mat = scene.materials[m.material];
    Mesh micro = displace_mesh(m, mat, scene.textures[mat.height_texture.texture], metric, rate, s.max_level);
    auto it = displaced_material.find(m.material);
    if (it == displaced_material.end()) {
      scene.materials.push_back(material_after_displacement(mat, " (displaced)"));
      it = displaced_material.emplace(m.material, int(scene.materials.size()) - 1).first;
    }
    micro.material = it->second;
    stats.meshes++;
    stats.base_triangles += m.triangle_count();
    stats.micro_triangles += micro.triangle_count();
    stats.micro_vertices += micro.positions.size();
    stats.mesh_bytes += mesh_bytes(micro);
    m = std::move(micro);
  }
  stats.bytes = stats.mesh_bytes + stats.micro_triangles * kEmbreeBytesPerTriangle;

  // Direct: the mesh stays; its material copy carries the height map for the Accel (mode
  // Displacement: no bump; Both: the bump at the displacement scale, as above).
  std::map<int, int> direct_material;
  std::map<int, bool> pyramid_counted;
  for (size_t i : direct) {
    Mesh& m = scene.meshes[i];
    // (A copy, not a reference: the push_back below may move the materials.)
    const Material mat = scene.materials[m.material];
    auto it = direct_material.find(m.material);
    if (it == direct_material.end()) {
      Material copy = material_after_displacement(mat, " (displaced directly)");
      copy.direct_displacement = {mat.height_texture, mat.displacement_scale, mat.height_midlevel,
                                  mat.height_mode == HeightMode::Displacement};
      scene.materials.push_back(copy);
      it = direct_material.emplace(m.material, int(scene.materials.size()) - 1).first;
      // The alpha coverage filters (render/alpha_coverage.*) act on triangle geometry only.
      if (mat.alpha_mode != AlphaMode::Opaque)
        stats.warnings.push_back("displacement: material '" + mat.name + "' is " +
                                 (mat.alpha_mode == AlphaMode::Mask ? "MASK" : "BLEND") +
                                 "; displaced at ray time (direct), its meshes are drawn opaque (alpha ignored)");
    }
    const int tex = mat.height_texture.texture;
    if (!pyramid_counted[tex]) {
      stats.direct_bytes += HeightMinMaxPyramid::bytes_for(scene.textures[tex].width(), scene.textures[tex].height());
      pyramid_counted[tex] = true;
    }
    stats.direct_bytes += direct_triangle_bytes(m);
    m.material = it->second;
    stats.meshes++;
    stats.direct_meshes++;
    stats.base_triangles += m.triangle_count();
  }
  stats.bytes += stats.direct_bytes;
  if (!direct.empty() && stats.direct_bytes > s.budget_bytes) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "displacement: direct needs %.1f MiB (min-max pyramids + base triangles), over --displacement-budget %.1f MiB",
                  stats.direct_bytes / 1048576.0, s.budget_bytes / 1048576.0);
    stats.warnings.push_back(buf);
  }
  return stats;
}

}  // namespace relief
