#include "relief/options/option_values.h"

#include <cmath>
#include <sstream>

#include "relief/error.h"
#include "relief/image/image.h"

namespace relief {

namespace {

bool parse_float(const std::string& s, float* out) {
  try {
    size_t used = 0;
    float v = std::stof(s, &used);
    if (used != s.size() || !std::isfinite(v)) return false;
    *out = v;
    return true;
  } catch (...) {
    return false;
  }
}

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

Vec3f parse_vec3(const std::string& flag, const std::string& text) {
  std::stringstream ss(text);
  std::string part;
  float v[3];
  int n = 0;
  while (std::getline(ss, part, ',')) {
    if (n == 3 || !parse_float(part, &v[n])) throw Error(flag + ": expected x,y,z (three numbers), got '" + text + "'");
    ++n;
  }
  if (n != 3) throw Error(flag + ": expected x,y,z (three numbers), got '" + text + "'");
  return {v[0], v[1], v[2]};
}

bool parse_on_off(const std::string& flag, const std::string& text) {
  std::string t = lower(text);
  if (t == "on" || t == "true" || t == "1") return true;
  if (t == "off" || t == "false" || t == "0") return false;
  throw Error(flag + ": expected on or off, got '" + text + "'");
}

void apply_normal_map_convention(Scene& scene, const std::string& text) {
  if (text.empty()) return;
  const std::string t = lower(text);
  if (t != "opengl" && t != "directx")
    throw Error("--normal-map-convention: expected opengl or directx, got '" + text + "'");
  for (Material& m : scene.materials) {
    m.normal_map_y_down = t == "directx";
    m.normal_map_convention_source = Material::ConventionSource::Override;
  }
}

Environment parse_environment(const std::string& text) {
  Environment env;
  std::string l = lower(text);
  auto ends = [&](const std::string& suf) { return l.size() >= suf.size() && l.compare(l.size() - suf.size(), suf.size(), suf) == 0; };
  // The default sky by name, also for scenes that have lights (`relief view`'s env "sky" as a flag).
  if (l == "sky") {
    env.kind = Environment::Kind::DefaultSky;
    env.source = "default sky";
    return env;
  }
  if (ends(".hdr") || ends(".exr") || ends(".png") || ends(".jpg")) {
    env.kind = Environment::Kind::Map;
    Image img = read_image(text);
    // Keep RGB only; LDR maps are sRGB-encoded and become linear radiance.
    Image rgb(img.width, img.height, 3);
    const bool ldr = img.source_bits <= 16;
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x) {
        Vec3f c = img.rgb(x, y);
        for (int ch = 0; ch < 3; ++ch) {
          float v = ldr ? srgb_to_linear(c[ch]) : c[ch];
          rgb.at(x, y, ch) = std::isfinite(v) && v > 0 ? v : 0.f;
        }
      }
    env.map = std::move(rgb);
    env.source = text;
    return env;
  }
  Vec3f c = parse_vec3("--env", text);
  if (c.x < 0 || c.y < 0 || c.z < 0) throw Error("--env: colour components must not be negative, got '" + text + "'");
  env.kind = Environment::Kind::Constant;
  env.color = c;
  env.source = "constant " + text;
  return env;
}

int find_camera(const Scene& scene, const std::string& text) {
  for (size_t i = 0; i < scene.cameras.size(); ++i)
    if (scene.cameras[i].name == text) return int(i);
  try {
    size_t used = 0;
    int idx = std::stoi(text, &used);
    if (used == text.size() && idx >= 0 && idx < int(scene.cameras.size())) return idx;
  } catch (...) {
  }
  throw Error("--camera: no camera named or numbered '" + text + "' (the scene has " +
              std::to_string(scene.cameras.size()) + ")");
}

void add_default_light_if_unlit(Scene& scene) {
  if (scene.environment.kind != Environment::Kind::None || !scene.lights.empty() || scene.has_emitters()) return;
  scene.environment.kind = Environment::Kind::DefaultSky;
  scene.environment.source = "default sky (the scene has no lights)";
}

}  // namespace relief
