// MikkTSpace, written for relief so that it reproduces the reference implementation (mikktspace.c by
// Morten S. Mikkelsen, entry point genTangSpaceDefault) bit for bit.
//
// Bit identity needs two things: every binary32 operation in the same order as the reference (this file is
// compiled with -ffp-contract=off, see CMakeLists.txt), and the same decisions wherever the reference is
// order dependent. The phases, and what of the reference each one must reproduce:
//
//  1. Triangle list. Faces are split into triangles in face order; a quad is split along its shorter uv
//     diagonal (ties: shorter position diagonal, then 0-2), triangles (0,1,2),(0,2,3) or (0,1,3),(1,2,3).
//  2. Weld. Corners with equal position, normal and uv (C float ==) share one "representative" corner. Which
//     corner represents a class only matters through the sign of zero (-0 == +0). A hash table per grid cell
//     finds the classes; only in a cell where some class mixes -0 and +0 we pick, to be exact, the same
//     representative as the reference: its 2048-cell grid along the longest bounding box axis, then a recursive median-of-box
//     split inside each cell with its exact swap sequence, and in each leaf the first entry of the class.
//     Cells are independent, so they run in parallel.
//  3. Triangles whose welded corners have two equal positions are "degenerate" and are left out; the good ones
//     keep their order. Per good triangle: the first order derivatives of eq. 18/19 of the thesis, sign from the
//     uv winding, magnitudes; a triangle with zero uv area or a zero derivative is "group with anything".
//     Quads whose two triangles disagree in orientation are forced to one (the larger uv area wins).
//  4. Edge adjacency over welded corners. The reference sorts edges by (min, max, triangle) and pairs each
//     unpaired edge with the next opposite-wound unpaired edge of the same key. We bucket edges by their
//     smaller endpoint with a stable counting sort, so inside a bucket entries are in triangle order, and pair
//     them the same way; buckets are independent.
//  5. Groups ("4 rules"): triangle corners sharing a welded vertex, connected through edges around it and of
//     equal orientation. Done sequentially in the reference's depth first order, because the first group
//     that reaches a "group with anything" triangle fixes its orientation.
//  6. One tangent space per group: the angle-weighted average of the projected, normalised derivatives of its
//     triangles (in ascending triangle order). With the 180 degree threshold a group is split only where
//     projected derivatives are exactly opposite; a cheap sufficient test proves the common case and the
//     exact pairwise rule runs otherwise. Groups are independent, so they run in parallel.
//  7. Output per corner; a quad corner that got two spaces averages them (order free) and takes the
//     orientation of the later group. Degenerate triangles then copy the space of the first good corner with
//     the same welded vertex; a quad with one degenerate triangle fills its fourth corner from a coinciding
//     corner. Corners that got nothing keep the reference's initial space (1,0,0), sign -1.
#include "relief/mesh/mikktspace.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <bit>
#include <cfloat>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <numbers>
#include <string>
#include <type_traits>
#include <utility>

#include <sys/mman.h>

#include "relief/error.h"

