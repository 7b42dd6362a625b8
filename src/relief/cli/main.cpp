// relief: the command line. `relief render [SCENE]` renders (the built-in demo without a scene),
// `relief view [SCENE]` renders it live in a browser, `relief info SCENE` says what was loaded.
#include <CLI/CLI.hpp>

#include <atomic>
#include <cmath>
#include <csignal>
#include <pthread.h>
#include <cstdio>
#include <iostream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "relief/options/option_values.h"
#include "relief/error.h"
#include "relief/mesh/mesh_tangents.h"
#include "relief/film/render_parts.h"
#include "relief/options/numeric_flags.h"
#include "relief/render/renderer.h"
#include "relief/scene/load_scene.h"
#include "relief/scene/scene_info.h"
#include "relief/shading/shading_normal_mode.h"
#include "relief/tools/bake_tool.h"
#include "relief/tools/furnace_tool.h"
#include "relief/tools/merge_tool.h"
#include "relief/tools/peak_memory.h"
#include "relief/scene/scene_instances.h"
#include "relief/tools/tangent_tool.h"
#include "relief/tools/render_job.h"
#include "relief/tools/texture_tool.h"
#include "relief/tools/view/view_server.h"
#include "relief/tools/view/view_session.h"

namespace {

// Set by SIGINT/SIGTERM: the renderer finishes the pass in flight, the image so far is written.
std::atomic<bool> g_stop{false};
volatile std::sig_atomic_t g_signal = 0;
extern "C" void on_stop_signal(int sig) {
  g_signal = sig;
  g_stop.store(true);
}

template <class T>
struct is_optional : std::false_type {};
template <class T>
struct is_optional<std::optional<T>> : std::true_type {};

// A flag that takes a number: taken as text and parsed by options/numeric_flags (the whole token,
// the table's range), so a bad value is the table's one-line error, a relief::Error out of
// app.parse. A std::string field (--displacement-budget, kept as text for RenderOptions) gets the
// text once it parses; a std::optional field (bake's --max-front: absent means automatic) gets the
// number. The default shown is the field's (none for NaN or an empty optional, "not given").
template <class T>
void add_number(CLI::App* app, const char* flag, T& field, const std::string& help) {
  CLI::Option* opt = app->add_option_function<std::string>(
      flag,
      [flag, &field](const std::string& text) {
        if constexpr (std::is_same_v<T, std::string>) {
          relief::parse_integer_flag(flag, text);
          field = text;
        } else if constexpr (is_optional<T>::value) {
          field = relief::parse_numeric_flag<typename T::value_type>(flag, text);
        } else {
          field = relief::parse_numeric_flag<T>(flag, text);
        }
      },
      help);
  const relief::NumericFlag& row = relief::numeric_flag(flag);
  if (!row.used_by(app->get_name()))  // the table's subcommands are the CLI's (README.md, tests)
    throw std::logic_error(std::string(flag) + " is not listed for " + app->get_name() + " in options/numeric_flags.cpp");
  const relief::NumberKind kind = row.kind;
  opt->type_name(kind == relief::NumberKind::Real ? "FLOAT" : kind == relief::NumberKind::Integer ? "INT" : "BYTES");
  // The default is checked too: a table range that leaves it out, or that the field's type cannot
  // hold, fails every run (a programming error, which any CLI test finds).
  if constexpr (std::is_same_v<T, std::string>) {
    relief::parse_integer_flag(flag, field);
    opt->default_str(field);
  } else if constexpr (is_optional<T>::value) {
    if (field) throw std::logic_error(std::string(flag) + ": an optional flag has no default");
  } else if constexpr (std::is_floating_point_v<T>) {
    if (std::isnan(field)) return;
    relief::check_numeric_flag(flag, field);
    opt->default_str(relief::numeric_text(double(field)));
  } else {
    relief::check_numeric_flag(flag, field);
    opt->default_str(std::to_string(field));
  }
}

// The input caps and the path confinement, shared by every subcommand that reads a scene.
void add_load_options(CLI::App* app, relief::LoadOptions& o) {
  add_number(app, "--max-image-dimension", o.max_image_dimension, "largest image side accepted");
  add_number(app, "--max-image-pixels", o.max_image_pixels, "largest image (width x height) accepted");
  add_number(app, "--max-buffer-bytes", o.max_buffer_bytes, "largest file or glTF buffer read (K/M/G suffixes)");
  add_number(app, "--max-accessor-count", o.max_accessor_count, "largest glTF accessor count");
  add_number(app, "--max-triangles", o.max_triangles, "most triangles in a scene");
  app->add_flag("--allow-external-paths", o.allow_external_paths,
                "let buffer/image/texture paths leave the asset's folder (.., absolute paths, symlinks)");
}

// The options of `relief render` that decide the image (RenderOptions, tools/render_job.h), shared
// by render and view: a scene or demo, its size, sampling, camera, shading, AOVs, display, the caps.
void add_render_options(CLI::App* app, relief::RenderOptions& o) {
  app->add_option("scene", o.scene, "scene file (.gltf, .glb, .obj); omitted: the built-in demo");
  app->add_option("--demo", o.demo, "built-in scene without a file: default, or surfaces (one height map as normal map, bump and displacement)");
  add_number(app, "--bump-scale", o.bump_scale, "override every material's bump scale (world units per unit of height)");
  add_number(app, "--displacement-scale", o.displacement_scale, "override every material's displacement scale (world units per unit of height)");
  add_number(app, "--displacement-rate", o.displacement_rate, "target micro-edge length on screen, pixels");
  add_number(app, "--displacement-budget", o.displacement_budget, "most bytes for displaced geometry (K/M/G suffixes); over it the rate is coarsened");
  app->add_option("--displacement-method", o.displacement_method,
                  "tessellate|direct|auto: micro-meshes before the render, the height field ray traced on the base mesh, "
                  "or tessellate what fits the budget and trace the rest directly")
      ->capture_default_str();
  add_number(app, "--width", o.width, "image width in pixels");
  add_number(app, "--height", o.height, "image height in pixels");
  add_number(app, "--spp", o.spp, "samples per pixel");
  add_number(app, "--max-depth", o.max_depth, "maximum path length in bounces");
  add_number(app, "--seed", o.seed, "random seed (same seed, same image, any thread count)");
  add_number(app, "--threads", o.threads, "worker threads (0 = all cores)");
  app->add_option("--sampler", o.sampler, "sobol|independent: Owen-scrambled Sobol' (Z-order) or independent random numbers")
      ->capture_default_str();
  app->add_option("--bvh-quality", o.bvh_quality,
                  "auto|low|medium|high: Embree's BVH build (auto: by the scene's size; COMPACT from 1 M triangles)")
      ->capture_default_str();
  app->add_option("--env", o.env, "environment: FILE.hdr|FILE.exr, sky (the default sky) or a constant colour r,g,b");
  app->add_option("--camera", o.camera, "the scene's camera to use, by name or index");
  app->add_option("--look-from", o.look_from, "camera position x,y,z");
  app->add_option("--look-at", o.look_at, "camera target x,y,z");
  app->add_option("--up", o.up, "camera up vector x,y,z");
  add_number(app, "--fov", o.fov, "vertical field of view in degrees (0 = the camera's)");
  app->add_option("--normal-maps", o.normal_maps, "on|off: off ignores every normal map")->capture_default_str();
  app->add_option("--shading-normals", o.shading_normals,
                  std::string(relief::shading_normal_mode_list()) + ": how shading normals act on the BSDF")
      ->capture_default_str();
  app->add_option("--terminator-offset", o.terminator_offset,
                  "on|off: shadow rays of smooth-normal meshes leave from the vertex tangent planes (Hanika 2021)")
      ->capture_default_str();
  app->add_option("--normal-map-aa", o.normal_map_aa, "on|off: widen glossy lobes where mip-filtered normals spread (Toksvig)")
      ->capture_default_str();
  app->add_option("--normal-map-convention", o.normal_map_convention,
                  "opengl|directx: green up (glTF) or down, for every normal map (default: what the file says)");
  app->add_option("--tangents", o.tangents, "file|mikktspace|uv-derivative: where vertex tangents come from")->capture_default_str();
  app->add_option("--aov", o.aovs, "extra passes: normal,geometric_normal,tangent,bitangent,uv,albedo,depth,spp");
  add_number(app, "--exposure", o.exposure, "exposure in stops (PNG)");
  app->add_option("--tonemap", o.tonemap, "clamp|aces|reinhard (PNG)")->capture_default_str();
  app->add_flag("-q,--quiet", o.quiet, "no progress or summary on stderr");
  add_load_options(app, o.load);
  app->add_option("--variant", o.load.variant, "KHR_materials_variants: the variant whose materials to use (relief info lists them)");
}

struct RenderArgs {
  relief::RenderOptions o;  // everything that decides the image (tools/render_job.h)
  std::string output = "relief.png";
  relief::CheckpointOptions checkpoint;  // --checkpoint, --checkpoint-every, --resume
  std::string passes;  // FIRST:COUNT: render only those passes, to a part EXR (film/render_parts.h)
};

int run_render(const RenderArgs& a) {
  using namespace relief;
  const RenderOptions& o = a.o;
  RenderJob job = prepare_render_job(o);
  for (const std::string& note : job.notes)
    if (!o.quiet) std::fprintf(stderr, "relief: note: %s\n", note.c_str());
  for (const std::string& w : job.warnings) std::fprintf(stderr, "relief: warning: %s\n", w.c_str());
  if (!o.quiet && !job.displacement_summary.empty()) std::fprintf(stderr, "relief: %s\n", job.displacement_summary.c_str());
  const Scene& scene = job.scene;
  const Camera& cam = job.camera;
  const RenderSettings& s = job.settings;
  OutputOptions out = job.output;

  std::optional<PassRange> part;
  if (!a.passes.empty()) {
    part = parse_pass_range("--passes", a.passes, s.spp);
    if (!a.checkpoint.checkpoint.empty() || !a.checkpoint.resume.empty())
      throw Error("--passes: cannot be combined with --checkpoint or --resume (a part is rerun whole)");
    // A part sees only its own passes' sums, so it could not stop a pixel on the whole frame's error.
    if (s.adaptive.enabled())
      throw Error("--passes: cannot be combined with --noise-threshold (a part cannot see the whole render's error)");
    const std::string ext = a.output.size() >= 4 ? a.output.substr(a.output.size() - 4) : "";
    if (ext != ".exr" && ext != ".EXR") throw file_error(a.output, "--passes writes a part EXR: the output must end in .exr");
  }

  if (!o.quiet)
    std::fprintf(stderr, "relief: %zu textures, %zu bytes of texels in memory\n", scene.textures.size(),
                 texture_memory_bytes(scene.textures));
  Accumulation acc = part ? start_render_part(s.width, s.height, s.aovs, job.settings_hash, *part)
                          : start_accumulation(job, a.checkpoint);
  RenderControl control;
  control.cancel = &g_stop;
  control.checkpoint_path = a.checkpoint.checkpoint;
  control.checkpoint_every = a.checkpoint.checkpoint_every;
  if (part) control.stop_at_samples = part->end();
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);

