#include "relief/scene/surfaces_demo.h"

#include <cmath>

#include "relief/scene/demo_scene.h"
#include "relief/scene/mesh_shapes.h"

namespace relief {

float height_domes(float x, float y, int cells) {
  const float cx = (x * cells - std::floor(x * cells)) - 0.5f, cy = (y * cells - std::floor(y * cells)) - 0.5f;
  const float r2 = (cx * cx + cy * cy) / (0.42f * 0.42f);
  // A smooth dome (1 - r²)² : zero slope at its rim, so the height is smooth everywhere.
  return r2 < 1 ? (1 - r2) * (1 - r2) : 0.f;
}

Scene make_surfaces_demo_scene() {
  Scene s;
  s.source = "built-in surfaces demo";
  constexpr int kSize = 512, kCells = 8;
  constexpr float kRadius = 0.6f, kHeight = 0.08f;  // dome height in world units

  Image height(kSize, kSize, 1);
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) height.at(x, y, 0) = height_domes((x + 0.5f) / kSize, (y + 0.5f) / kSize, kCells);
  s.textures.push_back(make_texture(height, TextureRole::Data, "procedural domes (height)"));
  // The same field as a tangent-space normal map. On a UV sphere with the height texture scaled by
  // (1, 0.5) (square cells at the equator) the bump's slope is s·∂h/∂st / (2πr) in both directions
  // at the equator, so the normal map gets strength kHeight / (2πr): the two agree there.
  s.textures.push_back(make_texture(normal_map_from_height(kSize, [](float x, float y) { return height_domes(x, y, kCells); },
                                                          kHeight / (2 * kPi * kRadius)),
                                   TextureRole::Normal, "procedural domes (normal map)"));

  TextureRef tex;
  tex.transform.scale = {1.f, 0.5f};
  Material base;
  base.base_color = {0.75f, 0.42f, 0.2f};
  base.metallic = 0;
  base.roughness = 0.45f;

  auto add = [&](Mesh mesh, Material mat) {
    mesh.material = int(s.materials.size());
    s.materials.push_back(std::move(mat));
    s.meshes.push_back(std::move(mesh));
  };
  const float spacing = 1.55f;
  Material normal_mapped = base;
  normal_mapped.name = "domes: normal map";
  normal_mapped.normal_texture = tex;
  normal_mapped.normal_texture.texture = 1;
  add(make_uv_sphere({-spacing, kRadius + kHeight, 0}, kRadius, 96, 48), normal_mapped);

  Material bumped = base;
  bumped.name = "domes: bump";
  bumped.height_texture = tex;
  bumped.height_texture.texture = 0;
  bumped.bump_scale = bumped.displacement_scale = kHeight;
  bumped.height_midlevel = 0;
  bumped.height_mode = HeightMode::Bump;
  add(make_uv_sphere({0, kRadius + kHeight, 0}, kRadius, 96, 48), bumped);

  Material displaced = bumped;
  displaced.name = "domes: displacement";
  displaced.height_mode = HeightMode::Both;
  add(make_uv_sphere({spacing, kRadius + kHeight, 0}, kRadius, 96, 48), displaced);

  // In front of each sphere a flat tile with the same technique, where the sun's grazing light shows
  // the displaced domes' shadows. The tile is kTile wide with 8×8 domes, so its bump slope is
  // s·∂h/∂st / kTile: the normal map (baked for 2πr) gets normal_scale 2πr / kTile (the scale
  // multiplies the tangent-space slope exactly, its z staying put).
  constexpr float kTile = 1.3f;
  auto tile = [&](float cx, Material mat) {
    Mesh m = make_parametric_mesh(
        [&](float u, float v) { return Vec3f(cx + (u - 0.5f) * kTile, 0.002f, 1.45f + (v - 0.5f) * kTile); }, 4, 4);
    m.name = "tile";
    mat.name += " (tile)";
    mat.normal_texture.transform = mat.height_texture.transform = TextureTransform{};
    mat.normal_scale = 2 * kPi * kRadius / kTile;
    add(std::move(m), mat);
  };
  tile(-spacing, normal_mapped);
  tile(0, bumped);
  tile(spacing, displaced);

  Material floor;
  floor.name = "floor";
  floor.base_color = {0.6f, 0.6f, 0.62f};
  floor.metallic = 0;
  floor.roughness = 0.8f;
  add(make_floor(30.f, 0.f, 1.f), floor);

  PunctualLight sun;
  sun.type = PunctualLight::Type::Directional;
  sun.name = "low sun";
  sun.direction = normalize(Vec3f(0.8f, -0.36f, -0.45f));  // from the front left, about 19° high
  sun.color = {1.f, 0.95f, 0.88f};
  sun.intensity = 3.2f;
  s.lights.push_back(sun);
  s.environment.kind = Environment::Kind::DefaultSky;
  s.environment.source = "default sky";

  Camera cam;
  cam.name = "surfaces";
  cam.yfov = 32.f * kPi / 180.f;
  cam.camera_to_world = Mat4::look_at({0.f, 2.7f, 6.6f}, {0.f, 0.35f, 0.55f}, {0, 1, 0});
  s.cameras.push_back(cam);
  return s;
}

}  // namespace relief