namespace relief {
namespace {

using Clock = std::chrono::steady_clock;

// ---------------------------------------------------------------------------------------------------------
// binary32 helpers, each in the evaluation order the reference uses.

inline Vec3f sub3(Vec3f a, Vec3f b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3f add3(Vec3f a, Vec3f b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Vec3f mul3(float s, Vec3f v) { return {s * v.x, s * v.y, s * v.z}; }
inline float dot3(Vec3f a, Vec3f b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline float sq_len3(Vec3f v) { return v.x * v.x + v.y * v.y + v.z * v.z; }
inline bool same3(Vec3f a, Vec3f b) { return a.x == b.x && a.y == b.y && a.z == b.z; }
// "not zero" in the reference's sense: magnitude above the smallest normal float.
inline bool nonzero(float v) { return std::fabs(v) > FLT_MIN; }
inline bool nonzero3(Vec3f v) { return nonzero(v.x) || nonzero(v.y) || nonzero(v.z); }
// Reciprocal length first, then a scale: that is how the reference normalises.
inline Vec3f unit3(Vec3f v) { return mul3(1.0f / std::sqrt(sq_len3(v)), v); }
// Removes the component along n (n as given, not renormalised) and normalises what is left, if anything.
inline Vec3f project_unit(Vec3f n, Vec3f v) {
  Vec3f w = sub3(v, mul3(dot3(n, v), n));
  return nonzero3(w) ? unit3(w) : w;
}

// Triangle flags, as in the reference.
constexpr uint8_t kDegenerate = 1;
constexpr uint8_t kQuadOneDegenerate = 2;
constexpr uint8_t kGroupWithAny = 4;
constexpr uint8_t kOrientPreserving = 8;

// A tangent space as the reference carries it around.
struct TSpace {
  Vec3f os;  // normalised tangent (s direction)
  float mag_s;
  Vec3f ot;  // normalised bitangent (t direction)
  float mag_t;
};

bool same_tspace(const TSpace& a, const TSpace& b) {
  return a.mag_s == b.mag_s && a.mag_t == b.mag_t && same3(a.os, b.os) && same3(a.ot, b.ot);
}

// Average of the two spaces a quad corner receives from its two triangles. Identical spaces are kept as they
// are (averaging them would not be exact). Symmetric in its arguments.
TSpace average_tspace(const TSpace& a, const TSpace& b) {
  if (same_tspace(a, b)) return a;
  TSpace r;
  r.mag_s = 0.5f * (a.mag_s + b.mag_s);
  r.mag_t = 0.5f * (a.mag_t + b.mag_t);
  r.os = add3(a.os, b.os);
  r.ot = add3(a.ot, b.ot);
  if (nonzero3(r.os)) r.os = unit3(r.os);
  if (nonzero3(r.ot)) r.ot = unit3(r.ot);
  return r;
}

// Uninitialised, trivially copyable scratch array. Large ones ask for transparent huge pages: the phases
// below touch a few hundred bytes per triangle of fresh memory, and page faults are a visible part of the
// run time otherwise. Pages never touched cost nothing, so capacities can be generous.
template <class T>
class Buffer {
  static_assert(std::is_trivially_copyable_v<T>);

 public:
  Buffer() = default;
  explicit Buffer(size_t n) { allocate(n); }
  Buffer(Buffer&& o) noexcept : p_(std::exchange(o.p_, nullptr)), n_(std::exchange(o.n_, 0)) {}
  Buffer& operator=(Buffer&& o) noexcept {
    if (this != &o) {
      std::free(p_);
      p_ = std::exchange(o.p_, nullptr);
      n_ = std::exchange(o.n_, 0);
    }
    return *this;
  }
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;
  ~Buffer() { std::free(p_); }

  void allocate(size_t n) {
    std::free(p_);
    p_ = nullptr;
    n_ = n;
    if (n == 0) return;
    size_t bytes = n * sizeof(T);
    constexpr size_t kHuge = size_t(2) << 20;
    if (bytes >= 2 * kHuge) {
      bytes = (bytes + kHuge - 1) / kHuge * kHuge;
      p_ = static_cast<T*>(std::aligned_alloc(kHuge, bytes));
#ifdef MADV_HUGEPAGE
      if (p_) madvise(p_, bytes, MADV_HUGEPAGE);
#endif
    } else {
      p_ = static_cast<T*>(std::malloc(bytes));
    }
    if (!p_) throw std::bad_alloc();
  }
  T* data() { return p_; }
  const T* data() const { return p_; }
  size_t size() const { return n_; }
  bool empty() const { return n_ == 0; }
  T& operator[](size_t i) { return p_[i]; }
  const T& operator[](size_t i) const { return p_[i]; }

 private:
  T* p_ = nullptr;
  size_t n_ = 0;
};

template <class F>
void parallel_range(size_t n, size_t grain, F&& body) {
  if (n == 0) return;
  if (n <= grain) {
    body(size_t(0), n);
    return;
  }
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, grain),
                    [&](const tbb::blocked_range<size_t>& r) { body(r.begin(), r.end()); });
}

template <class T>
void fill_parallel(Buffer<T>& b, T value) {
  parallel_range(b.size(), 1 << 16, [&](size_t lo, size_t hi) { std::fill(b.data() + lo, b.data() + hi, value); });
}

// ---------------------------------------------------------------------------------------------------------
// Phase 2: the weld.

constexpr int kWeldCells = 2048;

// The reference evaluates this in a non-inlined function so that it is the same for equal inputs; plain
// binary32 without contraction gives that here as well. NaN (only from an empty box) goes to cell 0.
inline int weld_cell(float lo, float hi, float v) {
  const float f = static_cast<float>(kWeldCells) * ((v - lo) / (hi - lo));
  if (!(f >= 0.0f)) return 0;
  const int i = f < static_cast<float>(kWeldCells) ? static_cast<int>(f) : kWeldCells - 1;
  return std::min(i, kWeldCells - 1);
}

struct WeldEntry {
  float p[3];
  uint32_t slot;  // position in the triangle list
};

struct WeldContext {
  const MikkTSpaceInput* mesh;
  uint32_t* rep;  // per triangle list slot: corner id, replaced by the representative corner
};

inline bool same_corner(const MikkTSpaceInput& m, uint32_t a, uint32_t b) {
  if (a == b) return true;
  return same3(m.positions[a], m.positions[b]) && same3(m.normals[a], m.normals[b]) &&
         m.texcoords[a].x == m.texcoords[b].x && m.texcoords[a].y == m.texcoords[b].y;
}

// Final step inside one box: each entry joins the first earlier entry (in box order) with equal attributes.
void weld_leaf(const WeldContext& ctx, const WeldEntry* e, int count) {
  for (int l = 1; l < count; ++l) {
    const uint32_t mine = ctx.rep[e[l].slot];
    for (int l2 = 0; l2 < l; ++l2) {
      const uint32_t other = ctx.rep[e[l2].slot];
      if (same_corner(*ctx.mesh, mine, other)) {
        ctx.rep[e[l].slot] = other;
        break;
      }
    }
  }
}

// Recursive box split of one cell, with an explicit stack. The split plane is the box middle on its longest
// axis; the in-place partition below makes exactly the reference's swaps, because the order of the entries
// in the final boxes decides which corner becomes the representative.
void weld_cell_entries(const WeldContext& ctx, WeldEntry* e, int count, std::vector<std::pair<int, int>>& stack) {
  stack.clear();
  stack.emplace_back(0, count - 1);
  while (!stack.empty()) {
    const auto [lo, hi] = stack.back();
    stack.pop_back();
    float mn[3], mx[3];
    for (int c = 0; c < 3; ++c) mn[c] = mx[c] = e[lo].p[c];
    for (int l = lo + 1; l <= hi; ++l)
      for (int c = 0; c < 3; ++c) {
        const float v = e[l].p[c];
        if (mn[c] > v)
          mn[c] = v;
        else if (mx[c] < v)
          mx[c] = v;
      }
    const float dx = mx[0] - mn[0], dy = mx[1] - mn[1], dz = mx[2] - mn[2];
    const int axis = (dy > dx && dy > dz) ? 1 : (dz > dx ? 2 : 0);
    const float split = 0.5f * (mx[axis] + mn[axis]);
    // Stop once the middle is no longer strictly inside the box (NaN also stops here).
    if (!(split < mx[axis] && split > mn[axis])) {
      weld_leaf(ctx, e + lo, hi - lo + 1);
      continue;
    }
    // Hoare-style partition: from the left find an entry not below the split, from the right one below it,
    // swap them; the meeting entry goes to the side it belongs to.
    int left = lo, right = hi;
    while (left < right) {
      bool have_left = false, have_right = false;
      while (!have_left && left < right) {
        have_left = !(e[left].p[axis] < split);
        if (!have_left) ++left;
      }
      while (!have_right && left < right) {
        have_right = e[right].p[axis] < split;
        if (!have_right) --right;
      }
      if (have_left && have_right) {
        std::swap(e[left], e[right]);
        ++left;
        --right;
      }
    }
    if (left == right) {
      if (e[right].p[axis] < split)
        ++left;
      else
        --right;
    }
    if (left < hi) stack.emplace_back(left, hi);
    if (lo < right) stack.emplace_back(lo, right);
  }
}

// Bitwise identical attributes (stronger than same_corner, which lets -0 and +0 match).
inline bool identical_corner(const MikkTSpaceInput& m, uint32_t a, uint32_t b) {
  return std::memcmp(&m.positions[a], &m.positions[b], sizeof(Vec3f)) == 0 &&
         std::memcmp(&m.normals[a], &m.normals[b], sizeof(Vec3f)) == 0 &&
         std::memcmp(&m.texcoords[a], &m.texcoords[b], sizeof(Vec2f)) == 0;
}

// Hash of a corner, consistent with same_corner(): -0 hashes like +0 (NaN never matches anyway).
inline uint32_t float_key(float v) { return v == 0.0f ? 0u : std::bit_cast<uint32_t>(v); }
inline size_t corner_hash(const MikkTSpaceInput& mesh, uint32_t c) {
  const Vec3f p = mesh.positions[c], n = mesh.normals[c];
  const Vec2f t = mesh.texcoords[c];
  const uint32_t w[8] = {float_key(p.x), float_key(p.y), float_key(p.z), float_key(n.x),
                         float_key(n.y), float_key(n.z), float_key(t.x), float_key(t.y)};
  uint64_t h = 0x9E3779B97F4A7C15ull;
  for (uint32_t v : w) h = (h ^ v) * 0xFF51AFD7ED558CCDull;
  return static_cast<size_t>(h ^ (h >> 29));
}

void weld(const MikkTSpaceInput& mesh, Buffer<uint32_t>& rep) {
  const size_t n = rep.size();
  // Fixed chunks of the triangle list, so that the parallel passes below give the sequential result.
  const size_t chunks = std::min<size_t>(64, (n + 4095) / 4096);
  auto chunk_begin = [&](size_t c) { return n * c / chunks; };
  // Bounding box over the triangle list, strict comparisons as in the reference. Chunk boxes merged in any
  // order differ from the sequential one at most in the sign of a zero bound, which changes no cell below.
  std::vector<Vec3f> chunk_lo(chunks), chunk_hi(chunks);
  tbb::parallel_for(size_t(0), chunks, [&](size_t c) {
    Vec3f mn = mesh.positions[rep[chunk_begin(c)]], mx = mn;
    for (size_t i = chunk_begin(c) + 1; i < chunk_begin(c + 1); ++i) {
      const Vec3f p = mesh.positions[rep[i]];
      if (mn.x > p.x) mn.x = p.x; else if (mx.x < p.x) mx.x = p.x;
      if (mn.y > p.y) mn.y = p.y; else if (mx.y < p.y) mx.y = p.y;
      if (mn.z > p.z) mn.z = p.z; else if (mx.z < p.z) mx.z = p.z;
    }
    chunk_lo[c] = mn;
    chunk_hi[c] = mx;
  });
  Vec3f mn = chunk_lo[0], mx = chunk_hi[0];
  for (size_t c = 1; c < chunks; ++c) {
    for (int a = 0; a < 3; ++a) {
      if (mn[a] > chunk_lo[c][a]) mn[a] = chunk_lo[c][a];
      if (mx[a] < chunk_hi[c][a]) mx[a] = chunk_hi[c][a];
    }
  }
  const Vec3f dim = sub3(mx, mn);
  int axis = 0;
  float lo = mn.x, hi = mx.x;
  if (dim.y > dim.x && dim.y > dim.z) {
    axis = 1;
    lo = mn.y;
    hi = mx.y;
  } else if (dim.z > dim.x) {
    axis = 2;
    lo = mn.z;
    hi = mx.z;
  }
  auto cell_of = [&](size_t i) { return weld_cell(lo, hi, mesh.positions[rep[i]][axis]); };

  // Counting sort of the slots into cells; slots enter their cell in triangle list order (per chunk counts,
  // so chunk c writes after chunks 0..c-1 in every cell).
  std::vector<uint32_t> counts(chunks * kWeldCells, 0);
  tbb::parallel_for(size_t(0), chunks, [&](size_t c) {
    uint32_t* cnt = &counts[c * kWeldCells];
    for (size_t i = chunk_begin(c); i < chunk_begin(c + 1); ++i) ++cnt[cell_of(i)];
  });
  std::vector<uint32_t> start(kWeldCells + 1, 0);
  uint32_t sum = 0;
  for (int k = 0; k < kWeldCells; ++k) {
    start[k] = sum;
    for (size_t c = 0; c < chunks; ++c) sum += std::exchange(counts[c * kWeldCells + k], sum);
  }
  start[kWeldCells] = sum;
  Buffer<uint32_t> table(n);
  tbb::parallel_for(size_t(0), chunks, [&](size_t c) {
    uint32_t* cursor = &counts[c * kWeldCells];
    for (size_t i = chunk_begin(c); i < chunk_begin(c + 1); ++i) table[cursor[cell_of(i)]++] = static_cast<uint32_t>(i);
  });

  // Which corner represents a class matters only through the sign of zero: members of a class compare equal,
  // so unless a class mixes -0 and +0 its members are bitwise identical and any representative gives the same
  // result. So each cell is first welded with a hash table (first entry of a class represents it); only a
  // cell with a class that mixes signs of zero is redone with the reference's box splits.
  const WeldContext ctx{&mesh, rep.data()};
  tbb::parallel_for(tbb::blocked_range<int>(0, kWeldCells, 8), [&](const tbb::blocked_range<int>& r) {
    std::vector<WeldEntry> entries;
    std::vector<std::pair<int, int>> stack;
    std::vector<uint32_t> hash_table, found;
    for (int k = r.begin(); k < r.end(); ++k) {
      const uint32_t b = start[k], e = start[k + 1];
      if (e - b < 2) continue;
      size_t size = 16;
      while (size < 2 * size_t(e - b)) size *= 2;
      const size_t mask = size - 1;
      hash_table.assign(size, UINT32_MAX);
      found.resize(e - b);
      bool mixed = false;
      for (uint32_t j = b; j < e; ++j) {
        const uint32_t corner = rep[table[j]];
        size_t h = corner_hash(mesh, corner) & mask;
        for (;; h = (h + 1) & mask) {
          const uint32_t other = hash_table[h];
          if (other == UINT32_MAX) {
            hash_table[h] = corner;
            found[j - b] = corner;
            break;
          }
          if (same_corner(mesh, corner, other)) {
            found[j - b] = other;
            mixed = mixed || !identical_corner(mesh, corner, other);
            break;
          }
        }
      }
      if (!mixed) {
        for (uint32_t j = b; j < e; ++j) rep[table[j]] = found[j - b];
        continue;
      }
      entries.resize(e - b);
      for (uint32_t j = b; j < e; ++j) {
        const uint32_t slot = table[j];
        const Vec3f p = mesh.positions[rep[slot]];
        entries[j - b] = WeldEntry{{p.x, p.y, p.z}, slot};
      }
      weld_cell_entries(ctx, entries.data(), static_cast<int>(e - b), stack);
    }
  });
}

// Corner order of the triangles a face is split into (phase 1): a triangle, or one half of a quad split
// along 0-2 or 1-3.
constexpr uint8_t kPatterns[5][3] = {{0, 1, 2}, {0, 1, 2}, {0, 2, 3}, {0, 1, 3}, {1, 2, 3}};

// ---------------------------------------------------------------------------------------------------------
// Phase 6 helpers: the tangent space of a set of triangles around one welded vertex.

struct GroupScratch {
  struct Member {
    uint32_t tri;      // good triangle index
    uint8_t corner;    // which corner of it is the group's vertex
    bool any;          // "group with anything" triangle
    bool well_formed;  // projected derivatives were normalised from a safe length (fast test only)
    Vec3f os, ot;      // projected, normalised derivatives
  };
  std::vector<Member> members;
  std::vector<uint32_t> subset;
  std::vector<std::vector<uint32_t>> unique_sets;
};

struct Mesh {
  const MikkTSpaceInput* in = nullptr;
  // Good triangles, in the reference's order (input order, degenerate ones removed).
  Buffer<uint32_t> g_rep;     // 3 per triangle: representative corner of each corner
  Buffer<uint32_t> g_face;    // face of the triangle
  Buffer<uint8_t> g_pattern;  // which corners of the face (kPatterns)
  Buffer<uint8_t> g_flags;
  Buffer<TSpace> g_deriv;  // per triangle: os, ot (signed, normalised) and their magnitudes
};

// Angle weighted average over `subset` (indices into scratch.members, ascending triangle order), as in the
// thesis: each triangle contributes its projected derivatives weighted by its angle at the vertex.
TSpace evaluate_space(const Mesh& m, Vec3f n, const GroupScratch& scratch, const std::vector<uint32_t>& subset) {
  TSpace res{{0, 0, 0}, 0, {0, 0, 0}, 0};
  float angle_sum = 0;
  const auto& pos = m.in->positions;
  for (uint32_t idx : subset) {
    const GroupScratch::Member& mb = scratch.members[idx];
    if (mb.any) continue;
    const uint32_t t = mb.tri;
    const int k = mb.corner;
    const Vec3f p0 = pos[m.g_rep[3 * t + (k > 0 ? k - 1 : 2)]];
    const Vec3f p1 = pos[m.g_rep[3 * t + k]];
    const Vec3f p2 = pos[m.g_rep[3 * t + (k < 2 ? k + 1 : 0)]];
    const Vec3f e1 = project_unit(n, sub3(p0, p1));
    const Vec3f e2 = project_unit(n, sub3(p2, p1));
    float c = dot3(e1, e2);
    c = c > 1 ? 1 : (c < -1 ? -1 : c);
    // The reference calls the double precision acos here.
    const float angle = static_cast<float>(std::acos(static_cast<double>(c)));
    const TSpace& d = m.g_deriv[t];
    res.os = add3(res.os, mul3(angle, mb.os));
    res.ot = add3(res.ot, mul3(angle, mb.ot));
    res.mag_s += angle * d.mag_s;
    res.mag_t += angle * d.mag_t;
    angle_sum += angle;
  }
  if (nonzero3(res.os)) res.os = unit3(res.os);
  if (nonzero3(res.ot)) res.ot = unit3(res.ot);
  if (angle_sum > 0) {
    res.mag_s /= angle_sum;
    res.mag_t /= angle_sum;
  }
  return res;
}

inline bool safe_length(Vec3f v) {
  const float l2 = sq_len3(v);
  return l2 > 1e-30f && l2 < 1e30f;
}

// Fills scratch.members (sorted by triangle) for a group; returns true when the fast test proves that with
// the 180 degree threshold no pair of members is separated, i.e. the whole group is one subgroup.
// Proof of the test: all non-"any" members have unit vectors within 88.8 degrees of the first one, so any
// two are less than 177.7 degrees apart and their computed dot product is far above -1.
bool prepare_group(const Mesh& m, Vec3f n, uint32_t rep, const uint32_t* tris, uint32_t count,
                   GroupScratch& scratch) {
  auto& mem = scratch.members;
  mem.resize(count);
  for (uint32_t i = 0; i < count; ++i) mem[i].tri = tris[i];
  std::sort(mem.begin(), mem.end(), [](const auto& a, const auto& b) { return a.tri < b.tri; });
  int first_good = -1;
  bool simple = true;
  for (uint32_t i = 0; i < count; ++i) {
    GroupScratch::Member& mb = mem[i];
    const uint32_t t = mb.tri;
    mb.corner = m.g_rep[3 * t] == rep ? 0 : (m.g_rep[3 * t + 1] == rep ? 1 : 2);
    mb.any = (m.g_flags[t] & kGroupWithAny) != 0;
    const TSpace& d = m.g_deriv[t];
    const Vec3f ws = sub3(d.os, mul3(dot3(n, d.os), n));
    const Vec3f wt = sub3(d.ot, mul3(dot3(n, d.ot), n));
    const bool ns = nonzero3(ws), nt = nonzero3(wt);
    mb.os = ns ? unit3(ws) : ws;
    mb.ot = nt ? unit3(wt) : wt;
    mb.well_formed = ns && nt && safe_length(ws) && safe_length(wt);
    if (mb.any || !simple) continue;
    if (!mb.well_formed) {
      simple = false;
    } else if (first_good < 0) {
      first_good = static_cast<int>(i);
    } else {
      const GroupScratch::Member& r = mem[first_good];
      if (!(dot3(r.os, mb.os) > 0.02f && dot3(r.ot, mb.ot) > 0.02f)) simple = false;
    }
  }
  return simple;
}

}  // namespace

std::vector<CornerTangent> compute_mikktspace(const MikkTSpaceInput& mesh) { return compute_mikktspace(mesh, nullptr); }

std::vector<CornerTangent> compute_mikktspace(const MikkTSpaceInput& in, MikkTSpacePhaseTimes* times) {
  auto t_last = Clock::now();
  auto lap = [&](double MikkTSpacePhaseTimes::*field) {
    const auto now = Clock::now();
    if (times) times->*field = std::chrono::duration<double>(now - t_last).count();
    t_last = now;
  };

  // ---- validation and the triangle list (phase 1)
  const size_t nfaces = in.face_sizes.size();
  Buffer<uint32_t> face_first(nfaces + 1);  // first corner of each face
  Buffer<uint32_t> face_tri(nfaces + 1);    // first triangle of each face
  uint64_t ncorners64 = 0, ntri64 = 0;
  for (size_t f = 0; f < nfaces; ++f) {
    const unsigned s = in.face_sizes[f];
    if (s != 3 && s != 4)
      throw Error("MikkTSpace: face " + std::to_string(f) + " has " + std::to_string(s) +
                  " corners; only triangles and quads are supported");
    face_first[f] = static_cast<uint32_t>(ncorners64);
    face_tri[f] = static_cast<uint32_t>(ntri64);
    ncorners64 += s;
    ntri64 += s == 3 ? 1 : 2;
    if (ncorners64 >= (uint64_t(1) << 30)) throw Error("MikkTSpace: mesh has too many corners");
  }
  if (in.positions.size() != ncorners64 || in.normals.size() != ncorners64 || in.texcoords.size() != ncorners64)
    throw Error("MikkTSpace: face sizes add up to " + std::to_string(ncorners64) + " corners but there are " +
                std::to_string(in.positions.size()) + " positions, " + std::to_string(in.normals.size()) +
                " normals and " + std::to_string(in.texcoords.size()) + " texture coordinates");
  const uint32_t ncorners = static_cast<uint32_t>(ncorners64);
  const uint32_t ntri = static_cast<uint32_t>(ntri64);
  face_first[nfaces] = ncorners;
  face_tri[nfaces] = ntri;

  // The reference's initial space: tangent (1,0,0), orientation false (sign -1).
  // The result is large and freshly allocated: ask for huge pages before the first touch (see Buffer).
  std::vector<CornerTangent> out;
  out.reserve(ncorners);
#ifdef MADV_HUGEPAGE
  if (ncorners * sizeof(CornerTangent) >= (size_t(8) << 20)) {
    const uintptr_t lo = (reinterpret_cast<uintptr_t>(out.data()) + (size_t(2) << 20) - 1) & ~((uintptr_t(2) << 20) - 1);
    const uintptr_t hi = (reinterpret_cast<uintptr_t>(out.data() + ncorners)) & ~((uintptr_t(2) << 20) - 1);
    if (hi > lo) madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);
  }
#endif
  out.resize(ncorners, CornerTangent{Vec3f(1, 0, 0), -1.0f});
  if (ntri == 0) return out;

