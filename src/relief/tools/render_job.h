// RenderJob: the options of `relief render` as plain data, and the one function that turns them
// into what the renderer takes (scene loaded and prepared, camera, settings). The CLI and the
// Python module both go through it, so an option means the same thing from either.
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "relief/film/film.h"
#include "relief/render/renderer.h"
#include "relief/scene/load_scene.h"
#include "relief/scene/scene.h"

namespace relief {

// Every option of `relief render` that decides the image (the CLI's flags, same names and defaults).
struct RenderOptions {
  LoadOptions load;
  std::string scene;  // file; empty: the demo named by `demo`
  std::string demo;   // "", "default" or "surfaces"
  int width = 640, height = 480, spp = 64, max_depth = 8, threads = 0;
  float noise_threshold = 0;  // adaptive sampling (film/adaptive_sampling.h): 0 off
  int min_spp = 0;            // 0: automatic
  int64_t seed = 0;
  std::string env, camera, look_from, look_at, up;
  std::string normal_maps = "on", normal_map_aa = "on", normal_map_convention, aovs;
  std::string tangents = "file", sampler = "sobol", shading_normals = "matte", terminator_offset = "on";
  float fov = 0;
  float bump_scale = NAN, displacement_scale = NAN, displacement_rate = 1;
  std::string displacement_budget = "2G";
  std::string bvh_quality = "auto";  // --bvh-quality (render/accel.h BvhQuality)
  std::string displacement_method = "auto";  // tessellate|direct|auto (displacement/displacement.h)
  // Output (PNG display transform); not part of the image's sums.
  float exposure = 0;
  std::string tonemap = "clamp";
  bool quiet = false;  // no notes or progress on stderr
};

// What render_progressive needs, built from RenderOptions.
struct RenderJob {
  Scene scene;
  Camera camera;
  RenderSettings settings;
  OutputOptions output;
  uint64_t settings_hash = 0;
  std::vector<std::string> notes;     // e.g. "computed MikkTSpace tangents for ..."
  std::vector<std::string> warnings;  // e.g. displacement budget exceeded
  std::string displacement_summary;   // empty when nothing was displaced
};

// Validates the options (relief::Error with the flag's name on a bad value), loads the scene or
// builds the demo, prepares tangents, applies overrides, picks the camera and tessellates
// displacement. Throws relief::Error("FILE: problem") for a bad scene file.
RenderJob prepare_render_job(const RenderOptions& options);

// The camera the options pick for a prepared scene: --camera (or the scene's first, or the default
// framing at the options' aspect), then --look-from / --look-at / --up and --fov. prepare_render_job
// calls it; `relief view` calls it again for each new view, so its image is the command line's.
Camera job_camera(const Scene& scene, const RenderOptions& options);

// `relief render`'s --checkpoint, --checkpoint-every and --resume.
struct CheckpointOptions {
  std::string checkpoint, resume;
  double checkpoint_every = 0;
};
// Validates them (relief::Error naming the flag) and returns the accumulation the render starts
// from: fresh, or the checkpoint `resume`, refused ("FILE: problem") when another scene, camera,
// size, seed, depth, sampler or AOV list made it.
Accumulation start_accumulation(const RenderJob& job, const CheckpointOptions& options);

}  // namespace relief
