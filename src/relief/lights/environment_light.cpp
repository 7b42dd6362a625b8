#include "relief/lights/environment_light.h"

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

Vec3f EnvironmentLight::radiance(Vec3f dir, float* pdf) const {
  switch (kind_) {
    case Environment::Kind::None: if (pdf) *pdf = 0; return Vec3f(0.f);
    case Environment::Kind::Constant: if (pdf) *pdf = uniform_sphere_pdf(); return color_;
    default: {
      float sin_theta = 0;
      const Vec2f uv = equirect_uv(dir, &sin_theta);
      if (pdf) *pdf = sampler_.pdf_at_uv(uv, sin_theta);
      return sample_texture(map_, uv).xyz();
    }
  }
}

namespace {


// A direction uniform over the lower hemisphere of unit n (dot <= 0) restricted to the lune where
// it is also above unit m's horizon (dot > 0): false with the probability the hemisphere puts
// outside the lune. The lune between the two great circles has solid angle 2θ (θ the angle
// between n and m) out of the hemisphere's 2π, so u.x < θ/π decides, and u.x rescaled to [0, 1)
// with u.y places the direction uniformly in it: in the basis e1 = n, e2 = m's part normal to n,
// e3 = e1 × e2, d = sqrt(1 - z²) (cos ψ e1 + sin ψ e2) + z e3 with z = 1 - 2 u.y uniform (the
// sphere's area is uniform in z, Archimedes) and ψ uniform in [π/2, π/2 + θ], where d·n =
// sqrt(1 - z²) cos ψ <= 0 and d·m = sqrt(1 - z²) cos(ψ - θ) >= 0.
bool sample_lower_hemisphere_lune(Vec2f u, Vec3f n, Vec3f m, Vec3f* dir) {
  const float c = dot(n, m);
  const Vec3f t = m - n * c;
  const float s = length(t);
  const float ux = sample_number(u.x);
  if (!(s > 1e-6f)) {
    if (!(c < 0)) return false;  // m = n (or m = 0): the lune is empty
    // m = -n: the whole lower hemisphere (mirrored uniform sphere, as without m).
    Vec3f d = sample_uniform_sphere({ux, u.y});
    if (dot(d, n) > 0) d = normalize(d - n * (2.f * dot(d, n)));
    *dir = d;
    return true;
  }
  // θ <= π/2 · sin θ for θ <= π/2 (sin is concave there): most samples of a thin lune are refused
  // before the arctangent (the factor's extra 1e-4 covers |m| = 1 up to rounding).
  if (c > 0 && ux >= 0.50005f * s) return false;
  const float theta = std::atan2(s, c);
  const float share = theta * kInvPi;
  if (!(ux < share)) return false;
  const float psi = 0.5f * kPi + theta * std::min(ux / share, kOneMinusEpsilon);
  const Vec3f e2 = t / s, e3 = cross(n, e2);
  const float z = 1.f - 2.f * sample_number(u.y);
  const float r = std::sqrt(std::max(0.f, 1.f - z * z));
  *dir = normalize(n * (r * std::cos(psi)) + e2 * (r * std::sin(psi)) + e3 * z);
  return true;
}

}  // namespace

Vec3f EnvironmentLight::sample(Vec2f u, Vec3f n, bool below_horizon_only, Vec3f* radiance_out, float* pdf_out,
                               const Vec3f* lit_below) const {
  Vec3f dir;
  float pdf = 0;
  if (kind_ == Environment::Kind::Constant) {
    if (is_black(n)) {
      dir = sample_uniform_sphere(u);
    } else if (below_horizon_only && lit_below) {
      if (!sample_lower_hemisphere_lune(u, n, *lit_below, &dir)) {
        *radiance_out = Vec3f(0.f);
        *pdf_out = 0.f;
        return Vec3f(0.f);
      }
    } else if (below_horizon_only) {
      dir = sample_uniform_sphere(u);
      // Mirrored through n's plane into the lower hemisphere (uniform there, stratification kept).
      if (dot(dir, n) > 0) dir = normalize(dir - n * (2.f * dot(dir, n)));
    } else {
      constexpr float s = kConstantCosineShare;
      const float ux = sample_number(u.x);
      if (ux < s) {
        dir = Frame::from_normal(n).to_world(sample_cosine_hemisphere(std::min(ux / s, kOneMinusEpsilon), u.y));
      } else {
        dir = sample_uniform_sphere({clamp_below_one((ux - s) / (1.f - s)), u.y});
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

float EnvironmentLight::map_pdf(Vec3f dir) const {
  return kind_ == Environment::Kind::None ? 0.f : sampler_.pdf(dir);
}

}  // namespace relief