  const auto& P = in.positions;
  const auto& T = in.texcoords;
  // Per triangle list slot: the original corner id, replaced by the representative corner in the weld.
  Buffer<uint32_t> rep(3 * size_t(ntri));
  Buffer<uint32_t> tri_face(ntri);
  Buffer<uint8_t> tri_pattern(ntri);
  parallel_range(nfaces, 1 << 13, [&](size_t b, size_t e) {
    for (size_t f = b; f < e; ++f) {
      const uint32_t c = face_first[f], t = face_tri[f];
      tri_face[t] = static_cast<uint32_t>(f);
      if (in.face_sizes[f] == 3) {
        tri_pattern[t] = 0;
      } else {
        // Quad: split along the shorter uv diagonal; uv is taken as (u, v, 1) like the reference does. Ties
        // go to the shorter position diagonal, then to 0-2.
        auto uv_dist = [&](uint32_t a, uint32_t b2) {
          return sq_len3(sub3(Vec3f(T[b2].x, T[b2].y, 1.0f), Vec3f(T[a].x, T[a].y, 1.0f)));
        };
        const float uv02 = uv_dist(c, c + 2), uv13 = uv_dist(c + 1, c + 3);
        bool diag02;
        if (uv02 < uv13)
          diag02 = true;
        else if (uv13 < uv02)
          diag02 = false;
        else
          diag02 = !(sq_len3(sub3(P[c + 3], P[c + 1])) < sq_len3(sub3(P[c + 2], P[c])));
        tri_face[t + 1] = static_cast<uint32_t>(f);
        tri_pattern[t] = diag02 ? 1 : 3;
        tri_pattern[t + 1] = diag02 ? 2 : 4;
        for (int k = 0; k < 3; ++k) rep[3 * size_t(t + 1) + k] = c + kPatterns[tri_pattern[t + 1]][k];
      }
      for (int k = 0; k < 3; ++k) rep[3 * size_t(t) + k] = c + kPatterns[tri_pattern[t]][k];
    }
  });
  auto slot_corner = [&](const Buffer<uint32_t>& face, const Buffer<uint8_t>& pattern, size_t tri, int k) {
    return face_first[face[tri]] + kPatterns[pattern[tri]][k];
  };
  lap(&MikkTSpacePhaseTimes::setup);

