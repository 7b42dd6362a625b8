// relief_bench --part efficiency, scenes `bumpsphere` and `textured`: noise per shading-normal mode
// at equal samples per pixel (shading_mode_noise.cpp). For each mode the scene is rendered with
// seeds 0 and 9; noise = RMSE(seed 0, seed 9) / √2 (the per-render RMSE about the mean image, as
// the two renders are independent with equal variance), mean = mean radiance of both, brightest =
// the largest pixel value (mean of R, G, B) of either.
//   bumpsphere  a Lambert 0.8 sphere (specular 0) with an 8×8 hemispherical-bump normal map (the
//               normals of a hemisphere per cell: tilts up to 90° at each bump's rim) under one
//               small quad light, no environment, 256² (issue 19's scene)
//   textured    the texture bench's five-texture asset (texture_bench.h) under a white sky, 320×240
#pragma once

#include <string>

#include "relief/scene/scene.h"

namespace relief_bench {

struct ModeNoiseOptions {
  int spp = 64, depth = 5, threads = 0;
  std::string png_dir;  // non-empty: also write each mode's seed-0 render as DIR/SCENE_MODE.png
};

relief::Scene make_bump_sphere_scene();
// Prints the table for scene `name` ("bumpsphere" or "textured"); false for another name.
bool run_mode_noise(const std::string& name, const ModeNoiseOptions& options);

}  // namespace relief_bench
