#include "relief/displacement/height_minmax_pyramid.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>

namespace relief {

namespace {

int wrap_index(int64_t i, int n, Wrap mode) {
  if (i >= 0 && i < n) return int(i);
  if (mode == Wrap::ClampToEdge) return i < 0 ? 0 : n - 1;
  if (mode == Wrap::MirroredRepeat) {
    const int64_t period = 2 * int64_t(n);
    int64_t m = i % period;
    if (m < 0) m += period;
    return int(m < n ? m : period - 1 - m);
  }
  int64_t m = i % n;
  if (m < 0) m += n;
  return int(m);
}

// Cell i of an unbounded row (texels i and i + 1, wrapped) as a cell of [0, n) whose texels hold
// the same values or a superset: Repeat has period n (cell n - 1 pairs texels n - 1 and 0); the
// cells of a mirrored period are the first period's reversed (cell n - 1 is texel n - 1 alone, a
// subset of cell n - 2's; the last cell of the period is texel 0 alone, cell 0's); ClampToEdge
// cells beyond the edges are single edge texels, subsets of the edge cells.
int wrap_cell(int64_t i, int n, Wrap mode) {
  if (mode == Wrap::ClampToEdge) return int(std::clamp<int64_t>(i, 0, n - 1));
  if (mode == Wrap::MirroredRepeat) {
    const int64_t period = 2 * int64_t(n);
    int64_t m = i % period;
    if (m < 0) m += period;
    if (m < n) return int(m);
    return int(std::max<int64_t>(0, period - 2 - m));
  }
  int64_t m = i % n;
  if (m < 0) m += n;
  return int(m);
}

// The pieces of cells [a, b] (unbounded indices) in [0, n) under a wrap mode: at most two intervals
// (a range shorter than n crosses at most one multiple of n, and each side maps monotonically).
int wrapped_pieces(int64_t a, int64_t b, int n, Wrap mode, int out[2][2]) {
  if (mode == Wrap::ClampToEdge) {
    out[0][0] = wrap_cell(a, n, mode), out[0][1] = wrap_cell(b, n, mode);
    return 1;
  }
  if (b - a + 1 >= n) {
    out[0][0] = 0, out[0][1] = n - 1;
    return 1;
  }
  // The first multiple of n above a (floored division).
  int64_t q = a / n;
  if (a % n != 0 && a < 0) --q;
  const int64_t cut = (q + 1) * n;
  int count = 0;
  auto piece = [&](int64_t s, int64_t e) {
    const int p = wrap_cell(s, n, mode), r = wrap_cell(e, n, mode);
    out[count][0] = std::min(p, r), out[count][1] = std::max(p, r);
    ++count;
  };
  if (b < cut) {
    piece(a, b);
  } else {
    piece(a, cut - 1);
    piece(cut, b);
  }
  return count;
}

}  // namespace

int HeightMinMaxPyramid::wrap(int64_t i, int n, Wrap mode) { return wrap_index(i, n, mode); }

HeightMinMaxPyramid::HeightMinMaxPyramid(const Texture& height)
    : tex_(&height), width_(height.width()), height_(height.height()), wrap_s_(height.wrap_s), wrap_t_(height.wrap_t) {
  if (width_ <= 0 || height_ <= 0) return;
  // Level kFirstLevel from the texels, then each coarser level from the 2×2 nodes below it.
  int w = (width_ + 3) >> kFirstLevel, h = (height_ + 3) >> kFirstLevel;
  Level first{w, h, std::vector<float>(2 * size_t(w) * size_t(h))};
  tbb::parallel_for(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& r) {
    for (int by = r.begin(); by != r.end(); ++by)
      for (int bx = 0; bx < w; ++bx) {
        HeightRange hr;
        // The block's cells: their texels and the texel row and column after them (wrapped).
        for (int y = by << kFirstLevel; y <= std::min(height_ - 1, ((by + 1) << kFirstLevel) - 1) + 1; ++y)
          for (int x = bx << kFirstLevel; x <= std::min(width_ - 1, ((bx + 1) << kFirstLevel) - 1) + 1; ++x)
            hr.add(height.texel(wrap_index(x, width_, wrap_s_), wrap_index(y, height_, wrap_t_)).x);
        first.lo_hi[2 * (size_t(by) * w + bx)] = hr.lo;
        first.lo_hi[2 * (size_t(by) * w + bx) + 1] = hr.hi;
      }
  });
  levels_.push_back(std::move(first));
  while (levels_.back().width > 1 || levels_.back().height > 1) {
    const Level& f = levels_.back();
    Level c{(f.width + 1) / 2, (f.height + 1) / 2, {}};
    c.lo_hi.resize(2 * size_t(c.width) * size_t(c.height));
    for (int y = 0; y < c.height; ++y)
      for (int x = 0; x < c.width; ++x) {
        HeightRange hr;
        for (int dy = 0; dy < 2; ++dy)
          for (int dx = 0; dx < 2; ++dx) {
            const int fx = 2 * x + dx, fy = 2 * y + dy;
            if (fx >= f.width || fy >= f.height) continue;
            hr.add(HeightRange{f.lo_hi[2 * (size_t(fy) * f.width + fx)], f.lo_hi[2 * (size_t(fy) * f.width + fx) + 1]});
          }
        c.lo_hi[2 * (size_t(y) * c.width + x)] = hr.lo;
        c.lo_hi[2 * (size_t(y) * c.width + x) + 1] = hr.hi;
      }
    levels_.push_back(std::move(c));
  }
}

