// relief.render: prepares the job like `relief render`, renders on a worker thread with the GIL
// released, and meanwhile keeps the calling thread in Python's hands: it wakes on every finished
// pass (or every 50 ms), calls the progress callback and runs Python's signal handlers, so Ctrl-C
// (KeyboardInterrupt) stops the render between tiles (RenderControl::cancel; the partial pass is
// dropped, as in the CLI) and the samples done so far come back.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <exception>
#include <mutex>
#include <optional>
#include <thread>

#include <pybind11/stl.h>

#include "bindings.h"
#include "relief/error.h"

namespace relief_python {

namespace {

using namespace relief;

struct RenderResult {
  py::array_t<float> radiance;  // H x W x 3, the averages of the samples done
  py::dict aovs;                // name -> H x W x C
  uint32_t samples_done = 0;
  int spp = 0;  // planned
  bool complete = false;
  uint64_t settings_hash = 0;
  double seconds = 0;
  uint64_t rays = 0;
  std::vector<std::string> notes, warnings, files;
};

// What the rendering thread tells the calling thread.
struct Mailbox {
  std::mutex mutex;
  std::condition_variable wake;
  uint32_t done = 0, total = 0;
  bool new_pass = false, finished = false;
};

// The result's arrays take the film's pixels (moved, not copied).
RenderResult make_result(const RenderJob& job, const Accumulation& acc, Film&& film, bool complete,
                         const RenderStats& stats) {
  RenderResult r;
  const py::ssize_t h = film.height, w = film.width;
  r.radiance = to_numpy(std::move(film.radiance.pixels), {h, w, 3});
  for (size_t i = 0; i < film.aov_kinds.size(); ++i)
    r.aovs[aov_name(film.aov_kinds[i])] =
        to_numpy(std::move(film.aovs[i].pixels), {h, w, py::ssize_t(aov_channels(film.aov_kinds[i]))});
  r.samples_done = acc.samples_done;
  r.spp = job.settings.spp;
  r.complete = complete;
  r.settings_hash = job.settings_hash;
  r.seconds = stats.seconds;
  r.rays = stats.rays;
  r.notes = job.notes;
  r.warnings = job.warnings;
  return r;
}

RenderResult render(py::object scene, py::object progress, py::kwargs kwargs) {
  RenderKeywords k;
  k.options.quiet = true;  // a library call says nothing on stderr unless asked (quiet=False)
  if (!scene.is_none()) k.options.scene = path_string(scene, "scene");
  apply_render_keywords(kwargs, k);
  if (!progress.is_none() && !PyCallable_Check(progress.ptr()))
    throw py::type_error("progress: expected a callable(done_spp, total_spp), got " +
                         std::string(py::str(py::type::handle_of(progress).attr("__name__"))));

  std::optional<RenderJob> job_storage;
  Accumulation acc;
  {
    py::gil_scoped_release unlocked;  // loading and tessellating can take a while
    job_storage.emplace(prepare_render_job(k.options));
    acc = start_accumulation(*job_storage, k.checkpoint);
  }
  const RenderJob& job = *job_storage;
  const RenderOptions& o = k.options;
  if (!o.quiet)
    for (const std::string& note : job.notes) std::fprintf(stderr, "relief: note: %s\n", note.c_str());
  for (const std::string& w : job.warnings)
    PyErr_WarnEx(PyExc_RuntimeWarning, w.c_str(), 1) == 0 ? void() : throw py::error_already_set();

  std::atomic<bool> cancel{false};
  Mailbox mail;
  RenderControl control;
  control.cancel = &cancel;
  control.checkpoint_path = k.checkpoint.checkpoint;
  control.checkpoint_every = k.checkpoint.checkpoint_every;
  control.on_pass = [&mail](uint32_t done, uint32_t total) {
    std::lock_guard<std::mutex> lock(mail.mutex);
    mail.done = done;
    mail.total = total;
    mail.new_pass = true;
    mail.wake.notify_one();
  };
  RenderStats stats;
  bool complete = false;
  std::exception_ptr render_error;
  std::thread worker([&] {
    try {
      complete = render_progressive(job.scene, job.camera, job.settings, acc, control, &stats);
    } catch (...) {
      render_error = std::current_exception();
    }
    std::lock_guard<std::mutex> lock(mail.mutex);
    mail.finished = true;
    mail.wake.notify_one();
  });

  // The worker uses this frame's locals: nothing below may leave before it is joined, so Python
  // errors are kept and raised after the join.
  std::optional<py::error_already_set> python_error;
  uint32_t reported = acc.samples_done;
  for (bool finished = false; !finished;) {
    uint32_t done = 0, total = 0;
    {
      py::gil_scoped_release unlocked;
      std::unique_lock<std::mutex> lock(mail.mutex);
      mail.wake.wait_for(lock, std::chrono::milliseconds(50), [&] { return mail.new_pass || mail.finished; });
      mail.new_pass = false;
      finished = mail.finished;
      done = mail.done;
      total = mail.total;
    }
    if (cancel.load()) continue;  // stopping: only wait for the worker now
    if (PyErr_CheckSignals() != 0) {
      cancel.store(true);
      // Ctrl-C: stop cleanly and return what was done (result.complete is False). Any other
      // exception a signal handler raises propagates.
      if (PyErr_ExceptionMatches(PyExc_KeyboardInterrupt)) PyErr_Clear();
      else python_error.emplace();
      continue;
    }
    if (!progress.is_none() && done > reported) {
      reported = done;
      try {
        progress(done, total);
      } catch (py::error_already_set& e) {
        cancel.store(true);
        // Ctrl-C while the callback ran surfaces inside it: the same clean stop as above.
        if (!e.matches(PyExc_KeyboardInterrupt)) python_error.emplace(std::move(e));
      }
    }
  }
  {
    py::gil_scoped_release unlocked;
    worker.join();
  }
  if (python_error) throw std::move(*python_error);
  if (render_error) std::rethrow_exception(render_error);

  Film film = acc.to_film();  // zeros when no pass finished
  std::vector<std::string> files;
  if (!k.output.empty() && acc.samples_done > 0) {
    OutputOptions out = job.output;
    out.samples_per_pixel = acc.samples_done;
    files = write_film(film, k.output, out);
  }
  RenderResult result = make_result(job, acc, std::move(film), complete, stats);
  result.files = std::move(files);
  return result;
}

}  // namespace

void bind_render(py::module_& m) {
  py::class_<RenderResult>(m, "RenderResult", "What relief.render returns.")
      .def_readonly("radiance", &RenderResult::radiance, "float32 H x W x 3: linear radiance, the mean of the samples done")
      .def_readonly("aovs", &RenderResult::aovs, "dict: AOV name (as --aov) -> float32 H x W x C")
      .def_readonly("samples_done", &RenderResult::samples_done, "samples per pixel rendered")
      .def_readonly("spp", &RenderResult::spp, "samples per pixel planned")
      .def_readonly("complete", &RenderResult::complete, "False when stopped early (Ctrl-C)")
      .def_readonly("settings_hash", &RenderResult::settings_hash,
                    "hash of everything that decides the pixels (as checkpoints record it)")
      .def_readonly("seconds", &RenderResult::seconds, "rendering time")
      .def_readonly("rays", &RenderResult::rays, "rays traced")
      .def_readonly("notes", &RenderResult::notes, "what the CLI prints as notes (e.g. computed tangents)")
      .def_readonly("warnings", &RenderResult::warnings, "what the CLI prints as warnings (also raised as RuntimeWarning)")
      .def_readonly("files", &RenderResult::files, "files written for output=")
      .def("__repr__", [](const RenderResult& r) {
        return "<relief.RenderResult " + std::to_string(r.radiance.shape(1)) + "x" + std::to_string(r.radiance.shape(0)) +
               ", " + std::to_string(r.samples_done) + "/" + std::to_string(r.spp) + " spp" +
               (r.complete ? "" : ", interrupted") + ">";
      });
  m.def("render", &render, py::arg("scene") = py::none(), py::kw_only(), py::arg("progress") = py::none(),
        R"(render(scene=None, *, progress=None, **options) -> RenderResult

Renders a scene file (.gltf, .glb, .obj), or the built-in demo without one, like `relief render`.
Every option of `relief render` is a keyword with the flag's name, '-' as '_' (spp=16, width=320,
max_depth=4, aov="normal,uv" or ["normal", "uv"], output="x.exr", checkpoint=..., resume=...);
quiet defaults to True. Unknown keywords and values of the wrong type raise TypeError; bad values
and bad files raise relief.Error with the CLI's message.
progress(done_spp, total_spp) is called on this thread after finished passes (not necessarily every
one), with increasing counts. Ctrl-C stops the render and returns what was done (complete False);
an exception from progress stops the render and propagates.)");
}

}  // namespace relief_python
