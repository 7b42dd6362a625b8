// LightSet: every source of light next-event estimation can aim at — emissive triangles (area
// lights), KHR_lights_punctual lights, and the environment — with one-sample selection among them.
//
// Selection, in two stages from one uniform number:
//   1. infinite lights (the environment, directional lights) against the finite ones: each
//      infinite light and the finite lights as a whole get one equal share (an infinite light's
//      power has no common scale with a triangle's without a scene size, so no power split),
//      except a constant-colour environment, which gets kConstantEnvironmentWeight of a share: its
//      light samples only cover the directions below the receiver's horizon (EnvironmentLight);
//   2. among the finite lights (emissive triangles, point and spot lights): a light tree
//      (lights/light_tree.*, Conty Estevez & Kulla 2018) by power, distance and orientation at the
//      shading point, or, for comparison, by power alone (LightSelection::Power).
// An emissive triangle is then sampled uniformly in solid angle (lights/spherical_triangle.*, Arvo
// 1995) where it is near (its bounding sphere wider than kAreaSamplingMaxSin2 allows, seen from the
// shading point) and subtends a solid angle in [kMinSphericalSolidAngle, kMaxSphericalSolidAngle],
// and uniformly by area otherwise; pdf_emitter() makes the same choice.
#pragma once

#include <cstdint>
#include <vector>

#include "relief/math/distribution.h"
#include "relief/lights/environment_light.h"
#include "relief/lights/light_tree.h"
#include "relief/scene/scene.h"

namespace relief {

struct LightSample {
  Vec3f wi;            // unit direction from the shading point toward the light
  float distance = 0;  // to the light point; INFINITY for directional lights and the environment
  Vec3f radiance;      // arriving radiance (punctual: the irradiance factor, see `delta`)
  float pdf = 0;       // solid-angle pdf including the selection probability; for delta lights the selection probability
  bool delta = false;  // punctual light: no MIS, `radiance` already includes the 1/d² falloff
  int32_t mesh = -1;   // emissive triangle sampled: its mesh and triangle (-1: another kind of light)
  uint32_t triangle = 0;
};

enum class LightSelection {
  Tree,   // light tree: power × orientation / distance² at the shading point (the default)
  Power,  // by power alone, independent of the shading point (the former scheme; for comparisons)
};

// Solid-angle range (steradians) in which an emissive triangle is sampled by solid angle rather
// than by area. Below 3e-4 sr (about 1° across) the area density d²/(A cos θ_l) is within a few
// per cent of constant over the triangle, so uniform solid angle buys nothing for its trigonometry;
// above 2π − 0.06 the shading point lies almost in the triangle's plane, inside it, where Arvo's
// inversion degenerates (all three angles → π, sin α → 0 in its denominator). The double-precision
// sampler still passes its uniformity test at 6.24 sr (spherical_triangle_test), so this is a
// margin, not the edge; area sampling is well defined there (the BSDF sample covers that case
// well anyway: the light fills the hemisphere).
constexpr float kMinSphericalSolidAngle = 3e-4f;
// A triangle whose bounding sphere (centre: the centroid, radius R: to the farthest corner) lies
// within a cone of half-angle asin(√kAreaSamplingMaxSin2) ≈ 2.9° around the direction from the
// shading point, R² ≤ kAreaSamplingMaxSin2 · d² with d the distance to the centroid, is sampled by
// area without computing its solid angle (an atan2 and three square roots in double, which
// dominated the light sample on a scene of 1152 small emitters). Why by area is as good there: the
// area estimator differs from the solid-angle one by the factor (A cos θ_l / d_x²) / Ω over the
// triangle, whose mean is 1; every point is within R of the centroid, so d_x / d ∈ [1 − 1/20,
// 1 + 1/20] and 1/d_x² within ±11 %, and the direction turns by at most 2.9°, so cos θ_l changes by
// at most 0.05 · tan θ_l relative (±9 % at θ_l = 60°): for θ_l up to 60° a relative variance of
// the factor of about 1 % or less (a uniform spread of ±20 % has 1.3 %), beside the cos θ_i,
// visibility and selection noise it multiplies (tests/light_test.cpp measures it). (Ω < π · 0.0025 ≈ 0.008 sr there: the old rule alone sampled such
// triangles by solid angle above 3e-4 sr.)
constexpr float kAreaSamplingMaxSin2 = 0.0025f;
// The selection weight of a constant-colour environment (a directional light or all finite lights
// together weigh 1): for the default (microfacet) mode BSDF sampling carries it above the horizon
// and its light samples only the sliver below it that smooth normals light, so it should take few
// of the light samples from other lights. (The same for every mode: the selection stays
// independent of the receiver's BSDF, so pdf_emitter needs no more than it had.)
constexpr float kConstantEnvironmentWeight = 0.125f;
constexpr float kMaxSphericalSolidAngle = 6.22f;

class LightSet {
 public:
  explicit LightSet(const Scene& scene, LightSelection selection = LightSelection::Tree);