  // ---- weld (phase 2)
  weld(in, rep);
  lap(&MikkTSpacePhaseTimes::weld);

  // ---- degenerate triangles and per-triangle attributes (phase 3)
  Buffer<uint8_t> tri_flags(ntri);
  parallel_range(ntri, 1 << 14, [&](size_t b, size_t e) {
    for (size_t t = b; t < e; ++t) {
      const Vec3f p0 = P[rep[3 * t]], p1 = P[rep[3 * t + 1]], p2 = P[rep[3 * t + 2]];
      tri_flags[t] = (same3(p0, p1) || same3(p0, p2) || same3(p1, p2)) ? kDegenerate : 0;
    }
  });
  size_t ndegen = 0;
  for (uint32_t t = 0; t < ntri; ++t) ndegen += tri_flags[t] & kDegenerate;
  // Quads with exactly one degenerate triangle get their fourth corner filled at the end.
  size_t nquad_one = 0;
  if (ndegen > 0)
    for (size_t f = 0; f < nfaces; ++f) {
      if (in.face_sizes[f] != 4) continue;
      const uint32_t t = face_tri[f];
      if (((tri_flags[t] ^ tri_flags[t + 1]) & kDegenerate) != 0) {
        tri_flags[t] |= kQuadOneDegenerate;
        tri_flags[t + 1] |= kQuadOneDegenerate;
        ++nquad_one;
      }
    }
  // Good triangles first in input order (what the reference's reordering amounts to).
  const uint32_t ng = static_cast<uint32_t>(ntri - ndegen);
  Buffer<uint32_t> good_tris, degen_tris;
  Mesh m;
  m.in = &in;
  m.g_flags.allocate(ng);
  m.g_deriv.allocate(ng);
  if (ndegen == 0) {
    m.g_rep = std::move(rep);
    m.g_face = std::move(tri_face);
    m.g_pattern = std::move(tri_pattern);
  } else {
    good_tris.allocate(ng);
    degen_tris.allocate(ndegen);
    size_t a = 0, d = 0;
    for (uint32_t t = 0; t < ntri; ++t) (tri_flags[t] & kDegenerate ? degen_tris[d++] : good_tris[a++]) = t;
    m.g_rep.allocate(3 * size_t(ng));
    m.g_face.allocate(ng);
    m.g_pattern.allocate(ng);
    parallel_range(ng, 1 << 13, [&](size_t b, size_t e) {
      for (size_t g = b; g < e; ++g) {
        const uint32_t t = good_tris[g];
        for (int k = 0; k < 3; ++k) m.g_rep[3 * g + k] = rep[3 * size_t(t) + k];
        m.g_face[g] = tri_face[t];
        m.g_pattern[g] = tri_pattern[t];
      }
    });
  }
  parallel_range(ng, 1 << 13, [&](size_t b, size_t e) {
    for (size_t g = b; g < e; ++g) {
      // First order derivatives (thesis eq. 18 and 19) from the welded corners.
      const uint32_t* r = &m.g_rep[3 * g];
      const Vec3f v1 = P[r[0]], v2 = P[r[1]], v3 = P[r[2]];
      const Vec2f t1 = T[r[0]], t2 = T[r[1]], t3 = T[r[2]];
      const float t21x = t2.x - t1.x, t21y = t2.y - t1.y, t31x = t3.x - t1.x, t31y = t3.y - t1.y;
      const Vec3f d1 = sub3(v2, v1), d2 = sub3(v3, v1);
      const float area2 = t21x * t31y - t21y * t31x;  // signed uv area times 2
      const Vec3f os = sub3(mul3(t31y, d1), mul3(t21y, d2));
      const Vec3f ot = add3(mul3(-t31x, d1), mul3(t21x, d2));
      const uint8_t old = ndegen ? tri_flags[good_tris[g]] : 0;
      uint8_t flags = (old & kQuadOneDegenerate) | kGroupWithAny;
      if (area2 > 0) flags |= kOrientPreserving;
      TSpace d{{0, 0, 0}, 0, {0, 0, 0}, 0};
      if (nonzero(area2)) {
        const float abs_area = std::fabs(area2);
        const float len_s = std::sqrt(sq_len3(os)), len_t = std::sqrt(sq_len3(ot));
        const float s = (flags & kOrientPreserving) ? 1.0f : -1.0f;
        if (nonzero(len_s)) d.os = mul3(s / len_s, os);
        if (nonzero(len_t)) d.ot = mul3(s / len_t, ot);
        d.mag_s = len_s / abs_area;
        d.mag_t = len_t / abs_area;
        if (nonzero(d.mag_s) && nonzero(d.mag_t)) flags &= static_cast<uint8_t>(~kGroupWithAny);
      }
      m.g_flags[g] = flags;
      m.g_deriv[g] = d;
    }
  });
  // A quad whose two (good) triangles disagree in orientation takes one orientation: the first triangle's
  // unless it is the one with the smaller uv area while the second is healthy.
  auto uv_area = [&](size_t g) {
    const uint32_t* r = &m.g_rep[3 * g];
    const Vec2f t1 = T[r[0]], t2 = T[r[1]], t3 = T[r[2]];
    const float t21x = t2.x - t1.x, t21y = t2.y - t1.y, t31x = t3.x - t1.x, t31y = t3.y - t1.y;
    const float a = t21x * t31y - t21y * t31x;
    return a < 0 ? -a : a;
  };
  parallel_range(ng > 0 ? ng - 1 : 0, 1 << 14, [&](size_t b, size_t e) {
    for (size_t g = b; g < e; ++g) {
      if (m.g_face[g] != m.g_face[g + 1]) continue;
      const uint8_t fa = m.g_flags[g], fb = m.g_flags[g + 1];
      if (((fa ^ fb) & kOrientPreserving) == 0) continue;
      const bool keep_first = (fb & kGroupWithAny) != 0 || uv_area(g) >= uv_area(g + 1);
      const size_t src = keep_first ? g : g + 1, dst = keep_first ? g + 1 : g;
      m.g_flags[dst] =
          static_cast<uint8_t>((m.g_flags[dst] & ~kOrientPreserving) | (m.g_flags[src] & kOrientPreserving));
    }
  });
  lap(&MikkTSpacePhaseTimes::triangles);

