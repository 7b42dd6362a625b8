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
// back to the median on the longest axis, so no trail is deeper than 32 + log2(n) < 64 bits.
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
Float4 load_lanes(const float (&f)[2]) { return load2(f); }

// Importance (LightTree::importance) of the nodes in the lanes of `nd` at the query point, in lanes
// 0..W-1 of `out`. The scalar formula with its branches turned into lane selects: every lane takes
// the same operations on the same values as the scalar code would, so each result is the scalar
// result bit for bit (the remaining lanes hold garbage). Angles are combined through their sines and
// cosines: cos(θ − θ_o) = cos θ cos θ_o + sin θ sin θ_o, and likewise for θ_u. Out of line, so that
// sample() and pmf() run the same instructions.
template <int W>
[[gnu::noinline]] void lanes_importance(const LightTree::NodeLanes<W>& nd, const Query& q, float* out) {
  const Float4 zero = splat4(0.f), one = splat4(1.f);
  const Float4 r2 = load_lanes(nd.radius2), phi = load_lanes(nd.phi);
  // From the centre toward p.
  const Float4 dx = q.px - load_lanes(nd.cx), dy = q.py - load_lanes(nd.cy), dz = q.pz - load_lanes(nd.cz);
  const Float4 dist2 = dx * dx + dy * dy + dz * dz;
  const Float4 ax = load_lanes(nd.ax), ay = load_lanes(nd.ay), az = load_lanes(nd.az);
  // Whole-box plane tests, exact where the sphere bounds below are loose (coplanar lights, points
  // inside the sphere): max over the box of dot(q − p, v) is dot(centre − p, v) + dot(half, |v|).
  // All on or below the receiver's plane; p sees only backs (a cluster of one facing).
  const Float4 reach_n = load_lanes(nd.hx) * q.anx + load_lanes(nd.hy) * q.any + load_lanes(nd.hz) * q.anz;
  Mask4 culled = q.has_n & (reach_n - (dx * q.nx + dy * q.ny + dz * q.nz) <= zero);
  culled = culled | ((load_lanes(nd.cos_o) == one) & (dx * ax + dy * ay + dz * az + load_lanes(nd.back) <= zero));
  // Outside the bounding sphere; inside it every direction is possible.
  const Mask4 outside = (dist2 > r2) & (dist2 > splat4(1e-20f));
  const Float4 inv_dist = one / sqrt4(dist2);
  const Float4 inv_dist2 = inv_dist * inv_dist;
  const Float4 wx = dx * inv_dist, wy = dy * inv_dist, wz = dz * inv_dist;
  const Float4 sin2_u = min4(r2 * inv_dist2, one);
  const Float4 sin_u = sqrt4(sin2_u), cos_u = sqrt4(max4(zero, one - sin2_u));
  // Emitter side: θ' = max(0, θ − θ_o − θ_u) must stay below θ_e.
  const Float4 cos_o = load_lanes(nd.cos_o), sin_o = load_lanes(nd.sin_o);
  const Float4 cos_t = clamp4(ax * wx + ay * wy + az * wz, splat4(-1.f), one);
  const Float4 sin_t = sqrt4(max4(zero, one - cos_t * cos_t));
  const Float4 c1 = cos_t * cos_o + sin_t * sin_o;  // cos(θ − θ_o), θ − θ_o in (0, π]
  const Float4 s1 = sin_t * cos_o - cos_t * sin_o;
  const Float4 cos_p = select4((cos_t < cos_o) & (c1 < cos_u), c1 * cos_u + max4(s1, zero) * sin_u, one);
  Mask4 outside_culled = cos_p <= load_lanes(nd.cos_e);
  // Receiver side: θ'_i = max(0, θ_i − θ_u) below π/2.
  const Float4 cos_i = clamp4(-(q.nx * wx + q.ny * wy + q.nz * wz), splat4(-1.f), one);
  const Float4 sin_i = sqrt4(max4(zero, one - cos_i * cos_i));
  const Mask4 tilted = q.has_n & (cos_i < cos_u);
  const Float4 cos_r = select4(tilted, cos_i * cos_u + sin_i * sin_u, one);
  outside_culled = outside_culled | (tilted & (cos_r <= zero));
  const Float4 importance =
      select4(outside, phi * inv_dist2 * (cos_p * cos_r), phi / max4(r2, splat4(1e-20f)));
  culled = culled | (outside & outside_culled) | mask_not(importance > zero);
  const Float4 result = select4(culled, zero, min4(importance, splat4(1e30f)));
  float all[4];
  store4(all, result);
  for (int i = 0; i < W; ++i) out[i] = all[i];
}

