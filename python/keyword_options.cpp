// relief.render's keyword arguments: one per `relief render` flag, the flag's name with '_' for '-'
// (--aov is `aov`, -o is `output`), so the CLI's help describes them. Values are checked for type
// here, numbers also for their flag's range (options/numeric_flags.h, the table the CLI parses
// them with: the same relief.Error message); names and the rest are checked by prepare_render_job,
// the CLI's own code.
#include <algorithm>
#include <functional>
#include <map>

#include "bindings.h"
#include "relief/options/numeric_flags.h"

namespace relief_python {

namespace {

std::string type_name(py::handle v) { return py::str(py::type::handle_of(v).attr("__name__")); }

[[noreturn]] void wrong_type(const std::string& name, const char* expected, py::handle v) {
  throw py::type_error(name + ": expected " + expected + ", got " + type_name(v));
}

// The flag a keyword stands for: max_depth -> --max-depth.
std::string flag_of(const std::string& keyword) {
  std::string flag = "--" + keyword;
  std::replace(flag.begin(), flag.end(), '_', '-');
  return flag;
}

// Python's bool is an int; a flag given True where a number is meant is a mistake, so refuse it.
// The value must be in its flag's range (relief.Error, the value as Python writes it), which the
// field's type T holds (numeric_flags.h checks that wherever the CLI or prepare_render_job set it).
template <class T>
T as_integer(py::handle v, const std::string& name) {
  if (!py::isinstance<py::int_>(v) || py::isinstance<py::bool_>(v)) wrong_type(name, "int", v);
  const std::string flag = flag_of(name), shown = py::str(v);
  int overflow = 0;
  const long long x = PyLong_AsLongLongAndOverflow(v.ptr(), &overflow);
  if (x == -1 && PyErr_Occurred()) throw py::error_already_set();
  if (overflow != 0) relief::reject_numeric_flag(relief::numeric_flag(flag), shown);  // past int64: past every range
  return T(relief::check_integer_flag(flag, int64_t(x), shown));
}

// An int is taken as a real too; one too large for a double is out of every range.
template <class T>
T as_real(py::handle v, const std::string& name) {
  if (py::isinstance<py::bool_>(v) || !(py::isinstance<py::float_>(v) || py::isinstance<py::int_>(v)))
    wrong_type(name, "float", v);
  const std::string flag = flag_of(name), shown = py::str(v);
  double d = PyFloat_AsDouble(v.ptr());
  if (d == -1.0 && PyErr_Occurred()) {
    if (!PyErr_ExceptionMatches(PyExc_OverflowError)) throw py::error_already_set();
    PyErr_Clear();
    d = NAN;
  }
  return T(relief::check_real_flag(flag, d, std::is_same_v<T, float>, shown));
}

bool as_bool(py::handle v, const std::string& name) {
  if (!py::isinstance<py::bool_>(v)) wrong_type(name, "bool", v);
  return v.cast<bool>();
}

std::string as_string(py::handle v, const std::string& name) {
  if (!py::isinstance<py::str>(v)) wrong_type(name, "str", v);
  return v.cast<std::string>();
}

// --aov takes "normal,uv"; from Python also ["normal", "uv"].
std::string as_name_list(py::handle v, const std::string& name) {
  if (py::isinstance<py::str>(v)) return v.cast<std::string>();
  if (!py::isinstance<py::list>(v) && !py::isinstance<py::tuple>(v)) wrong_type(name, "str or list of str", v);
  std::string joined;
  for (py::handle item : v) {
    if (!joined.empty()) joined += ',';
    joined += as_string(item, name);
  }
  return joined;
}

template <class Target>
using Setter = std::function<void(Target&, py::handle, const std::string&)>;

template <class Target, class Field>
Setter<Target> integer(Field Target::*field) {
  return [field](Target& t, py::handle v, const std::string& n) { t.*field = as_integer<Field>(v, n); };
}
template <class Target, class Field>
Setter<Target> real(Field Target::*field) {
  return [field](Target& t, py::handle v, const std::string& n) { t.*field = as_real<Field>(v, n); };
}
template <class Target>
Setter<Target> text(std::string Target::*field) {
  return [field](Target& t, py::handle v, const std::string& n) { t.*field = as_string(v, n); };
}
template <class Target>
Setter<Target> path(std::string Target::*field) {
  return [field](Target& t, py::handle v, const std::string& n) { t.*field = path_string(v, n.c_str()); };
}
template <class Target>
Setter<Target> flag(bool Target::*field) {
  return [field](Target& t, py::handle v, const std::string& n) { t.*field = as_bool(v, n); };
}

using relief::LoadOptions;
using relief::RenderOptions;

const std::map<std::string, Setter<LoadOptions>>& load_setters() {
  static const std::map<std::string, Setter<LoadOptions>> table = {
      {"max_image_dimension", integer(&LoadOptions::max_image_dimension)},
      {"max_image_pixels", integer(&LoadOptions::max_image_pixels)},
      {"max_buffer_bytes", integer(&LoadOptions::max_buffer_bytes)},
      {"max_accessor_count", integer(&LoadOptions::max_accessor_count)},
      {"max_triangles", integer(&LoadOptions::max_triangles)},
      {"allow_external_paths", flag(&LoadOptions::allow_external_paths)},
      {"variant", text(&LoadOptions::variant)},
  };
  return table;
}

const std::map<std::string, Setter<RenderOptions>>& render_setters() {
  static const std::map<std::string, Setter<RenderOptions>> table = {
      {"demo", text(&RenderOptions::demo)},
      {"width", integer(&RenderOptions::width)},
      {"height", integer(&RenderOptions::height)},
      {"spp", integer(&RenderOptions::spp)},
      {"noise_threshold", real(&RenderOptions::noise_threshold)},
      {"min_spp", integer(&RenderOptions::min_spp)},
      {"max_depth", integer(&RenderOptions::max_depth)},
      {"threads", integer(&RenderOptions::threads)},
      {"seed", integer(&RenderOptions::seed)},
      {"env", path(&RenderOptions::env)},
      {"camera", text(&RenderOptions::camera)},
      {"look_from", text(&RenderOptions::look_from)},
      {"look_at", text(&RenderOptions::look_at)},
      {"up", text(&RenderOptions::up)},
      {"normal_maps", text(&RenderOptions::normal_maps)},
      {"normal_map_aa", text(&RenderOptions::normal_map_aa)},
      {"normal_map_convention", text(&RenderOptions::normal_map_convention)},
      {"aov", [](RenderOptions& o, py::handle v, const std::string& n) { o.aovs = as_name_list(v, n); }},
      {"tangents", text(&RenderOptions::tangents)},
      {"sampler", text(&RenderOptions::sampler)},
      {"shading_normals", text(&RenderOptions::shading_normals)},
      {"terminator_offset", text(&RenderOptions::terminator_offset)},
      {"fov", real(&RenderOptions::fov)},
      {"bump_scale", real(&RenderOptions::bump_scale)},
      {"displacement_scale", real(&RenderOptions::displacement_scale)},
      {"displacement_rate", real(&RenderOptions::displacement_rate)},
      {"displacement_budget", text(&RenderOptions::displacement_budget)},
      {"displacement_method", text(&RenderOptions::displacement_method)},
      {"bvh_quality", text(&RenderOptions::bvh_quality)},
      {"exposure", real(&RenderOptions::exposure)},
      {"tonemap", text(&RenderOptions::tonemap)},
      {"quiet", flag(&RenderOptions::quiet)},
  };
  return table;
}

const std::map<std::string, Setter<RenderKeywords>>& output_setters() {
  static const std::map<std::string, Setter<RenderKeywords>> table = {
      {"output", path(&RenderKeywords::output)},
      {"checkpoint", [](RenderKeywords& k, py::handle v, const std::string& n) { k.checkpoint.checkpoint = path_string(v, n.c_str()); }},
      {"resume", [](RenderKeywords& k, py::handle v, const std::string& n) { k.checkpoint.resume = path_string(v, n.c_str()); }},
      {"checkpoint_every", [](RenderKeywords& k, py::handle v, const std::string& n) {
         k.checkpoint.checkpoint_every = as_real<double>(v, n);
       }},
  };
  return table;
}

// relief.bake's keywords: `relief bake`'s flags with '_' for '-' (high, low and the output files
// are not keywords: relief.bake returns the maps instead of writing them).
const std::map<std::string, Setter<relief::BakeToolOptions>>& bake_setters() {
  using relief::BakeToolOptions;
  static const std::map<std::string, Setter<BakeToolOptions>> table = {
      {"maps", [](BakeToolOptions& o, py::handle v, const std::string& n) { o.maps = as_name_list(v, n); }},
      {"size", [](BakeToolOptions& o, py::handle v, const std::string& n) { o.settings.size = as_integer<int>(v, n); }},
      {"uv_set", [](BakeToolOptions& o, py::handle v, const std::string& n) { o.settings.uv_set = as_integer<int>(v, n); }},
      {"max_front", [](BakeToolOptions& o, py::handle v, const std::string& n) { o.max_front = as_real<double>(v, n); }},
      {"max_back", [](BakeToolOptions& o, py::handle v, const std::string& n) { o.max_back = as_real<double>(v, n); }},
      {"samples", [](BakeToolOptions& o, py::handle v, const std::string& n) { o.settings.samples = as_integer<int>(v, n); }},
      {"padding", [](BakeToolOptions& o, py::handle v, const std::string& n) { o.settings.padding = as_integer<int>(v, n); }},
      {"threads", [](BakeToolOptions& o, py::handle v, const std::string& n) { o.settings.threads = as_integer<int>(v, n); }},
      {"cage", [](BakeToolOptions& o, py::handle v, const std::string& n) { o.cage = path_string(v, n.c_str()); }},
      {"quiet", flag(&BakeToolOptions::quiet)},
  };
  return table;
}

template <class Target>
bool apply(const std::map<std::string, Setter<Target>>& table, Target& target, const std::string& name, py::handle v) {
  auto it = table.find(name);
  if (it == table.end()) return false;
  it->second(target, v, name);
  return true;
}

[[noreturn]] void unknown_keyword(const char* function, const std::string& name) {
  throw py::type_error(std::string(function) + "() got an unexpected keyword argument '" + name + "'");
}

}  // namespace

std::string path_string(py::handle value, const char* what) {
  if (!py::isinstance<py::str>(value) && !py::hasattr(value, "__fspath__")) wrong_type(what, "str or os.PathLike", value);
  py::object fspath = py::module_::import("os").attr("fspath")(value);
  if (!py::isinstance<py::str>(fspath)) wrong_type(what, "str or os.PathLike", value);
  return fspath.cast<std::string>();
}

void apply_render_keywords(const py::kwargs& kwargs, RenderKeywords& target) {
  for (auto [key, value] : kwargs) {
    const std::string name = key.cast<std::string>();
    if (!apply(render_setters(), target.options, name, value) && !apply(load_setters(), target.options.load, name, value) &&
        !apply(output_setters(), target, name, value))
      unknown_keyword("render", name);
  }
}

void apply_load_keywords(const py::kwargs& kwargs, LoadOptions& target, const char* function) {
  for (auto [key, value] : kwargs) {
    const std::string name = key.cast<std::string>();
    if (!apply(load_setters(), target, name, value)) unknown_keyword(function, name);
  }
}

void apply_bake_keywords(const py::kwargs& kwargs, relief::BakeToolOptions& target) {
  for (auto [key, value] : kwargs) {
    const std::string name = key.cast<std::string>();
    if (!apply(bake_setters(), target, name, value) && !apply(load_setters(), target.load, name, value))
      unknown_keyword("bake", name);
  }
}

}  // namespace relief_python
