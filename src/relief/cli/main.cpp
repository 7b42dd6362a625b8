// relief: the command line. `relief render [SCENE]` renders (the built-in demo without a scene),
// `relief info SCENE` says what was loaded.
#include <CLI/CLI.hpp>

#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <iostream>

#include "relief/cli/cli_values.h"
#include "relief/displacement/displacement.h"
#include "relief/error.h"
#include "relief/mesh/mesh_tangents.h"
#include "relief/render/camera_rays.h"
#include "relief/render/renderer.h"
#include "relief/render/sampler.h"
#include "relief/scene/demo_scene.h"
#include "relief/scene/load_scene.h"
#include "relief/scene/scene_info.h"
#include "relief/shading/shading_normal_mode.h"
#include "relief/tools/furnace_tool.h"
#include "relief/scene/surfaces_demo.h"
#include "relief/tools/tangent_tool.h"
#include "relief/tools/texture_tool.h"

namespace {

// Set by SIGINT/SIGTERM: the renderer finishes the pass in flight, the image so far is written.
std::atomic<bool> g_stop{false};
volatile std::sig_atomic_t g_signal = 0;
extern "C" void on_stop_signal(int sig) {
  g_signal = sig;
  g_stop.store(true);
}

// The input caps and the path confinement, shared by every subcommand that reads a scene.
void add_load_options(CLI::App* app, relief::LoadOptions& o) {
  app->add_option("--max-image-dimension", o.max_image_dimension, "largest image side accepted")->capture_default_str();
  app->add_option("--max-image-pixels", o.max_image_pixels, "largest image (width x height) accepted")->capture_default_str();
  app->add_option("--max-buffer-bytes", o.max_buffer_bytes, "largest file or glTF buffer read")->capture_default_str();
  app->add_option("--max-accessor-count", o.max_accessor_count, "largest glTF accessor count")->capture_default_str();
  app->add_option("--max-triangles", o.max_triangles, "most triangles in a scene")->capture_default_str();
  app->add_flag("--allow-external-paths", o.allow_external_paths,
                "let buffer/image/texture paths leave the asset's folder (.., absolute paths, symlinks)");
}

struct RenderArgs {
  relief::LoadOptions load;
  std::string scene;
  std::string output = "relief.png";
  int width = 640, height = 480, spp = 64, max_depth = 8, threads = 0;
  int64_t seed = 0;
  std::string env, camera, look_from, look_at, up, normal_maps = "on", normal_map_aa = "on", normal_map_convention, aovs,
      tonemap = "clamp", tangents = "file";
  std::string sampler = "sobol";
  std::string shading_normals = "microfacet", terminator_offset = "on";
  float fov = 0, exposure = 0;
  bool quiet = false;
  std::string checkpoint, resume;
  double checkpoint_every = 0;
  std::string demo;
  float bump_scale = NAN, displacement_scale = NAN, displacement_rate = 1;
  std::string displacement_budget = "2G";
};

int run_render(const RenderArgs& a) {
  using namespace relief;
  if (a.spp <= 0) throw Error("--spp: must be a positive number of samples per pixel, got " + std::to_string(a.spp));
  if (a.width <= 0 || a.height <= 0 || a.width > 16384 || a.height > 16384)
    throw Error("--width/--height: must be between 1 and 16384");
  if (a.max_depth < 0) throw Error("--max-depth: must not be negative, got " + std::to_string(a.max_depth));
  if (a.threads < 0) throw Error("--threads: must not be negative, got " + std::to_string(a.threads));
  if (!(a.fov >= 0 && a.fov < 180)) throw Error("--fov: must be between 0 and 180 degrees");

  RenderSettings s;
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
  OutputOptions out;
  out.exposure = a.exposure;
  out.tone_map = parse_tone_map(a.tonemap);
  out.samples_per_pixel = uint64_t(a.spp);

  const TangentSource tangent_source = parse_tangent_source(a.tangents);
  if (!a.demo.empty() && !a.scene.empty()) throw Error("--demo: give a scene file or --demo, not both");
  if (!a.demo.empty() && a.demo != "default" && a.demo != "surfaces")
    throw Error("--demo: expected default or surfaces, got '" + a.demo + "'");
  if (!(a.displacement_rate > 0)) throw Error("--displacement-rate: must be a positive number of pixels");
  const uint64_t displacement_budget = parse_bytes("--displacement-budget", a.displacement_budget);
  Scene scene = !a.scene.empty()       ? load_scene(a.scene, a.load)
                : a.demo == "surfaces" ? make_surfaces_demo_scene()
                                       : make_demo_scene();
  for (Material& m : scene.materials) {  // --bump-scale / --displacement-scale override every height map
    if (std::isfinite(a.bump_scale)) m.bump_scale = a.bump_scale;
    if (std::isfinite(a.displacement_scale)) m.displacement_scale = a.displacement_scale;
  }
  for (const std::string& note : prepare_tangents(scene, tangent_source))
    if (!a.quiet) std::fprintf(stderr, "relief: note: %s\n", note.c_str());
  apply_normal_map_convention(scene, a.normal_map_convention);
  if (!a.env.empty()) scene.environment = parse_environment(a.env);
  add_default_light_if_unlit(scene);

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

  // Displacement: tessellated for this camera and image size (displacement/displacement.h).
  DisplacementSettings ds;
  ds.rate = a.displacement_rate;
  ds.budget_bytes = displacement_budget;
  ds.width = a.width;
  ds.height = a.height;
  const DisplacementStats displaced = displace_scene(scene, cam, ds);
  for (const std::string& w : displaced.warnings) std::fprintf(stderr, "relief: warning: %s\n", w.c_str());
  if (!a.quiet && displaced.meshes > 0) std::fprintf(stderr, "relief: %s\n", displaced.summary().c_str());

  if (!(a.checkpoint_every >= 0)) throw Error("--checkpoint-every: must not be negative");
  if (a.checkpoint_every > 0 && a.checkpoint.empty()) throw Error("--checkpoint-every needs --checkpoint FILE");

  if (!a.quiet)
    std::fprintf(stderr, "relief: %zu textures, %zu bytes of texels in memory\n", scene.textures.size(),
                 texture_memory_bytes(scene.textures));
  const uint64_t hash = render_settings_hash(scene, cam, s);
  Accumulation acc(s.width, s.height, s.aovs, hash);
  if (!a.resume.empty()) {
    acc = load_checkpoint(a.resume);
    if (acc.settings_hash != hash || acc.width != s.width || acc.height != s.height || acc.aov_kinds != s.aovs)
      throw file_error(a.resume, "checkpoint was made with another scene, camera, size, seed, depth, sampler or AOV list");
  }
  RenderControl control;
  control.cancel = &g_stop;
  control.checkpoint_path = a.checkpoint;
  control.checkpoint_every = a.checkpoint_every;
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);

