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
#include "relief/render/light_tree.h"

#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "relief/math/frame.h"

namespace relief {

namespace {

constexpr float kOneMinusEpsilon = 0x1.fffffep-1f;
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

// Importance of a node at p (see LightTree::importance). Angles are combined through their sines
// and cosines: cos(θ − θ_o) = cos θ cos θ_o + sin θ sin θ_o, and likewise for θ_u.
float node_importance(const LightTree::Node& nd, Vec3f p, Vec3f n) {
  const float r2 = nd.radius2;
  const Vec3f d = p - nd.center;  // from the centre toward p
  const float dist2 = dot(d, d);
  // Whole-box plane tests, exact where the sphere bounds below are loose (coplanar lights, points
  // inside the sphere): max over the box of dot(q − p, v) is dot(centre − p, v) + dot(half, |v|).
  const bool has_n = !(n.x == 0 && n.y == 0 && n.z == 0);
  if (has_n && dot(nd.half, vabs(n)) - dot(d, n) <= 0) return 0;  // all on or below the receiver's plane
  if (nd.cos_o == 1 && dot(d, nd.axis) + dot(nd.half, vabs(nd.axis)) <= 0) return 0;  // p sees only backs
  float importance;
  if (dist2 > r2 && dist2 > 1e-20f) {  // outside the bounding sphere; inside it every direction is possible
    const float inv_dist = 1.f / std::sqrt(dist2);
    const float inv_dist2 = inv_dist * inv_dist;
    importance = nd.phi * inv_dist2;
    const Vec3f wd = d * inv_dist;
    const float sin2_u = std::min(r2 * inv_dist2, 1.f);
    const float sin_u = std::sqrt(sin2_u), cos_u = std::sqrt(std::max(0.f, 1 - sin2_u));
    // Emitter side: θ' = max(0, θ − θ_o − θ_u) must stay below θ_e.
    float cos_t = std::clamp(dot(nd.axis, wd), -1.f, 1.f);
    float cos_p = 1;
    if (cos_t < nd.cos_o) {
      const float sin_t = std::sqrt(std::max(0.f, 1 - cos_t * cos_t));
      const float c1 = cos_t * nd.cos_o + sin_t * nd.sin_o;  // cos(θ − θ_o), θ − θ_o in (0, π]
      const float s1 = sin_t * nd.cos_o - cos_t * nd.sin_o;
      if (c1 < cos_u) cos_p = c1 * cos_u + std::max(s1, 0.f) * sin_u;
    }
    if (cos_p <= nd.cos_e) return 0;
    // Receiver side: θ'_i = max(0, θ_i − θ_u) below π/2.
    float cos_r = 1;
    if (has_n) {
      const float cos_i = std::clamp(-dot(n, wd), -1.f, 1.f);
      if (cos_i < cos_u) {
        const float sin_i = std::sqrt(std::max(0.f, 1 - cos_i * cos_i));
        cos_r = cos_i * cos_u + sin_i * sin_u;
        if (cos_r <= 0) return 0;
      }
    }
    importance *= cos_p * cos_r;
  } else {
    importance = nd.phi / std::max(r2, 1e-20f);
  }
  if (!(importance > 0)) return 0;
  return std::min(importance, 1e30f);
}

// The probability of the left child of interior node `node`. One out-of-line function for sample()
// and pmf() alike, so that both compute it with the same instructions (no differing contraction or
// reassociation after inlining).
//
// Where neither child has any importance although the walk got here (the node's looser bounds let
// it through: two back-facing triangles under one wide cone), the children are weighed by φ
// alone, so that the pmf over all lights still sums to one. Those lights contribute nothing at p
// (the bounds are conservative), so such a sample is wasted either way; returning "no light"
// instead would lose the same probability mass without a proper pmf.
[[gnu::noinline]] float left_probability(const LightTree::Node* nodes, int node, Vec3f p, Vec3f n) {
  const LightTree::Node& l = nodes[node + 1];
  const LightTree::Node& r = nodes[nodes[node].right];
  const float il = node_importance(l, p, n);
  const float ir = node_importance(r, p, n);
  const float sum = il + ir;
  if (sum > 0) return il / sum;
  return l.phi / (l.phi + r.phi);  // φ > 0 for every node
}

// Whether anything under the root can light p at all (out of line for the same reason).
[[gnu::noinline]] bool root_has_importance(const LightTree::Node* nodes, Vec3f p, Vec3f n) {
  return node_importance(nodes[0], p, n) > 0;
}

LightTree::Node make_node(const Bounds3f& box, const Cone& cone, float phi) {
  LightTree::Node nd;
  nd.center = box.center();
  const Vec3f diag = box.diagonal();
  nd.radius2 = 0.25f * dot(diag, diag);
  nd.half = diag * 0.5f;
  nd.axis = cone.axis;
  nd.cos_o = std::cos(cone.theta_o);
  nd.sin_o = std::max(0.f, std::sin(cone.theta_o));  // sin(float(π)) < 0
  nd.cos_e = std::cos(cone.theta_e);
  nd.phi = phi;
  nd.right = -1;
  nd.light = -1;
  return nd;
}

struct Builder {
  std::vector<LightTree::Node>& nodes;
  std::vector<uint64_t>& bits;   // per light: its trail (LightTree::trail_bits_)
  std::vector<int8_t>& depths;   // per light: its depth (LightTree::trail_depth_)

