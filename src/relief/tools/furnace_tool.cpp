#include "relief/tools/furnace_tool.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "relief/scene/demo_scene.h"
#include "relief/scene/mesh_shapes.h"

namespace relief {

namespace {

constexpr float kCameraDistance = 3.5f;
constexpr float kFovDeg = 40.f;

// 8 × 4 bumps: h = A sin(2π·8x) sin(2π·4y), A chosen for a largest slope |∇h| of about 2.5.
float bump_height(float x, float y) {
  const float a = 2.5f / (2.f * kPi * 8.f);
  return a * std::sin(2.f * kPi * 8.f * x) * std::sin(2.f * kPi * 4.f * y);
}

}  // namespace

Scene make_furnace_scene(const FurnaceOptions& o) {
  Scene s;
  s.source = "relief furnace";
  Mesh m = o.shape == FurnaceShape::Sphere ? make_uv_sphere({0, 0, 0}, 1.f, 128, 64)
                                           : make_quad({0, 0, 0}, {0, 0, 1}, 6.f);
  m.material = 0;
  s.meshes.push_back(std::move(m));
  Material mat;
  mat.name = "furnace";
  mat.base_color = Vec3f(1.f);
  if (o.material == FurnaceMaterial::Diffuse) {
    mat.metallic = 0;
    mat.roughness = 1;
    mat.specular = 0;  // pure Lambertian
  } else {
    mat.metallic = 1;  // Schlick with F0 = base colour = 1: F = 1
    mat.roughness = o.roughness;
  }
  if (o.normal_map) {
    s.textures.push_back(make_texture(normal_map_from_height(256, bump_height, 1.f), TextureRole::Normal, "furnace bumps"));
    mat.normal_texture.texture = 0;
  }
  s.materials.push_back(mat);
  s.environment.kind = Environment::Kind::Constant;
  s.environment.color = Vec3f(1.f);
  return s;
}

Camera furnace_camera(const FurnaceOptions& o) {
  Camera c;
  c.yfov = kFovDeg * kPi / 180.f;
  if (o.shape == FurnaceShape::Sphere) c.camera_to_world = Mat4::look_at({0, 0, kCameraDistance}, {0, 0, 0}, {0, 1, 0});
  else c.camera_to_world = Mat4::look_at({0, -2.f, 2.f}, {0, 0, 0}, {0, 1, 0});  // 45° onto the plane
  return c;
}

FurnaceResult summarise_furnace(std::vector<float> values) {
  FurnaceResult r;
  r.pixels = int(values.size());
  if (values.empty()) return r;
  double sum = 0;
  int off = 0;
  for (float v : values) {
    sum += v;
    if (std::fabs(v - 1.f) > 0.02f) ++off;
  }
  r.mean = sum / values.size();
  r.fraction_off = double(off) / values.size();
  r.values = values;
  std::sort(values.begin(), values.end());
  r.min = values.front();
  r.p5 = values[size_t(std::floor(0.05 * double(values.size() - 1)))];
  return r;
}

FurnaceResult run_furnace(const FurnaceOptions& o) {
  const Scene scene = make_furnace_scene(o);
  const Camera cam = furnace_camera(o);
  RenderSettings rs;
  rs.width = rs.height = o.size;
  rs.spp = o.spp;
  rs.seed = o.seed;
  rs.threads = o.threads;
  rs.progress = false;
  rs.path.shading.shading_normals = o.mode;
  RenderStats stats;
  const Film film = render(scene, cam, rs, &stats);
  // The region: pixel centres within kFurnaceRegion of the sphere's silhouette radius (for the
  // plane, which fills the view, the same disc).
  const float half = 0.5f * o.size, tan_half = std::tan(0.5f * kFovDeg * kPi / 180.f);
  const float silhouette = std::tan(std::asin(1.f / kCameraDistance)) / tan_half * half;
  const float radius = kFurnaceRegion * silhouette;
  std::vector<float> values;
  for (int y = 0; y < o.size; ++y)
    for (int x = 0; x < o.size; ++x) {
      const float dx = x + 0.5f - half, dy = y + 0.5f - half;
      if (dx * dx + dy * dy > radius * radius) continue;
      const float v = (film.radiance.at(x, y, 0) + film.radiance.at(x, y, 1) + film.radiance.at(x, y, 2)) / 3.f;
      values.push_back(v);
    }
  FurnaceResult r = summarise_furnace(std::move(values));
  r.stats = stats;
  return r;
}

void print_furnace(const FurnaceOptions& o, const FurnaceResult& r, std::ostream& out) {
  char line[256];
  std::snprintf(line, sizeof line,
                "furnace: %s, %d spp, %dx%d, %d pixels in the central region\n"
                "mean %.4f  p5 %.4f  min %.4f  off>2%% %.1f%%  (%.2f M samples/s)\n",
                shading_normal_mode_name(o.mode), o.spp, o.size, o.size, r.pixels, r.mean, r.p5, r.min,
                100.0 * r.fraction_off, r.stats.seconds > 0 ? r.stats.samples / r.stats.seconds * 1e-6 : 0.0);
  out << line;
}

void run_furnace_all_modes(const FurnaceOptions& options, std::ostream& out) {
  char line[256];
  std::snprintf(line, sizeof line, "furnace: every shading-normal mode, %d spp, %dx%d\n%-22s %7s %7s %7s %8s %10s\n",
                options.spp, options.size, options.size, "mode", "mean", "p5", "min", "off>2%", "M spp/s");
  out << line;
  for (ShadingNormalMode mode : kAllShadingNormalModes) {
    FurnaceOptions o = options;
    o.mode = mode;
    const FurnaceResult r = run_furnace(o);
    const std::string name = std::string(shading_normal_mode_name(mode)) + (mode == kDefaultShadingNormalMode ? " (default)" : "");
    std::snprintf(line, sizeof line, "%-22s %7.4f %7.4f %7.4f %7.1f%% %10.2f\n", name.c_str(), r.mean, r.p5, r.min,
                  100.0 * r.fraction_off, r.stats.seconds > 0 ? r.stats.samples / r.stats.seconds * 1e-6 : 0.0);
    out << line;
  }
}

}  // namespace relief
