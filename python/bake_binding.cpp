// relief.bake: `relief bake`'s maps as numpy arrays instead of files.
#include <sstream>

#include <pybind11/stl.h>

#include "bindings.h"

namespace relief_python {

namespace {

struct BakeResult {
  py::array_t<float> normal, object_normal, height;
  py::array_t<uint8_t> miss, covered;
  float scale = 1, midlevel = 0.5f, max_front = 0, max_back = 0;
  uint64_t texels_covered = 0, texels_missed = 0, samples_overlapped = 0;
  std::vector<std::string> log;
};

py::array_t<float> vectors(const std::vector<relief::Vec3f>& v, int size) {
  std::vector<float> flat;
  flat.reserve(v.size() * 3);
  for (const relief::Vec3f& x : v) flat.insert(flat.end(), {x.x, x.y, x.z});
  return to_numpy(std::move(flat), {size, size, 3});
}

py::array_t<uint8_t> mask(const std::vector<uint8_t>& v, int size) {
  py::array_t<uint8_t> a({py::ssize_t(size), py::ssize_t(size)});
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

BakeResult bake(py::object high, py::object low, py::kwargs kwargs) {
  relief::BakeToolOptions o;
  o.high = path_string(high, "high");
  o.low = path_string(low, "low");
  o.quiet = true;
  apply_bake_keywords(kwargs, o);
  std::ostringstream log;
  relief::BakeToolResult r;
  {
    py::gil_scoped_release unlocked;
    r = relief::bake_in_memory(o, log);
  }
  const relief::bake::BakeMaps& m = r.maps;
  BakeResult out;
  out.normal = vectors(m.tangent_normal, m.size);
  if (!m.object_normal.empty()) out.object_normal = vectors(m.object_normal, m.size);
  out.height = to_numpy(std::vector<float>(m.height), {m.size, m.size});
  out.miss = mask(m.miss, m.size);
  out.covered = mask(m.covered, m.size);
  out.scale = r.height.scale;
  out.midlevel = r.height.midlevel;
  out.max_front = m.max_front;
  out.max_back = m.max_back;
  out.texels_covered = m.texels_covered;
  out.texels_missed = m.texels_missed;
  out.samples_overlapped = m.samples_overlapped;
  std::istringstream lines(log.str());
  for (std::string line; std::getline(lines, line);) out.log.push_back(line);
  return out;
}

}  // namespace

void bind_bake(py::module_& m) {
  py::class_<BakeResult>(m, "BakeResult", "The maps of relief.bake, row 0 at the top (v = 0).")
      .def_readonly("normal", &BakeResult::normal, "float32 N x N x 3: unit tangent-space normals in LOW's MikkTSpace frame (+y = bitangent, OpenGL)")
      .def_readonly("object_normal", &BakeResult::object_normal, "float32 N x N x 3 world-space normals (maps='normal,object-normal'), else None")
      .def_readonly("height", &BakeResult::height, "float32 N x N: signed distance from LOW to HIGH along the ray, world units")
      .def_readonly("miss", &BakeResult::miss, "uint8 N x N: 1 where LOW's layout found no HIGH in reach")
      .def_readonly("covered", &BakeResult::covered, "uint8 N x N: 1 inside LOW's UV layout (before padding)")
      .def_readonly("scale", &BakeResult::scale, "height map encoding: distance = (texel - midlevel) * scale")
      .def_readonly("midlevel", &BakeResult::midlevel, "height map encoding (see scale)")
      .def_readonly("max_front", &BakeResult::max_front, "ray reach used outward")
      .def_readonly("max_back", &BakeResult::max_back, "ray reach used inward")
      .def_readonly("texels_covered", &BakeResult::texels_covered)
      .def_readonly("texels_missed", &BakeResult::texels_missed)
      .def_readonly("samples_overlapped", &BakeResult::samples_overlapped, "samples covered by more than one LOW triangle")
      .def_readonly("log", &BakeResult::log, "warnings, as `relief bake` prints them");
  m.def("bake", &bake, py::arg("high"), py::arg("low"),
        "bake(high, low, *, maps='normal', size=1024, uv_set=0, max_front=None, max_back=None, cage=None, samples=1, "
        "padding=16, threads=0, max_...=caps) -> BakeResult\n\n"
        "`relief bake`'s maps of HIGH in LOW's UV layout and MikkTSpace basis, as numpy arrays. Raises relief.Error "
        "(the CLI's one-line message) on bad input.");
}

}  // namespace relief_python
