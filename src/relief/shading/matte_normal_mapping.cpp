// The matte shading-normal mode; the model, its derivation and its sampling are in the header.
// Written from the papers cited there; no code taken from other renderers.
#include "relief/shading/matte_normal_mapping.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "relief/math/distribution.h"

namespace relief {

namespace {

// One try's acceptance probability a = At / (1 + Ap), and the probability 1 - (1-a)^K that one of
// kMatteTries tries accepts.
float accept_within_tries(const MicrofacetSurface& s) {
  const float a = std::clamp(s.at / (1.f + s.ap), 0.f, 1.f);
  float miss = 1.f;
  for (int i = 0; i < kMatteTries; ++i) miss *= 1.f - a;
  return 1.f - miss;
}

// Two numbers in [0, 1) for try `k` ≥ 1, from the bits of the sample's (u.y, u.z): a 64-bit
// finaliser (Stafford's "Mix13" variant of the SplitMix64 finaliser) of the bits and the try.
Vec2f try_numbers(Vec2f u, int k) {
  uint32_t a = 0, b = 0;
  std::memcpy(&a, &u.x, 4);
  std::memcpy(&b, &u.y, 4);
  uint64_t z = (uint64_t(a) << 32 | b) + uint64_t(k) * 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  z ^= z >> 31;
  constexpr float kInv24 = 1.f / 16777216.f;
  return {float(uint32_t(z >> 40)) * kInv24, float(uint32_t(z >> 8) & 0xffffffu) * kInv24};
}

}  // namespace

float matte_lobe_shape(float m_o, float m_i, float norm) { return std::min(m_o * m_i / norm, kMatteLobeCap / kPi); }

float matte_lobe_norm(const MicrofacetSurface& s) { return s.flat ? 0.f : kPi * s.at * s.at / (1.f + s.ap); }

Vec3f matte_lobe_color(const BsdfParams& p) { return microfacet_reflectance_estimate(p, 1.f / 21.f); }

float matte_lobe_pdf(const MicrofacetSurface& s, Vec3f w) {
  if (s.flat || !(w.z > 0)) return 0.f;
  const float m = microfacet_mirror_weight(s, w);
  return m > 0 ? accept_within_tries(s) * m * w.z / matte_lobe_norm(s) : 0.f;
}

namespace {

// The whole mode at ωi, with m(ωi) (`m_i`) given: the walk's terms plus the matte lobe.
Vec3f eval_with(const BsdfParams& p, const MicrofacetSurface& s, const MicrofacetView& v, Vec3f wi, float m_i,
                float* pdf) {
  Vec3f f = microfacet_eval_pdf(p, s, v, wi, pdf);
  const float m_o = std::max(0.f, 1.f - v.kp - v.kt);
  if (m_o > 0 && m_i > 0) {
    const float norm = matte_lobe_norm(s);
    f += matte_lobe_color(p) * matte_lobe_shape(m_o, m_i, norm);
    *pdf += m_o * accept_within_tries(s) * m_i * wi.z / norm;
  }
  return f;
}

}  // namespace

Vec3f matte_eval_pdf(const BsdfParams& p, const MicrofacetSurface& s, const MicrofacetView& v, Vec3f wi, float* pdf) {
  if (s.flat || !(v.wo.z > 0) || !(wi.z > 0)) return microfacet_eval_pdf(p, s, v, wi, pdf);
  return eval_with(p, s, v, wi, microfacet_mirror_weight(s, wi), pdf);
}

std::optional<BsdfSample> matte_sample(const BsdfParams& p, const MicrofacetSurface& s, const MicrofacetView& v,
                                       Vec3f u, Vec2f u_walk) {
  if (s.flat || !(v.wo.z > 0) || u_walk.x < v.kp + v.kt) {
    // The walk's continuous branches: its direction, and the mode's f and pdf there.
    std::optional<BsdfSample> b = microfacet_sample(p, s, v, u, u_walk);
    if (!b || s.flat) return b;
    float pdf = 0;
    const Vec3f f = matte_eval_pdf(p, s, v, b->wi, &pdf);
    if (!(pdf > 0) || !std::isfinite(pdf)) return std::nullopt;
    b->pdf = pdf;
    b->value = f * (b->wi.z / pdf);
    return b;
  }
  // The matte lobe, by rejection from a cosine lobe about ωt (header). Frame about ωt: ωp, ωp × ωt.
  const Vec3f bx = s.wp, by = s.fp.b;
  const Vec2f u0{u.y, u.z};
  // The first try's acceptance number: u_walk.x rescaled within the branch's interval.
  const float m_o = std::max(0.f, 1.f - v.kp - v.kt);
  const float u_accept0 = m_o > 0 ? std::min((u_walk.x - v.kp - v.kt) / m_o, 0.99999994f) : 0.f;
  for (int k = 0; k < kMatteTries; ++k) {
    const Vec3f c = sample_cosine_hemisphere(k == 0 ? u0 : try_numbers(u0, k));
    const Vec3f w = normalize(bx * c.x + by * c.y + s.wt * c.z);
    if (!(w.z > 0)) continue;
    const float m = microfacet_mirror_weight(s, w);
    const float envelope = s.at * std::max(dot(w, s.wt), 0.f);
    const float ua = k == 0 ? u_accept0 : try_numbers(u0, kMatteTries + k).x;
    if (!(m > 0) || !(ua * envelope < m * w.z)) continue;
    BsdfSample out;
    out.wi = w;
    const Vec3f f = eval_with(p, s, v, w, m, &out.pdf);
    if (!(out.pdf > 0) || !std::isfinite(out.pdf)) return std::nullopt;
    out.value = f * (w.z / out.pdf);
    return out;
  }
  return std::nullopt;
}

}  // namespace relief