  // ---- edge adjacency (phase 4). nbr[3g+e]: good triangle across edge e (corner e -> e+1), or -1.
  const size_t nslots = 3 * size_t(ng);
  Buffer<int32_t> nbr(nslots);
  fill_parallel(nbr, int32_t(-1));
  {
    auto edge_end = [&](size_t j) { return m.g_rep[j % 3 < 2 ? j + 1 : j - 2]; };
    // Stable counting sort of the edges by their smaller welded endpoint. After the scatter, end[v] is the end
    // of bucket v and the start of bucket v + 1.
    Buffer<uint32_t> end(ncorners);
    fill_parallel(end, uint32_t(0));
    for (size_t j = 0; j < nslots; ++j) ++end[std::min(m.g_rep[j], edge_end(j))];
    uint32_t sum = 0;
    for (uint32_t v = 0; v < ncorners; ++v) sum += std::exchange(end[v], sum);
    Buffer<uint32_t> edges(nslots);  // edge ids 3 * triangle + edge number
    for (size_t j = 0; j < nslots; ++j) edges[end[std::min(m.g_rep[j], edge_end(j))]++] = static_cast<uint32_t>(j);
    // Inside a bucket the entries are in triangle order, as in the reference's (min, max, triangle) order.
    // Each unpaired edge pairs with the first later unpaired edge of the same endpoints and opposite winding.
    parallel_range(ncorners, 1 << 14, [&](size_t vb, size_t ve) {
      for (size_t v = vb; v < ve; ++v) {
        const uint32_t b = v == 0 ? 0 : end[v - 1], e = end[v];
        for (uint32_t x = b; x + 1 < e; ++x) {
          const uint32_t ex = edges[x];
          if (nbr[ex] != -1) continue;
          const uint32_t sx = m.g_rep[ex], tx = edge_end(ex);
          for (uint32_t y = x + 1; y < e; ++y) {
            const uint32_t ey = edges[y];
            if (nbr[ey] != -1) continue;
            if (m.g_rep[ey] == tx && edge_end(ey) == sx) {
              nbr[ex] = static_cast<int32_t>(ey / 3);
              nbr[ey] = static_cast<int32_t>(ex / 3);
              break;
            }
          }
        }
      }
    });
  }
  lap(&MikkTSpacePhaseTimes::neighbors);

