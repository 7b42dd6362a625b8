// Which surface point of the low-poly mesh each bake sample stands for: the texel grid of the
// output map laid over LOW's UV layout. A sample at texture coordinates (s, t) belongs to the
// triangle whose UV image contains it, with that triangle's barycentrics there.
//
// Coverage follows the top-left rule of rasterisers (a point on an edge shared by two triangles
// belongs to exactly one of them), with each edge function evaluated in double precision and in a
// canonical vertex order, so that the two triangles of a shared edge see exactly opposite values.
// A sample that still lies in more than one triangle's UV image is an overlap (stacked islands,
// e.g. mirrored halves on top of each other): the triangle met first (lowest mesh, then triangle
// index) keeps it, and the overlap is counted.
#pragma once

#include <cstdint>
#include <vector>

#include "relief/math/vec.h"
#include "relief/scene/scene.h"

namespace relief::bake {

// The sub-texel sample positions of `count` samples: Hammersley points (i + 1/2) / count and the
// base-2 radical inverse of i (Hammersley 1960; stratified in every elementary interval of base 2
// when count is a power of two), shifted by half a cell so that count = 1 is the texel centre.
std::vector<Vec2f> texel_sample_offsets(int count);

// A sample's place on LOW: mesh index (-1: no triangle covers it), triangle, barycentrics of the
// triangle's vertices 1 and 2 (Embree's u, v: the point is (1-b1-b2) P0 + b1 P1 + b2 P2).
struct UvSample {
  int32_t mesh = -1;
  uint32_t triangle = 0;
  float b1 = 0, b2 = 0;
};

// The triangles of `scene` whose UV image (UV set `uv_set`, glTF convention: v = 0 at the top row)
// reaches each band of `band_rows` texel rows of a size x size map, in (mesh, triangle) order.
struct UvBands {
  int size = 0, band_rows = 0;
  std::vector<std::vector<std::pair<int32_t, uint32_t>>> triangles;  // per band
};
UvBands bin_uv_triangles(const Scene& scene, int uv_set, int size, int band_rows);

// Rasterises band `band` of `bands`: for each texel row y in the band (top row first), each texel
// x and each offset k, the sample at texture coordinates ((x + o_k.x) / size, (y + o_k.y) / size).
// out gets rows * size * offsets.size() entries (row-major, samples of a texel consecutive);
// `overlapped` counts the samples that more than one triangle covers.
void rasterize_band(const Scene& scene, int uv_set, const UvBands& bands, int band, const std::vector<Vec2f>& offsets,
                    std::vector<UvSample>* out, uint64_t* overlapped);

}  // namespace relief::bake
