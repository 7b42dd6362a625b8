#include "relief/tools/render_job.h"

#include "relief/options/option_values.h"
#include "relief/displacement/displacement.h"
#include "relief/error.h"
#include "relief/mesh/mesh_tangents.h"
#include "relief/options/numeric_flags.h"
#include "relief/render/camera_rays.h"
#include "relief/sampling/sampler.h"
#include "relief/scene/demo_scene.h"
#include "relief/scene/scene_instances.h"
#include "relief/scene/surfaces_demo.h"
#include "relief/shading/shading_normal_mode.h"

namespace relief {

namespace {

// The numbers, against the one table (options/numeric_flags.h). The CLI and relief.render have
// checked each as they parsed it; this holds every other caller to the same ranges.
void check_numbers(const RenderOptions& a) {
  check_numeric_flag("--width", a.width);
  check_numeric_flag("--height", a.height);
  check_numeric_flag("--spp", a.spp);
  check_numeric_flag("--noise-threshold", a.noise_threshold);
  check_numeric_flag("--min-spp", a.min_spp);
  check_numeric_flag("--max-depth", a.max_depth);
  check_numeric_flag("--seed", a.seed);
  check_numeric_flag("--threads", a.threads);
  check_numeric_flag("--fov", a.fov);
  if (!std::isnan(a.bump_scale)) check_numeric_flag("--bump-scale", a.bump_scale);  // NaN: not given
  if (!std::isnan(a.displacement_scale)) check_numeric_flag("--displacement-scale", a.displacement_scale);
  check_numeric_flag("--displacement-rate", a.displacement_rate);
  check_numeric_flag("--exposure", a.exposure);
  check_numeric_flag("--max-image-dimension", a.load.max_image_dimension);
  check_numeric_flag("--max-image-pixels", a.load.max_image_pixels);
  check_numeric_flag("--max-buffer-bytes", a.load.max_buffer_bytes);
  check_numeric_flag("--max-accessor-count", a.load.max_accessor_count);
  check_numeric_flag("--max-triangles", a.load.max_triangles);
}

}  // namespace

Camera job_camera(const Scene& scene, const RenderOptions& a) {
  const float aspect = float(a.width) / float(a.height);
  Camera cam;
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
  return cam;
}

RenderJob prepare_render_job(const RenderOptions& a) {
  check_numbers(a);

  RenderJob job;
  RenderSettings& s = job.settings;
  s.width = a.width;
  s.height = a.height;
  s.spp = a.spp;
  s.adaptive.noise_threshold = a.noise_threshold;
  s.adaptive.min_spp = a.min_spp;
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
  const uint64_t displacement_budget = uint64_t(parse_integer_flag("--displacement-budget", a.displacement_budget));
  const DisplacementMethod displacement_method = parse_displacement_method(a.displacement_method);
  Scene& scene = job.scene;
  s.bvh_quality = parse_bvh_quality(a.bvh_quality);
  LoadOptions load = a.load;
  load.keep_instances = true;  // meshes placed several times stay one mesh (render/accel_build.h)
  scene = !a.scene.empty()       ? load_scene(a.scene, load)
          : a.demo == "surfaces" ? make_surfaces_demo_scene()
                                 : make_demo_scene();
  for (Material& m : scene.materials) {  // --bump-scale / --displacement-scale override every height map
    if (!std::isnan(a.bump_scale)) m.bump_scale = a.bump_scale;
    if (!std::isnan(a.displacement_scale)) m.displacement_scale = a.displacement_scale;
  }
  job.notes = prepare_tangents(scene, tangent_source);
  apply_normal_map_convention(scene, a.normal_map_convention);
  if (!a.env.empty()) scene.environment = parse_environment(a.env);
  add_default_light_if_unlit(scene);

  Camera& cam = job.camera;
  cam = job_camera(scene, a);

  // Displacement: tessellated for this camera and image size, or ray traced on the base mesh
  // (--displacement-method; displacement/displacement.h).
  DisplacementSettings ds;
  ds.method = displacement_method;
  ds.rate = a.displacement_rate;
  ds.budget_bytes = displacement_budget;
  ds.width = a.width;
  ds.height = a.height;
  const DisplacementStats displaced = displace_scene(scene, cam, ds);
  job.warnings = displaced.warnings;
  if (displaced.meshes > 0) job.displacement_summary = displaced.summary();

  reserve_vertex_padding(scene);  // so Embree shares the vertex arrays (render/accel_build.h)
  job.settings_hash = render_settings_hash(scene, cam, s);
  return job;
}

Accumulation start_accumulation(const RenderJob& job, const CheckpointOptions& c) {
  check_numeric_flag("--checkpoint-every", c.checkpoint_every);
  if (c.checkpoint_every > 0 && c.checkpoint.empty()) throw Error("--checkpoint-every needs --checkpoint FILE");
  const RenderSettings& s = job.settings;
  if (c.resume.empty()) return Accumulation(s.width, s.height, s.aovs, job.settings_hash);
  Accumulation acc = load_checkpoint(c.resume);
  if (acc.settings_hash != job.settings_hash || acc.width != s.width || acc.height != s.height || acc.aov_kinds != s.aovs)
    throw file_error(c.resume, "checkpoint was made with another scene, camera, size, seed, depth, sampler or AOV list");
  return acc;
}

}  // namespace relief
