// relief.read_exr: every float layer of an EXR file (a render's radiance and AOVs) as numpy arrays,
// so what the CLI wrote can be compared with what relief.render returns without another package.
#include "bindings.h"
#include "relief/image/exr_layers.h"

namespace relief_python {

namespace {

py::dict read_exr(py::object path) {
  const std::string file = path_string(path, "path");
  std::vector<relief::NamedImage> layers;
  {
    py::gil_scoped_release unlocked;
    layers = relief::read_exr_layers(file);
  }
  py::dict out;
  for (relief::NamedImage& l : layers) {
    const relief::Image& img = l.image;
    out[py::str(l.name)] = to_numpy(std::move(l.image.pixels), {img.height, img.width, img.channels});
  }
  return out;
}

}  // namespace

void bind_exr(py::module_& m) {
  m.def("read_exr", &read_exr, py::arg("path"),
        R"(read_exr(path) -> dict

Every layer of an EXR file as float32 H x W x C arrays: "" for the R, G, B(, A) channels (a render's
radiance), and one entry per named layer (an AOV: "depth", "uv" from uv.U/uv.V, "normal" from
normal.R/G/B). Raises relief.Error("FILE: problem").)");
}

}  // namespace relief_python
