// The Python module `relief` (pybind11): what its files share. One file per concept: the module
// and its exception (relief_module.cpp), keyword arguments as RenderOptions (keyword_options.cpp),
// rendering (render_binding.cpp), MikkTSpace tangents (tangents_binding.cpp), EXR layers
// (exr_binding.cpp), image codes (image_binding.cpp), baking
// (bake_binding.cpp).
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>
#include <vector>

#include "relief/scene/load_scene.h"
#include "relief/tools/bake_tool.h"
#include "relief/tools/render_job.h"

namespace relief_python {

namespace py = pybind11;

void bind_render(py::module_& m);
void bind_tangents(py::module_& m);
void bind_exr(py::module_& m);
void bind_bake(py::module_& m);
void bind_image(py::module_& m);

// A float32 array of `shape` that takes over `values` (no copy).
py::array_t<float> to_numpy(std::vector<float>&& values, std::vector<py::ssize_t> shape);

// Everything relief.render accepts besides the scene and the progress callback: the fields of
// RenderOptions, CheckpointOptions and `output`, named as the CLI's flags with '_' for '-'.
struct RenderKeywords {
  relief::RenderOptions options;
  relief::CheckpointOptions checkpoint;
  std::string output;  // -o: also write the image (.png or .exr) as the CLI does
};
// Sets `target` from the keyword arguments. Unknown names and values of the wrong type raise
// TypeError, naming the keyword; a number out of its flag's range raises relief.Error("--flag:
// expected ..., got '...'") here, other bad values are left to prepare_render_job (relief.Error
// "--flag: ...").
void apply_render_keywords(const py::kwargs& kwargs, RenderKeywords& target);
// The same for the input caps alone (--max-image-dimension ... --allow-external-paths).
void apply_load_keywords(const py::kwargs& kwargs, relief::LoadOptions& target, const char* function);
// relief.bake's keywords (the flags of `relief bake` but the files) and the input caps.
void apply_bake_keywords(const py::kwargs& kwargs, relief::BakeToolOptions& target);
// str or os.PathLike as a path string.
std::string path_string(py::handle value, const char* what);

}  // namespace relief_python
