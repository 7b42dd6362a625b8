// Samplers: where the path tracer's random numbers come from, and the one place that says which
// number is used for what.
//
// A sampler is a small concrete value type (no virtual calls, no heap): the renderer makes one per
// tile, calls start_pixel_sample(x, y, i) for each (pixel, sample index) and then the path tracer
// asks for numbers in [0, 1) by *dimension*: get_1d(dim) or get_2d(dim). The path tracer is a
// template on the sampler type (PathTracer::radiance<S>), instantiated for the two kinds below, so
// every request is an inlined call.
//
//   IndependentSampler (sampling/independent_sampler.*): PCG32 per (seed, pixel, sample), the numbers
//     drawn in call order. The dimension is not used; the call order is fixed by the path tracer,
//     so this reproduces, bit for bit, the images relief made before samplers existed.
//   ZSobolSampler (sampling/zsobol_sampler.*, the default): Owen-scrambled Sobol' points (Burley
//     2020), pixels in Morton order with hashed base-4 digit permutations (Ahmed & Wonka 2020).
//     Every 1D/2D request draws from the first one or two Sobol' dimensions under a shuffle and a
//     scramble seeded by its dimension number ("padded" sampling), so the dimension numbers below
//     must be fixed per request: a request keeps its number whether or not earlier requests ran.
//
// Both are deterministic per (seed, pixel, sample index): images are identical for any thread
// count, and a resumed render continues exactly where it stopped.
#pragma once

#include <concepts>
#include <cstdint>
#include <string>

#include "relief/math/vec.h"

namespace relief {

enum class SamplerKind { Independent, Sobol };

// --sampler: "independent" or "sobol"; throws relief::Error("--sampler: ...") otherwise.
SamplerKind parse_sampler_kind(const std::string& text);
const char* sampler_kind_name(SamplerKind kind);

// ---- The fixed dimension layout -------------------------------------------------------------
// Dimension numbers count scalars (a 2D request takes two numbers, d and d+1), as a full
// high-dimensional Sobol' sequence would, so the layout would carry over to one unchanged.
//
//   dims 0, 1         camera: the 2D position inside the pixel (box filter)
//   per bounce b (b = 0 for the camera ray's hit), from base = 2 + 7·b:
//     base + 0        reserved                (1D)  (was the light choice; see below)
//     base + 1, + 2   light choice and point  (2D)  LightSet::sample: u.x chooses the light and,
//                                                   rescaled, places the point with u.y, so the
//                                                   2D points stay stratified across the lights
//     base + 3        reserved                (1D)  (was the BSDF lobe choice)
//     base + 4, + 5   lobe and direction      (2D)  bsdf_sample's u.y (chooses the lobe and, rescaled,
//                                                   samples the direction with u.z), for the same
//                                                   reason as the light point
//     base + 6        Russian roulette        (1D)  only used from bounce 3 on, but reserved always
//
// The path tracer requests them in this order (IndependentSampler depends on the order only).
namespace sample_dim {
inline constexpr uint32_t kPixel = 0;        // 2D
inline constexpr uint32_t kFirstBounce = 2;  // the first bounce's base
inline constexpr uint32_t kPerBounce = 7;    // dimensions per bounce
constexpr uint32_t bounce_base(int bounce) { return kFirstBounce + kPerBounce * uint32_t(bounce); }
constexpr uint32_t light_point(int bounce) { return bounce_base(bounce) + 1; }     // 2D
constexpr uint32_t bsdf_lobe(int bounce) { return bounce_base(bounce) + 3; }       // 1D, reserved (see above)
constexpr uint32_t bsdf_direction(int bounce) { return bounce_base(bounce) + 4; }  // 2D
constexpr uint32_t roulette(int bounce) { return bounce_base(bounce) + 6; }        // 1D
// The microfacet normal-mapping walk (shading/microfacet_normal_mapping.h): first facet, escape.
// Outside the per-bounce blocks (so the other modes' layout is untouched); requested after the
// BSDF direction, only in that mode and only where the surface is normal-mapped.
inline constexpr uint32_t kShadingWalkBase = 0x40000000u;
constexpr uint32_t shading_walk(int bounce) { return kShadingWalkBase + 2 * uint32_t(bounce); }  // 2D
// Alpha coverage keys (render/alpha_coverage.h): one per ray, for BLEND surfaces' stochastic test.
// coverage(b): the closest-hit ray that finds bounce b's vertex (b = 0: the camera ray, drawn
// after the pixel position); shadow_coverage(b): the shadow ray of bounce b's light sample. Outside
// the per-bounce blocks, and requested only in scenes with BLEND surfaces.
inline constexpr uint32_t kCoverageBase = 0x50000000u;
constexpr uint32_t coverage(int bounce) { return kCoverageBase + 2 * uint32_t(bounce); }             // 1D
constexpr uint32_t shadow_coverage(int bounce) { return kCoverageBase + 2 * uint32_t(bounce) + 1; }  // 1D
}  // namespace sample_dim

// What PathTracer::radiance and the renderer need of a sampler.
template <class S>
concept PixelSampler = requires(S s, int xy, uint64_t index, uint32_t dim) {
  s.start_pixel_sample(xy, xy, index);
  { s.get_1d(dim) } -> std::same_as<float>;
  { s.get_2d(dim) } -> std::same_as<Vec2f>;
};

}  // namespace relief
