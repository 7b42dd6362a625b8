// relief.tangents: the MikkTSpace tangents `relief tangents --dump` prints, as numpy arrays.
#include <sstream>

#include <pybind11/stl.h>

#include "bindings.h"
#include "relief/tools/tangent_tool.h"

namespace relief_python {

namespace {

struct Tangents {
  py::array_t<float> tangent;                             // N x 4: x, y, z, sign
  py::array_t<int32_t> face, corner, mesh, primitive;     // N each
  std::vector<std::string> notes;
};

template <class T, class U>
py::array_t<T> column(const std::vector<U>& values) {
  py::array_t<T> a(py::ssize_t(values.size()));
  auto v = a.template mutable_unchecked<1>();
  for (size_t i = 0; i < values.size(); ++i) v(py::ssize_t(i)) = T(values[i]);
  return a;
}

Tangents tangents(py::object path, py::kwargs kwargs) {
  const std::string file = path_string(path, "path");
  relief::LoadOptions load;
  apply_load_keywords(kwargs, load, "tangents");
  std::ostringstream notes;
  relief::FileTangents t;
  {
    py::gil_scoped_release unlocked;
    t = relief::compute_file_tangents(file, load, notes);
  }
  Tangents r;
  std::vector<float> flat;
  flat.reserve(t.tangents.size() * 4);
  for (const relief::Vec4f& v : t.tangents) flat.insert(flat.end(), {v.x, v.y, v.z, v.w});
  r.tangent = to_numpy(std::move(flat), {py::ssize_t(t.tangents.size()), 4});
  r.face = column<int32_t>(t.face);
  r.corner = column<int32_t>(t.corner);
  r.mesh = column<int32_t>(t.mesh);
  r.primitive = column<int32_t>(t.primitive);
  std::istringstream lines(notes.str());
  for (std::string line; std::getline(lines, line);) r.notes.push_back(line);
  return r;
}

}  // namespace

void bind_tangents(py::module_& m) {
  py::class_<Tangents>(m, "Tangents", "MikkTSpace tangents per face corner, in the file's order (as --dump).")
      .def_readonly("tangent", &Tangents::tangent, "float32 N x 4: tangent x, y, z and sign (+1/-1), bitangent = sign * cross(normal, tangent)")
      .def_readonly("face", &Tangents::face, "int32 N: face index over the whole file (OBJ f lines; glTF triangles primitive by primitive)")
      .def_readonly("corner", &Tangents::corner, "int32 N: corner within its face (0..2, 0..3 for quads)")
      .def_readonly("mesh", &Tangents::mesh, "int32 N: glTF mesh index, -1 for OBJ")
      .def_readonly("primitive", &Tangents::primitive, "int32 N: glTF primitive index within the mesh, -1 for OBJ")
      .def_readonly("notes", &Tangents::notes, "messages about the input (e.g. computed face normals)");
  m.def("tangents", &tangents, py::arg("path"),
        R"(tangents(path, **load_options) -> Tangents

MikkTSpace tangents of a mesh file (.obj, .gltf, .glb), one row per face corner in the order
`relief tangents --dump` prints "face corner tx ty tz sign". OBJ: faces as in the file (quads as
quads, uv as stored); glTF: triangles primitive by primitive in mesh order, v flipped to v up.
Load options: max_image_dimension, max_image_pixels, max_buffer_bytes, max_accessor_count,
max_triangles, allow_external_paths (numbers in the CLI flags' ranges). Raises relief.Error("FILE: problem",
or "--max-...: expected ..., got '...'" for a cap out of range).)");
}

}  // namespace relief_python
