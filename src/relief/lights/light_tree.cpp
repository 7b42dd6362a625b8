// Light tree (Conty Estevez & Kulla 2018); see light_tree.h.
//
// Build: top-down, binned (12 bins per axis on the light centroids), choosing the split with the
// paper's surface-area-orientation heuristic (SAOH, §4.1):
//   cost = K_r · (φ_L · M_A(L) · M_Ω(L) + φ_R · M_A(R) · M_Ω(R)),   K_r = longest extent / extent along the axis,
// M_A the box surface area and M_Ω the orientation measure of the cone (the integral of the cosine
// falloff over the sphere). Compared with a plain longest-axis midpoint split, it keeps lights of
// different facing (a ceiling panel and a wall panel at the same place) in different subtrees,
// which is where the orientation term of the importance can tell them apart; the binned sweep is
// O(n) per level, like a midpoint split. Every leaf holds one light, so a subtree over k lights has
// exactly 2k − 1 nodes, which fixes the depth-first node layout before the children are built and
// lets the two halves be built in parallel into their own ranges. From depth 32 on the split falls
// back to the median on the longest axis, so no leaf is deeper than 32 + log2(n) < 64 levels.
//
// Collapse (see light_tree.h): the binary tree's node b becomes a four-child node whose slots are
// b's children's children (a child that is a leaf takes one slot itself), so a light at binary
// depth D is ⌈D/2⌉ steps from the root and its trail of 2-bit slots fits 64 bits.
#include "relief/lights/light_tree.h"

#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "relief/math/distribution.h"
#include "relief/math/float4.h"
#include "relief/math/frame.h"