  RenderStats stats;
  const bool complete = render_progressive(scene, cam, s, acc, control, &stats);
  out.samples_per_pixel = acc.samples_done;
  std::vector<std::string> files;
  if (acc.samples_done > 0) files = write_film(acc.to_film(), a.output, out);
  if (!a.quiet) {
    std::fprintf(stderr, "relief: %dx%d, %u spp in %.2f s (%.2f M samples/s, %.2f M rays/s)\n", a.width, a.height,
                 acc.samples_done, stats.seconds, stats.samples / stats.seconds * 1e-6, stats.rays / stats.seconds * 1e-6);
    for (const std::string& f : files) std::fprintf(stderr, "wrote %s\n", f.c_str());
  }
  if (!complete) {
    std::fprintf(stderr, "relief: interrupted by signal %d after %u of %d samples per pixel%s%s\n", int(g_signal),
                 acc.samples_done, a.spp, a.checkpoint.empty() ? "" : "; checkpoint in ", a.checkpoint.c_str());
    return 128 + (g_signal ? int(g_signal) : SIGINT);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"relief: a path tracer for surface detail (normal maps done right)"};
  app.require_subcommand(1);
  RenderArgs ra;
  CLI::App* render = app.add_subcommand("render", "render a glTF/OBJ scene (or the built-in demo) to PNG or EXR");
  render->add_option("scene", ra.scene, "scene file (.gltf, .glb, .obj); omitted: the built-in demo");
  render->add_option("--demo", ra.demo, "built-in scene without a file: default, or surfaces (one height map as normal map, bump and displacement)");
  render->add_option("--bump-scale", ra.bump_scale, "override every material's bump scale (world units per unit of height)");
  render->add_option("--displacement-scale", ra.displacement_scale, "override every material's displacement scale (world units per unit of height)");
  render->add_option("--displacement-rate", ra.displacement_rate, "target micro-edge length on screen, pixels")->capture_default_str();
  render->add_option("--displacement-budget", ra.displacement_budget, "most bytes for displaced geometry (K/M/G suffixes); over it the rate is coarsened")->capture_default_str();
  render->add_option("-o,--output", ra.output, "output image, .png (sRGB) or .exr (linear float)")->capture_default_str();
  render->add_option("--width", ra.width, "image width in pixels")->capture_default_str();
  render->add_option("--height", ra.height, "image height in pixels")->capture_default_str();
  render->add_option("--spp", ra.spp, "samples per pixel")->capture_default_str();
  render->add_option("--max-depth", ra.max_depth, "maximum path length in bounces")->capture_default_str();
  render->add_option("--seed", ra.seed, "random seed (same seed, same image, any thread count)")->capture_default_str();
  render->add_option("--threads", ra.threads, "worker threads (0 = all cores)")->capture_default_str();
  render->add_option("--sampler", ra.sampler, "sobol|independent: Owen-scrambled Sobol' (Z-order) or independent random numbers")
      ->capture_default_str();
  render->add_option("--env", ra.env, "environment: FILE.hdr|FILE.exr or a constant colour r,g,b");
  render->add_option("--camera", ra.camera, "the scene's camera to use, by name or index");
  render->add_option("--look-from", ra.look_from, "camera position x,y,z");
  render->add_option("--look-at", ra.look_at, "camera target x,y,z");
  render->add_option("--up", ra.up, "camera up vector x,y,z");
  render->add_option("--fov", ra.fov, "vertical field of view in degrees");
  render->add_option("--normal-maps", ra.normal_maps, "on|off: off ignores every normal map")->capture_default_str();
  render->add_option("--shading-normals", ra.shading_normals,
                     "microfacet|flip|chiang|estevez: how shading normals act on the BSDF")
      ->capture_default_str();
  render->add_option("--terminator-offset", ra.terminator_offset,
                     "on|off: shadow rays of smooth-normal meshes leave from the vertex tangent planes (Hanika 2021)")
      ->capture_default_str();
  render->add_option("--normal-map-aa", ra.normal_map_aa,
                     "on|off: widen glossy lobes where mip-filtered normals spread (Toksvig)")->capture_default_str();
  render->add_option("--normal-map-convention", ra.normal_map_convention,
                     "opengl|directx: green up (glTF) or down, for every normal map (default: what the file says)");
  render->add_option("--tangents", ra.tangents, "file|mikktspace|uv-derivative: where vertex tangents come from")
      ->capture_default_str();
  render->add_option("--aov", ra.aovs, "extra passes: normal,geometric_normal,tangent,bitangent,uv,albedo,depth");
  render->add_option("--exposure", ra.exposure, "exposure in stops (PNG)")->capture_default_str();
  render->add_option("--tonemap", ra.tonemap, "clamp|aces|reinhard (PNG)")->capture_default_str();
  render->add_flag("-q,--quiet", ra.quiet, "no progress or summary on stderr");
  add_load_options(render, ra.load);
  render->add_option("--checkpoint", ra.checkpoint, "save the render state to FILE (atomically) when stopped early, and every --checkpoint-every seconds");
  render->add_option("--checkpoint-every", ra.checkpoint_every, "seconds between checkpoints (0 = only when interrupted)");
  render->add_option("--resume", ra.resume, "continue the render saved in a checkpoint FILE (same scene and settings)");