  bool empty() const { return infinite_count_ == 0 && !has_finite_; }
  // p: the shading point; n: its geometric normal turned to the side being shaded (lights wholly
  // below that side's horizon are not chosen), or Vec3f(0) when unknown; u: a 2D uniform point.
  // u.x makes every discrete choice (infinite or finite, which light) and is then rescaled to
  // [0, 1) within the chosen light's interval, so it goes on to place the point on that light:
  // the 2D points stay stratified across the lights. A quad light is two triangles; with a separate
  // choice number each triangle would get a random half of the Sobol' points, no longer a net.
  // (Each choice spends bits of u.x: after a walk of depth d about 24 - d bits remain for the point.)
  // bsdf_exact: the receiver's BSDF is sampled nearly in proportion to f·cos (the microfacet
  // shading-normal mode), so a constant environment is light-sampled below the horizon only
  // (EnvironmentLight::sample's below_horizon_only); pdf_environment must be told the same.
  // lit_below: passed on to EnvironmentLight::sample (where below n's horizon light counts).
  bool sample(Vec3f p, Vec3f n, Vec2f u, LightSample* out, bool bsdf_exact = true,
              const Vec3f* lit_below = nullptr) const;
  // Solid-angle pdf with which sample(p, n, ...) would have produced the direction that hit emissive
  // triangle (mesh, triangle) at point `hit_p` (for MIS on BSDF-sampled hits).
  float pdf_emitter(uint32_t mesh, uint32_t triangle, Vec3f p, Vec3f n, Vec3f hit_p) const;
  // Solid-angle pdf with which sample(p, n, ...) would have produced environment direction dir
  // (the constant colour's density depends on n, see EnvironmentLight::sample).
  float pdf_environment(Vec3f dir, Vec3f n, bool bsdf_exact = true) const {
    if (!environment_.present()) return 0;
    return environment_pick_ * environment_.pdf(dir, n, bsdf_exact);
  }
  // The environment's radiance along dir, and (pdf not null) *pdf = pdf_environment(dir, n,
  // bsdf_exact), a map's from the same direction-to-map conversion.
  Vec3f environment_radiance(Vec3f dir, Vec3f n, bool bsdf_exact, float* pdf) const;
  const EnvironmentLight& environment() const { return environment_; }
  size_t emissive_triangle_count() const { return emissive_count_; }

  // For tests and benchmarks: the finite lights (index = position in the tree), the probability of
  // choosing finite light i at (p, n), and the light tree.
  size_t finite_light_count() const { return finite_.size(); }
  float finite_selection_pmf(int finite_light, Vec3f p, Vec3f n) const;
  int finite_light_of_triangle(uint32_t mesh, uint32_t triangle) const;
  const LightTree& tree() const { return tree_; }
  // Whether sample() and pdf_emitter() sample emissive triangle (mesh, triangle) by solid angle
  // from p (else by area); false for a triangle that is not a light.
  bool samples_by_solid_angle(uint32_t mesh, uint32_t triangle, Vec3f p) const;

 private:
  struct FiniteLight {
    int32_t mesh;        // emissive triangle: mesh index; -1: punctual light `index`
    uint32_t index;      // triangle in the mesh, or index into Scene::lights
    float area;
    Vec3f ng;            // emissive triangle: Mesh::geometric_normal
    bool textured;       // emissive triangle: its emission depends on the point (an emissive texture)
    Vec3f centroid;      // emissive triangle: its bounding sphere (kAreaSamplingMaxSin2)
    float radius2;
  };
  const Scene& scene_;
  EnvironmentLight environment_;
  LightSelection selection_;
  std::vector<FiniteLight> finite_;
  LightTree tree_;
  Distribution1D power_distribution_;       // LightSelection::Power
  std::vector<int> emitter_index_offset_;   // per mesh: index in finite_ of its first triangle, or -1
  std::vector<uint32_t> directional_;       // indices into Scene::lights
  size_t emissive_count_ = 0;
  int infinite_count_ = 0;                  // environment (0/1) + directional lights
  bool has_finite_ = false;
  float infinite_share_ = 0;                // probability of stage 1 choosing an infinite light
  float environment_weight_ = 0;            // the environment's weight among the infinite lights
  float infinite_weight_ = 0;               // environment_weight_ + one per directional light
  float environment_pick_ = 0;              // probability of choosing the environment
  float directional_pick_ = 0;              // ... and one directional light
  float finite_share_ = 0;                  // 1 - infinite_share_

  int select_finite(Vec3f p, Vec3f n, float u, float* pmf, float* u_remapped) const;
  bool sample_punctual(const PunctualLight& l, Vec3f p, float sel, LightSample* out) const;
  bool sample_triangle(const FiniteLight& fl, Vec3f p, float sel, Vec2f u, LightSample* out) const;
  // Where fl is far enough from p to be sampled by area without its solid angle (kAreaSamplingMaxSin2).
  static bool far_for_area_sampling(const FiniteLight& fl, Vec3f p) {
    const Vec3f d = p - fl.centroid;
    return fl.radius2 <= kAreaSamplingMaxSin2 * dot(d, d);
  }
};

}  // namespace relief