namespace relief {

namespace {

constexpr int kBins = 12;
constexpr int kMedianDepth = 32;
constexpr int kParallelMin = 4096;  // lights in a subtree worth a task of its own

struct Cone {
  Vec3f axis;
  float theta_o = 0, theta_e = 0;
  bool valid = false;
  float cos_o = 1;  // cos(theta_o), for the cheap containment test in merge()
};

Cone make_cone(Vec3f axis, float theta_o, float theta_e) { return {axis, theta_o, theta_e, true, std::cos(theta_o)}; }

float angle_of(Vec3f a, Vec3f b) { return std::acos(std::clamp(dot(a, b), -1.f, 1.f)); }

// Conty & Kulla 2018, Algorithm 1: the smallest cone (of this form) containing both.
Cone merge(Cone a, Cone b) {
  if (!a.valid) return b;
  if (!b.valid) return a;
  if (b.theta_o > a.theta_o) std::swap(a, b);
  const float theta_e = std::max(a.theta_e, b.theta_e);
  // Most merges during the build add a single light's cone (θ_o = 0) to a wider one that already
  // holds it: cos θ_d ≥ cos θ_a decides that without an acos. (A near miss takes the full path.)
  if (a.theta_o >= kPi || (b.theta_o == 0 && dot(a.axis, b.axis) > a.cos_o + 1e-6f)) {
    a.theta_e = theta_e;
    return a;
  }
  const float theta_d = angle_of(a.axis, b.axis);
  if (std::min(theta_d + b.theta_o, kPi) <= a.theta_o) {
    a.theta_e = theta_e;
    return a;
  }
  const float theta_o = 0.5f * (a.theta_o + theta_d + b.theta_o);
  if (theta_o >= kPi) return make_cone(a.axis, kPi, theta_e);
  const float theta_r = theta_o - a.theta_o;  // rotate a's axis toward b's by this much
  Vec3f w = b.axis - a.axis * dot(a.axis, b.axis);
  float wl = length(w);
  w = wl > 1e-6f ? w / wl : Frame::from_normal(a.axis).t;  // (anti)parallel: any perpendicular
  Vec3f axis = normalize(a.axis * std::cos(theta_r) + w * std::sin(theta_r));
  return make_cone(axis, theta_o, theta_e);
}

// M_Ω of the paper (§4.1): ∫ over the sphere of the cone's cosine falloff.
float orientation_measure(const Cone& c) {
  const float to = c.theta_o, tw = std::min(c.theta_o + c.theta_e, kPi);
  const float so = std::sin(to), co = std::cos(to);
  return 2 * kPi * (1 - co) + 0.5f * kPi * (2 * tw * so - std::cos(to - 2 * tw) - 2 * to * so + co);
}

float surface_area(const Bounds3f& b) {
  if (b.empty()) return 0;
  Vec3f d = b.diagonal();
  return 2 * (d.x * d.y + d.y * d.z + d.z * d.x);
}

struct Item {
  Bounds3f box;
  Vec3f centroid;
  Cone cone;
  float phi;
  int light;
};

struct Bin {
  Bounds3f box;
  Cone cone;
  float phi = 0;
  int count = 0;
  void add(const Bounds3f& b, const Cone& c, float p, int n) {
    box.extend(b);
    cone = merge(cone, c);
    phi += p;
    count += n;
  }
};

// The binary tree of the build, collapsed to LightTree::WideNode afterwards.
struct Link {
  int32_t right;  // interior: index of the right child (the left child is this + 1); leaf: -1
  int32_t index;  // interior: its entry in the pairs (its children's bounds); leaf: the light's index
};

// A node's bounds as the build makes them (LightTree keeps them in lanes, put_lane).
struct Node {
  Vec3f center;   // of the box
  float radius2;  // squared radius of the box's bounding sphere (half its diagonal)
  Vec3f half;     // half the box's extent per axis
  Vec3f axis;
  float cos_o, sin_o, cos_e;
  float phi;
};

Node make_node(const Bounds3f& box, const Cone& cone, float phi) {
  Node nd;
  nd.center = box.center();
  const Vec3f diag = box.diagonal();
  nd.radius2 = 0.25f * dot(diag, diag);
  nd.half = diag * 0.5f;
  nd.axis = cone.axis;
  nd.cos_o = std::cos(cone.theta_o);
  nd.sin_o = std::max(0.f, std::sin(cone.theta_o));  // sin(float(π)) < 0
  nd.cos_e = std::cos(cone.theta_e);
  nd.phi = phi;
  return nd;
}

template <int W>
void put_lane(LightTree::NodeLanes<W>& l, int i, const Node& nd) {
  l.cx[i] = nd.center.x, l.cy[i] = nd.center.y, l.cz[i] = nd.center.z;
  l.radius2[i] = nd.radius2;
  l.radius[i] = std::sqrt(nd.radius2);
  l.hx[i] = nd.half.x, l.hy[i] = nd.half.y, l.hz[i] = nd.half.z;
  l.ax[i] = nd.axis.x, l.ay[i] = nd.axis.y, l.az[i] = nd.axis.z;
  l.cos_o[i] = nd.cos_o, l.sin_o[i] = nd.sin_o, l.cos_e[i] = nd.cos_e;
  l.back[i] = dot(nd.half, vabs(nd.axis));
  l.phi[i] = nd.phi;
}

// The shading point and receiver normal, in every lane.
struct Query {
  Float4 px, py, pz, nx, ny, nz, anx, any, anz;
  Mask4 has_n;
  Query(Vec3f p, Vec3f n)
      : px(splat4(p.x)), py(splat4(p.y)), pz(splat4(p.z)), nx(splat4(n.x)), ny(splat4(n.y)), nz(splat4(n.z)),
        anx(splat4(std::fabs(n.x))), any(splat4(std::fabs(n.y))), anz(splat4(std::fabs(n.z))),
        has_n(mask_all(!(n.x == 0 && n.y == 0 && n.z == 0))) {}
};

Float4 load_lanes(const float (&f)[4]) { return load4(f); }

// Importance (LightTree::importance) of the nodes in the lanes of `nd` at the query point, in
// `out`. The scalar formula with its branches turned into lane selects: every lane takes the same
// operations on the same values as the scalar code would, so each result is the scalar result bit
// for bit. Angles are combined through their sines and cosines: cos(θ − θ_o) = cos θ cos θ_o +
// sin θ sin θ_o, and likewise for θ_u. Every sine and cosine is a length along d = p − centre
// times 1/|d| (cos θ = (axis·d)/|d|, sin θ = √(|d|² − (axis·d)²)/|d|, sin θ_u = r/|d|, cos θ_u =
// √(|d|² − r²)/|d|), so the square roots run side by side with the one for |d| instead of after
// it: the walk is one chain of dependent node evaluations, and its length is the walk's time.
// Out of line, so that sample() and pmf() run the same instructions.
[[gnu::noinline]] void lanes_importance(const LightTree::NodeLanes<4>& nd, const Query& q, float (&out)[4]) {
  const Float4 zero = splat4(0.f), one = splat4(1.f), minus_one = splat4(-1.f);
  const Float4 r2 = load_lanes(nd.radius2), phi = load_lanes(nd.phi);
  // From the centre toward p.
  const Float4 dx = q.px - load_lanes(nd.cx), dy = q.py - load_lanes(nd.cy), dz = q.pz - load_lanes(nd.cz);
  const Float4 dist2 = dx * dx + dy * dy + dz * dz;
  const Float4 ax = load_lanes(nd.ax), ay = load_lanes(nd.ay), az = load_lanes(nd.az);
  const Float4 along_axis = dx * ax + dy * ay + dz * az;       // |d| cos θ
  const Float4 along_n = dx * q.nx + dy * q.ny + dz * q.nz;    // −|d| cos θ_i
  // Whole-box plane tests, exact where the sphere bounds below are loose (coplanar lights, points
  // inside the sphere): max over the box of dot(q − p, v) is dot(centre − p, v) + dot(half, |v|).
  // All on or below the receiver's plane; p sees only backs (a cluster of one facing).
  const Float4 reach_n = load_lanes(nd.hx) * q.anx + load_lanes(nd.hy) * q.any + load_lanes(nd.hz) * q.anz;
  Mask4 culled = q.has_n & (reach_n - along_n <= zero);
  culled = culled | ((load_lanes(nd.cos_o) == one) & (along_axis + load_lanes(nd.back) <= zero));
  // Outside the bounding sphere; inside it every direction is possible.
  const Mask4 outside = (dist2 > r2) & (dist2 > splat4(1e-20f));
  const Float4 inv_dist = one / sqrt4(dist2);
  const Float4 inv_dist2 = inv_dist * inv_dist;
  const Float4 sin_u = min4(load_lanes(nd.radius) * inv_dist, one);
  const Float4 cos_u = sqrt4(max4(zero, dist2 - r2)) * inv_dist;
  // Emitter side: θ' = max(0, θ − θ_o − θ_u) must stay below θ_e.
  const Float4 cos_o = load_lanes(nd.cos_o), sin_o = load_lanes(nd.sin_o);
  const Float4 cos_t = clamp4(along_axis * inv_dist, minus_one, one);
  const Float4 sin_t = min4(sqrt4(max4(zero, dist2 - along_axis * along_axis)) * inv_dist, one);
  const Float4 c1 = cos_t * cos_o + sin_t * sin_o;  // cos(θ − θ_o), θ − θ_o in (0, π]
  const Float4 s1 = sin_t * cos_o - cos_t * sin_o;
  const Float4 cos_p = select4((cos_t < cos_o) & (c1 < cos_u), c1 * cos_u + max4(s1, zero) * sin_u, one);
  Mask4 outside_culled = cos_p <= load_lanes(nd.cos_e);
  // Receiver side: θ'_i = max(0, θ_i − θ_u) below π/2.
  const Float4 cos_i = clamp4(-along_n * inv_dist, minus_one, one);
  const Float4 sin_i = min4(sqrt4(max4(zero, dist2 - along_n * along_n)) * inv_dist, one);
  const Mask4 tilted = q.has_n & (cos_i < cos_u);
  const Float4 cos_r = select4(tilted, cos_i * cos_u + sin_i * sin_u, one);
  outside_culled = outside_culled | (tilted & (cos_r <= zero));
  const Float4 importance =
      select4(outside, phi * inv_dist2 * (cos_p * cos_r), phi / max4(r2, splat4(1e-20f)));
  culled = culled | (outside & outside_culled) | mask_not(importance > zero);
  store4(out, select4(culled, zero, min4(importance, splat4(1e30f))));
}

// The weights a node's four slots are chosen by: their importance, or where no slot has any
// although the walk got here (the node's looser bounds let it through: back-facing triangles
// under one wide cone), their φ alone, so that the pmf over all lights still sums to one. Those
// lights contribute nothing at p (the bounds are conservative), so such a sample is wasted either
// way; returning "no light" instead would lose the same probability mass without a proper pmf.
// At the root, no importance means that no light reaches p: returns null. Else the weights, with
// their running sums in `prefix` (prefix[3]: the total, always added in this order).
const float* slot_weights(const float (&importance)[4], const float (&phi)[4], bool root, float (&prefix)[4]) {
  const float* w = importance;
  prefix[0] = w[0], prefix[1] = prefix[0] + w[1], prefix[2] = prefix[1] + w[2], prefix[3] = prefix[2] + w[3];
  if (prefix[3] > 0) return w;
  if (root) return nullptr;
  w = phi;  // φ > 0 for every used slot
  prefix[0] = w[0], prefix[1] = prefix[0] + w[1], prefix[2] = prefix[1] + w[2], prefix[3] = prefix[2] + w[3];
  return w;
}

struct Builder {
  std::vector<Link>& links;
  std::vector<LightTree::NodeLanes<2>>& pairs;
  std::vector<uint64_t>& bits;   // per light: its trail (LightTree::trail_bits_)
  std::vector<int8_t>& depths;   // per light: its depth (LightTree::trail_depth_)