  RenderStats stats;
  bool complete = render_progressive(scene, cam, s, acc, control, &stats);
  out.samples_per_pixel = acc.samples_done;
  std::vector<std::string> files;
  if (part) {
    // An interrupted part keeps the passes it finished: merge then names the rest as missing.
    complete = acc.samples_done == part->end();
    if (acc.sample_count() > 0) write_render_part(a.output, acc, uint32_t(s.spp)), files.push_back(a.output);
  } else if (acc.samples_done > 0) {
    files = write_film(acc.to_film(), a.output, out);
  }
  if (!o.quiet) {
    std::fprintf(stderr, "relief: %dx%d, %u spp in %.2f s (%.2f M samples/s, %.2f M rays/s)\n", s.width, s.height,
                 acc.sample_count(), stats.seconds, stats.samples / stats.seconds * 1e-6, stats.rays / stats.seconds * 1e-6);
    if (acc.adaptive() && acc.sample_count() > 0)
      std::fprintf(stderr, "relief: adaptive: %.1f%% of the %d-spp cap (%.1f samples per pixel on average)\n",
                   100.0 * double(adaptive_total_samples(acc)) / (double(s.width) * s.height * s.spp), s.spp,
                   double(adaptive_total_samples(acc)) / (double(s.width) * s.height));
    // Peak memory of the whole process (getrusage's ru_maxrss, KiB on Linux) per triangle stored.
    const uint64_t unique = unique_triangle_count(scene), drawn = drawn_triangle_count(scene);
    std::fprintf(stderr, "relief: %llu triangles (%llu drawn, %zu instances), BVH %.2f s, peak RSS %.1f MiB = %.1f bytes/triangle\n",
                 (unsigned long long)unique, (unsigned long long)drawn, scene.instances.size(), stats.bvh_seconds,
                 peak_rss_bytes() / 1048576.0, unique ? double(peak_rss_bytes()) / double(unique) : 0.0);
    for (const std::string& f : files) std::fprintf(stderr, "wrote %s\n", f.c_str());
  }
  if (!complete) {
    std::fprintf(stderr, "relief: interrupted by signal %d after %u of %d samples per pixel%s%s\n", int(g_signal),
                 acc.samples_done, part ? int(part->end()) : s.spp, a.checkpoint.checkpoint.empty() ? "" : "; checkpoint in ",
                 a.checkpoint.checkpoint.c_str());
    return 128 + (g_signal ? int(g_signal) : SIGINT);
  }
  return 0;
}

