#include "relief/tools/view/view_session.h"

#include <stdlib.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "relief/error.h"
#include "relief/film/film.h"
#include "relief/image/image.h"
#include "relief/options/option_values.h"
#include "relief/shading/shading_normal_mode.h"
#include "relief/tools/view/frame_image.h"
#include "relief/tools/view/json_writer.h"

namespace relief {

namespace {

using clock = std::chrono::steady_clock;

// Preview frames (while the user drags) have a quarter of the image's width and height: 1/16 of
// the samples per pass, so a pass and a frame follow the pointer.
constexpr int kPreviewDivisor = 4;
// Frames come at most this often while passes are short; and when copying the sums takes long
// (large images), at most one copy per kPublishCostRatio of the time spent rendering.
constexpr double kMinPublishSeconds = 0.1;
constexpr double kPublishCostRatio = 20;

// The camera flags that decide a displaced scene's tessellation (displacement/displacement.h).
std::string camera_key(const RenderOptions& o) {
  return o.look_from + " " + o.look_at + " " + o.up + " " + std::to_string(o.fov) + " " + o.camera;
}

std::string make_temp_dir() {
  std::string pattern = (std::filesystem::temp_directory_path() / "relief_view_XXXXXX").string();
  if (!mkdtemp(pattern.data())) throw Error("relief view: cannot make a temporary folder for saved images");
  return pattern;
}

std::vector<unsigned char> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw file_error(path, "cannot read the saved image back");
  return std::vector<unsigned char>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::string scene_name(const RenderOptions& o) {
  if (!o.scene.empty()) return std::filesystem::path(o.scene).filename().string();
  return o.demo == "surfaces" ? "built-in demo (surfaces)" : "built-in demo";
}

}  // namespace

ViewSession::ViewSession(const RenderOptions& options, std::ostream& notes) : base_(options), notes_(notes) {
  RenderOptions o = base_;
  o.quiet = true;
  prepare_scene(o);
  state_ = initial_view_state(base_, job_.scene, job_.camera);
  current_camera_ = job_.camera;
  current_shading_ = job_.settings.path.shading;
  temp_dir_ = make_temp_dir();

  // The diagnostics read copies of the normal maps (so the render thread never waits for them)
  // and the scene file; the first status waits for them.
  Scene maps;
  {
    std::shared_lock lock(scene_mutex_);
    maps.materials = job_.scene.materials;
    maps.textures.resize(job_.scene.textures.size());
    for (const Material& m : maps.materials)
      if (m.normal_texture.valid() && size_t(m.normal_texture.texture) < maps.textures.size())
        maps.textures[size_t(m.normal_texture.texture)] = job_.scene.textures[size_t(m.normal_texture.texture)];
  }
  diagnostics_ = std::async(std::launch::async, [maps = std::move(maps), this] {
                   // After the first frame (or a stop before it, or 10 s): measuring 2048² maps
                   // takes about a second of a core, which the first pass should not share.
                   {
                     std::unique_lock lock(mutex_);
                     changed_.wait_for(lock, std::chrono::seconds(10), [this] { return frame_ > 0 || quit_ || !want_run_; });
                   }
                   Diagnostics d;
                   d.normal_maps = normal_map_reports(maps);
                   d.tangent_check = scene_tangent_check(base_.scene, base_.load, notes_);
                   return d;
                 }).share();
  thread_ = std::thread([this] { render_loop(); });
}

ViewSession::~ViewSession() {
  close();
  if (diagnostics_.valid()) diagnostics_.wait();
  std::error_code ec;
  if (!temp_dir_.empty()) std::filesystem::remove_all(temp_dir_, ec);
}

void ViewSession::close() {
  {
    std::lock_guard lock(mutex_);
    quit_ = true;
    cancel_ = true;
  }
  changed_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void ViewSession::prepare_scene(const RenderOptions& options) {
  RenderOptions o = options;
  o.normal_map_convention.clear();  // the file's conventions are recorded, then the state's applied
  RenderJob job = prepare_render_job(o);
  for (const std::string& note : job.notes) notes_ << "relief: note: " << note << "\n";
  for (const std::string& w : job.warnings) notes_ << "relief: warning: " << w << "\n";
  std::unique_lock lock(scene_mutex_);
  job_ = std::move(job);
  {
    std::lock_guard accel_lock(accel_mutex_);
    accel_.reset();  // built again by the first inspection (inspector_accel)
  }
  file_y_down_.clear();
  file_convention_source_.clear();
  for (const Material& m : job_.scene.materials) {
    file_y_down_.push_back(m.normal_map_y_down);
    file_convention_source_.push_back(m.normal_map_convention_source);
  }
  scene_environment_ = job_.scene.environment;
  displaced_ = !job_.displacement_summary.empty();
  prepared_camera_ = camera_key(o);
}

void ViewSession::prepare_view(const ViewState& s, Camera& camera, RenderSettings& settings) {
  const RenderOptions o = view_render_options(base_, s);
  // A displaced scene is tessellated for its camera: a new full-resolution view gets a new one
  // (the command line's); previews keep the last (a drag would otherwise re-tessellate per frame).
  if (displaced_ && !s.preview && camera_key(o) != prepared_camera_) {
    RenderOptions p = o;
    p.env = base_.env;  // the scene's environment is recorded as prepared; the state's applied below
    p.quiet = true;
    prepare_scene(p);
  }
  {
    std::unique_lock lock(scene_mutex_);
    Scene& scene = job_.scene;
    for (size_t i = 0; i < scene.materials.size(); ++i) {
      scene.materials[i].normal_map_y_down = file_y_down_[i];
      scene.materials[i].normal_map_convention_source = file_convention_source_[i];
    }
    apply_normal_map_convention(scene, o.normal_map_convention);
    // (The state's env was checked: a name or three numbers, never a file.)
    scene.environment = s.env == "scene" ? scene_environment_ : parse_environment(o.env);
    camera = job_camera(scene, o);
  }
  settings = job_.settings;
  settings.spp = s.spp;
  settings.aovs = view_aovs();
  settings.progress = false;
  settings.path.shading.normal_maps = parse_on_off("normal_maps", s.normal_maps);
  settings.path.shading.shading_normals = parse_shading_normal_mode(s.shading_normals);
  if (s.preview) {
    settings.width = std::max(1, base_.width / kPreviewDivisor);
    settings.height = std::max(1, base_.height / kPreviewDivisor);
  }
}

void ViewSession::render_loop() {
  Accumulation acc;
  Camera camera;
  RenderSettings settings;
  uint64_t generation = 0;
  std::unique_lock lock(mutex_);
  for (;;) {
    changed_.wait(lock, [&] { return quit_ || restart_pending_ || (want_run_ && !complete_); });
    if (quit_) return;
    if (restart_pending_) {
      restart_pending_ = false;
      const ViewState s = state_;
      generation = generation_;
      lock.unlock();
      try {
        prepare_view(s, camera, settings);
      } catch (const std::exception& e) {
        // (A re-tessellation that fails, e.g. the file changed on disk: nothing more is rendered.)
        notes_ << "relief view: error: " << e.what() << "\n";
        lock.lock();
        want_run_ = false;
        continue;
      }
      acc = Accumulation(settings.width, settings.height, settings.aovs,
                         render_settings_hash(job_.scene, camera, settings));
      lock.lock();
      current_camera_ = camera;
      current_shading_ = settings.path.shading;
      if (restart_pending_ || quit_) continue;  // superseded while preparing
      complete_ = false;
    }
    if (!want_run_ || complete_) continue;
    cancel_ = false;  // (under mutex_: a stop or restart after this point sets it again)
    run_start_ = clock::now();
    run_first_sample_ = acc.samples_done;
    const uint32_t before = acc.samples_done;
    rendering_ = true;
    lock.unlock();

    RenderControl control;
    control.cancel = &cancel_;
    const ShadingOptions shading = settings.path.shading;
    control.on_pass = [&](uint32_t done, uint32_t target) { on_pass(acc, generation, done, target, camera, shading); };
    bool complete = false, failed = false;
    try {
      complete = render_progressive(job_.scene, camera, settings, acc, control);
    } catch (const std::exception& e) {
      notes_ << "relief view: error: " << e.what() << "\n";
      failed = true;
    }
    // A stop between the last publish and now: show the passes done.
    bool publish_rest = false;
    {
      std::lock_guard guard(mutex_);
      publish_rest = generation == generation_ && acc.samples_done > before &&
                     (!snapshot_ || snapshot_->generation != generation || snapshot_->acc.samples_done != acc.samples_done);
    }
    if (publish_rest) publish(acc, generation, camera, shading);
    lock.lock();
    rendering_ = false;
    if (generation == generation_) {
      complete_ = complete;
      if (complete || failed) want_run_ = false;
      eta_seconds_ = complete ? 0 : -1;
    }
    changed_.notify_all();
  }
}

void ViewSession::on_pass(const Accumulation& acc, uint64_t generation, uint32_t done, uint32_t target,
                          const Camera& camera, const ShadingOptions& shading) {
  const auto now = clock::now();
  bool due = false;
  {
    std::lock_guard lock(mutex_);
    if (generation != generation_) return;  // superseded: nobody wants this view any more
    spp_done_ = done;
    const double seconds = std::chrono::duration<double>(now - run_start_).count();
    const double samples = double(done - run_first_sample_) * double(acc.width) * double(acc.height);
    samples_per_second_ = seconds > 0 ? samples / seconds : 0;
    eta_seconds_ = samples_per_second_ > 0 ? double(target - done) * double(acc.width) * acc.height / samples_per_second_ : -1;
    const bool first = !snapshot_ || snapshot_->generation != generation;
    due = first || done == target || std::chrono::duration<double>(now - last_publish_).count() >= publish_interval_;
  }
  if (due) publish(acc, generation, camera, shading);
  else changed_.notify_all();
}

void ViewSession::publish(const Accumulation& acc, uint64_t generation, const Camera& camera,
                          const ShadingOptions& shading) {
  const auto start = clock::now();
  auto snap = std::make_shared<Snapshot>();
  snap->acc = acc;
  snap->camera = camera;
  snap->shading = shading;
  snap->generation = generation;
  const auto end = clock::now();
  {
    std::lock_guard lock(mutex_);
    if (generation != generation_) return;
    snapshot_ = std::move(snap);
    ++frame_;
    last_publish_ = end;
    publish_interval_ = std::max(kMinPublishSeconds, kPublishCostRatio * std::chrono::duration<double>(end - start).count());
  }
  changed_.notify_all();
}

ViewProgress ViewSession::progress_locked() const {
  ViewProgress p;
  p.frame = frame_;
  p.generation = generation_;
  p.frame_generation = snapshot_ ? snapshot_->generation : 0;
  p.spp = spp_done_;
  p.target_spp = uint32_t(state_.spp);
  p.running = !quit_ && (restart_pending_ || rendering_ || (want_run_ && !complete_));
  p.samples_per_second = samples_per_second_;
  p.eta_seconds = p.running ? eta_seconds_ : (complete_ ? 0 : -1);
  return p;
}

ViewProgress ViewSession::progress() {
  std::lock_guard lock(mutex_);
  return progress_locked();
}

ViewState ViewSession::state() {
  std::lock_guard lock(mutex_);
  return state_;
}

bool ViewSession::wait_until(const std::function<bool(const ViewProgress&)>& done, std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  return changed_.wait_for(lock, timeout, [&] { return done(progress_locked()); });
}

void ViewSession::update_state(const std::string& json_text) {
  {
    std::lock_guard lock(mutex_);
    ViewState s = state_;
    merge_view_state(s, json_text);  // throws, changing nothing
    const bool restart = view_restarts(state_, s);
    const bool display = s.aov != state_.aov || s.exposure != state_.exposure || s.tonemap != state_.tonemap;
    state_ = s;
    if (restart) {
      ++generation_;
      restart_pending_ = true;
      want_run_ = true;
      complete_ = false;
      spp_done_ = 0;
      samples_per_second_ = 0;
      eta_seconds_ = -1;
      cancel_ = true;
    } else if (display && snapshot_) {
      ++frame_;  // the same sums, shown another way
    }
  }
  changed_.notify_all();
}

void ViewSession::stop() {
  {
    std::lock_guard lock(mutex_);
    want_run_ = false;
    cancel_ = true;
  }
  changed_.notify_all();
}

void ViewSession::resume() {
  {
    std::lock_guard lock(mutex_);
    if (!complete_) want_run_ = true;
  }
  changed_.notify_all();
}

ViewSession::Frame ViewSession::frame() {
  std::shared_ptr<const Snapshot> snap;
  uint64_t number = 0;
  ViewState s;
  {
    std::lock_guard lock(mutex_);
    snap = snapshot_;
    number = frame_;
    s = state_;
  }
  Frame f;
  if (!snap) return f;
  f.frame = number;
  f.spp = snap->acc.samples_done;
  std::lock_guard lock(png_mutex_);
  if (png_frame_ != number || !png_) {
    png_ = std::make_shared<const std::vector<unsigned char>>(
        encode_png_fast(frame_image(snap->acc, s.aov, s.exposure, s.tonemap)));
    png_frame_ = number;
  }
  f.png = png_;
  return f;
}

std::vector<unsigned char> ViewSession::save(const std::string& format) {
  if (format != "exr" && format != "png") throw Error("save: expected exr or png");
  std::shared_ptr<const Snapshot> snap;
  ViewState s;
  {
    std::lock_guard lock(mutex_);
    snap = snapshot_;
    s = state_;
  }
  if (!snap || snap->acc.sample_count() == 0) throw Error("save: nothing rendered yet");
  // The frame's image in the file relief render writes (stb's encoder: the same bytes).
  if (format == "png") return encode_png(frame_image(snap->acc, s.aov, s.exposure, s.tonemap));
  OutputOptions out;
  out.samples_per_pixel = snap->acc.samples_done;
  const std::string path = (std::filesystem::path(temp_dir_) / ("save-" + std::to_string(++save_count_) + ".exr")).string();
  write_film(snap->acc.to_film(), path, out);
  std::vector<unsigned char> bytes = read_bytes(path);
  std::error_code ec;
  std::filesystem::remove(path, ec);
  return bytes;
}

PixelInspection ViewSession::inspect(int x, int y) {
  if (x < 0 || y < 0 || x >= base_.width || y >= base_.height)
    throw Error("inspect: (" + std::to_string(x) + ", " + std::to_string(y) + ") is outside the " +
                std::to_string(base_.width) + "x" + std::to_string(base_.height) + " image");
  std::shared_ptr<const Snapshot> snap;
  Camera camera;
  ShadingOptions shading;
  {
    std::lock_guard lock(mutex_);
    snap = snapshot_;
    camera = snap ? snap->camera : current_camera_;
    shading = snap ? snap->shading : current_shading_;
  }
  PixelInspection p;
  p.x = x;
  p.y = y;
  {
    // The centre ray of the image shown (the snapshot's camera), at full resolution.
    std::shared_lock lock(scene_mutex_);
    trace_pixel_centre(job_.scene, inspector_accel(), camera, base_.width, base_.height, shading, p);
  }
  if (snap) read_accumulated_pixel(snap->acc, base_.width, base_.height, p);
  return p;
}

const Accel& ViewSession::inspector_accel() {
  std::lock_guard lock(accel_mutex_);
  if (!accel_) accel_ = std::make_unique<Accel>(job_.scene);
  return *accel_;
}

bool ViewSession::wait_for_diagnostics(std::chrono::milliseconds timeout) {
  return diagnostics_.wait_for(timeout) == std::future_status::ready;
}

std::string ViewSession::status_json() {
  // Computed once, in the background after the first frame; until then the status says so rather
  // than keep the page waiting.
  const bool diagnosed = wait_for_diagnostics(std::chrono::milliseconds(0));
  static const Diagnostics kNone;
  const Diagnostics& d = diagnosed ? diagnostics_.get() : kNone;
  ViewProgress p;
  ViewState s;
  {
    std::lock_guard lock(mutex_);
    p = progress_locked();
    s = state_;
  }
  std::vector<bool> directx_in_use;
  size_t meshes = 0, triangles = 0;
  {
    std::shared_lock lock(scene_mutex_);
    for (const Material& m : job_.scene.materials) directx_in_use.push_back(m.normal_map_y_down);
    meshes = job_.scene.meshes.size();
    for (const Mesh& m : job_.scene.meshes) triangles += m.triangle_count();
  }
  JsonWriter w;
  w.begin_object()
      .field("frame", p.frame)
      .field("generation", p.generation)
      .field("spp", p.spp)
      .field("target_spp", p.target_spp)
      .field("samples_per_second", p.samples_per_second);
  if (p.eta_seconds >= 0) w.field("eta_seconds", p.eta_seconds);
  else w.null_field("eta_seconds");
  w.field("running", p.running)
      .field("width", base_.width)
      .field("height", base_.height)
      .field("preview", s.preview)
      .key("state")
      .json(view_state_json(s))
      .field("command", view_render_command(base_, s))
      .key("scene")
      .begin_object()
      .field("name", scene_name(base_))
      .field("meshes", uint64_t(meshes))
      .field("triangles", uint64_t(triangles))
      .end_object()
      .field("diagnostics_ready", diagnosed)
      .key("normal_maps")
      .json(normal_maps_json(d.normal_maps, directx_in_use))
      .key("tangent_check")
      .json(tangent_check_json(d.tangent_check))
      .end_object();
  return w.str();
}

}  // namespace relief