  // Builds items[0, count) into links[at, at + 2·count − 1) and pairs[pair_at, pair_at + count − 1)
  // (a subtree over k lights has k − 1 interior nodes, so its pairs' range is fixed before its
  // children are built too), and the bounds of its root into lane `lane` of `slot`, its parent's
  // pair. `known`: the items' bounds as the parent's split already merged them (bins), or null.
  template <int W>
  void build(Item* items, int count, int at, int pair_at, int depth, uint64_t trail, const Bin* known,
             LightTree::NodeLanes<W>* slot, int lane) {
    Bin all;
    Bounds3f cbox;
    if (known) {
      all = *known;
      for (int i = 0; i < count; ++i) cbox.extend(items[i].centroid);
    } else {
      for (int i = 0; i < count; ++i) {
        all.add(items[i].box, items[i].cone, items[i].phi, 1);
        cbox.extend(items[i].centroid);
      }
    }
    put_lane(*slot, lane, make_node(all.box, all.cone, all.phi));
    if (count == 1) {
      links[size_t(at)] = {-1, items[0].light};
      bits[items[0].light] = trail;
      depths[items[0].light] = static_cast<int8_t>(depth);
      return;
    }
    Bin lb, rb;
    bool have_bins = false;
    const int mid = split(items, count, all.box, cbox, depth, &lb, &rb, &have_bins);
    const int left_at = at + 1, right_at = at + 2 * mid;
    links[size_t(at)] = {right_at, pair_at};
    LightTree::NodeLanes<2>* children = &pairs[size_t(pair_at)];
    auto left = [&] { build(items, mid, left_at, pair_at + 1, depth + 1, trail, have_bins ? &lb : nullptr, children, 0); };
    auto right = [&] {
      build(items + mid, count - mid, right_at, pair_at + mid, depth + 1, trail | (uint64_t(1) << depth),
            have_bins ? &rb : nullptr, children, 1);
    };
    if (count >= kParallelMin) {
      tbb::parallel_invoke(left, right);
    } else {
      left();
      right();
    }
  }

