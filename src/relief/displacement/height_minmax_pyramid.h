// A min-max mip pyramid of a height texture: per block of cells (the squares between four texel
// centres, over which the micro-surface is linear) the smallest and largest texel value at its
// corners, at every power-of-two block size, so that the height range over any rectangle of texels
// costs at most four node reads plus the wrap (Thonat et al. 2021, "Tessellation-Free Displacement
// Mapping for Ray Tracing", ACM TOG 40(6), its min-max mipmap of the displacement that bounds the displaced
// surface over a part of the UV domain).
//
// Memory: the finest stored level has one node (two floats) per 4×4 texels, so the whole pyramid is
// 8 / 16 · 4/3 = 0.67 bytes per texel — at most the height texture's own size for every stored
// format (8-bit: 1 byte per texel). Up to 2×2 cells (a traversal leaf's) read their 3×3 texels
// themselves (Texture::texel). Built once per texture (render/accel_displaced.* shares it between
// the meshes that use the texture).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "relief/texture/texture.h"

namespace relief {

struct HeightRange {
  float lo = INFINITY, hi = -INFINITY;
  void add(float v) { lo = std::min(lo, v), hi = std::max(hi, v); }
  void add(HeightRange r) { lo = std::min(lo, r.lo), hi = std::max(hi, r.hi); }
};

class HeightMinMaxPyramid {
 public:
  static constexpr int kFirstLevel = 2;  // the finest stored level: 4×4 texels per node

  HeightMinMaxPyramid() = default;
  explicit HeightMinMaxPyramid(const Texture& height);  // channel 0 of level 0

  // Range of channel 0 over texels [x0, x1] × [y0, y1] (inclusive, unwrapped integer texel
  // indices; the texture's wrap modes map them into the image). Conservative: it is the range over
  // the cells [x0, x1 - 1] × [y0, y1 - 1] (see below), a superset.
  HeightRange range(int x0, int x1, int y0, int y1) const {
    return cell_range(x0, std::max(x0, x1 - 1), y0, std::max(y0, y1 - 1));
  }
  // Range over the cells [c0, c1] × [d0, d1], cell (i, j) being the square between texel centres
  // (i, j) and (i + 1, j + 1), i.e. over texels [c0, c1 + 1] × [d0, d1 + 1]. A node of level l
  // stores one 2^l-aligned block of cells, so a block query (the traversal's nodes) reads one node
  // and is exact; other rectangles read at most 2×2 nodes of the first level whose nodes are as
  // large; up to 2×2 cells read their texels.
  HeightRange cell_range(int c0, int c1, int d0, int d1) const;
  // The value of one texel (unwrapped indices), as range() reads it.
  float texel(int x, int y) const;

  // Texel index i of an unbounded row mapped into [0, n) by a wrap mode (glTF sampler semantics).
  static int wrap(int64_t i, int n, Wrap mode);

  // Bytes of the stored levels, and the same predicted for a texture size (the render log's figure).
  uint64_t bytes() const;
  static uint64_t bytes_for(int width, int height);
  int width() const { return width_; }
  int height() const { return height_; }
  const Texture* texture() const { return tex_; }

 private:
  struct Level {
    int width = 0, height = 0;
    std::vector<float> lo_hi;  // 2 floats per node, rows top to bottom
  };
  HeightRange cells_in_image(int c0, int c1, int d0, int d1) const;  // 0 <= c0 <= c1 < width_, same for d
  const Texture* tex_ = nullptr;
  int width_ = 0, height_ = 0;
  Wrap wrap_s_ = Wrap::Repeat, wrap_t_ = Wrap::Repeat;
  std::vector<Level> levels_;  // levels_[k] is level kFirstLevel + k
};

}  // namespace relief