  std::string info_scene, info_convention;
  relief::LoadOptions info_load;
  CLI::App* info = app.add_subcommand("info", "print what relief loads from a scene file");
  info->add_option("scene", info_scene, "scene file (.gltf, .glb, .obj)")->required();
  info->add_option("--normal-map-convention", info_convention, "opengl|directx: as for render");
  add_load_options(info, info_load);

  relief::TangentToolOptions tt;
  CLI::App* tangents = app.add_subcommand("tangents", "MikkTSpace tangents of an asset: write, dump or check them");
  tangents->add_option("input", tt.input, "scene file (.gltf, .glb, .obj)")->required();
  tangents->add_option("-o,--output", tt.output, "write the asset with TANGENT added, as .glb");
  tangents->add_flag("--dump", tt.dump, "print 'face corner tx ty tz sign' per face corner, in the file's order");
  tangents->add_flag("--check", tt.check, "compare the file's TANGENT with MikkTSpace: angular errors, sign disagreements");
  add_load_options(tangents, tt.load);

  relief::FurnaceOptions fo;
  std::string furnace_mode = relief::shading_normal_mode_name(fo.mode);
  CLI::App* furnace = app.add_subcommand("furnace", "white furnace of the shading-normal modes: mean, p5, min, pixels off by >2%");
  furnace->add_option("--shading-normals", furnace_mode, "microfacet|flip|chiang|estevez")->capture_default_str();
  furnace->add_option("--spp", fo.spp, "samples per pixel")->capture_default_str();
  furnace->add_option("--seed", fo.seed, "random seed")->capture_default_str();
  furnace->add_option("--threads", fo.threads, "worker threads (0 = all cores)")->capture_default_str();
  relief::TextureToolOptions tx;
  CLI::App* texture = app.add_subcommand("texture", "normal maps: from a height map, flip green, BC5 DDS, stats, convention guess");
  texture->add_option("input", tx.input, "image file (PNG, JPEG, EXR, DDS, ...)")->required();
  texture->add_option("-o,--output", tx.output, "write OUT.png (8-bit RGB) or OUT.dds (BC5)");
  texture->add_flag("--from-height", tx.from_height, "the input is a height map (channel 0): make its normal map");
  texture->add_option("--strength", tx.strength, "height-to-slope factor for --from-height (texel units)")->capture_default_str();
  texture->add_option("--convention", tx.convention, "opengl|directx: convention of the normal map --from-height writes")
      ->capture_default_str();
  texture->add_flag("--flip-green", tx.flip_green, "G = 1 - G (OpenGL <-> DirectX)");
  texture->add_flag("--stats", tx.stats, "mean length, fraction of texels with blue <= 0.5, two-channel, likely convention");
  texture->add_flag("--guess-convention", tx.guess_convention, "estimate OpenGL or DirectX from the map, and how sure");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (render->parsed()) return run_render(ra);
    if (info->parsed()) {
      relief::Scene scene = relief::load_scene(info_scene, info_load);
      relief::prepare_tangents(scene, relief::TangentSource::File);
      relief::apply_normal_map_convention(scene, info_convention);
      std::cout << relief::describe_scene(scene);
      return 0;
    }
    if (furnace->parsed()) {
      fo.mode = relief::parse_shading_normal_mode(furnace_mode);
      if (fo.spp <= 0) throw relief::Error("--spp: must be a positive number of samples per pixel");
      relief::print_furnace(fo, relief::run_furnace(fo), std::cout);
      return 0;
    }
    if (texture->parsed()) {
      relief::run_texture_tool(tx, std::cout);
      return 0;
    }
    if (tangents->parsed()) {
      relief::run_tangent_tool(tt, std::cout, std::cerr);
      return 0;
    }
  } catch (const relief::Error& e) {
    std::fprintf(stderr, "relief: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "relief: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
