// Shared pieces of relief_bench's parts.
#pragma once

#include "relief/scene/scene.h"

// RenderSettings::sampler (sampling/sampler.h) where the tree has it.
#if __has_include("relief/sampling/sampler.h")
#define RELIEF_BENCH_HAS_SAMPLER 1
#include "relief/sampling/sampler.h"
#else
#define RELIEF_BENCH_HAS_SAMPLER 0
#endif

namespace relief_bench {

// A unit sphere with the demo's wave normal map under the default sky (render_bench.cpp).
relief::Scene make_sphere_scene();

}  // namespace relief_bench
