// PYBIND11_MODULE(relief): the module object, relief.Error, and the parts bound in their own files.
#include "bindings.h"

#include "relief/error.h"

namespace relief_python {

py::array_t<float> to_numpy(std::vector<float>&& values, std::vector<py::ssize_t> shape) {
  auto* owned = new std::vector<float>(std::move(values));
  py::capsule free_when_done(owned, [](void* p) { delete static_cast<std::vector<float>*>(p); });
  return py::array_t<float>(shape, owned->data(), free_when_done);
}

}  // namespace relief_python

PYBIND11_MODULE(relief, m) {
  namespace py = pybind11;
  m.doc() = "relief: a path tracer for surface detail (normal maps, bump, displacement), from Python";
  // relief::Error carries the one-line message the CLI prints ("FILE: problem", "--flag: problem").
  py::register_exception<relief::Error>(m, "Error", PyExc_RuntimeError);
  relief_python::bind_render(m);
  relief_python::bind_tangents(m);
  relief_python::bind_exr(m);
  relief_python::bind_image(m);
  relief_python::bind_bake(m);
}
