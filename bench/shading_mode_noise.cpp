#include "shading_mode_noise.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "relief/image/image.h"
#include "relief/render/renderer.h"
#include "relief/scene/mesh_shapes.h"
#include "relief/shading/shading_normal_mode.h"
#include "texture_bench.h"

namespace relief_bench {

using namespace relief;

namespace {

// 8×8 cells, each a hemisphere of the cell's inscribed radius: at (x, y) from the centre in units
// of that radius, n = (x, y, √(1 - x² - y²)) inside, (0, 0, 1) outside; encoded n/2 + 1/2.
Image hemispherical_bump_map(int size) {
  Image img(size, size, 3);
  const int cells = 8;
  const float cell = float(size) / cells;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const float fx = (x + 0.5f) / cell, fy = (y + 0.5f) / cell;
      const float dx = 2.f * (fx - std::floor(fx)) - 1.f, dy = 2.f * (fy - std::floor(fy)) - 1.f;
      const float r2 = dx * dx + dy * dy;
      const Vec3f n = r2 < 1.f ? Vec3f(dx, -dy, std::sqrt(1.f - r2)) : Vec3f(0, 0, 1);
      for (int c = 0; c < 3; ++c) img.at(x, y, c) = 0.5f * n[c] + 0.5f;
    }
  return img;
}

}  // namespace

Scene make_bump_sphere_scene() {
  Scene s;
  s.source = "bench: Lambert sphere, hemispherical bumps, small quad light";
  s.textures.push_back(make_texture(hemispherical_bump_map(512), TextureRole::Normal, "hemispherical bumps"));
  Material m;
  m.name = "lambert 0.8";
  m.base_color = Vec3f(0.8f);
  m.metallic = 0;
  m.roughness = 1;
  m.specular = 0;  // exactly base_color / π on the facet
  m.normal_texture.texture = 0;
  s.materials.push_back(m);
  Mesh sphere = make_uv_sphere({0, 0, 0}, 1.f, 192, 96);
  sphere.material = 0;
  s.meshes.push_back(std::move(sphere));
  Material lamp;
  lamp.name = "light";
  lamp.base_color = Vec3f(0.f);
  lamp.specular = 0;
  lamp.emissive = Vec3f(500.f);
  s.materials.push_back(lamp);
  const Vec3f light_pos{2.f, 2.5f, 2.5f};
  Mesh quad = make_quad(light_pos, normalize(-light_pos), 0.3f);
  quad.material = 1;
  s.meshes.push_back(std::move(quad));
  s.environment.kind = Environment::Kind::None;
  Camera cam;
  cam.name = "front";
  cam.yfov = 40.f * kPi / 180.f;
  cam.camera_to_world = Mat4::look_at({0, 0, 3.6f}, {0, 0, 0}, {0, 1, 0});
  s.cameras.push_back(cam);
  return s;
}

bool run_mode_noise(const std::string& name, const ModeNoiseOptions& o) {
  Scene scene;
  int width = 256, height = 256;
  if (name == "bumpsphere") {
    scene = make_bump_sphere_scene();
  } else if (name == "textured") {
    scene = make_texture_bench_scene(512);
    scene.environment.kind = Environment::Kind::Constant;
    scene.environment.color = Vec3f(1.f);
    Camera cam;
    cam.yfov = 0.7f;
    cam.camera_to_world = Mat4::look_at({0, 1.5f, 5}, {0, 0, 0}, {0, 1, 0});
    scene.cameras.push_back(cam);
    width = 320;
    height = 240;
  } else {
    return false;
  }
  std::printf("%-10s noise per shading-normal mode, %dx%d, %d spp, depth %d, seeds 0 and 9\n", name.c_str(), width,
              height, o.spp, o.depth);
  std::printf("%-10s %-10s %9s %10s %11s %10s %9s\n", "scene", "mode", "mean", "brightest", "noise", "noise/flip",
              "time s");
  struct Row {
    ShadingNormalMode mode;
    double mean, brightest, noise, seconds;
  };
  std::vector<Row> rows;
  // --eff-mode-png also writes NAME_modes.png: flip | schussler | the default, side by side.
  constexpr ShadingNormalMode kCompared[3] = {ShadingNormalMode::Flip, ShadingNormalMode::Schussler, kDefaultShadingNormalMode};
  Image compared[3];
  for (ShadingNormalMode mode : kAllShadingNormalModes) {
    Image img[2];
    double seconds = 0;
    for (int k = 0; k < 2; ++k) {
      RenderSettings s;
      s.width = width;
      s.height = height;
      s.spp = o.spp;
      s.seed = k == 0 ? 0 : 9;
      s.threads = o.threads;
      s.path.max_depth = o.depth;
      s.path.shading.shading_normals = mode;
      s.progress = false;
      RenderStats st;
      img[k] = render(scene, scene.cameras.at(0), s, &st).radiance;
      seconds += st.seconds;
      if (k == 0 && !o.png_dir.empty()) {
        write_png(o.png_dir + "/" + name + "_" + shading_normal_mode_name(mode) + ".png", img[k]);
        for (int c = 0; c < 3; ++c)
          if (mode == kCompared[c]) compared[c] = img[k];
      }
    }
    double sum = 0, sq = 0, brightest = 0;
    const size_t n = img[0].pixels.size();
    for (size_t i = 0; i < n; ++i) {
      sum += double(img[0].pixels[i]) + img[1].pixels[i];
      const double d = double(img[0].pixels[i]) - img[1].pixels[i];
      sq += d * d;
    }
    for (int k = 0; k < 2; ++k)
      for (size_t p = 0; p + 2 < n; p += 3)
        brightest = std::max(brightest, (double(img[k].pixels[p]) + img[k].pixels[p + 1] + img[k].pixels[p + 2]) / 3.0);
    rows.push_back({mode, sum / (2.0 * n), brightest, std::sqrt(sq / n) / std::sqrt(2.0), seconds / 2});
  }
  if (!o.png_dir.empty()) {
    Image strip(3 * width, height, 3);
    for (int c = 0; c < 3; ++c)
      for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x)
          for (int ch = 0; ch < 3; ++ch) strip.at(c * width + x, y, ch) = compared[c].at(x, y, ch);
    write_png(o.png_dir + "/" + name + "_modes.png", strip);
  }
  double flip_noise = 0;
  for (const Row& r : rows)
    if (r.mode == ShadingNormalMode::Flip) flip_noise = r.noise;
  for (const Row& r : rows) {
    const std::string mode = std::string(shading_normal_mode_name(r.mode)) + (r.mode == kDefaultShadingNormalMode ? "*" : "");
    std::printf("%-10s %-10s %9.4f %10.3f %11.5f %10.2f %9.2f\n", name.c_str(), mode.c_str(), r.mean, r.brightest,
                r.noise, flip_noise > 0 ? r.noise / flip_noise : 0.0, r.seconds);
  }
  std::printf("(* = the default; noise = RMSE between the seed-0 and seed-9 renders / sqrt 2; brightest = largest "
              "pixel mean of R,G,B)\n");
  std::fflush(stdout);
  return true;
}

}  // namespace relief_bench