  // ---- groups (phase 5), sequential depth first in the reference's order.
  Buffer<int32_t> assigned(nslots);
  fill_parallel(assigned, int32_t(-1));
  // At most one group per good triangle corner; only what is used gets touched.
  Buffer<uint32_t> grp_rep(nslots), grp_first(nslots + 1), members(nslots);
  Buffer<uint8_t> grp_orient(nslots);
  uint32_t ngroups = 0, nmembers = 0;
  {
    std::vector<uint32_t> stack;
    for (uint32_t f = 0; f < ng; ++f) {
      if (m.g_flags[f] & kGroupWithAny) continue;
      for (int i = 0; i < 3; ++i) {
        if (assigned[3 * size_t(f) + i] >= 0) continue;
        const int32_t gid = static_cast<int32_t>(ngroups++);
        const uint32_t r = m.g_rep[3 * size_t(f) + i];
        const bool orient = (m.g_flags[f] & kOrientPreserving) != 0;
        grp_rep[gid] = r;
        grp_orient[gid] = orient;
        grp_first[gid] = nmembers;
        assigned[3 * size_t(f) + i] = gid;
        members[nmembers++] = f;
        // Neighbours across the two edges at this corner; the one across edge i is visited first.
        stack.clear();
        const int32_t right = nbr[3 * size_t(f) + (i > 0 ? i - 1 : 2)], left = nbr[3 * size_t(f) + i];
        if (right >= 0) stack.push_back(static_cast<uint32_t>(right));
        if (left >= 0) stack.push_back(static_cast<uint32_t>(left));
        while (!stack.empty()) {
          const uint32_t t = stack.back();
          stack.pop_back();
          const uint32_t* tr = &m.g_rep[3 * size_t(t)];
          const int k = tr[0] == r ? 0 : (tr[1] == r ? 1 : (tr[2] == r ? 2 : -1));
          if (k < 0) continue;
          int32_t* as = &assigned[3 * size_t(t)];
          if (as[k] >= 0) continue;  // already in this group or in another one
          uint8_t& fl = m.g_flags[t];
          // The first group to reach a "group with anything" triangle decides its orientation.
          if ((fl & kGroupWithAny) && as[0] < 0 && as[1] < 0 && as[2] < 0)
            fl = static_cast<uint8_t>((fl & ~kOrientPreserving) | (orient ? kOrientPreserving : 0));
          if (((fl & kOrientPreserving) != 0) != orient) continue;
          members[nmembers++] = t;
          as[k] = gid;
          const int32_t r2 = nbr[3 * size_t(t) + (k > 0 ? k - 1 : 2)], l2 = nbr[3 * size_t(t) + k];
          if (r2 >= 0) stack.push_back(static_cast<uint32_t>(r2));
          if (l2 >= 0) stack.push_back(static_cast<uint32_t>(l2));
        }
      }
    }
    grp_first[ngroups] = nmembers;
  }
  nbr = Buffer<int32_t>();
  lap(&MikkTSpacePhaseTimes::groups);

