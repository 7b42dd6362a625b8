// LightTree: importance-driven choice of one light among many, after Conty Estevez & Kulla 2018,
// "Importance Sampling of Many Lights with Adaptive Tree Splitting" (Proc. ACM CGIT 1(2)). A tree
// over the finite lights (emissive triangles, point and spot lights); every node bounds its lights
// by a box, a normal cone (axis, θ_o: normals lie within θ_o of the axis; θ_e: emission reaches θ_e
// beyond the normals) and a total intensity φ. The tree is built binary (the paper's SAOH) and then
// collapsed to four children per node, as wide BVHs are (Wald, Benthin & Boulos 2008, "Getting Rid
// of Packets: Efficient SIMD Single-Ray Traversal using Multi-branching BVHs", §3: a node takes its
// binary children's children): the importance is evaluated four lanes at a time (math/float4.h),
// so a node's four children cost what two did, and the walk takes half the steps.
// Choosing a light is one stochastic walk from the root, taking each child with probability
// proportional to its importance at the shading point (no splitting); pmf() recomputes the same
// product of child probabilities by following the light's stored trail of child slots from the
// root, so it equals sample()'s pmf bit for bit. Where all children of a node the walk reached have
// zero importance, they are weighed by φ instead, so the pmf over all lights always sums to one
// (unless every child of the root has zero importance at p: no light can reach it).
#pragma once

#include <cstdint>
#include <vector>

#include "relief/math/vec.h"

namespace relief {

// What the tree knows about one light.
struct LightBounds {
  Bounds3f box;
  Vec3f axis{0, 0, 1};  // unit
  float theta_o = 0;    // radians, [0, π]
  float theta_e = 0;    // radians, [0, π/2]
  float phi = 0;        // intensity scale (luminance); lights with phi <= 0 are never chosen
};

class LightTree {
 public:
  LightTree() = default;
  // Builds over lights[0..n). Light i keeps its index i in sample()/pmf().
  // Takes the bounds by value and frees them as soon as its build records exist, so a scene with
  // many emitters (emissive textures) does not hold both at the peak of the build.
  explicit LightTree(std::vector<LightBounds> lights);

  bool empty() const { return nodes_.empty(); }
  // p: the shading point; n: unit normal of the side being shaded, or Vec3f(0) for no receiver
  // cosine; u in [0,1), rescaled at every node to the chosen child's interval, so this one number
  // drives the whole walk. Returns the chosen light's index and its probability, or -1 where no
  // child of the root has importance at p (nothing in the tree can light it). `u_remapped`
  // (optional) gets u rescaled to [0, 1) within the chosen light's interval: uniform again, and
  // stratified where u was.
  int sample(Vec3f p, Vec3f n, float u, float* pmf, float* u_remapped = nullptr) const;
  // The probability that sample(p, n, ·) returns `light` (0 for a light not in the tree).
  float pmf(int light, Vec3f p, Vec3f n) const;

  size_t node_count() const { return nodes_.size(); }  // four-child nodes
  // Steps of the longest walk (≤ 32: the binary build stays under 64 levels, two a step).
  int max_depth() const { return max_depth_; }

  // Conty & Kulla's importance of a cluster (box, cone, φ) at p with receiver normal n (0 = none):
  //   φ · cos θ'_i · cos θ' / d²,  θ' = max(0, θ − θ_o − θ_u), zero if θ' ≥ θ_e,
  // θ the angle between the axis and the direction from the box centre to p, θ_u the half-angle
  // of the box's bounding sphere seen from p, θ'_i = max(0, θ_i − θ_u) for the angle θ_i between n
  // and the direction to the centre (zero if θ'_i ≥ π/2), d² = max(|p − centre|², r²). Besides, a
  // box wholly on or below the receiver's plane, or (for a cluster of one facing, θ_o = 0) one that
  // p sees only from behind, scores 0 — exact where the sphere bounds are loose: a large emissive
  // surface is not chosen from points on itself, nor from inside its bounding sphere.
  static float importance(const LightBounds& b, Vec3f p, Vec3f n);

  // The bounds of W nodes, lane by lane, as the importance needs them (the cone's angles as
  // cosines and sines, the back-face test's box term precomputed): a node's children are evaluated
  // in one pass of four-lane arithmetic (math/float4.h), bit for bit the scalar formula.
  template <int W>
  struct NodeLanes {
    float cx[W], cy[W], cz[W];  // box centre
    float radius2[W];           // squared radius of the box's bounding sphere (half its diagonal)
    float radius[W];            // and its square root
    float hx[W], hy[W], hz[W];  // half the box's extent per axis
    float ax[W], ay[W], az[W];  // cone axis
    float cos_o[W], sin_o[W], cos_e[W];
    float back[W];              // dot(half, |axis|): the box's reach along the axis
    float phi[W];               // 0 in an unused slot (never chosen)
  };
  // One node of the walk: up to four children (slots), their bounds in the lanes.
  struct WideNode {
    NodeLanes<4> lanes;
    int32_t child[4];  // >= 0: the child node's index; < 0: a leaf, light ~child (an unused slot has φ = 0)
  };

 private:
  std::vector<WideNode> nodes_;        // depth first from the root (nodes_[0])
  // Per input light, its path from the root (two arrays: 9 bytes a light instead of a padded 16):
  std::vector<uint64_t> trail_bits_;   // bits 2k, 2k+1: the child slot taken at depth k
  std::vector<int8_t> trail_depth_;    // the number of steps from the root; -1: not in the tree
  int max_depth_ = 0;
};

}  // namespace relief
