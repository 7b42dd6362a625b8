#include "relief/render/environment_light.h"

#include <algorithm>
#include <cmath>

#include "relief/math/frame.h"

namespace relief {

Image make_default_sky(int width, int height) {
  Image img(width, height, 3);
  const Vec3f zenith{0.30f, 0.50f, 0.95f}, horizon{0.95f, 0.97f, 1.0f};
  const Vec3f ground_near{0.32f, 0.29f, 0.26f}, ground_far{0.12f, 0.11f, 0.10f};
  for (int y = 0; y < height; ++y) {
    // Row centre's elevation: +π/2 at the top row, -π/2 at the bottom row.
    float theta = kPi * (y + 0.5f) / height;
    float elevation = 0.5f * kPi - theta;
    Vec3f c;
    if (y < height / 2) {
      float t = std::pow(std::sin(elevation), 0.6f);  // fast rise from the white horizon to blue
      c = lerp(horizon, zenith, t);
    } else {
      float t = std::sin(-elevation);
      c = lerp(ground_near, ground_far, t);
    }
    for (int x = 0; x < width; ++x)
      for (int ch = 0; ch < 3; ++ch) img.at(x, y, ch) = c[ch];
  }
  return img;
}

EnvironmentLight::EnvironmentLight(const Environment& env) : kind_(env.kind), color_(env.color) {
  if (kind_ == Environment::Kind::Constant) emits_ = max_component(color_) > 0;
  if (kind_ == Environment::Kind::Map || kind_ == Environment::Kind::DefaultSky) {
    const Image sky = kind_ == Environment::Kind::DefaultSky && env.map.empty() ? make_default_sky() : Image();
    const Image& img = sky.empty() ? env.map : sky;
    map_ = make_texture(img, TextureRole::Data, "environment");
    map_.levels.resize(1);  // looked up at level 0 only: no mip chain
    map_.wrap_s = Wrap::Repeat;
    map_.wrap_t = Wrap::ClampToEdge;
    map_.filter = Filter::Bilinear;
    std::vector<float> lum(size_t(img.width) * img.height);
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x) {
        float l = luminance(img.rgb(x, y));
        lum[size_t(y) * img.width + x] = std::isfinite(l) ? std::max(l, 0.f) : 0.f;
        emits_ = emits_ || lum[size_t(y) * img.width + x] > 0;
      }
    sampler_ = EnvironmentSampler(img.width, img.height, lum);
  }
}

Vec3f EnvironmentLight::radiance(Vec3f dir) const { return radiance(dir, nullptr); }

Vec3f EnvironmentLight::radiance(Vec3f dir, float* pdf) const {
  switch (kind_) {
    case Environment::Kind::None: if (pdf) *pdf = 0; return Vec3f(0.f);
    case Environment::Kind::Constant: if (pdf) *pdf = uniform_sphere_pdf(); return color_;
    default: {
      const Vec2f uv = equirect_uv(dir);
      if (pdf) *pdf = sampler_.pdf_at_uv(uv);
      return sample_texture(map_, uv).xyz();
    }
  }
}

namespace {

constexpr float kBelowOne = 0x1.fffffep-1f;

// The density of a constant colour's light samples (EnvironmentLight::sample) in direction dir.
float constant_pdf(Vec3f dir, Vec3f n, bool below_horizon_only) {
  if (is_black(n)) return uniform_sphere_pdf();
  // Uniform over the hemisphere below n's horizon (dot <= 0, where BSDF samples end the path).
  if (below_horizon_only) return dot(dir, n) <= 0 ? 2.f * uniform_sphere_pdf() : 0.f;
  constexpr float s = EnvironmentLight::kConstantCosineShare;
  return s * cosine_hemisphere_pdf(dot(dir, n)) + (1.f - s) * uniform_sphere_pdf();
}

}  // namespace

Vec3f EnvironmentLight::sample(Vec2f u, Vec3f n, bool below_horizon_only, Vec3f* radiance_out, float* pdf_out) const {
  Vec3f dir;
  float pdf = 0;
  if (kind_ == Environment::Kind::Constant) {
    if (is_black(n)) {
      dir = sample_uniform_sphere(u);
    } else if (below_horizon_only) {
      dir = sample_uniform_sphere(u);
      // Mirrored through n's plane into the lower hemisphere (uniform there, stratification kept).
      if (dot(dir, n) > 0) dir = normalize(dir - n * (2.f * dot(dir, n)));
    } else {
      constexpr float s = kConstantCosineShare;
      const float ux = std::clamp(std::isfinite(u.x) ? u.x : 0.f, 0.f, kBelowOne);
      if (ux < s) {
        dir = Frame::from_normal(n).to_world(sample_cosine_hemisphere(std::min(ux / s, kBelowOne), u.y));
      } else {
        dir = sample_uniform_sphere({std::clamp((ux - s) / (1.f - s), 0.f, kBelowOne), u.y});
      }
    }
    pdf = constant_pdf(dir, n, below_horizon_only);
    *radiance_out = pdf > 0 ? color_ : Vec3f(0.f);
  } else if (kind_ != Environment::Kind::None) {
    // The map is read at the sampled point itself, not at equirect_uv(dir) (the same point up to
    // the round trip's rounding).
    Vec2f uv;
    dir = sampler_.sample(u, &pdf, &uv);
    *radiance_out = pdf > 0 ? sample_texture(map_, uv).xyz() : Vec3f(0.f);
  } else {
    *radiance_out = Vec3f(0.f);
  }
  *pdf_out = pdf;
  return dir;
}

float EnvironmentLight::pdf(Vec3f dir, Vec3f n, bool below_horizon_only) const {
  switch (kind_) {
    case Environment::Kind::None: return 0;
    case Environment::Kind::Constant: return constant_pdf(dir, n, below_horizon_only);
    default: return sampler_.pdf(dir);
  }
}

}  // namespace relief