  // ---- one tangent space per group (phase 6)
  Buffer<TSpace> spaces(ngroups);
  Buffer<uint8_t> split(ngroups);
  parallel_range(ngroups, 256, [&](size_t b, size_t e) {
    GroupScratch scratch;
    for (size_t g = b; g < e; ++g) {
      const uint32_t first = grp_first[g], count = grp_first[g + 1] - first;
      const Vec3f n = in.normals[grp_rep[g]];
      split[g] = !prepare_group(m, n, grp_rep[g], &members[first], count, scratch);
      if (split[g]) continue;
      scratch.subset.resize(count);
      for (uint32_t i = 0; i < count; ++i) scratch.subset[i] = i;
      spaces[g] = evaluate_space(m, n, scratch, scratch.subset);
    }
  });
  // Groups the fast test could not clear: the reference's exact rule. Triangle f's corner takes the space of
  // the members t with (either is "group with anything") or (same face) or (both projected derivative cosines
  // above the threshold cosine), a set that may differ from triangle to triangle.
  std::vector<TSpace> extra_spaces;
  std::vector<int32_t> extra_of;  // per good triangle corner: index into extra_spaces, or -1
  {
    const float cos_threshold = static_cast<float>(
        std::cos(static_cast<double>((180.0f * static_cast<float>(std::numbers::pi)) / 180.0f)));
    GroupScratch scratch;
    for (uint32_t g = 0; g < ngroups; ++g) {
      if (!split[g]) continue;
      if (extra_of.empty()) extra_of.assign(nslots, -1);
      const uint32_t first = grp_first[g], count = grp_first[g + 1] - first;
      const Vec3f n = in.normals[grp_rep[g]];
      prepare_group(m, n, grp_rep[g], &members[first], count, scratch);
      const auto& mem = scratch.members;
      scratch.unique_sets.clear();
      std::vector<int32_t> set_space;
      for (uint32_t i = 0; i < count; ++i) {
        scratch.subset.clear();
        for (uint32_t j = 0; j < count; ++j) {
          const bool any = mem[i].any || mem[j].any;
          const bool same_face = m.g_face[mem[i].tri] == m.g_face[mem[j].tri];
          const float cs = dot3(mem[i].os, mem[j].os), ct = dot3(mem[i].ot, mem[j].ot);
          if (any || same_face || (cs > cos_threshold && ct > cos_threshold)) scratch.subset.push_back(j);
        }
        size_t u = 0;
        while (u < scratch.unique_sets.size() && scratch.unique_sets[u] != scratch.subset) ++u;
        if (u == scratch.unique_sets.size()) {
          scratch.unique_sets.push_back(scratch.subset);
          set_space.push_back(static_cast<int32_t>(extra_spaces.size()));
          extra_spaces.push_back(evaluate_space(m, n, scratch, scratch.subset));
        }
        extra_of[3 * size_t(mem[i].tri) + mem[i].corner] = set_space[u];
      }
    }
  }
  lap(&MikkTSpacePhaseTimes::spaces);