// The probability of the left child of an interior node whose children have importance il, ir and
// intensity phil, phir. Out of line: sample() and pmf() compute it with the same instructions.
//
// Where neither child has any importance although the walk got here (the node's looser bounds let
// it through: two back-facing triangles under one wide cone), the children are weighed by φ
// alone, so that the pmf over all lights still sums to one. Those lights contribute nothing at p
// (the bounds are conservative), so such a sample is wasted either way; returning "no light"
// instead would lose the same probability mass without a proper pmf.
[[gnu::noinline]] float left_probability(float il, float ir, float phil, float phir) {
  const float sum = il + ir;
  if (sum > 0) return il / sum;
  return phil / (phil + phir);  // φ > 0 for every node
}

struct Builder {
  std::vector<LightTree::Link>& links;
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
  links_.resize(size_t(2 * n - 1));
  pairs_.resize(size_t(n - 1));
  Builder b{links_, pairs_, trail_bits_, trail_depth_};
  b.build(items.data(), n, 0, 0, 0, 0, nullptr, &top_, 0);
  if (n > 1) {  // the root's children, beside it for the walk's first step
    for (int lane = 0; lane < 2; ++lane) {
      const NodeLanes<2>& c = pairs_[0];
      top_.cx[lane + 1] = c.cx[lane], top_.cy[lane + 1] = c.cy[lane], top_.cz[lane + 1] = c.cz[lane];
      top_.radius2[lane + 1] = c.radius2[lane];
      top_.hx[lane + 1] = c.hx[lane], top_.hy[lane + 1] = c.hy[lane], top_.hz[lane + 1] = c.hz[lane];
      top_.ax[lane + 1] = c.ax[lane], top_.ay[lane + 1] = c.ay[lane], top_.az[lane + 1] = c.az[lane];
      top_.cos_o[lane + 1] = c.cos_o[lane], top_.sin_o[lane + 1] = c.sin_o[lane], top_.cos_e[lane + 1] = c.cos_e[lane];
      top_.back[lane + 1] = c.back[lane];
      top_.phi[lane + 1] = c.phi[lane];
    }
  }
  for (size_t i = 0; i < count; ++i) {
    max_depth_ = std::max(max_depth_, int(trail_depth_[i]));
  }
}

namespace {
// The walk: at each interior node, its children's importance and intensity.
struct ChildWeights {
  float il, ir, phil, phir;
};
}  // namespace

int LightTree::sample(Vec3f p, Vec3f n, float u, float* pmf, float* u_remapped) const {
  *pmf = 0;
  if (links_.empty()) return -1;
  const Query q(p, n);
  float top[4];
  lanes_importance(top_, q, top);  // the root and its children
  if (!(top[0] > 0)) return -1;
  u = sample_number(u);
  float prob = 1;
  int node = 0;
  ChildWeights w{top[1], top[2], top_.phi[1], top_.phi[2]};
  while (links_[size_t(node)].right >= 0) {
    const float pl = left_probability(w.il, w.ir, w.phil, w.phir);
    if (u < pl) {
      u = std::min(u / pl, kOneMinusEpsilon);
      prob *= pl;
      node = node + 1;
    } else {
      const float pr = 1 - pl;
      u = clamp_below_one((u - pl) / pr);
      prob *= pr;
      node = links_[size_t(node)].right;
    }
    const Link& l = links_[size_t(node)];
    if (l.right >= 0) {
      const NodeLanes<2>& c = pairs_[size_t(l.index)];
      float imp[2];
      lanes_importance(c, q, imp);
      w = {imp[0], imp[1], c.phi[0], c.phi[1]};
    }
  }
  *pmf = prob;
  if (u_remapped) *u_remapped = u;
  return links_[size_t(node)].index;
}

float LightTree::pmf(int light, Vec3f p, Vec3f n) const {
  if (light < 0 || size_t(light) >= trail_depth_.size() || trail_depth_[light] < 0) return 0;
  const Query q(p, n);
  float top[4];
  lanes_importance(top_, q, top);
  if (!(top[0] > 0)) return 0;
  const uint64_t bits = trail_bits_[light];
  const int depth = trail_depth_[light];
  float prob = 1;
  int node = 0;
  ChildWeights w{top[1], top[2], top_.phi[1], top_.phi[2]};
  for (int k = 0; k < depth; ++k) {
    const float pl = left_probability(w.il, w.ir, w.phil, w.phir);
    if ((bits >> k) & 1) {
      prob *= 1 - pl;
      node = links_[size_t(node)].right;
    } else {
      prob *= pl;
      node = node + 1;
    }
    if (k + 1 < depth) {
      const NodeLanes<2>& c = pairs_[size_t(links_[size_t(node)].index)];
      float imp[2];
      lanes_importance(c, q, imp);
      w = {imp[0], imp[1], c.phi[0], c.phi[1]};
    }
  }
  return prob;
}

}  // namespace relief
