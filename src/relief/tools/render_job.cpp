#include "relief/tools/render_job.h"

#include "relief/options/option_values.h"
#include "relief/displacement/displacement.h"
#include "relief/error.h"
#include "relief/mesh/mesh_tangents.h"
#include "relief/render/camera_rays.h"
#include "relief/sampling/sampler.h"
#include "relief/scene/demo_scene.h"
#include "relief/scene/surfaces_demo.h"
#include "relief/shading/shading_normal_mode.h"

namespace relief {

RenderJob prepare_render_job(const RenderOptions& a) {
  if (a.spp <= 0) throw Error("--spp: must be a positive number of samples per pixel, got " + std::to_string(a.spp));
  if (a.width <= 0 || a.height <= 0 || a.width > 16384 || a.height > 16384)
    throw Error("--width/--height: must be between 1 and 16384");
  if (a.max_depth < 0) throw Error("--max-depth: must not be negative, got " + std::to_string(a.max_depth));
  if (a.threads < 0) throw Error("--threads: must not be negative, got " + std::to_string(a.threads));
  if (!(a.fov >= 0 && a.fov < 180)) throw Error("--fov: must be between 0 and 180 degrees");

  RenderJob job;
  RenderSettings& s = job.settings;
  s.width = a.width;
  s.height = a.height;
  s.spp = a.spp;
  s.seed = uint64_t(a.seed);
  s.threads = a.threads;
  s.path.max_depth = a.max_depth;
  s.path.shading.normal_maps = parse_on_off("--normal-maps", a.normal_maps);
  s.sampler = parse_sampler_kind(a.sampler);
  s.path.shading.shading_normals = parse_shading_normal_mode(a.shading_normals);
  s.path.terminator_offset = parse_on_off("--terminator-offset", a.terminator_offset);
  s.path.shading.normal_map_aa = parse_on_off("--normal-map-aa", a.normal_map_aa);
  s.aovs = parse_aov_list(a.aovs);
  s.progress = !a.quiet;
  job.output.exposure = a.exposure;
  job.output.tone_map = parse_tone_map(a.tonemap);
  job.output.samples_per_pixel = uint64_t(a.spp);

  const TangentSource tangent_source = parse_tangent_source(a.tangents);
  if (!a.demo.empty() && !a.scene.empty()) throw Error("--demo: give a scene file or --demo, not both");
  if (!a.demo.empty() && a.demo != "default" && a.demo != "surfaces")
    throw Error("--demo: expected default or surfaces, got '" + a.demo + "'");
  if (!(a.displacement_rate > 0)) throw Error("--displacement-rate: must be a positive number of pixels");
  const uint64_t displacement_budget = parse_bytes("--displacement-budget", a.displacement_budget);
  Scene& scene = job.scene;
  scene = !a.scene.empty()       ? load_scene(a.scene, a.load)
          : a.demo == "surfaces" ? make_surfaces_demo_scene()
                                 : make_demo_scene();
  for (Material& m : scene.materials) {  // --bump-scale / --displacement-scale override every height map
    if (std::isfinite(a.bump_scale)) m.bump_scale = a.bump_scale;
    if (std::isfinite(a.displacement_scale)) m.displacement_scale = a.displacement_scale;
  }
  job.notes = prepare_tangents(scene, tangent_source);
  apply_normal_map_convention(scene, a.normal_map_convention);
  if (!a.env.empty()) scene.environment = parse_environment(a.env);
  add_default_light_if_unlit(scene);

  const float aspect = float(a.width) / float(a.height);
  Camera& cam = job.camera;
  if (!a.camera.empty()) cam = scene.cameras[find_camera(scene, a.camera)];
  else if (!scene.cameras.empty()) cam = scene.cameras[0];
  else cam = default_camera(scene.bounds(), aspect);
  if (!a.look_from.empty() || !a.look_at.empty() || !a.up.empty()) {
    Vec3f from = a.look_from.empty() ? cam.camera_to_world.point(Vec3f(0.f)) : parse_vec3("--look-from", a.look_from);
    Vec3f at = a.look_at.empty() ? scene.bounds().center() : parse_vec3("--look-at", a.look_at);
    Vec3f up = a.up.empty() ? Vec3f(0, 1, 0) : parse_vec3("--up", a.up);
    if (length(at - from) <= 0) throw Error("--look-from and --look-at must differ");
    cam.camera_to_world = Mat4::look_at(from, at, up);
  }
  if (a.fov > 0) cam.yfov = a.fov * kPi / 180.f;

  // Displacement: tessellated for this camera and image size (displacement/displacement.h).
  DisplacementSettings ds;
  ds.rate = a.displacement_rate;
  ds.budget_bytes = displacement_budget;
  ds.width = a.width;
  ds.height = a.height;
  const DisplacementStats displaced = displace_scene(scene, cam, ds);
  job.warnings = displaced.warnings;
  if (displaced.meshes > 0) job.displacement_summary = displaced.summary();

  job.settings_hash = render_settings_hash(scene, cam, s);
  return job;
}

Accumulation start_accumulation(const RenderJob& job, const CheckpointOptions& c) {
  if (!(c.checkpoint_every >= 0)) throw Error("--checkpoint-every: must not be negative");
  if (c.checkpoint_every > 0 && c.checkpoint.empty()) throw Error("--checkpoint-every needs --checkpoint FILE");
  const RenderSettings& s = job.settings;
  if (c.resume.empty()) return Accumulation(s.width, s.height, s.aovs, job.settings_hash);
  Accumulation acc = load_checkpoint(c.resume);
  if (acc.settings_hash != job.settings_hash || acc.width != s.width || acc.height != s.height || acc.aov_kinds != s.aovs)
    throw file_error(c.resume, "checkpoint was made with another scene, camera, size, seed, depth, sampler or AOV list");
  return acc;
}

}  // namespace relief
