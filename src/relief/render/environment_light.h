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
  Vec3f radiance(Vec3f dir) const;
  // Samples a direction toward the environment: returns it, with its radiance and solid-angle pdf.
  // n: the receiver's unit geometric normal on the side being shaded, or Vec3f(0) when unknown.
  // A constant colour with n known is sampled only below n's horizon, uniformly over that
  // hemisphere (pdf 0 above it): above the horizon BSDF sampling carries a constant environment on
  // its own, with MIS weight 1 — constant radiance times a BSDF sampled in proportion to itself
  // needs no second technique, and a light sample there only adds a shadow ray and variance (the
  // idea of MIS compensation: Karlík, Šik, Vévoda, Skřivan, Křivánek 2019, "MIS Compensation:
  // Optimizing Sampling Techniques in Multiple Importance Sampling", ACM TOG 38(6)). Below the
  // horizon BSDF samples end the path, but a smooth mesh with the terminator offset still takes
  // light there (above its interpolated normal's horizon), so the light sample covers it. Without
  // n it is the uniform sphere. Maps ignore n (their luminance CDF does the work).
  Vec3f sample(Vec2f u, Vec3f n, Vec3f* radiance, float* pdf) const;
  float pdf(Vec3f dir, Vec3f n) const;
  bool constant() const { return kind_ == Environment::Kind::Constant; }

 private:
  Environment::Kind kind_;
  Vec3f color_;
  Texture map_;
  EnvironmentSampler sampler_;
  bool emits_ = false;
};

}  // namespace relief