struct ViewArgs {
  relief::RenderOptions o;  // the scene and every option that decides the image, as for render
  relief::ViewServerOptions server;
};

// `relief view`: the session renders, the server serves, this thread waits for SIGINT or SIGTERM.
// The signals are blocked before any thread starts (threads inherit the mask), so none of them is
// interrupted by one, and sigwait takes it here; then the server and the render thread stop and
// the process exits 0.
int run_view(const ViewArgs& a) {
  using namespace relief;
  check_bind_address(a.server.bind);
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  std::ostringstream discarded;
  ViewSession session(a.o, a.o.quiet ? static_cast<std::ostream&>(discarded) : std::cerr);
  ViewServer server(session, a.server);
  server.start();
  std::printf("relief view: %s\n", server.url().c_str());  // the first line (tests and scripts read it)
  std::fflush(stdout);
  int sig = 0;
  sigwait(&stop_signals, &sig);
  if (!a.o.quiet) std::fprintf(stderr, "relief view: stopping (signal %d)\n", sig);
  server.stop();
  session.close();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
#if defined(__GLIBC__)
  // Blocks of 1 MiB and more (decoded images, mip levels, BVH and light-tree build buffers) get
  // their own mappings and go back to the system when freed. glibc's default threshold grows to
  // the largest block freed so far (up to 32 MiB), after which the loader's transient image buffers
  // come from the heap and stay resident as fragmentation: 7 MB of the peak on a scene with five
  // 2048² textures (issue 10's memory goal).
  mallopt(M_MMAP_THRESHOLD, 1 << 20);
#endif
  CLI::App app{"relief: a path tracer for surface detail (normal maps done right)"};
  app.require_subcommand(1);
  RenderArgs ra;
  CLI::App* render = app.add_subcommand("render", "render a glTF/OBJ scene (or the built-in demo) to PNG or EXR");
  add_render_options(render, ra.o);
  render->add_option("-o,--output", ra.output, "output image, .png (sRGB) or .exr (linear float)")->capture_default_str();
  render->add_option("--checkpoint", ra.checkpoint.checkpoint, "save the render state to FILE (atomically) when stopped early, and every --checkpoint-every seconds");
  add_number(render, "--checkpoint-every", ra.checkpoint.checkpoint_every, "seconds between checkpoints (0 = only when interrupted)");
  render->add_option("--resume", ra.checkpoint.resume, "continue the render saved in a checkpoint FILE (same scene and settings)");
  add_number(render, "--noise-threshold", ra.o.noise_threshold,
             "adaptive sampling: a pixel stops once its error (relative to sqrt of its brightness) is below this; 0 = off; --spp is the cap");
  add_number(render, "--min-spp", ra.o.min_spp, "adaptive sampling: samples before a pixel may stop (0 = automatic: 64 at threshold 0.01)");
  render->add_option("--passes", ra.passes,
                     "FIRST:COUNT: render only passes FIRST..FIRST+COUNT-1 of the --spp render, as a part EXR for `relief merge`");

  ViewArgs va;
  CLI::App* view = app.add_subcommand("view", "a live render in the browser, with an inspector for the tangent frame under any pixel");
  add_render_options(view, va.o);
  add_number(view, "--port", va.server.port, "TCP port to serve on (0 = any free port)");
  view->add_option("--bind", va.server.bind, "address to serve on (numeric IPv4 or IPv6)")->capture_default_str();

  relief::MergeOptions mo;
  CLI::App* merge = app.add_subcommand("merge", "add the part EXRs of a render split with --passes into its image");
  merge->add_option("parts", mo.parts, "part EXR files (any order)")->required();
  merge->add_option("-o,--output", mo.output, "output image, .png (sRGB) or .exr (linear float)")->required();
  merge->add_flag("--allow-missing", mo.allow_missing, "write the image of the passes present when some are in no part");
  add_number(merge, "--exposure", mo.exposure, "exposure in stops (PNG)");
  merge->add_option("--tonemap", mo.tonemap, "clamp|aces|reinhard (PNG)")->capture_default_str();
  merge->add_flag("-q,--quiet", mo.quiet, "no summary on stderr");

  std::string info_scene, info_convention;
  relief::LoadOptions info_load;
  info_load.keep_instances = true;  // as render loads it: instances and unique triangles reported
  CLI::App* info = app.add_subcommand("info", "print what relief loads from a scene file");
  info->add_option("scene", info_scene, "scene file (.gltf, .glb, .obj)")->required();
  info->add_option("--normal-map-convention", info_convention, "opengl|directx: as for render");
  add_load_options(info, info_load);
  info->add_option("--variant", info_load.variant, "KHR_materials_variants: show the materials of this variant");

  relief::TangentToolOptions tt;
  CLI::App* tangents = app.add_subcommand("tangents", "MikkTSpace tangents of an asset: write, dump or check them");
  tangents->add_option("input", tt.input, "scene file (.gltf, .glb, .obj)")->required();
  tangents->add_option("-o,--output", tt.output, "write the asset with TANGENT added, as .glb");
  tangents->add_flag("--dump", tt.dump, "print 'face corner tx ty tz sign' per face corner, in the file's order");
  tangents->add_flag("--check", tt.check, "compare the file's TANGENT with MikkTSpace: angular errors, sign disagreements");
  add_load_options(tangents, tt.load);

  relief::FurnaceOptions fo;
  std::string furnace_mode = "all";
  CLI::App* furnace = app.add_subcommand("furnace", "white furnace of the shading-normal modes: mean, p5, min, pixels off by >2%");
  furnace->add_option("--shading-normals", furnace_mode,
                      std::string("all|") + relief::shading_normal_mode_list() + ": all = a row per mode, the default first")
      ->capture_default_str();
  add_number(furnace, "--spp", fo.spp, "samples per pixel");
  add_number(furnace, "--seed", fo.seed, "random seed");
  add_number(furnace, "--threads", fo.threads, "worker threads (0 = all cores)");
  relief::TextureToolOptions tx;
  CLI::App* texture = app.add_subcommand("texture", "normal maps: from a height map, flip green, BC5 DDS, stats, convention guess");
  texture->add_option("input", tx.input, "image file (PNG, JPEG, EXR, DDS, ...)")->required();
  texture->add_option("-o,--output", tx.output, "write OUT.png (8-bit RGB) or OUT.dds (BC5)");
  texture->add_flag("--from-height", tx.from_height, "the input is a height map (channel 0): make its normal map");
  add_number(texture, "--strength", tx.strength, "height-to-slope factor for --from-height (texel units)");
  texture->add_option("--convention", tx.convention, "opengl|directx: convention of the normal map --from-height writes")
      ->capture_default_str();
  texture->add_flag("--flip-green", tx.flip_green, "G = 1 - G (OpenGL <-> DirectX)");
  texture->add_flag("--stats", tx.stats, "mean length, fraction of texels with blue <= 0.5, two-channel, likely convention");
  texture->add_flag("--guess-convention", tx.guess_convention, "estimate OpenGL or DirectX from the map, and how sure");

  relief::BakeToolOptions bk;
  CLI::App* bake = app.add_subcommand("bake", "bake normal and height maps of HIGH into LOW's UV layout and MikkTSpace basis");
  bake->add_option("high", bk.high, "the detailed mesh (.gltf, .glb, .obj)")->required();
  bake->add_option("low", bk.low, "the mesh the maps are for, with its UV layout (.gltf, .glb, .obj)")->required();
  bake->add_option("-o,--output", bk.output, "OUT.png (8/16-bit PNG maps) or OUT.dds (BC5 normal map): maps go to OUT.MAP.png/.dds")->required();
  bake->add_option("--maps", bk.maps, "normal,height,object-normal")->capture_default_str();
  add_number(bake, "--size", bk.settings.size, "map width and height in texels");
  add_number(bake, "--uv-set", bk.settings.uv_set, "LOW's TEXCOORD set of the layout (0 or 1)");
  add_number(bake, "--max-front", bk.max_front, "ray reach outward from LOW (default: 0.02 x LOW's diagonal)");
  add_number(bake, "--max-back", bk.max_back, "ray reach inward from LOW (default: 0.02 x LOW's diagonal)");
  bake->add_option("--cage", bk.cage, "cage mesh of LOW's topology: rays run from it through LOW");
  add_number(bake, "--samples", bk.settings.samples, "samples per texel (stratified)");
  bake->add_option("--convention", bk.convention, "opengl|directx: the normal map's green axis")->capture_default_str();
  add_number(bake, "--bits", bk.bits, "8 or 16 bits per channel for PNG maps");
  add_number(bake, "--padding", bk.settings.padding, "texels of dilation around each island");
  bake->add_option("--output-asset", bk.output_asset, "write LOW with its tangents and the baked map applied, as .glb");
  bake->add_option("--asset-detail", bk.asset_detail, "normal|displacement: how the asset carries the detail (default: normal when baked)");
  add_number(bake, "--threads", bk.settings.threads, "worker threads (0 = all cores)");
  bake->add_flag("-q,--quiet", bk.quiet, "no progress or summary on stderr");
  add_load_options(bake, bk.load);

  try {
    app.parse(argc, argv);  // numeric flags throw relief::Error here (add_number)
    if (render->parsed()) return run_render(ra);
    if (view->parsed()) return run_view(va);
    if (info->parsed()) {
      relief::Scene scene = relief::load_scene(info_scene, info_load);
      relief::prepare_tangents(scene, relief::TangentSource::File);
      relief::apply_normal_map_convention(scene, info_convention);
      std::cout << relief::describe_scene(scene);
      return 0;
    }
    if (furnace->parsed()) {
      if (furnace_mode == "all") {
        relief::run_furnace_all_modes(fo, std::cout);
      } else {
        fo.mode = relief::parse_shading_normal_mode(furnace_mode);
        relief::print_furnace(fo, relief::run_furnace(fo), std::cout);
      }
      return 0;
    }
    if (merge->parsed()) {
      relief::run_merge(mo, std::cerr);
      return 0;
    }
    if (texture->parsed()) {
      relief::run_texture_tool(tx, std::cout);
      return 0;
    }
    if (bake->parsed()) {
      relief::run_bake_tool(bk, std::cerr);
      return 0;
    }
    if (tangents->parsed()) {
      relief::run_tangent_tool(tt, std::cout, std::cerr);
      return 0;
    }
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const relief::Error& e) {
    std::fprintf(stderr, "relief: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "relief: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
