#include "relief/tools/bake/uv_raster.h"

#include <algorithm>
#include <cmath>

namespace relief::bake {

std::vector<Vec2f> texel_sample_offsets(int count) {
  std::vector<Vec2f> offsets;
  offsets.reserve(size_t(count));
  for (int i = 0; i < count; ++i) {
    uint32_t bits = uint32_t(i);  // base-2 radical inverse: the bits of i mirrored behind the point
    bits = (bits << 16) | (bits >> 16);
    bits = ((bits & 0x00ff00ffu) << 8) | ((bits & 0xff00ff00u) >> 8);
    bits = ((bits & 0x0f0f0f0fu) << 4) | ((bits & 0xf0f0f0f0u) >> 4);
    bits = ((bits & 0x33333333u) << 2) | ((bits & 0xccccccccu) >> 2);
    bits = ((bits & 0x55555555u) << 1) | ((bits & 0xaaaaaaaau) >> 1);
    const double radical = double(bits) * 0x1p-32;
    // Half a cell of the 1/count grid on both axes: count = 1 gives (0.5, 0.5).
    const double y = std::fmod(radical + 0.5 / count, 1.0);
    offsets.push_back({float((i + 0.5) / count), float(y)});
  }
  return offsets;
}

namespace {

// Edge function of the directed edge a -> b at p, twice the signed area of (a, b, p), in double
// and in a canonical order of the two endpoints, so that b -> a gives exactly the negation.
double edge_function(Vec2f a, Vec2f b, double px, double py) {
  const bool swap = b.x < a.x || (b.x == a.x && b.y < a.y);
  const Vec2f lo = swap ? b : a, hi = swap ? a : b;
  const double e = (double(hi.x) - lo.x) * (py - lo.y) - (double(hi.y) - lo.y) * (px - lo.x);
  return swap ? -e : e;
}

// The top-left rule for a triangle of positive area (counter-clockwise in (x, y) as laid out, the
// winding normalised by the caller): a point exactly on edge a -> b is inside when the edge is a
// "top" edge (horizontal, running toward -x) or a "left" edge (running toward -y).
bool owns_edge(Vec2f a, Vec2f b) { return (a.y == b.y && b.x < a.x) || b.y < a.y; }

struct UvTriangle {
  Vec2f q[3];  // texel-space corners (u * size, v * size), counter-clockwise
  bool flipped;
  double area2;
};

bool uv_triangle(const Mesh& m, const std::vector<Vec2f>& uv, uint32_t t, int size, UvTriangle* out) {
  const uint32_t* idx = &m.indices[3 * size_t(t)];
  for (int k = 0; k < 3; ++k) {
    const Vec2f u = uv[idx[k]];
    if (!std::isfinite(u.x) || !std::isfinite(u.y)) return false;
    out->q[k] = {u.x * float(size), u.y * float(size)};
  }
  out->area2 = edge_function(out->q[0], out->q[1], out->q[2].x, out->q[2].y);
  if (!(std::fabs(out->area2) > 0)) return false;  // no UV area: no texel belongs to it
  out->flipped = out->area2 < 0;  // mirrored islands are wound the other way
  if (out->flipped) std::swap(out->q[1], out->q[2]), out->area2 = -out->area2;
  return true;
}

}  // namespace

UvBands bin_uv_triangles(const Scene& scene, int uv_set, int size, int band_rows) {
  UvBands bands;
  bands.size = size;
  bands.band_rows = band_rows;
  bands.triangles.resize(size_t((size + band_rows - 1) / band_rows));
  for (size_t mi = 0; mi < scene.meshes.size(); ++mi) {
    const Mesh& m = scene.meshes[mi];
    const std::vector<Vec2f>& uv = uv_set == 1 ? m.uv1 : m.uv0;
    if (uv.empty()) continue;
    for (uint32_t t = 0; t < uint32_t(m.triangle_count()); ++t) {
      UvTriangle tri;
      if (!uv_triangle(m, uv, t, size, &tri)) continue;
      const float lo = std::min({tri.q[0].y, tri.q[1].y, tri.q[2].y}), hi = std::max({tri.q[0].y, tri.q[1].y, tri.q[2].y});
      // Rows whose sample offsets may fall inside [lo, hi]: floor(lo) .. floor(hi), within the map
      // (UVs outside [0,1] are not wrapped: the bake writes one copy of the layout).
      const int first = std::max(0, int(std::floor(std::max(lo, -1.f))));
      const int last = std::min(size - 1, int(std::floor(std::min(hi, float(size)))));
      for (int band = first / band_rows; band <= last / band_rows && last >= first; ++band)
        bands.triangles[size_t(band)].push_back({int32_t(mi), t});
    }
  }
  return bands;
}

void rasterize_band(const Scene& scene, int uv_set, const UvBands& bands, int band, const std::vector<Vec2f>& offsets,
                    std::vector<UvSample>* out, uint64_t* overlapped) {
  const int size = bands.size;
  const int y0 = band * bands.band_rows, y1 = std::min(size, y0 + bands.band_rows);
  const size_t per_texel = offsets.size();
  out->assign(size_t(y1 - y0) * size_t(size) * per_texel, UvSample{});
  uint64_t overlaps = 0;
  for (const auto& [mi, t] : bands.triangles[size_t(band)]) {
    const Mesh& m = scene.meshes[size_t(mi)];
    const std::vector<Vec2f>& uv = uv_set == 1 ? m.uv1 : m.uv0;
    UvTriangle tri;
    if (!uv_triangle(m, uv, t, size, &tri)) continue;
    const Vec2f* q = tri.q;
    const float xlo = std::min({q[0].x, q[1].x, q[2].x}), xhi = std::max({q[0].x, q[1].x, q[2].x});
    const float ylo = std::min({q[0].y, q[1].y, q[2].y}), yhi = std::max({q[0].y, q[1].y, q[2].y});
    const int tx0 = std::max(0, int(std::floor(std::max(xlo, -1.f)))), tx1 = std::min(size - 1, int(std::floor(std::min(xhi, float(size)))));
    const int ty0 = std::max(y0, int(std::floor(std::max(ylo, -1.f)))), ty1 = std::min(y1 - 1, int(std::floor(std::min(yhi, float(size)))));
    const bool own[3] = {owns_edge(q[1], q[2]), owns_edge(q[2], q[0]), owns_edge(q[0], q[1])};
    for (int y = ty0; y <= ty1; ++y)
      for (int x = tx0; x <= tx1; ++x)
        for (size_t k = 0; k < per_texel; ++k) {
          const double px = x + double(offsets[k].x), py = y + double(offsets[k].y);
          // w_i: the edge opposite corner i, so w_i / area is corner i's barycentric.
          const double w[3] = {edge_function(q[1], q[2], px, py), edge_function(q[2], q[0], px, py),
                               edge_function(q[0], q[1], px, py)};
          bool inside = true;
          for (int e = 0; e < 3 && inside; ++e) inside = w[e] > 0 || (w[e] == 0 && own[e]);
          if (!inside) continue;
          UvSample& s = (*out)[(size_t(y - y0) * size_t(size) + size_t(x)) * per_texel + k];
          if (s.mesh >= 0) {
            ++overlaps;
            continue;
          }
          // Barycentrics of the file's corners 1 and 2 (undoing the winding swap).
          const double c1 = w[1] / tri.area2, c2 = w[2] / tri.area2;
          s.mesh = mi;
          s.triangle = t;
          s.b1 = float(tri.flipped ? c2 : c1);
          s.b2 = float(tri.flipped ? c1 : c2);
        }
  }
  *overlapped += overlaps;
}

}  // namespace relief::bake
