// Sampling distributions: discrete 1D tables, piecewise-constant 2D tables, the equirectangular
// environment map sampler, and the small closed-form warps (sphere, cosine hemisphere, triangle).
//
// Every `u` argument is a uniform random number in [0,1) (components of a Vec2f likewise).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "relief/math/vec.h"

namespace relief {

// The largest float below 1: the top of the [0,1) that sample numbers live in.
constexpr float kOneMinusEpsilon = 0x1.fffffep-1f;
// x clamped to [0, kOneMinusEpsilon].
inline float clamp_below_one(float x) { return std::min(std::max(x, 0.f), kOneMinusEpsilon); }
// A sampler's number made safe for a warp: non-finite to 0, then clamped to [0,1).
inline float sample_number(float u) { return clamp_below_one(std::isfinite(u) ? u : 0.f); }

// A discrete distribution over indices 0..n-1 with probability proportional to non-negative weights
// (negative or non-finite weights count as 0). When every weight is 0 (or there are none to sum) it
// falls back to the uniform distribution over the n entries. With total() > 0 an index whose weight
// is 0 is never returned.
class Distribution1D {
 public:
  Distribution1D() = default;
  explicit Distribution1D(std::vector<float> weights);

  // Picks the index i with cdf()[i] <= u < cdf()[i+1] (the inverse CDF). A guide table narrows the
  // search to the entries that u's cell of [0,1) can land on (the "guide table" or cutpoint method,
  // H.-C. Chen, Y. Asau 1974, "On Generating Random Variates from an Empirical Distribution", AIIE
  // Trans. 6(2); L. Devroye 1986, "Non-Uniform Random Variate Generation", §III.2.4): the result is
  // the same as a binary search over the whole CDF, in O(1) expected steps. Optionally returns its
  // probability mass (== pdf(i))
  // and u re-scaled to [0,1) within the chosen entry's CDF interval, so that it can be reused.
  // Returns -1 only for an empty distribution.
  int sample(float u, float* pdf_mass = nullptr, float* u_remapped = nullptr) const;
  // Probability mass of index i (0 outside [0, size())).
  float pdf(int i) const;
  float total() const { return total_; }   // sum of the (clamped) weights; 0 for the uniform fallback
  int size() const { return static_cast<int>(weights_.size()); }
  float weight(int i) const { return weights_[static_cast<size_t>(i)]; }
  // The inverse CDF alone (the index sample(u) returns), on a CDF of n + 1 entries and its guide
  // table; *u_remapped as in sample(). Distribution2D keeps its rows' tables in flat arrays and
  // samples them with this.
  static int sample_index(const float* cdf, const uint32_t* guide, int n, int last_nonzero, float u,
                          float* u_remapped);
  // cdf()[i] = P(index < i); size() + 1 entries, cdf()[0] == 0, cdf().back() == 1 (non-empty).
  const std::vector<float>& cdf() const { return cdf_; }

 private:
  std::vector<float> weights_;
  std::vector<float> cdf_;
  // guide_[j] = the inverse CDF at j / size(), j = 0..size(): a u in [j, j+1) / size() has its index
  // in [guide_[j], guide_[j+1]].
  std::vector<uint32_t> guide_;
  float total_ = 0;
  int last_nonzero_ = -1;  // largest index with a non-zero weight (size()-1 in the uniform fallback)
  friend class Distribution2D;
};

// A piecewise-constant density over [0,1]^2 from a width x height grid of non-negative weights
// (row-major, row 0 first; row y covers [y/height, (y+1)/height) of the second coordinate). Sampled by
// the marginal (rows) / conditional (columns in the row) method of pbrt-v3 §13.6.7. All-zero weights
// give the uniform density 1.
class Distribution2D {
 public:
  Distribution2D() = default;
  Distribution2D(int width, int height, const std::vector<float>& weights);

  // u.y picks the row (marginal), u.x the column within it. Returns a point in [0,1)^2; *pdf gets its
  // density with respect to area on [0,1]^2.
  Vec2f sample(Vec2f u, float* pdf = nullptr) const;
  // Density at p (p outside [0,1]^2 is clamped onto the border cells).
  float pdf(Vec2f p) const;
  int width() const { return width_; }
  int height() const { return height_; }
  float total() const { return marginal_.total(); }

 private:
  int width_ = 0, height_ = 0;
  // The rows' conditional distributions (Distribution1D's tables, row after row in flat arrays, so
  // that a lookup touches a few adjacent cache lines rather than three heap blocks per row):
  std::vector<float> row_cdf_;          // height × (width + 1)
  std::vector<uint32_t> row_guide_;     // height × (width + 1)
  std::vector<int> row_last_nonzero_;   // height
  // The density of each cell, marginal mass × conditional mass × cell count, as sample() reports it.
  std::vector<float> density_;          // height × width
  Distribution1D marginal_;             // over rows, weighted by row sums
};

// Equirectangular (latitude-longitude) mapping, Y up:
//   u = 0.5 + atan2(x, -z) / (2π),  v = acos(y) / π,  u, v in [0,1]; v = 0 is +Y (image row 0).
// So the image centre (u = 0.5, v = 0.5) looks down -Z, u = 0.75 toward +X.
Vec3f equirect_direction(Vec2f uv);
// dir need not be normalised (must be non-zero). *sin_theta (optional) gets sin θ of the direction,
// sqrt(x² + z²) of the normalised dir (the solid-angle density's factor, without a sine of v).
Vec2f equirect_uv(Vec3f dir, float* sin_theta = nullptr);

// Importance sampling of an equirectangular environment map by luminance. The weight of pixel
// (x, y) is luminance[y * width + x] * sin θ_y with θ_y = π (y + 0.5) / height (the row's solid angle),
// and the returned densities are with respect to solid angle:
//   pdf_solid_angle = pdf_uv / (2π² sin θ)   (0 where sin θ = 0).
class EnvironmentSampler {
 public:
  EnvironmentSampler() = default;
  EnvironmentSampler(int width, int height, const std::vector<float>& luminance);

  // *uv_out (optional) gets the equirectangular point of the returned direction, as sampled (so a
  // lookup of the map there needs no round trip through the direction).
  Vec3f sample(Vec2f u, float* pdf_solid_angle = nullptr, Vec2f* uv_out = nullptr) const;
  float pdf(Vec3f dir) const;
  // pdf() at the direction whose equirect_uv() is `uv`.
  float pdf_at_uv(Vec2f uv) const;
  // The same with that direction's sin θ given (equirect_uv's *sin_theta).
  float pdf_at_uv(Vec2f uv, float sin_theta) const;
  const Distribution2D& distribution() const { return dist_; }

 private:
  Distribution2D dist_;
};

// Uniform direction on the unit sphere; density 1/(4π).
Vec3f sample_uniform_sphere(Vec2f u);
constexpr float uniform_sphere_pdf() { return 0.25f * kInvPi; }

// Cosine-weighted direction on the +z hemisphere (Malley's method on Shirley & Chiu's 1997
// concentric disk mapping); density cos θ / π.
Vec3f sample_cosine_hemisphere(float u1, float u2);
inline Vec3f sample_cosine_hemisphere(Vec2f u) { return sample_cosine_hemisphere(u.x, u.y); }
inline float cosine_hemisphere_pdf(float cos_theta) { return cos_theta > 0 ? cos_theta * kInvPi : 0.f; }

// Uniform point on a triangle as barycentrics (b0, b1); the third is 1 - b0 - b1. Uses Heitz 2019,
// "A Low-Distortion Map Between Triangle and Square".
Vec2f sample_uniform_triangle(Vec2f u);

}  // namespace relief