  // Builds items[0, count) into nodes[at, at + 2·count − 1). `known`: the items' bounds as the
  // parent's split already merged them (bins), or null.
  void build(Item* items, int count, int at, int depth, uint64_t trail, const Bin* known) {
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
    nodes[at] = make_node(all.box, all.cone, all.phi);
    if (count == 1) {
      nodes[at].light = items[0].light;
      bits[items[0].light] = trail;
      depths[items[0].light] = static_cast<int8_t>(depth);
      return;
    }
    Bin lb, rb;
    bool have_bins = false;
    const int mid = split(items, count, all.box, cbox, depth, &lb, &rb, &have_bins);
    const int left_at = at + 1, right_at = at + 2 * mid;
    nodes[at].right = right_at;
    auto left = [&] { build(items, mid, left_at, depth + 1, trail, have_bins ? &lb : nullptr); };
    auto right = [&] {
      build(items + mid, count - mid, right_at, depth + 1, trail | (uint64_t(1) << depth), have_bins ? &rb : nullptr);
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
  return node_importance(make_node(b.box, c, b.phi), p, n);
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
  nodes_.resize(size_t(2 * n - 1));
  Builder b{nodes_, trail_bits_, trail_depth_};
  b.build(items.data(), n, 0, 0, 0, nullptr);
  for (size_t i = 0; i < count; ++i) {
    max_depth_ = std::max(max_depth_, int(trail_depth_[i]));
  }
}

int LightTree::sample(Vec3f p, Vec3f n, float u, float* pmf, float* u_remapped) const {
  *pmf = 0;
  if (nodes_.empty() || !root_has_importance(nodes_.data(), p, n)) return -1;
  u = std::clamp(std::isfinite(u) ? u : 0.f, 0.f, kOneMinusEpsilon);
  float prob = 1;
  int node = 0;
  while (nodes_[node].light < 0) {
    const float pl = left_probability(nodes_.data(), node, p, n);
    if (u < pl) {
      u = std::min(u / pl, kOneMinusEpsilon);
      prob *= pl;
      node = node + 1;
    } else {
      const float pr = 1 - pl;
      u = std::clamp((u - pl) / pr, 0.f, kOneMinusEpsilon);
      prob *= pr;
      node = nodes_[node].right;
    }
  }
  *pmf = prob;
  if (u_remapped) *u_remapped = u;
  return nodes_[node].light;
}

float LightTree::pmf(int light, Vec3f p, Vec3f n) const {
  if (light < 0 || size_t(light) >= trail_depth_.size() || trail_depth_[light] < 0) return 0;
  if (!root_has_importance(nodes_.data(), p, n)) return 0;
  const uint64_t bits = trail_bits_[light];
  const int depth = trail_depth_[light];
  float prob = 1;
  int node = 0;
  for (int k = 0; k < depth; ++k) {
    const float pl = left_probability(nodes_.data(), node, p, n);
    if ((bits >> k) & 1) {
      prob *= 1 - pl;
      node = nodes_[node].right;
    } else {
      prob *= pl;
      node = node + 1;
    }
  }
  return prob;
}

}  // namespace relief