  // Reorders items and returns the size of the left part, in [1, count); with a binned split, also
  // the two parts' merged bounds (*have_bins).
  int split(Item* items, int count, const Bounds3f& box, const Bounds3f& cbox, int depth, Bin* lb, Bin* rb,
            bool* have_bins) {
    Bin best_left, best_right;
    const Vec3f cext = cbox.diagonal();
    const Vec3f ext = box.diagonal();
    const float max_ext = max_component(ext);
    float best_cost = INFINITY;
    int best_axis = -1, best_bin = -1;
    if (depth < kMedianDepth) {
      for (int axis = 0; axis < 3; ++axis) {
        if (!(cext[axis] > 0)) continue;
        std::array<Bin, kBins> bins;
        const float scale = kBins / cext[axis];
        for (int i = 0; i < count; ++i) {
          int b = std::min(int((items[i].centroid[axis] - cbox.lo[axis]) * scale), kBins - 1);
          bins[std::max(b, 0)].add(items[i].box, items[i].cone, items[i].phi, 1);
        }
        // Sweep: costs of the left parts from the left, then add the right parts from the right.
        std::array<float, kBins - 1> left_cost;
        std::array<Bin, kBins - 1> left_acc;
        Bin acc;
        for (int b = 0; b < kBins - 1; ++b) {
          acc.add(bins[b].box, bins[b].cone, bins[b].phi, bins[b].count);
          left_acc[b] = acc;
          left_cost[b] = acc.count ? acc.phi * surface_area(acc.box) * orientation_measure(acc.cone) : -1;
        }
        const float kr = ext[axis] > 0 ? max_ext / ext[axis] : 1e6f;
        acc = Bin();
        for (int b = kBins - 1; b >= 1; --b) {
          acc.add(bins[b].box, bins[b].cone, bins[b].phi, bins[b].count);
          if (!acc.count || left_cost[b - 1] < 0 || acc.count == count) continue;
          const float cost = kr * (left_cost[b - 1] + acc.phi * surface_area(acc.box) * orientation_measure(acc.cone));
          if (cost < best_cost) {
            best_cost = cost;
            best_axis = axis;
            best_bin = b - 1;  // left part: bins [0, b - 1]
            best_left = left_acc[b - 1];
            best_right = acc;
          }
        }
      }
    }
    if (best_axis >= 0 && best_cost > 0 && std::isfinite(best_cost)) {
      const int axis = best_axis;
      const float scale = kBins / cext[axis];
      Item* m = std::partition(items, items + count, [&](const Item& it) {
        int b = std::min(int((it.centroid[axis] - cbox.lo[axis]) * scale), kBins - 1);
        return std::max(b, 0) <= best_bin;
      });
      const int mid = int(m - items);
      if (mid > 0 && mid < count) {
        *lb = best_left;
        *rb = best_right;
        *have_bins = mid == best_left.count;
        return mid;
      }
    }
    // Median on the longest centroid axis (also for coincident centroids: any halving will do).
    int axis = 0;
    if (cext.y > cext[axis]) axis = 1;
    if (cext.z > cext[axis]) axis = 2;
    const int mid = count / 2;
    std::nth_element(items, items + mid, items + count,
                     [axis](const Item& a, const Item& b) { return a.centroid[axis] < b.centroid[axis]; });
    return mid;
  }
};

// Copies lane `from` of `src` into lane `to` of `dst`.
template <int A, int B>
void copy_lane(LightTree::NodeLanes<A>& dst, int to, const LightTree::NodeLanes<B>& src, int from) {
  dst.cx[to] = src.cx[from], dst.cy[to] = src.cy[from], dst.cz[to] = src.cz[from];
  dst.radius2[to] = src.radius2[from], dst.radius[to] = src.radius[from];
  dst.hx[to] = src.hx[from], dst.hy[to] = src.hy[from], dst.hz[to] = src.hz[from];
  dst.ax[to] = src.ax[from], dst.ay[to] = src.ay[from], dst.az[to] = src.az[from];
  dst.cos_o[to] = src.cos_o[from], dst.sin_o[to] = src.sin_o[from], dst.cos_e[to] = src.cos_e[from];
  dst.back[to] = src.back[from];
  dst.phi[to] = src.phi[from];
}

// The collapse (see the top of this file): binary nodes into four-child nodes, depth first.
struct Collapser {
  const std::vector<Link>& links;
  const std::vector<LightTree::NodeLanes<2>>& pairs;
  std::vector<LightTree::WideNode>& nodes;
  std::vector<uint64_t>& bits;
  std::vector<int8_t>& depths;

