// Bump mapping (shading/bump_map.*, applied by render/shading_point.cpp): the sign convention,
// constant heights, agreement with a normal map baked from the same height, normal map + bump.
#include "relief/shading/bump_map.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

#include "relief/render/accel.h"
#include "relief/render/shading_point.h"
#include "relief/render/surface_hit.h"
#include "relief/scene/demo_scene.h"
#include "relief/scene/mesh_shapes.h"

using namespace relief;

namespace {

float angle_deg(Vec3f a, Vec3f b) { return std::acos(std::clamp(dot(normalize(a), normalize(b)), -1.f, 1.f)) * 180.f / kPi; }

// A unit square in z = 0 facing +Z, x = u - 0.5, y = 0.5 - v: T = +X, B = +Y (image up), Lu = Lv = 1.
Scene plane_scene() {
  Scene s;
  Mesh m = make_parametric_mesh([](float u, float v) { return Vec3f(u - 0.5f, 0.5f - v, 0.f); }, 4, 4);
  m.material = 0;
  s.meshes.push_back(std::move(m));
  Material mat;
  mat.metallic = 0;
  s.materials.push_back(mat);
  return s;
}

int add_height_texture(Scene& s, int size, const std::function<float(float, float)>& h) {
  Image img(size, size, 1);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) img.at(x, y, 0) = h((x + 0.5f) / size, (y + 0.5f) / size);
  s.textures.push_back(make_texture(img, TextureRole::Data, "height"));
  return int(s.textures.size()) - 1;
}

// The shading normal (before the viewer repair) where a ray straight down hits the plane at (u, v).
Vec3f shading_normal_at(const Scene& s, const Accel& accel, float u, float v) {
  Ray ray{{u - 0.5f, 0.5f - v, 1.f}, {0, 0, -1}};
  RayHit rh = accel.intersect(ray);
  EXPECT_TRUE(rh.hit);
  SurfaceHit hit = make_surface_hit(s, ray, rh);
  return make_shading_point(s, hit, -ray.dir, ShadingOptions{}).normal_aov;
}

}  // namespace

TEST(BumpMap, TangentSpaceNormalTiltsAgainstTheSlope) {
  // Height rising along +u: the normal tilts toward -T; rising up the image (+v_up): toward -B.
  Vec3f n = bump_tangent_space_normal({2.f, 0.f}, {1.f, 1.f}, 0.1f);
  EXPECT_NEAR(n.x, -0.2f / std::sqrt(1.04f), 1e-6f);
  EXPECT_FLOAT_EQ(n.y, 0.f);
  n = bump_tangent_space_normal({0.f, 3.f}, {2.f, 0.5f}, 0.1f);  // slope = s·hv/Lv = 0.6
  EXPECT_NEAR(n.y, -0.6f / std::sqrt(1.36f), 1e-6f);
  EXPECT_EQ(bump_tangent_space_normal({1.f, 1.f}, {0.f, 1.f}, 1.f), Vec3f(0, 0, 1));  // no UV area
}

TEST(BumpMap, HeightGradientIsPerMeshUvAndFollowsTheTextureTransform) {
  Scene s;
  const int t = add_height_texture(s, 64, [](float x, float y) { return 0.25f * x + 0.5f * y; });
  TextureRef ref;
  ref.texture = t;
  Vec2f g = height_gradient(s.textures[t], ref, {0.4f, 0.6f});
  EXPECT_NEAR(g.x, 0.25f, 1e-4f);
  EXPECT_NEAR(g.y, -0.5f, 1e-4f);  // v_up = 1 - v
  ref.transform.scale = {0.5f, 0.5f};  // texture stretched twice: half the slope per mesh UV
  g = height_gradient(s.textures[t], ref, {0.4f, 0.6f});
  EXPECT_NEAR(g.x, 0.125f, 1e-4f);
  EXPECT_NEAR(g.y, -0.25f, 1e-4f);
}

TEST(BumpMap, RampTiltsTheShadingNormalTowardMinusTangent) {
  Scene s = plane_scene();
  // h = u across the image (clamped so the central differences stay on the ramp).
  s.materials[0].height_texture.texture = add_height_texture(s, 64, [](float x, float) { return x; });
  s.textures[0].wrap_s = s.textures[0].wrap_t = Wrap::ClampToEdge;
  s.materials[0].bump_scale = 0.1f;
  Accel accel(s);
  for (float u : {0.3f, 0.5f, 0.7f}) {
    Vec3f n = shading_normal_at(s, accel, u, 0.5f);
    EXPECT_LT(n.x, 0.f) << "rising along +u must tilt toward -T = -X";
    EXPECT_NEAR(n.y, 0.f, 1e-5f);
    EXPECT_NEAR(angle_deg(n, {0, 0, 1}), std::atan(0.1f) * 180.f / kPi, 0.01f);
  }
  // The same ramp up the image (h = 1 - v = v_up) tilts toward -B = -Y.
  Image ramp(64, 64, 1);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) ramp.at(x, y, 0) = 1 - (y + 0.5f) / 64;
  s.textures[0] = make_texture(ramp, TextureRole::Data, "ramp");
  s.textures[0].wrap_s = s.textures[0].wrap_t = Wrap::ClampToEdge;
  Vec3f n = shading_normal_at(s, accel, 0.5f, 0.5f);
  EXPECT_LT(n.y, 0.f);
  EXPECT_NEAR(n.x, 0.f, 1e-5f);
}