  // ---- output (phase 7), one face at a time. Good triangles of a face are consecutive; in the common case
  // without degenerate triangles good triangle = triangle.
  parallel_range(nfaces, 1 << 12, [&](size_t b, size_t e) {
    // First good triangle of face b.
    size_t g = ndegen == 0 ? face_tri[b]
                           : static_cast<size_t>(std::lower_bound(good_tris.data(), good_tris.data() + ng,
                                                                  face_tri[b]) - good_tris.data());
    for (size_t f = b; f < e; ++f) {
      TSpace acc[4];
      int hits[4] = {0, 0, 0, 0};
      int32_t last_group[4] = {-1, -1, -1, -1};
      for (; g < ng && m.g_face[g] == f; ++g) {
        for (int k = 0; k < 3; ++k) {
          const size_t j = 3 * g + k;
          const int32_t gid = assigned[j];
          if (gid < 0) continue;
          const TSpace& s = (!extra_of.empty() && extra_of[j] >= 0) ? extra_spaces[extra_of[j]] : spaces[gid];
          const int c = kPatterns[m.g_pattern[g]][k];
          acc[c] = hits[c] == 0 ? s : average_tspace(acc[c], s);
          ++hits[c];
          last_group[c] = std::max(last_group[c], gid);  // the reference writes groups in id order
        }
      }
      for (int c = 0; c < in.face_sizes[f]; ++c)
        if (hits[c] > 0)
          out[face_first[f] + c] = CornerTangent{acc[c].os, grp_orient[last_group[c]] ? 1.0f : -1.0f};
    }
  });

  // Degenerate triangles copy whole spaces in the reference; only tangent and sign are output, so copying the
  // output entries is the same.
  if (ndegen > 0) {
    // Degenerate triangles (not half of a quad with one good triangle) copy the space of the first good
    // triangle corner, in good triangle order, with the same welded vertex.
    Buffer<int32_t> first_use(ncorners);
    fill_parallel(first_use, int32_t(-1));
    for (size_t j = nslots; j-- > 0;) first_use[m.g_rep[j]] = static_cast<int32_t>(j);
    for (size_t d = 0; d < ndegen; ++d) {
      const uint32_t t = degen_tris[d];
      if (tri_flags[t] & kQuadOneDegenerate) continue;
      for (int k = 0; k < 3; ++k) {
        const int32_t j = first_use[rep[3 * size_t(t) + k]];
        if (j < 0) continue;
        out[slot_corner(tri_face, tri_pattern, t, k)] = out[slot_corner(m.g_face, m.g_pattern, j / 3, j % 3)];
      }
    }
    // A quad with one degenerate triangle: its corner outside the good triangle copies the space of a good
    // triangle corner at the same position.
    if (nquad_one > 0) {
      for (uint32_t g = 0; g < ng; ++g) {
        if (!(m.g_flags[g] & kQuadOneDegenerate)) continue;
        const uint32_t c0 = face_first[m.g_face[g]];
        const uint8_t* pat = kPatterns[m.g_pattern[g]];
        const int present = (1 << pat[0]) | (1 << pat[1]) | (1 << pat[2]);
        const int missing = !(present & 2) ? 1 : (!(present & 4) ? 2 : (!(present & 8) ? 3 : 0));
        const Vec3f target = P[c0 + missing];
        for (int k = 0; k < 3; ++k) {
          if (same3(P[c0 + pat[k]], target)) {
            out[c0 + missing] = out[c0 + pat[k]];
            break;
          }
        }
      }
    }
  }
  lap(&MikkTSpacePhaseTimes::output);
  return out;
}

}  // namespace relief
