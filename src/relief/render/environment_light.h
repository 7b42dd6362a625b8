// EnvironmentLight: the radiance of rays that leave the scene, and its importance sampling.
// Constant colours are sampled mostly cosine-weighted about the receiver's normal (see sample());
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
  // n: the receiver's unit normal on the side being shaded, or Vec3f(0) when unknown. A constant
  // colour is sampled, where n is known, from a mixture: with probability kConstantCosineShare the
  // cosine-weighted hemisphere about n (what a diffuse receiver integrates: a uniform sphere spent
  // half of its samples below the horizon, where they carry nothing), otherwise the uniform sphere,
  // which keeps every direction reachable (the terminator offset and smooth normals let light in
  // below n's horizon). u.x picks the component and, rescaled, goes on to place the direction, so
  // the 2D points stay stratified. Maps ignore n (their luminance CDF does the work).
  Vec3f sample(Vec2f u, Vec3f n, Vec3f* radiance, float* pdf) const;
  float pdf(Vec3f dir, Vec3f n) const;
  static constexpr float kConstantCosineShare = 0.9f;

 private:
  Environment::Kind kind_;
  Vec3f color_;
  Texture map_;
  EnvironmentSampler sampler_;
  bool emits_ = false;
};

}  // namespace relief
