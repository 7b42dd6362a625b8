// Film: per-pixel radiance (linear, float) and the AOVs, and how they are written out.
// Pixels are box-filtered: each sample lands uniformly inside its pixel and counts equally.
#pragma once

#include <string>
#include <vector>

#include "relief/image/image.h"

namespace relief {

// Spp: the samples each pixel took (adaptive sampling stops pixels early; without it every pixel
// has the render's count). Not a sum of path attributes: Accumulation::to_film fills it.
enum class Aov { Normal, GeometricNormal, Tangent, Bitangent, Uv, Albedo, Depth, Spp };

const char* aov_name(Aov aov);
int aov_channels(Aov aov);
// Parses "normal,uv,..." (names as aov_name gives them); throws relief::Error on an unknown name.
std::vector<Aov> parse_aov_list(const std::string& list);

enum class ToneMap { Clamp, Aces, Reinhard };
ToneMap parse_tone_map(const std::string& name);

struct Film {
  int width = 0, height = 0;
  Image radiance;                 // 3 channels, linear
  std::vector<Aov> aov_kinds;
  std::vector<Image> aovs;        // one per aov_kinds entry
  Film(int w, int h, const std::vector<Aov>& kinds);
};

struct OutputOptions {
  float exposure = 0;  // stops: radiance × 2^exposure before tone mapping (PNG only)
  ToneMap tone_map = ToneMap::Clamp;
  uint64_t samples_per_pixel = 0;  // recorded in EXR metadata
};

// Display transform for PNG: exposure, tone map, sRGB encoding.
Image to_display(const Image& radiance, const OutputOptions& options);
// Vector AOVs as v·0.5+0.5, uv and albedo as they are, depth and spp divided by their maximum; no tone map.
Image aov_to_png(const Image& aov, Aov kind);

// Writes `path` (.png or .exr). PNG: the display image, plus PATH_STEM.NAME.png per AOV.
// EXR: linear radiance as R,G,B plus one float layer per AOV named as aov_name gives.
// Returns the list of files written.
std::vector<std::string> write_film(const Film& film, const std::string& path, const OutputOptions& options);

}  // namespace relief