  // Appends the four-child node of binary interior node b (depth `depth`, trail `trail`) and,
  // depth first, the nodes below it; returns its index.
  int32_t collapse(int b, int depth, uint64_t trail) {
    const int32_t at = int32_t(nodes.size());
    nodes.emplace_back();
    LightTree::WideNode w{};  // unused slots: φ = 0
    int binary[4];            // per slot: its binary node
    int slots = 0;
    const LightTree::NodeLanes<2>& children = pairs[size_t(links[size_t(b)].index)];
    const int child_node[2] = {b + 1, links[size_t(b)].right};
    for (int c = 0; c < 2; ++c) {
      const Link& l = links[size_t(child_node[c])];
      if (l.right < 0) {  // a leaf: one slot
        copy_lane(w.lanes, slots, children, c);
        binary[slots++] = child_node[c];
      } else {  // its two children
        const LightTree::NodeLanes<2>& grand = pairs[size_t(l.index)];
        const int grand_node[2] = {child_node[c] + 1, l.right};
        for (int g = 0; g < 2; ++g) {
          copy_lane(w.lanes, slots, grand, g);
          binary[slots++] = grand_node[g];
        }
      }
    }
    for (int k = 0; k < 4; ++k) w.child[k] = -1;
    for (int k = 0; k < slots; ++k) {
      const uint64_t t = trail | (uint64_t(k) << (2 * depth));
      const Link& l = links[size_t(binary[k])];
      if (l.right < 0) {
        w.child[k] = ~l.index;
        bits[size_t(l.index)] = t;
        depths[size_t(l.index)] = static_cast<int8_t>(depth + 1);
      } else {
        w.child[k] = collapse(binary[k], depth + 1, t);
      }
    }
    nodes[size_t(at)] = w;
    return at;
  }
};

}  // namespace

float LightTree::importance(const LightBounds& b, Vec3f p, Vec3f n) {
  Cone c = make_cone(b.axis, b.theta_o, b.theta_e);
  NodeLanes<4> lanes{};
  put_lane(lanes, 0, make_node(b.box, c, b.phi));
  float out[4];
  lanes_importance(lanes, Query(p, n), out);
  return out[0];
}

LightTree::LightTree(std::vector<LightBounds> lights) {
  const size_t count = lights.size();
  std::vector<Item> items;
  items.reserve(lights.size());
  for (size_t i = 0; i < lights.size(); ++i) {
    const LightBounds& l = lights[i];
    const float axis_len = length(l.axis);
    if (!(l.phi > 0) || !std::isfinite(l.phi) || l.box.empty() || !(std::fabs(axis_len - 1) < 1e-3f) ||
        !is_finite(l.box.lo) || !is_finite(l.box.hi))
      continue;
    Cone c = make_cone(l.axis / axis_len, std::clamp(l.theta_o, 0.f, kPi), std::clamp(l.theta_e, 0.f, 0.5f * kPi));
    items.push_back({l.box, l.box.center(), c, l.phi, int(i)});
  }
  std::vector<LightBounds>().swap(lights);
  trail_bits_.assign(count, 0);
  trail_depth_.assign(count, -1);
  if (items.empty()) return;
  const int n = int(items.size());
  std::vector<Link> links(size_t(2 * n - 1));
  std::vector<NodeLanes<2>> pairs(size_t(n - 1));
  NodeLanes<2> root{};  // the root's own bounds, in lane 0
  Builder b{links, pairs, trail_bits_, trail_depth_};
  b.build(items.data(), n, 0, 0, 0, 0, nullptr, &root, 0);
  std::vector<Item>().swap(items);
  if (n == 1) {  // a root with one slot: the light
    WideNode w{};
    copy_lane(w.lanes, 0, root, 0);
    w.child[0] = ~links[0].index;
    w.child[1] = w.child[2] = w.child[3] = -1;
    nodes_.push_back(w);
    trail_bits_[size_t(links[0].index)] = 0;
    trail_depth_[size_t(links[0].index)] = 1;
  } else {
    nodes_.reserve(size_t(n - 1));  // at most one per binary interior node; usually about a third
    Collapser{links, pairs, nodes_, trail_bits_, trail_depth_}.collapse(0, 0, 0);
    nodes_.shrink_to_fit();
  }
  for (size_t i = 0; i < count; ++i) {
    max_depth_ = std::max(max_depth_, int(trail_depth_[i]));
  }
}

int LightTree::sample(Vec3f p, Vec3f n, float u, float* pmf, float* u_remapped) const {
  *pmf = 0;
  if (nodes_.empty()) return -1;
  const Query q(p, n);
  u = sample_number(u);
  float prob = 1;
  int32_t node = 0;
  for (bool root = true;; root = false) {
    const WideNode& wn = nodes_[size_t(node)];
    float imp[4], prefix[4];
    lanes_importance(wn.lanes, q, imp);
    const float* w = slot_weights(imp, wn.lanes.phi, root, prefix);
    if (!w) return -1;
    // The slot whose interval of [0, Σw) holds u·Σw (no division before the next node is known:
    // the walk's time is its chain of dependent steps); the last slot of nonzero weight takes what
    // rounding leaves above the others, so a slot of weight 0 is never taken.
    const float t = u * prefix[3];
    int last = 3;
    while (last > 0 && !(w[last] > 0)) --last;
    int k = 0;
    while (k < last && !(w[k] > 0 && t < prefix[k])) ++k;
    node = wn.child[k];
    const float low = k > 0 ? prefix[k - 1] : 0.f;
    u = clamp_below_one((t - low) / w[k]);
    prob *= w[k] / prefix[3];  // as pmf() computes it
    if (node < 0) break;
  }
  *pmf = prob;
  if (u_remapped) *u_remapped = u;
  return ~node;
}

float LightTree::pmf(int light, Vec3f p, Vec3f n) const {
  if (light < 0 || size_t(light) >= trail_depth_.size() || trail_depth_[light] < 0) return 0;
  const Query q(p, n);
  const uint64_t bits = trail_bits_[size_t(light)];
  const int depth = trail_depth_[size_t(light)];
  float prob = 1;
  int32_t node = 0;
  for (int d = 0; d < depth; ++d) {
    const WideNode& wn = nodes_[size_t(node)];
    float imp[4], prefix[4];
    lanes_importance(wn.lanes, q, imp);
    const float* w = slot_weights(imp, wn.lanes.phi, d == 0, prefix);
    if (!w) return 0;
    const int k = int((bits >> (2 * d)) & 3);
    prob *= w[k] / prefix[3];
    node = wn.child[k];
  }
  return prob;
}

}  // namespace relief
