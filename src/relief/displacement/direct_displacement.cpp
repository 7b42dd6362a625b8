#include "relief/displacement/direct_displacement.h"

#include <algorithm>
#include <bit>
#include <cmath>

#include "relief/shading/bump_map.h"

namespace relief {

namespace {

using Tri = DirectDisplacedMesh::Triangle;

// Texel coordinates beyond this magnitude leave too few fractional bits for the lattice: such a
// triangle is displaced at its corners only (as is one without UV area).
constexpr float kMaxTexelCoordinate = 16777216.f;  // 2^24

// A line of the arrangement: x = k, y = k, x - y = k (texel space), or base edge k.
enum class LineKind : uint8_t { Vertical, Horizontal, Diagonal, BaseEdge };
struct Line {
  LineKind kind;
  int k;
};

float line_value(LineKind kind, Vec2f xy) {
  return kind == LineKind::Vertical ? xy.x : kind == LineKind::Horizontal ? xy.y : xy.x - xy.y;
}

// A vertex of a clipped cell polygon: a lattice point (i, j), a base corner, or the crossing of
// base edge `edge` with a lattice line (see the header: each computed from its own data only).
enum class VertexKind : uint8_t { Lattice, Corner, Crossing };
struct PolyVertex {
  Vec2f xy;
  VertexKind kind;
  int i = 0, j = 0;  // Lattice
  int edge = 0;      // Corner: the corner; Crossing: the base edge
  Line line{LineKind::Vertical, 0};  // Crossing: the lattice line
  float t = 0;       // Crossing: parameter along the edge in canonical order
};

struct Polygon {
  PolyVertex v[9];
  Line out[9];  // out[k]: the line of the side from v[k] to v[k + 1]
  int n = 0;
};

double orient2d(Vec2f a, Vec2f b, Vec2f c) {
  return (double(b.x) - a.x) * (double(c.y) - a.y) - (double(b.y) - a.y) * (double(c.x) - a.x);
}

// Canonical endpoints of base edge e.
inline void canonical_edge(const Tri& T, int e, int& a, int& b) {
  a = T.forward[e] ? e : (e + 1) % 3;
  b = T.forward[e] ? (e + 1) % 3 : e;
}

// Inside (or on) the half-plane of base edge e.
bool inside(const Tri& T, int e, const PolyVertex& v) {
  if (v.kind == VertexKind::Crossing && v.edge == e) return true;
  if (v.kind == VertexKind::Corner && (v.edge == e || v.edge == (e + 1) % 3)) return true;
  int a, b;
  canonical_edge(T, e, a, b);
  const double s = orient2d(T.xy[a], T.xy[b], v.xy) * (T.forward[e] ? 1.0 : -1.0) * T.orient;
  return s >= 0;
}

// Where side line `l` of a polygon meets base edge e: a crossing in e's canonical order, or the
// corner e shares with base edge l.
PolyVertex meet(const Tri& T, int e, Line l) {
  PolyVertex v;
  if (l.kind == LineKind::BaseEdge) {
    const int c = (l.k == (e + 1) % 3) ? (e + 1) % 3 : e;  // e's end shared with edge l.k
    v.kind = VertexKind::Corner;
    v.edge = c;
    v.xy = T.xy[c];
    return v;
  }
  int a, b;
  canonical_edge(T, e, a, b);
  const float fa = line_value(l.kind, T.xy[a]), fb = line_value(l.kind, T.xy[b]);
  // Not clamped to [0, 1]: clipping by one half-plane at a time makes intermediate vertices on
  // the edge's line beyond its ends, which a later half-plane removes.
  float t = (float(l.k) - fa) / (fb - fa);
  if (!std::isfinite(t)) t = 0;  // parallel (only through rounding): stay at the edge's start
  v.kind = VertexKind::Crossing;
  v.edge = e;
  v.line = l;
  v.t = t;
  v.xy = T.xy[a] * (1 - t) + T.xy[b] * t;
  return v;
}

// Sutherland & Hodgman 1974 ("Reentrant polygon clipping") against base edge e, keeping each
// side's line so that new vertices are made by `meet`.
void clip(const Tri& T, int e, Polygon& P) {
  Polygon out;
  for (int k = 0; k < P.n; ++k) {
    const PolyVertex& cur = P.v[k];
    const PolyVertex& nxt = P.v[(k + 1) % P.n];
    const Line l = P.out[k];
    const bool cin = inside(T, e, cur), nin = inside(T, e, nxt);
    const bool con = cin && ((cur.kind == VertexKind::Crossing && cur.edge == e) ||
                             (cur.kind == VertexKind::Corner && (cur.edge == e || cur.edge == (e + 1) % 3)));
    const bool non = nin && ((nxt.kind == VertexKind::Crossing && nxt.edge == e) ||
                             (nxt.kind == VertexKind::Corner && (nxt.edge == e || nxt.edge == (e + 1) % 3)));
    if (cin) {
      out.v[out.n] = cur;
      out.out[out.n] = (!nin && con) ? Line{LineKind::BaseEdge, e} : l;
      ++out.n;
      if (!nin && !con) {
        out.v[out.n] = meet(T, e, l);
        out.out[out.n] = Line{LineKind::BaseEdge, e};
        ++out.n;
      }
    } else if (nin && !non) {
      out.v[out.n] = meet(T, e, l);
      out.out[out.n] = l;
      ++out.n;
    }
    if (out.n > 7) break;  // cannot happen for a triangle cut by three half-planes
  }
  P = out;
}

PolyVertex lattice(int i, int j) {
  PolyVertex v;
  v.kind = VertexKind::Lattice;
  v.i = i, v.j = j;
  v.xy = {float(i), float(j)};
  return v;
}

// Cell (i, j)'s lower (x - i >= y - j) or upper triangle, clipped to the base triangle.
Polygon cell_polygon(const Tri& T, int i, int j, bool upper) {
  Polygon P;
  P.n = 3;
  if (!upper) {
    P.v[0] = lattice(i, j), P.v[1] = lattice(i + 1, j), P.v[2] = lattice(i + 1, j + 1);
    P.out[0] = {LineKind::Horizontal, j}, P.out[1] = {LineKind::Vertical, i + 1}, P.out[2] = {LineKind::Diagonal, i - j};
  } else {
    P.v[0] = lattice(i, j), P.v[1] = lattice(i + 1, j + 1), P.v[2] = lattice(i, j + 1);
    P.out[0] = {LineKind::Diagonal, i - j}, P.out[1] = {LineKind::Horizontal, j + 1}, P.out[2] = {LineKind::Vertical, i};
  }
  for (int e = 0; e < 3 && P.n >= 3; ++e) {
    bool all = true;
    for (int k = 0; k < P.n && all; ++k) all = inside(T, e, P.v[k]);
    if (!all) clip(T, e, P);
  }
  if (P.n < 3) P.n = 0;
  return P;
}

}  // namespace

DirectDisplacedMesh::Triangle DirectDisplacedMesh::setup(const Mesh& mesh, uint32_t t, const DirectDisplacement& params,
                                                          const Texture& height) {
  const auto& uvs = params.texture.texcoord == 1 ? mesh.uv1 : mesh.uv0;
  const float W = float(height.width()), H = float(height.height());
  const TextureTransform& xf = params.texture.transform;
  Tri T;
  T.ng = mesh.geometric_normal(t);
  if (!std::isfinite(T.ng.x)) T.ng = {0, 0, 1};
  for (int c = 0; c < 3; ++c) {
    const uint32_t i = mesh.indices[3 * size_t(t) + c];
    T.idx[c] = i;
    T.p[c] = mesh.positions[i];
    T.n[c] = mesh.normals.empty() ? T.ng : mesh.normals[i];
    const Vec2f uv = uvs.empty() ? Vec2f(0, 0) : uvs[i];
    const Vec2f st = xf.identity() ? uv : xf.apply(uv);
    T.xy[c] = {st.x * W - 0.5f, st.y * H - 0.5f};
  }
  for (int e = 0; e < 3; ++e) {
    const int a = e, b = (e + 1) % 3;
    // displacement.cpp's canonical order: by position, then index.
    const Vec3f pa = T.p[a], pb = T.p[b];
    bool f;
    if (pa.x != pb.x) f = pa.x < pb.x;
    else if (pa.y != pb.y) f = pa.y < pb.y;
    else if (pa.z != pb.z) f = pa.z < pb.z;
    else f = T.idx[a] <= T.idx[b];
    T.forward[e] = f;
  }
  const double area = orient2d(T.xy[0], T.xy[1], T.xy[2]);
  bool finite = true;
  for (int c = 0; c < 3; ++c)
    finite = finite && std::fabs(T.xy[c].x) < kMaxTexelCoordinate && std::fabs(T.xy[c].y) < kMaxTexelCoordinate;
  T.orient = (finite && std::fabs(area) > 1e-12) ? (area > 0 ? 1.f : -1.f) : 0.f;
  T.inv[0] = T.inv[1] = T.inv[2] = T.inv[3] = 0;
  T.ci0 = T.ci1 = T.cj0 = T.cj1 = 0;
  if (T.orient != 0) {
    const Vec2f e1 = T.xy[1] - T.xy[0], e2 = T.xy[2] - T.xy[0];
    const double inv_det = 1.0 / area;
    T.inv[0] = float(e2.y * inv_det), T.inv[1] = float(-e2.x * inv_det);
    T.inv[2] = float(-e1.y * inv_det), T.inv[3] = float(e1.x * inv_det);
    float x0 = T.xy[0].x, x1 = x0, y0 = T.xy[0].y, y1 = y0;
    for (int c = 1; c < 3; ++c) {
      x0 = std::min(x0, T.xy[c].x), x1 = std::max(x1, T.xy[c].x);
      y0 = std::min(y0, T.xy[c].y), y1 = std::max(y1, T.xy[c].y);
    }
    T.ci0 = int(std::floor(x0)), T.ci1 = int(std::floor(x1)), T.cj0 = int(std::floor(y0)), T.cj1 = int(std::floor(y1));
    for (int e = 0; e < 3; ++e) {
      const Vec2f a = T.xy[e], b = T.xy[(e + 1) % 3];
      const float len = std::sqrt((b.x - a.x) * (b.x - a.x) + (b.y - a.y) * (b.y - a.y));
      const float k = len > 0 ? T.orient / len : 0.f;
      T.line[e][0] = -(b.y - a.y) * k, T.line[e][1] = (b.x - a.x) * k;
      T.line[e][2] = -(T.line[e][0] * a.x + T.line[e][1] * a.y);
    }
  }
  return T;
}

DirectDisplacedMesh::DirectDisplacedMesh(const Mesh& mesh, const DirectDisplacement& params, const Texture& height,
                                         const HeightMinMaxPyramid* pyramid)
    : mesh_(&mesh), params_(params), tex_(&height), pyramid_(pyramid) {
  tris_.resize(mesh.triangle_count());
  for (size_t t = 0; t < tris_.size(); ++t) tris_[t] = setup(mesh, uint32_t(t), params, height);
}

namespace {

struct Evaluator {
  const Tri& T;
  const Texture& tex;
  float scale, mid;