float HeightMinMaxPyramid::texel(int x, int y) const {
  return tex_->texel(wrap_index(x, width_, wrap_s_), wrap_index(y, height_, wrap_t_)).x;
}

HeightRange HeightMinMaxPyramid::cells_in_image(int c0, int c1, int d0, int d1) const {
  HeightRange hr;
  if (c1 - c0 <= 1 && d1 - d0 <= 1) {  // up to 2×2 cells (a traversal leaf's): their texels, exact
    for (int y = d0; y <= d1 + 1; ++y)
      for (int x = c0; x <= c1 + 1; ++x) hr.add(texel(x, y));
    return hr;
  }
  // The first level at which the rectangle spans at most 2×2 nodes (one for an aligned block).
  int level = kFirstLevel;
  while (((c1 >> level) - (c0 >> level) > 1 || (d1 >> level) - (d0 >> level) > 1) &&
         level - kFirstLevel + 1 < int(levels_.size()))
    ++level;
  const Level& L = levels_[size_t(level - kFirstLevel)];
  for (int ny = d0 >> level; ny <= std::min(d1 >> level, L.height - 1); ++ny)
    for (int nx = c0 >> level; nx <= std::min(c1 >> level, L.width - 1); ++nx)
      hr.add(HeightRange{L.lo_hi[2 * (size_t(ny) * L.width + nx)], L.lo_hi[2 * (size_t(ny) * L.width + nx) + 1]});
  return hr;
}

HeightRange HeightMinMaxPyramid::cell_range(int c0, int c1, int d0, int d1) const {
  HeightRange hr;
  if (levels_.empty()) return hr;
  int px[2][2], py[2][2];
  const int nx = wrapped_pieces(c0, c1, width_, wrap_s_, px), ny = wrapped_pieces(d0, d1, height_, wrap_t_, py);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) hr.add(cells_in_image(px[i][0], px[i][1], py[j][0], py[j][1]));
  return hr;
}

uint64_t HeightMinMaxPyramid::bytes() const {
  uint64_t b = 0;
  for (const Level& L : levels_) b += L.lo_hi.size() * sizeof(float);
  return b;
}

uint64_t HeightMinMaxPyramid::bytes_for(int width, int height) {
  if (width <= 0 || height <= 0) return 0;
  uint64_t b = 0;
  int w = (width + 3) >> kFirstLevel, h = (height + 3) >> kFirstLevel;
  for (;;) {
    b += 2 * sizeof(float) * uint64_t(w) * uint64_t(h);
    if (w == 1 && h == 1) break;
    w = (w + 1) / 2, h = (h + 1) / 2;
  }
  return b;
}

}  // namespace relief
