// EnvironmentLight: the radiance of rays that leave the scene, and its importance sampling.
// Constant colours are light-sampled only below the receiver's horizon (see sample());
// maps (loaded or the built-in default sky) by luminance × solid angle (EnvironmentSampler).
#pragma once

#include "relief/math/distribution.h"
#include "relief/scene/scene.h"
#include "relief/texture/texture.h"

namespace relief {

// The built-in default sky: a blue-to-white sky over a darker ground with a sharp horizon, the look
// glTF viewers give unlit assets. An equirectangular image with the horizon on a row boundary;
// it depends on elevation only, so a few columns suffice (and keep lookups in cache).
Image make_default_sky(int width = 4, int height = 1024);

class EnvironmentLight {
 public:
  explicit EnvironmentLight(const Environment& env);
  // Whether it emits any light: not for Kind::None, nor for a black constant or an all-black map
  // (`--env 0,0,0`, which the Cycles comparison passes for "no environment"). LightSet gives a
  // present environment its own share of the light samples, so a black one would waste half of
  // them (the lambert scene's RMSE doubled).
  bool present() const { return emits_; }
  // (The constant colour, what most renders have, inline: it is asked for on every escaped ray.)
  Vec3f radiance(Vec3f dir) const { return kind_ == Environment::Kind::Constant ? color_ : radiance(dir, nullptr); }
  // radiance(dir) and, unless pdf is null, pdf(dir) (one direction-to-map conversion for both).
  Vec3f radiance(Vec3f dir, float* pdf) const;
  // Samples a direction toward the environment: returns it, with its radiance and solid-angle pdf.
  // n: the receiver's unit geometric normal on the side being shaded, or Vec3f(0) when unknown.
  // A constant colour with n known is sampled in one of two ways:
  //  * below_horizon_only (where the receiver's BSDF is sampled nearly in proportion to f·cos,
  //    the microfacet mode):
  //    uniformly below n's horizon only, pdf 0 above it. Above the horizon BSDF sampling carries a
  //    constant environment alone, with MIS weight 1: constant radiance times a BSDF sampled in
  //    proportion to itself needs no second technique, and a light sample there only adds a shadow
  //    ray and variance (MIS compensation: Karlík, Šik, Vévoda, Skřivan, Křivánek 2019, "MIS
  //    Compensation: Optimizing Sampling Techniques in Multiple Importance Sampling", ACM TOG
  //    38(6)). Below the horizon BSDF samples end the path, but a smooth mesh with the terminator
  //    offset still takes light there (above its interpolated normal's horizon): the light sample
  //    covers that.
  //  * otherwise (modes whose f has factors the BSDF sampler ignores, or that lose many BSDF
  //    samples below the surface): a mixture, with probability kConstantCosineShare the
  //    cosine-weighted hemisphere about n (a uniform sphere spent half of its samples below the
  //    horizon), else the uniform sphere (every direction stays reachable); u.x picks the
  //    component and, rescaled, places the direction, so the 2D points stay stratified.
  // Without n: the uniform sphere. Maps ignore n (their luminance CDF does the work).
  //
  // lit_below (below_horizon_only only; null: not used): the receiver takes light below n's
  // horizon only where it is also above the horizon of *lit_below (a smooth mesh's interpolated
  // normal, with the terminator offset; Vec3f(0): nowhere). Samples outside that region would be
  // refused by the caller, so they are not made: the sample fails (pdf 0) with exactly the
  // probability the uniform lower hemisphere puts outside it, and otherwise is uniform in the
  // region (a lune between the two horizons, of solid angle 2θ for normals θ apart), with the
  // same pdf 1/(2π). The estimator is the rejection one's, without the cost of every rejected
  // direction (4-5 % of nmsphere's render time).
  Vec3f sample(Vec2f u, Vec3f n, bool below_horizon_only, Vec3f* radiance, float* pdf,
               const Vec3f* lit_below = nullptr) const;
  float pdf(Vec3f dir, Vec3f n, bool below_horizon_only) const {
    return kind_ == Environment::Kind::Constant ? constant_pdf(dir, n, below_horizon_only) : map_pdf(dir);
  }
  static constexpr float kConstantCosineShare = 0.9f;
  // The density of a constant colour's light samples (sample()) in direction dir.
  static float constant_pdf(Vec3f dir, Vec3f n, bool below_horizon_only) {
    if (is_black(n)) return uniform_sphere_pdf();
    // Uniform over the hemisphere below n's horizon (dot <= 0, where BSDF samples end the path).
    if (below_horizon_only) return dot(dir, n) <= 0 ? 2.f * uniform_sphere_pdf() : 0.f;
    constexpr float s = kConstantCosineShare;
    return s * cosine_hemisphere_pdf(dot(dir, n)) + (1.f - s) * uniform_sphere_pdf();
  }
  bool constant() const { return kind_ == Environment::Kind::Constant; }

 private:
  float map_pdf(Vec3f dir) const;  // a map's pdf(dir) (0 for Kind::None)
  Environment::Kind kind_;
  Vec3f color_;
  Texture map_;
  EnvironmentSampler sampler_;
  bool emits_ = false;
};

}  // namespace relief
