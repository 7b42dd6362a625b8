#include "relief/scene/demo_scene.h"

#include <cmath>

#include "relief/scene/mesh_shapes.h"

namespace relief {

namespace {

float smoothstep(float e0, float e1, float x) {
  float t = std::clamp((x - e0) / (e1 - e0), 0.f, 1.f);
  return t * t * (3 - 2 * t);
}

float fract(float x) { return x - std::floor(x); }

int add_normal_texture(Scene& s, const std::string& name, Image img) {
  s.textures.push_back(make_texture(img, TextureRole::Normal, name));
  return int(s.textures.size()) - 1;
}

}  // namespace

Image normal_map_from_height(int size, const std::function<float(float, float)>& height, float strength) {
  Image img(size, size, 3);
  const float d = 1.f / size;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      float fx = (x + 0.5f) * d, fy = (y + 0.5f) * d;
      float dhdx = (height(fract(fx + d), fy) - height(fract(fx - d + 1), fy)) / (2 * d);
      float dhdy = (height(fx, fract(fy + d)) - height(fx, fract(fy - d + 1))) / (2 * d);
      // Surface z = h; the image's y runs down while tangent-space +Y runs up, so ∂h/∂Y = -∂h/∂y.
      Vec3f n = normalize(Vec3f(-dhdx * strength, dhdy * strength, 1));
      for (int c = 0; c < 3; ++c) img.at(x, y, c) = n[c] * 0.5f + 0.5f;
    }
  return img;
}

float height_bricks(float x, float y) {
  // Four rows of two bricks, every other row shifted by half a brick; bevelled edges, mortar at 0.
  const float rows = 4, cols = 2, mortar = 0.02f, bevel = 0.03f;
  float row = std::floor(y * rows);
  float bx = fract(x * cols + (std::fmod(row, 2.f) == 1 ? 0.5f : 0.f)), by = fract(y * rows);
  float ex = std::min(bx, 1 - bx) / cols, ey = std::min(by, 1 - by) / rows;  // distance to the edge in uv
  float e = std::min(ex, ey);
  return 0.02f * smoothstep(mortar, mortar + bevel, e);
}

float height_rivets(float x, float y) {
  // A grid of 6×6 hemispherical rivets.
  const float cells = 6, radius = 0.3f;
  float cx = fract(x * cells) - 0.5f, cy = fract(y * cells) - 0.5f;
  float r2 = cx * cx + cy * cy;
  return r2 < radius * radius ? std::sqrt(radius * radius - r2) / cells : 0.f;
}

float height_waves(float x, float y) {
  return 0.012f * (std::sin(2 * kPi * (8 * x + 2 * std::sin(2 * kPi * y))) + 0.5f * std::sin(2 * kPi * 6 * y));
}

Scene make_demo_scene() {
  Scene s;
  s.source = "built-in demo";
  const int bricks = add_normal_texture(s, "procedural bricks", normal_map_from_height(512, height_bricks, 1.f));
  const int rivets = add_normal_texture(s, "procedural rivets", normal_map_from_height(512, height_rivets, 1.f));
  const int waves = add_normal_texture(s, "procedural waves", normal_map_from_height(512, height_waves, 1.f));

  auto add = [&](Mesh mesh, Material mat) {
    mesh.material = int(s.materials.size());
    s.materials.push_back(std::move(mat));
    s.meshes.push_back(std::move(mesh));
  };

  Material floor;
  floor.name = "brick floor";
  floor.base_color = {0.55f, 0.32f, 0.24f};
  floor.metallic = 0;
  floor.roughness = 0.7f;
  floor.normal_texture.texture = bricks;
  add(make_floor(4.f, 0.f, 4.f), floor);

  Material gold;
  gold.name = "wavy gold";
  gold.base_color = {1.0f, 0.78f, 0.34f};
  gold.metallic = 1;
  gold.roughness = 0.25f;
  gold.normal_texture.texture = waves;
  add(make_uv_sphere({-0.85f, 0.75f, 0.f}, 0.75f), gold);

  Material paint;
  paint.name = "riveted paint";
  paint.base_color = {0.15f, 0.35f, 0.7f};
  paint.metallic = 0;
  paint.roughness = 0.35f;
  paint.normal_texture.texture = rivets;
  paint.normal_scale = 1.f;
  add(make_torus({1.05f, 0.32f, 0.3f}, 0.6f, 0.3f), paint);

  Material lamp;
  lamp.name = "area light";
  lamp.base_color = {0, 0, 0};
  lamp.metallic = 0;
  lamp.roughness = 1;
  lamp.emissive = {14.f, 12.5f, 11.f};
  add(make_quad({1.5f, 3.5f, 1.5f}, normalize(Vec3f(-0.3f, -1.f, -0.3f)), 1.0f), lamp);

  s.environment.kind = Environment::Kind::DefaultSky;
  s.environment.source = "default sky";

  Camera cam;
  cam.name = "demo";
  cam.yfov = 40.f * kPi / 180.f;
  cam.camera_to_world = Mat4::look_at({0.f, 1.7f, 5.2f}, {0.1f, 0.6f, 0.f}, {0, 1, 0});
  s.cameras.push_back(cam);
  return s;
}

}  // namespace relief
