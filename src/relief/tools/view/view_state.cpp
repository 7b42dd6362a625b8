#include "relief/tools/view/view_state.h"

#include <nlohmann/json.hpp>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>

#include "relief/error.h"
#include "relief/options/option_values.h"
#include "relief/shading/shading_normal_mode.h"
#include "relief/tools/view/json_writer.h"

namespace relief {

namespace {

using nlohmann::json;

constexpr const char* kNormalMaps[] = {"on", "off"};
constexpr const char* kConventions[] = {"file", "opengl", "directx"};
constexpr const char* kShadingNormals[] = {"matte", "schussler", "flip", "chiang", "estevez"};
constexpr const char* kAovNames[] = {"beauty", "normal", "geometric_normal", "tangent", "bitangent", "uv", "albedo", "depth"};
constexpr const char* kTonemaps[] = {"clamp", "aces", "reinhard"};

// A value as a message shows it: JSON, cut to keep the message one short line.
std::string shown(const json& v) {
  std::string s = v.dump();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

[[noreturn]] void bad_value(const std::string& field, const std::string& expected, const json& v) {
  throw Error("state: " + field + ": expected " + expected + ", got " + shown(v));
}

template <size_t N>
std::string one_of(const std::string& field, const json& v, const char* const (&names)[N]) {
  std::string list;
  for (size_t i = 0; i < N; ++i) list += (i ? (i + 1 == N ? " or " : ", ") : "") + std::string(names[i]);
  if (v.is_string())
    for (const char* n : names)
      if (v.get_ref<const std::string&>() == n) return n;
  bad_value(field, list, v);
}

// A finite number that is also a finite float.
float finite_float(const std::string& field, const json& v) {
  if (!v.is_number()) bad_value(field, "a number", v);
  const double d = v.get<double>();
  if (!std::isfinite(d) || std::fabs(d) > double(std::numeric_limits<float>::max())) bad_value(field, "a finite number", v);
  return float(d);
}

Vec3f vec3(const std::string& field, const json& v) {
  if (!v.is_array() || v.size() != 3) bad_value(field, "[x, y, z] (three numbers)", v);
  return {finite_float(field, v[0]), finite_float(field, v[1]), finite_float(field, v[2])};
}

// env: the names, or "r,g,b" of three finite numbers >= 0. Never a file: nothing that could name one
// reaches parse_environment.
std::string env_value(const json& v) {
  const char* expected = "scene, sky, white or \"r,g,b\" (three numbers >= 0)";
  if (!v.is_string()) bad_value("env", expected, v);
  const std::string& s = v.get_ref<const std::string&>();
  if (s == "scene" || s == "sky" || s == "white") return s;
  Vec3f c;
  try {
    c = parse_vec3("env", s);
  } catch (const Error&) {
    bad_value("env", expected, v);
  }
  if (!(c.x >= 0 && c.y >= 0 && c.z >= 0)) bad_value("env", expected, v);
  return s;
}

// Nesting deeper than this is refused before parsing (a state is an object of arrays: depth 2).
constexpr int kMaxDepth = 4;
bool nesting_within(const std::string& text, int max_depth) {
  int depth = 0;
  bool in_string = false, escaped = false;
  for (char c : text) {
    if (in_string) {
      if (escaped) escaped = false;
      else if (c == '\\') escaped = true;
      else if (c == '"') in_string = false;
      continue;
    }
    if (c == '"') in_string = true;
    else if (c == '[' || c == '{') {
      if (++depth > max_depth) return false;
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return true;
}

std::string one_line(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  return s;
}

std::string real_text(float v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", double(v));
  return buf;
}

// An argument as a POSIX shell reads it back: bare when it is made of safe characters only,
// otherwise in single quotes (a quote inside becomes '\'').
std::string shell_quote(const std::string& s) {
  bool safe = !s.empty();
  for (char c : s)
    safe &= (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '.' ||
            c == '/' || c == ',' || c == ':' || c == '=' || c == '+' || c == '-' || c == '@' || c == '%';
  if (safe) return s;
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

}  // namespace

std::string vec3_text(Vec3f v) { return real_text(v.x) + "," + real_text(v.y) + "," + real_text(v.z); }

const std::vector<Aov>& view_aovs() {
  static const std::vector<Aov> all = {Aov::Normal, Aov::GeometricNormal, Aov::Tangent, Aov::Bitangent,
                                       Aov::Uv,     Aov::Albedo,          Aov::Depth};
  return all;
}

ViewState initial_view_state(const RenderOptions& o, const Scene& scene, const Camera& camera) {
  ViewState s;
  const Mat4& m = camera.camera_to_world;
  s.look_from = !o.look_from.empty() ? parse_vec3("--look-from", o.look_from) : m.point(Vec3f(0.f));
  if (!o.look_at.empty()) {
    s.look_at = parse_vec3("--look-at", o.look_at);
  } else if (!o.look_from.empty() || !o.up.empty()) {
    s.look_at = scene.bounds().center();  // what job_camera aimed at
  } else {
    // The camera's own axis, to the depth of the scene's centre along it (the point an orbit turns
    // around); 1 unit ahead when the centre is behind the camera.
    const Vec3f forward = normalize(m.vector(Vec3f(0, 0, -1)));
    const Vec3f centre = scene.bounds().empty() ? s.look_from + forward : scene.bounds().center();
    float depth = dot(centre - s.look_from, forward);
    if (!(depth > 1e-4f)) depth = std::max(length(centre - s.look_from), 1.f);
    s.look_at = s.look_from + forward * depth;
  }
  // (With --look-from or --look-at but no --up, job_camera's up is +Y: the same camera again.)
  s.up = !o.up.empty()                              ? parse_vec3("--up", o.up)
         : !o.look_from.empty() || !o.look_at.empty() ? Vec3f(0, 1, 0)
                                                      : normalize(m.vector(Vec3f(0, 1, 0)));
  if (is_black(s.up) || !is_finite(s.up)) s.up = Vec3f(0, 1, 0);
  if (!(length(s.look_at - s.look_from) > 0)) s.look_at = s.look_from + Vec3f(0, 0, -1);
  s.fov = o.fov > 0 ? o.fov : camera.yfov * 180.f / kPi;
  if (!(s.fov > 0 && s.fov < 180)) s.fov = 45;
  s.normal_maps = parse_on_off("--normal-maps", o.normal_maps) ? "on" : "off";
  std::string convention = o.normal_map_convention;
  for (char& c : convention) c = char(std::tolower(static_cast<unsigned char>(c)));
  s.normal_map_convention = convention.empty() ? "file" : convention;
  s.shading_normals = shading_normal_mode_name(parse_shading_normal_mode(o.shading_normals));
  s.spp = o.spp;
  s.exposure = o.exposure;
  s.tonemap = o.tonemap;
  s.aov = "beauty";
  return s;
}

std::string view_state_json(const ViewState& s) {
  JsonWriter w;
  w.begin_object()
      .field("look_from", s.look_from)
      .field("look_at", s.look_at)
      .field("up", s.up)
      .field("fov", s.fov)
      .field("normal_maps", s.normal_maps)
      .field("normal_map_convention", s.normal_map_convention)
      .field("shading_normals", s.shading_normals)
      .field("spp", s.spp)
      .field("env", s.env)
      .field("preview", s.preview)
      .field("aov", s.aov)
      .field("exposure", s.exposure)
      .field("tonemap", s.tonemap)
      .end_object();
  return w.str();
}

void merge_view_state(ViewState& state, const std::string& text) {
  if (!nesting_within(text, kMaxDepth)) throw Error("state: JSON nested deeper than a state is");
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw Error("state: not JSON: " + one_line(e.what()));
  }
  if (!j.is_object()) throw Error("state: expected a JSON object of STATE fields, got " + shown(j));
  ViewState s = state;
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& k = it.key();
    const json& v = it.value();
    if (k == "look_from") s.look_from = vec3(k, v);
    else if (k == "look_at") s.look_at = vec3(k, v);
    else if (k == "up") s.up = vec3(k, v);
    else if (k == "fov") {
      const float f = finite_float(k, v);
      if (!(f > 0 && f < 180)) bad_value(k, "degrees > 0 and < 180", v);
      s.fov = f;
    } else if (k == "normal_maps") s.normal_maps = one_of(k, v, kNormalMaps);
    else if (k == "normal_map_convention") s.normal_map_convention = one_of(k, v, kConventions);
    else if (k == "shading_normals") s.shading_normals = one_of(k, v, kShadingNormals);
    else if (k == "spp") {
      if (!v.is_number_integer() || v.get<int64_t>() < 1 || v.get<int64_t>() > std::numeric_limits<int32_t>::max())
        bad_value(k, "an integer from 1 to 2147483647", v);
      s.spp = int(v.get<int64_t>());
    } else if (k == "env") s.env = env_value(v);
    else if (k == "preview") {
      if (!v.is_boolean()) bad_value(k, "true or false", v);
      s.preview = v.get<bool>();
    } else if (k == "aov") s.aov = one_of(k, v, kAovNames);
    else if (k == "exposure") s.exposure = finite_float(k, v);
    else if (k == "tonemap") s.tonemap = one_of(k, v, kTonemaps);
    else throw Error("state: unknown field " + shown(json(k)));
  }
  if (!(length(s.look_at - s.look_from) > 0)) throw Error("state: look_from and look_at must differ");
  state = s;
}

bool view_restarts(const ViewState& a, const ViewState& b) {
  auto same = [](Vec3f x, Vec3f y) { return x.x == y.x && x.y == y.y && x.z == y.z; };
  return !same(a.look_from, b.look_from) || !same(a.look_at, b.look_at) || !same(a.up, b.up) || a.fov != b.fov ||
         a.normal_maps != b.normal_maps || a.normal_map_convention != b.normal_map_convention ||
         a.shading_normals != b.shading_normals || a.spp != b.spp || a.env != b.env || a.preview != b.preview;
}

RenderOptions view_render_options(const RenderOptions& base, const ViewState& s) {
  RenderOptions o = base;
  o.look_from = vec3_text(s.look_from);
  o.look_at = vec3_text(s.look_at);
  o.up = vec3_text(s.up);
  o.fov = s.fov;
  o.spp = s.spp;
  o.normal_maps = s.normal_maps;
  o.normal_map_convention = s.normal_map_convention == "file" ? "" : s.normal_map_convention;
  o.shading_normals = s.shading_normals;
  o.env = s.env == "scene" ? base.env : s.env == "white" ? "1,1,1" : s.env;
  o.aovs = s.aov == "beauty" ? "" : s.aov;
  o.exposure = s.exposure;
  o.tonemap = s.tonemap;
  return o;
}

std::string view_render_command(const RenderOptions& base, const ViewState& state) {
  const RenderOptions o = view_render_options(base, state);
  const RenderOptions d;  // the defaults
  std::string c = "relief render";
  auto arg = [&](const std::string& flag, const std::string& value) { c += " " + flag + " " + shell_quote(value); };
  if (!o.scene.empty()) c += " " + shell_quote(o.scene);
  if (!o.demo.empty()) arg("--demo", o.demo);
  arg("--width", std::to_string(o.width));
  arg("--height", std::to_string(o.height));
  arg("--spp", std::to_string(o.spp));
  if (o.max_depth != d.max_depth) arg("--max-depth", std::to_string(o.max_depth));
  if (o.seed != d.seed) arg("--seed", std::to_string(o.seed));
  if (o.sampler != d.sampler) arg("--sampler", o.sampler);
  if (!o.camera.empty()) arg("--camera", o.camera);
  arg("--look-from", o.look_from);
  arg("--look-at", o.look_at);
  arg("--up", o.up);
  arg("--fov", real_text(o.fov));
  if (o.normal_maps != d.normal_maps) arg("--normal-maps", o.normal_maps);
  if (!o.normal_map_convention.empty()) arg("--normal-map-convention", o.normal_map_convention);
  if (o.shading_normals != d.shading_normals) arg("--shading-normals", o.shading_normals);
  if (o.terminator_offset != d.terminator_offset) arg("--terminator-offset", o.terminator_offset);
  if (o.normal_map_aa != d.normal_map_aa) arg("--normal-map-aa", o.normal_map_aa);
  if (o.tangents != d.tangents) arg("--tangents", o.tangents);
  if (!o.env.empty()) arg("--env", o.env);
  if (!std::isnan(o.bump_scale)) arg("--bump-scale", real_text(o.bump_scale));
  if (!std::isnan(o.displacement_scale)) arg("--displacement-scale", real_text(o.displacement_scale));
  if (o.displacement_rate != d.displacement_rate) arg("--displacement-rate", real_text(o.displacement_rate));
  if (o.displacement_budget != d.displacement_budget) arg("--displacement-budget", o.displacement_budget);
  if (o.displacement_method != d.displacement_method) arg("--displacement-method", o.displacement_method);
  const LoadOptions& l = o.load;
  const LoadOptions& ld = d.load;
  if (l.max_image_dimension != ld.max_image_dimension) arg("--max-image-dimension", std::to_string(l.max_image_dimension));
  if (l.max_image_pixels != ld.max_image_pixels) arg("--max-image-pixels", std::to_string(l.max_image_pixels));
  if (l.max_buffer_bytes != ld.max_buffer_bytes) arg("--max-buffer-bytes", std::to_string(l.max_buffer_bytes));
  if (l.max_accessor_count != ld.max_accessor_count) arg("--max-accessor-count", std::to_string(l.max_accessor_count));
  if (l.max_triangles != ld.max_triangles) arg("--max-triangles", std::to_string(l.max_triangles));
  if (l.allow_external_paths) c += " --allow-external-paths";
  if (!o.aovs.empty()) arg("--aov", o.aovs);
  if (o.exposure != d.exposure) arg("--exposure", real_text(o.exposure));
  if (o.tonemap != d.tonemap) arg("--tonemap", o.tonemap);
  c += " -o view.png";
  return c;
}

}  // namespace relief