TEST(BumpMap, ConstantHeightChangesNothing) {
  Scene s = plane_scene();
  Accel accel(s);
  const Vec3f plain = shading_normal_at(s, accel, 0.37f, 0.61f);
  s.materials[0].height_texture.texture = add_height_texture(s, 16, [](float, float) { return 0.7f; });
  s.materials[0].bump_scale = 5.f;
  EXPECT_EQ(shading_normal_at(s, accel, 0.37f, 0.61f), plain);
  // Also on top of a normal map: the normal-mapped normal is unchanged.
  Image nm_img(4, 4, 3);
  const Vec3f tilted = normalize(Vec3f(0.3f, -0.2f, 1.f));
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x)
      for (int c = 0; c < 3; ++c) nm_img.at(x, y, c) = tilted[c] * 0.5f + 0.5f;
  s.textures.push_back(make_texture(nm_img, TextureRole::Normal, "tilted"));
  s.materials[0].normal_texture.texture = int(s.textures.size()) - 1;
  const Vec3f with_bump = shading_normal_at(s, accel, 0.37f, 0.61f);
  s.materials[0].height_texture = TextureRef{};
  EXPECT_LT(angle_deg(with_bump, shading_normal_at(s, accel, 0.37f, 0.61f)), 1e-3f);
}

TEST(BumpMap, NormalMapAndBumpCombine) {
  // Normal map first, then the bump in the normal-mapped frame: a ramp along +u tilts the
  // normal-mapped normal further toward -T, by the bump's angle.
  Scene s = plane_scene();
  Image nm_img(4, 4, 3);
  const Vec3f tilted = normalize(Vec3f(0.f, 0.3f, 1.f));
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x)
      for (int c = 0; c < 3; ++c) nm_img.at(x, y, c) = tilted[c] * 0.5f + 0.5f;
  s.textures.push_back(make_texture(nm_img, TextureRole::Normal, "tilted"));
  s.materials[0].normal_texture.texture = 0;
  Accel accel(s);
  const Vec3f mapped = shading_normal_at(s, accel, 0.5f, 0.5f);
  EXPECT_NEAR(angle_deg(mapped, tilted), 0.f, 0.1f);
  s.materials[0].height_texture.texture = add_height_texture(s, 64, [](float x, float) { return x; });
  s.textures[1].wrap_s = s.textures[1].wrap_t = Wrap::ClampToEdge;
  s.materials[0].bump_scale = 0.2f;
  const Vec3f both = shading_normal_at(s, accel, 0.5f, 0.5f);
  EXPECT_LT(both.x, -0.1f);
  EXPECT_NEAR(angle_deg(both, mapped), std::atan(0.2f) * 180.f / kPi, 0.05f);
}

TEST(BumpMap, AgreesWithANormalMapBakedFromTheSameHeight) {
  // normal_map_from_height bakes (-s·∂h/∂x, s·∂h/∂y_down, 1) per texel; on the unit plane
  // (Lu = Lv = 1) the bump with scale s is the same surface. Where the height is smooth (the demo's
  // waves: 32+ texels per period at 256²) the two shading normals agree within 2°.
  auto waves = [](float x, float y) { return height_waves(x, y); };
  const float strength = 1.f;
  Scene s = plane_scene();
  s.textures.push_back(make_texture(normal_map_from_height(256, waves, strength), TextureRole::Normal, "baked"));
  const int height = add_height_texture(s, 256, waves);
  Accel accel(s);
  auto normals = [&](bool bump, float scale) {
    s.materials[0].normal_texture = TextureRef{};
    s.materials[0].height_texture = TextureRef{};
    if (bump) s.materials[0].height_texture.texture = height;
    else s.materials[0].normal_texture.texture = 0;
    s.materials[0].bump_scale = scale;
    std::mt19937 rng(7);  // fixed seed
    std::uniform_real_distribution<float> d(0.02f, 0.98f);
    std::vector<Vec3f> out;
    for (int i = 0; i < 2000; ++i) {
      float u = d(rng), v = d(rng);
      out.push_back(shading_normal_at(s, accel, u, v));
    }
    return out;
  };
  const std::vector<Vec3f> baked = normals(false, 0), bumped = normals(true, strength);
  float worst = 0, mean_tilt = 0;
  for (size_t i = 0; i < baked.size(); ++i) {
    worst = std::max(worst, angle_deg(baked[i], bumped[i]));
    mean_tilt += angle_deg(baked[i], {0, 0, 1}) / baked.size();
  }
  EXPECT_LT(worst, 2.f) << "worst " << worst << " mean tilt " << mean_tilt;
  EXPECT_GT(mean_tilt, 10.f);  // the comparison is not between two flat normals
  // Negative control: the opposite sign convention is far off.
  const std::vector<Vec3f> flipped = normals(true, -strength);
  float flipped_worst = 0;
  for (size_t i = 0; i < baked.size(); ++i) flipped_worst = std::max(flipped_worst, angle_deg(baked[i], flipped[i]));
  EXPECT_GT(flipped_worst, 20.f) << flipped_worst;  // measured: 0.61° agreeing, 103° flipped
}