  float texel(int i, int j) const {
    return tex.texel(HeightMinMaxPyramid::wrap(i, tex.width(), tex.wrap_s), HeightMinMaxPyramid::wrap(j, tex.height(), tex.wrap_t)).x;
  }
  // H on the cell triangles (see the header), at any point.
  float height_at(Vec2f xy) const {
    const float fi = std::floor(xy.x), fj = std::floor(xy.y);
    const int i = int(fi), j = int(fj);
    const float fx = xy.x - fi, fy = xy.y - fj;
    const float h00 = texel(i, j), h11 = texel(i + 1, j + 1);
    if (fx >= fy) {
      const float h10 = texel(i + 1, j);
      return h00 + fx * (h10 - h00) + fy * (h11 - h10);
    }
    const float h01 = texel(i, j + 1);
    return h00 + fy * (h01 - h00) + fx * (h11 - h01);
  }
  // H along a lattice line (exactly linear between its two lattice points).
  float height_on(Line l, Vec2f xy) const {
    if (l.kind == LineKind::Vertical) {
      const float fj = std::floor(xy.y);
      const float f = xy.y - fj;
      return (1 - f) * texel(l.k, int(fj)) + f * texel(l.k, int(fj) + 1);
    }
    if (l.kind == LineKind::Horizontal) {
      const float fi = std::floor(xy.x);
      const float f = xy.x - fi;
      return (1 - f) * texel(int(fi), l.k) + f * texel(int(fi) + 1, l.k);
    }
    const float fj = std::floor(xy.y);
    const float f = xy.y - fj;
    const int j = int(fj);
    return (1 - f) * texel(l.k + j, j) + f * texel(l.k + j + 1, j + 1);
  }
  // The displaced point of a polygon vertex and its base barycentrics (b1, b2).
  Vec3f displaced(const PolyVertex& v, Vec2f& b) const {
    Vec3f p, n;
    float h;
    if (v.kind == VertexKind::Corner) {
      p = T.p[v.edge], n = T.n[v.edge];
      b = {v.edge == 1 ? 1.f : 0.f, v.edge == 2 ? 1.f : 0.f};
      h = height_at(v.xy);
    } else if (v.kind == VertexKind::Crossing) {
      int a, c;
      canonical_edge(T, v.edge, a, c);
      // The lerp of displacement.cpp's edge points (lerp2), in the canonical order.
      p = T.p[a] * (1 - v.t) + T.p[c] * v.t;
      n = T.n[a] * (1 - v.t) + T.n[c] * v.t;
      float w[3] = {0, 0, 0};
      w[a] = 1 - v.t, w[c] = v.t;
      b = {w[1], w[2]};
      h = height_on(v.line, v.xy);
    } else {
      const Vec2f d = v.xy - T.xy[0];
      const float b1 = T.inv[0] * d.x + T.inv[1] * d.y, b2 = T.inv[2] * d.x + T.inv[3] * d.y, b0 = 1 - b1 - b2;
      p = T.p[0] * b0 + T.p[1] * b1 + T.p[2] * b2;
      n = T.n[0] * b0 + T.n[1] * b1 + T.n[2] * b2;
      b = {b1, b2};
      h = texel(v.i, v.j);
    }
    Vec3f nrm = normalize(n);
    if (is_black(nrm) || !std::isfinite(nrm.x)) nrm = T.ng;
    return p + nrm * ((h - mid) * scale);
  }
  // The fan of a polygon as micro-triangles wound like the base triangle.
  template <typename F>
  void fan(const Polygon& P, F&& f) const {
    Vec3f q[9];
    Vec2f b[9];
    for (int k = 0; k < P.n; ++k) q[k] = displaced(P.v[k], b[k]);
    for (int k = 1; k + 1 < P.n; ++k) {
      const int i1 = T.orient < 0 ? k + 1 : k, i2 = T.orient < 0 ? k : k + 1;
      MicroTriangle m{{q[0], q[i1], q[i2]}, {b[0], b[i1], b[i2]}, {P.v[0].xy, P.v[i1].xy, P.v[i2].xy}};
      if (f(m)) return;
    }
  }
  // A base triangle without UV area (or beyond the lattice's range): its displaced corners.
  MicroTriangle corners() const {
    MicroTriangle m;
    for (int c = 0; c < 3; ++c) {
      PolyVertex v;
      v.kind = VertexKind::Corner;
      v.edge = c;
      v.xy = T.xy[c];
      m.p[c] = displaced(v, m.b[c]);
      m.xy[c] = v.xy;
    }
    return m;
  }
};

// Slab test of a box; the entry distance in `entry` when it overlaps [tnear, tfar).
bool ray_box(const Bounds3f& b, Vec3f o, Vec3f inv, float tnear, float tfar, float& entry) {
  float t0 = tnear, t1 = tfar;
  const float lo[3] = {b.lo.x, b.lo.y, b.lo.z}, hi[3] = {b.hi.x, b.hi.y, b.hi.z};
  const float oo[3] = {o.x, o.y, o.z}, id[3] = {inv.x, inv.y, inv.z};
  for (int a = 0; a < 3; ++a) {
    if (std::isinf(id[a])) {
      if (oo[a] < lo[a] || oo[a] > hi[a]) return false;
      continue;
    }
    float n = (lo[a] - oo[a]) * id[a], f = (hi[a] - oo[a]) * id[a];
    if (n > f) std::swap(n, f);
    // Slabs widened by a few ulps (the products round).
    f *= 1 + 2e-7f * 3;
    t0 = std::max(t0, n), t1 = std::min(t1, f);
    if (t0 > t1) return false;
  }
  entry = t0;
  return true;
}

}  // namespace


namespace {

// The node's box (see the header): cells [ci0, ci1] × [cj0, cj1] of triangle T.
bool node_box(const Tri& T, const HeightMinMaxPyramid& pyr, float scale, float mid, int ci0, int ci1, int cj0, int cj1,
              Bounds3f& box) {
  // The rectangle clipped to the base triangle (plain Sutherland–Hodgman in floats, a little
  // generous: a point within 1e-3 texel of an edge counts as inside).
  Vec2f poly[8], tmp[8];
  int n = 4;
  poly[0] = {float(ci0), float(cj0)}, poly[1] = {float(ci1 + 1), float(cj0)};
  poly[2] = {float(ci1 + 1), float(cj1 + 1)}, poly[3] = {float(ci0), float(cj1 + 1)};
  for (int e = 0; e < 3 && n > 0; ++e) {
    const float* L = T.line[e];
    float s[8];
    bool all = true;
    for (int k = 0; k < n; ++k) {
      s[k] = L[0] * poly[k].x + L[1] * poly[k].y + L[2] + 1e-3f;
      all = all && s[k] >= 0;
    }
    if (all) continue;
    int m = 0;
    for (int k = 0; k < n && m < 7; ++k) {
      const int k1 = (k + 1) % n;
      if (s[k] >= 0) tmp[m++] = poly[k];
      if ((s[k] >= 0) != (s[k1] >= 0) && m < 8) {
        const float t = s[k] / (s[k] - s[k1]);
        tmp[m++] = poly[k] + (poly[k1] - poly[k]) * t;
      }
    }
    n = m;
    std::copy(tmp, tmp + n, poly);
  }
  if (n == 0) return false;
  Bounds3f pb, nb;
  for (int k = 0; k < n; ++k) {
    const Vec2f d = poly[k] - T.xy[0];
    const float b1 = T.inv[0] * d.x + T.inv[1] * d.y, b2 = T.inv[2] * d.x + T.inv[3] * d.y, b0 = 1 - b1 - b2;
    pb.extend(T.p[0] * b0 + T.p[1] * b1 + T.p[2] * b2);
    nb.extend(T.n[0] * b0 + T.n[1] * b1 + T.n[2] * b2);
  }
  // Unit normals over the hull of nb: each component bounded through |n| in [m, M].
  const Vec3f closest = vmin(vmax(Vec3f(0.f), nb.lo), nb.hi);
  const float m = length(closest), M = length(vmax(vabs(nb.lo), vabs(nb.hi)));
  float ulo[3], uhi[3];
  const float lo[3] = {nb.lo.x, nb.lo.y, nb.lo.z}, hi[3] = {nb.hi.x, nb.hi.y, nb.hi.z};
  for (int a = 0; a < 3; ++a) {
    if (!(m > 1e-6f)) {
      ulo[a] = -1, uhi[a] = 1;  // the hull reaches 0: any direction (the ng fallback included)
    } else {
      ulo[a] = std::max(-1.f, lo[a] / (lo[a] < 0 ? m : M));
      uhi[a] = std::min(1.f, hi[a] / (hi[a] > 0 ? m : M));
    }
  }
  const HeightRange hr = pyr.cell_range(ci0, ci1, cj0, cj1);
  const float d1 = (hr.lo - mid) * scale, d2 = (hr.hi - mid) * scale;
  const float dlo = std::min(d1, d2), dhi = std::max(d1, d2);
  float blo[3], bhi[3];
  const float plo[3] = {pb.lo.x, pb.lo.y, pb.lo.z}, phi[3] = {pb.hi.x, pb.hi.y, pb.hi.z};
  for (int a = 0; a < 3; ++a) {
    const float c[4] = {ulo[a] * dlo, ulo[a] * dhi, uhi[a] * dlo, uhi[a] * dhi};
    const float pad = 1e-5f * (std::fabs(plo[a]) + std::fabs(phi[a]) + std::fabs(dlo) + std::fabs(dhi)) + 1e-30f;
    blo[a] = plo[a] + std::min({c[0], c[1], c[2], c[3]}) - pad;
    bhi[a] = phi[a] + std::max({c[0], c[1], c[2], c[3]}) + pad;
  }
  box.lo = {blo[0], blo[1], blo[2]};
  box.hi = {bhi[0], bhi[1], bhi[2]};
  return true;
}

}  // namespace

Bounds3f DirectDisplacedMesh::bounds(uint32_t tri) const {
  const Tri& T = tris_[tri];
  Bounds3f box;
  if (T.orient == 0) {
    const Evaluator ev{T, *tex_, params_.scale, params_.midlevel};
    const MicroTriangle m = ev.corners();
    for (const Vec3f& p : m.p) box.extend(p);
    return box;
  }
  node_box(T, *pyramid_, params_.scale, params_.midlevel, T.ci0, T.ci1, T.cj0, T.cj1, box);
  return box;
}

bool intersect_micro_triangle(const MicroTriangle& m, Vec3f o, Vec3f d, float tnear, float tfar, float& t_out,
                              Vec3f& weights) {
  const double e1[3] = {double(m.p[1].x) - m.p[0].x, double(m.p[1].y) - m.p[0].y, double(m.p[1].z) - m.p[0].z};
  const double e2[3] = {double(m.p[2].x) - m.p[0].x, double(m.p[2].y) - m.p[0].y, double(m.p[2].z) - m.p[0].z};
  const double dd[3] = {d.x, d.y, d.z};
  const double pv[3] = {dd[1] * e2[2] - dd[2] * e2[1], dd[2] * e2[0] - dd[0] * e2[2], dd[0] * e2[1] - dd[1] * e2[0]};
  const double det = e1[0] * pv[0] + e1[1] * pv[1] + e1[2] * pv[2];
  if (det == 0 || !std::isfinite(det)) return false;
  const double inv = 1.0 / det;
  const double tv[3] = {double(o.x) - m.p[0].x, double(o.y) - m.p[0].y, double(o.z) - m.p[0].z};
  const double u = (tv[0] * pv[0] + tv[1] * pv[1] + tv[2] * pv[2]) * inv;
  if (u < 0 || u > 1) return false;
  const double qv[3] = {tv[1] * e1[2] - tv[2] * e1[1], tv[2] * e1[0] - tv[0] * e1[2], tv[0] * e1[1] - tv[1] * e1[0]};
  const double v = (dd[0] * qv[0] + dd[1] * qv[1] + dd[2] * qv[2]) * inv;
  if (v < 0 || u + v > 1) return false;
  const double t = (e2[0] * qv[0] + e2[1] * qv[1] + e2[2] * qv[2]) * inv;
  if (!(t >= tnear && t < tfar)) return false;
  t_out = float(t);
  if (!(t_out < tfar)) return false;
  weights = {float(1 - u - v), float(u), float(v)};
  return true;
}

namespace {

DirectHit hit_of(const MicroTriangle& m, float t, Vec3f w) {
  DirectHit h;
  h.t = t;
  h.b1 = m.b[0].x * w.x + m.b[1].x * w.y + m.b[2].x * w.z;
  h.b2 = m.b[0].y * w.x + m.b[1].y * w.y + m.b[2].y * w.z;
  Vec3f ng = normalize(cross(m.p[1] - m.p[0], m.p[2] - m.p[0]));
  h.ng = std::isfinite(ng.x) ? ng : Vec3f(0, 0, 1);
  return h;
}

}  // namespace

namespace {

// The micro-triangles of up to 2×2 cells, tested by `test` (true: stop). Cells wholly inside the
// base triangle (the common case) share their lattice points' displaced positions; cells on its
// edges are clipped (cell_polygon).
template <typename F>
bool leaf(const Tri& T, const Evaluator& ev, int ci0, int ci1, int cj0, int cj1, F&& test) {
  const int w = ci1 - ci0 + 2, h = cj1 - cj0 + 2;  // lattice points: at most 3 × 3
  bool inside_all = true;
  PolyVertex lv[9];
  for (int j = 0; j < h && inside_all; ++j)
    for (int i = 0; i < w && inside_all; ++i) {
      lv[j * w + i] = lattice(ci0 + i, cj0 + j);
      for (int e = 0; e < 3 && inside_all; ++e) inside_all = inside(T, e, lv[j * w + i]);
    }
  if (inside_all) {
    Vec3f q[9];
    Vec2f b[9];
    for (int k = 0; k < w * h; ++k) q[k] = ev.displaced(lv[k], b[k]);
    for (int j = 0; j + 1 < h; ++j)
      for (int i = 0; i + 1 < w; ++i) {
        const int a = j * w + i, r = a + 1, d = a + w + 1, u = a + w;  // (i,j) (i+1,j) (i+1,j+1) (i,j+1)
        const int tris[2][3] = {{a, r, d}, {a, d, u}};
        for (const auto& t3 : tris) {
          const int i1 = T.orient < 0 ? t3[2] : t3[1], i2 = T.orient < 0 ? t3[1] : t3[2];
          const MicroTriangle m{{q[t3[0]], q[i1], q[i2]}, {b[t3[0]], b[i1], b[i2]}, {lv[t3[0]].xy, lv[i1].xy, lv[i2].xy}};
          if (test(m)) return true;
        }
      }
    return false;
  }
  for (int j = cj0; j <= cj1; ++j)
    for (int i = ci0; i <= ci1; ++i)
      for (int upper = 0; upper < 2; ++upper) {
        const Polygon P = cell_polygon(T, i, j, upper == 1);
        bool stop = false;
        if (P.n >= 3) ev.fan(P, [&](const MicroTriangle& m) { return stop = test(m); });
        if (stop) return true;
      }
  return false;
}

}  // namespace

bool DirectDisplacedMesh::intersect(uint32_t tri, Vec3f o, Vec3f d, float tnear, float tfar, DirectHit& hit,
                                    bool any) const {
  const Tri& T = tris_[tri];
  const Evaluator ev{T, *tex_, params_.scale, params_.midlevel};
  float best = tfar;
  bool found = false;
  auto test = [&](const MicroTriangle& m) {
    float t;
    Vec3f w;
    if (intersect_micro_triangle(m, o, d, tnear, best, t, w)) {
      best = t;
      hit = hit_of(m, t, w);
      found = true;
      return any;
    }
    return false;
  };
  if (T.orient == 0) {
    test(ev.corners());
    return found;
  }
  const Vec3f inv{1.f / d.x, 1.f / d.y, 1.f / d.z};
  struct Node {
    int ci0, ci1, cj0, cj1;
    float entry;
  };
  Node stack[128];
  int top = 0;
  stack[top++] = {T.ci0, T.ci1, T.cj0, T.cj1, tnear};
  while (top > 0) {
    const Node nd = stack[--top];
    if (nd.entry >= best) continue;
    if (nd.ci1 - nd.ci0 <= 1 && nd.cj1 - nd.cj0 <= 1) {  // a leaf: up to 2×2 cells
      if (leaf(T, ev, nd.ci0, nd.ci1, nd.cj0, nd.cj1, test)) return true;
      continue;
    }
    // Split at the coarsest power-of-two boundary inside the range (the axis with the larger
    // one), so that nodes are the pyramid's aligned blocks and each reads one pyramid node.
    const int ki = std::bit_width(unsigned(nd.ci0 ^ nd.ci1)) - 1, kj = std::bit_width(unsigned(nd.cj0 ^ nd.cj1)) - 1;
    Node c[2];
    if (ki >= kj) {
      const int cut = int(unsigned(nd.ci1) >> ki << ki);  // (two's complement: also across 0)
      c[0] = {nd.ci0, cut - 1, nd.cj0, nd.cj1, 0}, c[1] = {cut, nd.ci1, nd.cj0, nd.cj1, 0};
    } else {
      const int cut = int(unsigned(nd.cj1) >> kj << kj);
      c[0] = {nd.ci0, nd.ci1, nd.cj0, cut - 1, 0}, c[1] = {nd.ci0, nd.ci1, cut, nd.cj1, 0};
    }
    bool ok[2];
    for (int k = 0; k < 2; ++k) {
      Bounds3f box;
      ok[k] = node_box(T, *pyramid_, params_.scale, params_.midlevel, c[k].ci0, c[k].ci1, c[k].cj0, c[k].cj1, box) &&
              ray_box(box, o, inv, tnear, best, c[k].entry);
    }
    if (ok[0] && ok[1] && c[1].entry < c[0].entry) std::swap(c[0], c[1]);
    // Far child first on the stack, so the near one is popped next.
    if (ok[0] && ok[1]) {
      stack[top++] = c[1];
      stack[top++] = c[0];
    } else if (ok[0] || ok[1]) {
      stack[top++] = ok[0] ? c[0] : c[1];
    }
    if (top > 126) top = 126;  // depth is about 2·log2(cells) < 64: never reached
  }
  return found;
}

void DirectDisplacedMesh::for_each_micro_triangle(uint32_t tri, const std::function<void(const MicroTriangle&)>& f) const {
  const Tri& T = tris_[tri];
  const Evaluator ev{T, *tex_, params_.scale, params_.midlevel};
  if (T.orient == 0) {
    f(ev.corners());
    return;
  }
  for (int j = T.cj0; j <= T.cj1; ++j)
    for (int i = T.ci0; i <= T.ci1; ++i)
      for (int upper = 0; upper < 2; ++upper) {
        const Polygon P = cell_polygon(T, i, j, upper == 1);
        if (P.n >= 3) ev.fan(P, [&](const MicroTriangle& m) {
          f(m);
          return false;
        });
      }
}

bool DirectDisplacedMesh::locate(const Mesh& mesh, uint32_t tri, const DirectDisplacement& params,
                                 const Texture& height, float b1, float b2, MicroTriangle& out, Vec3f& weights) {
  const Tri T = setup(mesh, tri, params, height);
  const Evaluator ev{T, height, params.scale, params.midlevel};
  if (T.orient == 0) {
    out = ev.corners();
    weights = {1 - b1 - b2, b1, b2};
    return true;
  }
  const Vec2f xy = T.xy[0] * (1 - b1 - b2) + T.xy[1] * b1 + T.xy[2] * b2;
  const int ci = int(std::floor(xy.x)), cj = int(std::floor(xy.y));
  float best = -INFINITY;
  auto search = [&](int i0, int i1, int j0, int j1) {
    for (int j = std::max(j0, T.cj0); j <= std::min(j1, T.cj1); ++j)
      for (int i = std::max(i0, T.ci0); i <= std::min(i1, T.ci1); ++i)
        for (int upper = 0; upper < 2; ++upper) {
          const Polygon P = cell_polygon(T, i, j, upper == 1);
          if (P.n < 3) continue;
          ev.fan(P, [&](const MicroTriangle& m) {
            const double area = orient2d(m.xy[0], m.xy[1], m.xy[2]);
            if (area == 0) return false;
            const float w0 = float(orient2d(m.xy[1], m.xy[2], xy) / area), w1 = float(orient2d(m.xy[2], m.xy[0], xy) / area);
            const Vec3f w{w0, w1, 1 - w0 - w1};
            const float worst = std::min({w.x, w.y, w.z});
            if (worst > best) best = worst, out = m, weights = w;
            return false;
          });
        }
  };
  search(ci, ci, cj, cj);
  if (best < -1e-4f) search(ci - 1, ci + 1, cj - 1, cj + 1);
  return best > -INFINITY;
}

Mesh micro_surface_mesh(const DirectDisplacedMesh& dm) {
  Mesh out;
  out.name = dm.mesh().name + " (micro-surface)";
  out.material = dm.mesh().material;
  for (uint32_t t = 0; t < dm.triangle_count(); ++t)
    dm.for_each_micro_triangle(t, [&](const MicroTriangle& m) {
      for (int c = 0; c < 3; ++c) {
        out.indices.push_back(uint32_t(out.positions.size()));
        out.positions.push_back(m.p[c]);
      }
    });
  return out;
}

}  // namespace relief
