// `relief furnace`: a white-furnace check of the shading-normal modes. A built-in scene (an
// albedo-1 Lambertian sphere carrying a steep bump normal map under a uniform white sky of
// radiance 1, so every pixel's exact value is 1) is rendered at 160², and the pixels of the
// sphere's central region (image-centre distance below kFurnaceRegion × the silhouette radius,
// away from the silhouette where pixels straddle sphere and sky) are summarised: mean, 5th
// percentile, minimum and the fraction of pixels off by more than 2%.
#pragma once

#include <cstdint>
#include <ostream>
#include <vector>

#include "relief/film/film.h"
#include "relief/render/renderer.h"
#include "relief/scene/scene.h"

namespace relief {

enum class FurnaceShape { Sphere, Plane };
enum class FurnaceMaterial { Diffuse, Conductor };  // albedo-1 Lambert; or metal with F = 1, GGX

struct FurnaceOptions {
  ShadingNormalMode mode = kDefaultShadingNormalMode;
  int spp = 256;
  int size = 160;
  uint64_t seed = 0;
  int threads = 0;
  FurnaceShape shape = FurnaceShape::Sphere;
  FurnaceMaterial material = FurnaceMaterial::Diffuse;
  float roughness = 0.5f;   // the conductor's
  bool normal_map = true;   // false: the same scene without its bump map
};

inline constexpr float kFurnaceRegion = 0.7f;

struct FurnaceResult {
  double mean = 0, p5 = 0, min = 0, fraction_off = 0;  // over the region, per pixel mean of R, G, B
  int pixels = 0;
  std::vector<float> values;  // the region's pixel values
  RenderStats stats;
};

// The scene: unit sphere at the origin (or a 6×6 plane through it facing the camera's side),
// normal map of 8 × 4 bumps whose normals tilt up to about 68° (slope 2.5).
Scene make_furnace_scene(const FurnaceOptions& options);
Camera furnace_camera(const FurnaceOptions& options);

FurnaceResult run_furnace(const FurnaceOptions& options);

// Summary statistics of a set of values (the region's): exposed for tests.
FurnaceResult summarise_furnace(std::vector<float> values);

// "mode spp mean p5 min off>2%" lines, as `relief furnace --shading-normals MODE` prints them.
void print_furnace(const FurnaceOptions& options, const FurnaceResult& r, std::ostream& out);
// `relief furnace` (--shading-normals all, the default): the furnace of every mode
// (kAllShadingNormalModes, the default first), one header line and a row per mode:
// "MODE  mean p5 min off>2%  M samples/s", the default marked. options.mode is ignored.
void run_furnace_all_modes(const FurnaceOptions& options, std::ostream& out);

}  // namespace relief
