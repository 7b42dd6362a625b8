// ViewSession: one `relief view` session. The scene is loaded and prepared once (prepare_render_job);
// a background thread renders it progressively (render_progressive, one sample per pixel per pass)
// for the current ViewState, always with every AOV so the inspector can report them, and starts
// over within a tile's time when the state changes (RenderControl::cancel, checked between tiles).
// After passes it publishes a copy of the sums (a snapshot: what frames, saves and the inspector
// read, so no reader ever touches sums being added to), at most every ~100 ms (more seldom when the
// copy itself is slow) and always after the first and the last pass. Any number of HTTP clients
// share the session; every public function is safe to call from any thread.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <future>
#include <memory>
#include <mutex>
#include <optional>
#include <ostream>
#include <shared_mutex>
#include <string>
#include <thread>
#include <vector>

#include "relief/render/accel.h"
#include "relief/tools/render_job.h"
#include "relief/tools/view/normal_map_report.h"
#include "relief/tools/view/pixel_inspector.h"
#include "relief/tools/view/view_state.h"

namespace relief {

// Where a session is, for status and for tests that wait on it.
struct ViewProgress {
  uint64_t frame = 0;       // counts published snapshots and display changes; 0: none yet
  uint64_t generation = 0;  // counts restarts (state changes that need a new accumulation)
  uint64_t frame_generation = 0;  // the generation the newest snapshot belongs to
  uint32_t spp = 0;         // samples per pixel done in this generation
  uint32_t target_spp = 0;
  bool running = false;     // rendering, or about to
  double samples_per_second = 0;
  double eta_seconds = -1;  // < 0: unknown
};

class ViewSession {
 public:
  // Loads and prepares the scene (relief::Error "FILE: problem" on a bad one) and starts rendering
  // the initial state. Notes and warnings of the preparation go to `notes`.
  ViewSession(const RenderOptions& options, std::ostream& notes);
  ~ViewSession();
  ViewSession(const ViewSession&) = delete;
  ViewSession& operator=(const ViewSession&) = delete;

  // Stops the render thread (cancelling the pass in flight); idempotent. Calls after it answer
  // from the last snapshot.
  void close();

  // docs/view_api.md's status object. Until the diagnostics are done (they start after the first
  // frame) "diagnostics_ready" is false, "normal_maps" [] and "tangent_check" null.
  std::string status_json();
  // Waits for the diagnostics; whether they are done.
  bool wait_for_diagnostics(std::chrono::milliseconds timeout);
  ViewProgress progress();
  ViewState state();
  int width() const { return base_.width; }
  int height() const { return base_.height; }

  // Merges a STATE update (relief::Error "state: ..." on a bad one, which changes nothing): a change
  // of anything but the display fields restarts the accumulation (and ends a stop); a display
  // change only makes a new frame.
  void update_state(const std::string& json_text);
  // Stop keeps the accumulation (the pass in flight is dropped); continue goes on from it, to the
  // same image an uninterrupted render gives.
  void stop();
  void resume();

  // The current frame as PNG bytes (encode_png_fast: the pixels of relief render's PNG, encoded
  // for speed), encoded once per frame number; png is null before the first pass has finished.
  struct Frame {
    uint64_t frame = 0;
    uint32_t spp = 0;
    std::shared_ptr<const std::vector<unsigned char>> png;
  };
  Frame frame();
  // The current image as a file's bytes: "exr" (write_film: radiance + every AOV, relief:spp) or
  // "png" (the frame as relief render's writer encodes it: the same bytes as its file).
  // relief::Error before the first pass.
  std::vector<unsigned char> save(const std::string& format);

  // The inspector for full-resolution pixel (x, y); relief::Error for a pixel outside the image.
  PixelInspection inspect(int x, int y);

  // Waits until `done(progress())` holds or `timeout` passes; returns whether it held.
  bool wait_until(const std::function<bool(const ViewProgress&)>& done, std::chrono::milliseconds timeout);

 private:
  // What a frame was rendered with, beside its sums.
  struct Snapshot {
    Accumulation acc;
    Camera camera;
    ShadingOptions shading;
    uint64_t generation = 0;
  };
  struct Diagnostics {
    std::vector<NormalMapReport> normal_maps;
    std::optional<TangentCheck> tangent_check;
  };

  void render_loop();
  // Applies `s` to the scene (convention, environment; for displaced scenes a new tessellation for
  // a new full-resolution camera) and returns the camera and settings to render it with.
  void prepare_view(const ViewState& s, Camera& camera, RenderSettings& settings);
  // The scene as the options prepare it, with the file's conventions and the scene's environment
  // recorded for the state's "file" and "scene". Takes scene_mutex_.
  void prepare_scene(const RenderOptions& options);
  void on_pass(const Accumulation& acc, uint64_t generation, uint32_t done, uint32_t target, const Camera& camera,
               const ShadingOptions& shading);
  void publish(const Accumulation& acc, uint64_t generation, const Camera& camera, const ShadingOptions& shading);
  ViewProgress progress_locked() const;

  const RenderOptions base_;  // the command line (the scene, its size, every fixed option)
  std::ostream& notes_;

  // The scene: written by the render thread only, between renders, under a unique lock; the
  // inspector and the diagnostics read it under a shared one.
  mutable std::shared_mutex scene_mutex_;
  RenderJob job_;
  // The inspector's own Embree scene for its centre rays, built by the first inspection (not in
  // the way of the first frame); inspector_accel() is called with scene_mutex_ held shared.
  std::mutex accel_mutex_;
  std::unique_ptr<Accel> accel_;
  const Accel& inspector_accel();
  std::vector<bool> file_y_down_;
  std::vector<Material::ConventionSource> file_convention_source_;
  Environment scene_environment_;
  bool displaced_ = false;             // the scene has displaced meshes: tessellated per camera
  std::string prepared_camera_;        // the camera flags the tessellation was made for
  std::shared_future<Diagnostics> diagnostics_;

  // Everything below is guarded by mutex_ (cancel_ is also read by the renderer's threads).
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  ViewState state_;
  uint64_t generation_ = 0, frame_ = 0;
  bool restart_pending_ = true, want_run_ = true, complete_ = false, quit_ = false;
  // The render thread is inside render_progressive: a stop asked for takes effect only when it
  // returns (the pass in flight may still finish), so "running" holds until then.
  bool rendering_ = false;
  std::atomic<bool> cancel_{false};
  uint32_t spp_done_ = 0;
  double samples_per_second_ = 0, eta_seconds_ = -1;
  std::chrono::steady_clock::time_point run_start_, last_publish_;
  uint32_t run_first_sample_ = 0;
  double publish_interval_ = 0.1;  // seconds
  std::shared_ptr<const Snapshot> snapshot_;
  Camera current_camera_;  // of the latest state (the inspector's before the first snapshot)
  ShadingOptions current_shading_;

  std::mutex png_mutex_;  // one encode per frame, whoever asks first
  uint64_t png_frame_ = 0;
  std::shared_ptr<const std::vector<unsigned char>> png_;

  std::string temp_dir_;  // save.exr's temporary files
  std::atomic<uint64_t> save_count_{0};
  std::thread thread_;
};

}  // namespace relief
