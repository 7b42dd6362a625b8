// Layered glTF materials from Material to image: the shading point's clearcoat and sheen fields
// (render/shading_point.cpp: factors × textures, the coat normal map decoded in the same tangent
// frame as the base normal map, on both return paths of make_shading_point), and renders: a coat
// brightens the highlight by what the layered BSDF says, a layered sphere under a sky has no NaN.
// (Materials without layers rendering bit-identically to before is what the existing render tests
// check: the layered path is taken only where BsdfLayers::any().)
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "relief/mesh/mesh_tangents.h"
#include "relief/render/accel.h"
#include "relief/render/renderer.h"
#include "relief/render/shading_point.h"
#include "relief/render/surface_hit.h"
#include "relief/scene/demo_scene.h"
#include "relief/scene/mesh_shapes.h"
#include "relief/shading/surface_bsdf.h"
#include "test_support.h"

using namespace relief;

namespace {

// A constant tangent-space normal tilted by `tilt` toward the tangent (+x).
Image tilted_map(float tilt) {
  Image map(4, 4, 3);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) {
      map.at(x, y, 0) = 0.5f + 0.5f * std::sin(tilt);
      map.at(x, y, 1) = 0.5f;
      map.at(x, y, 2) = 0.5f + 0.5f * std::cos(tilt);
    }
  return map;
}

Image constant_rgba(Vec4f v) {
  Image img(2, 2, 4);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 2; ++x)
    {
      img.at(x, y, 0) = v.x;
      img.at(x, y, 1) = v.y;
      img.at(x, y, 2) = v.z;
      img.at(x, y, 3) = v.w;
    }
  return img;
}

// The shading point near the centre of a plane facing +z, seen at a slant from above (or below).
ShadingPoint centre_point(Scene scene, ShadingNormalMode mode, bool from_below = false) {
  prepare_tangents(scene, TangentSource::File);
  Accel accel(scene);
  const Vec3f from{0.3f, 0.2f, from_below ? -2.f : 2.f};
  const Ray r{from, normalize(Vec3f(0.11f, 0.07f, 0) - from), INFINITY};  // off the quad's diagonal
  const RayHit rh = accel.intersect(r);
  EXPECT_TRUE(rh.hit);
  ShadingOptions so;
  so.shading_normals = mode;
  return make_shading_point(scene, make_surface_hit(scene, r, rh), -r.dir, so);
}

Scene plane_scene(const Material& m) {
  Scene scene;
  scene.materials.push_back(m);
  Mesh plane = make_quad({0, 0, 0}, {0, 0, 1}, 4.f);
  plane.material = 0;
  scene.meshes.push_back(std::move(plane));
  return scene;
}

}  // namespace

// The coat's normal map uses the base normal map's tangent frame: with the same texture for both,
// the coat normal is the base's shading normal (flip: the frame's z; matte: the facet ωp); without
// a coat normal texture it is the interpolated normal; factors multiply their textures' channels.
TEST(LayeredMaterial, ShadingPointLayersAndCoatNormalFrame) {
  const float tilt = 0.5f;
  Material m = test::diffuse_material(Vec3f(0.5f));
  m.normal_texture.texture = 0;
  m.clearcoat.factor = 0.8f;
  m.clearcoat.texture.texture = 1;  // R = 0.5
  m.clearcoat.roughness = 0.6f;
  m.clearcoat.roughness_texture.texture = 1;  // G = 0.25
  m.sheen.color = {1.f, 0.5f, 0.25f};
  m.sheen.color_texture.texture = 1;  // RGB = (0.5, 0.25, 1)
  m.sheen.roughness = 0.9f;
  m.sheen.roughness_texture.texture = 1;  // A = 0.5
  m.double_sided = true;
  for (ShadingNormalMode mode : {ShadingNormalMode::Flip, ShadingNormalMode::Matte})
    for (bool below : {false, true})
      for (bool coat_map : {true, false}) {
        Scene scene = plane_scene(m);
        scene.textures.push_back(make_texture(tilted_map(tilt), TextureRole::Normal, "tilted"));
        scene.textures.push_back(make_texture(constant_rgba({0.5f, 0.25f, 1.f, 0.5f}), TextureRole::Data, "factors"));
        if (coat_map) scene.materials[0].clearcoat.normal_texture.texture = 0;
        // From below (the back face of a double-sided material) the whole frame is reversed, the
        // coat's with it: the coat normal stays on the viewer's side.
        const ShadingPoint sp = centre_point(scene, mode, below);
        const BsdfLayers& l = sp.bsdf.layers;
        EXPECT_NEAR(l.clearcoat.weight, 0.4f, 1e-5f);
        EXPECT_NEAR(l.clearcoat.roughness, 0.15f, 1e-5f);
        EXPECT_NEAR(l.sheen.color.x, 0.5f, 1e-5f);
        EXPECT_NEAR(l.sheen.color.y, 0.125f, 1e-5f);
        EXPECT_NEAR(l.sheen.color.z, 0.25f, 1e-5f);
        EXPECT_NEAR(l.sheen.roughness, 0.45f, 1e-5f);
        const Vec3f base_normal = uses_microsurface(mode) ? sp.normals.micro.wp : Vec3f(0, 0, 1);
        // The interpolated normal in the local frame: the plane's normal, turned to the viewer.
        const Vec3f interpolated = sp.frame.to_local(Vec3f(0, 0, below ? -1.f : 1.f));
        const Vec3f expect = coat_map ? base_normal : interpolated;
        EXPECT_NEAR(l.clearcoat.normal.x, expect.x, 1e-4f) << shading_normal_mode_name(mode) << " map " << coat_map << " below " << below;
        EXPECT_NEAR(l.clearcoat.normal.y, expect.y, 1e-4f);
        EXPECT_NEAR(l.clearcoat.normal.z, expect.z, 1e-4f);
        // And the map really tilts it: the coat normal is tilted by `tilt` from the interpolated one.
        EXPECT_NEAR(std::acos(std::min(1.f, dot(l.clearcoat.normal, interpolated))), coat_map ? tilt : 0.f, 2e-3f);
        EXPECT_GT(l.clearcoat.normal.z, 0.5f);
      }
  // A material without layers: nothing set, the plain path.
  Scene plain = plane_scene(test::diffuse_material(Vec3f(0.5f)));
  EXPECT_FALSE(centre_point(plain, ShadingNormalMode::Matte).bsdf.layers.any());
  EXPECT_FALSE(centre_point(plain, ShadingNormalMode::Flip).bsdf.layers.any());
}

// A rough diffuse plane under a small light, seen at the light's mirror angle: a clearcoat adds its
// highlight. The centre pixel is Le Ω f(ωo, ωi) cos θi with the layered BSDF's own f (Ω = A/d², the
// light small against the coat lobe: roughness 0.3, α = 0.09 rad, the light 0.025 rad wide);
// 64 spp of light sampling leave under 2% noise; the light's extent changes f by a few %: 8%.
TEST(LayeredMaterial, ClearcoatBrightensTheHighlight) {
  const Vec3f to_light = normalize(Vec3f(0.5f, 0.f, 1.f)), to_camera = normalize(Vec3f(-0.5f, 0.f, 1.f));
  const float light_size = 0.05f, light_distance = 2.f, le = 500.f;
  double centre[2] = {0, 0}, exact[2] = {0, 0};
  for (int k = 0; k < 2; ++k) {
    Material m = test::diffuse_material(Vec3f(0.3f));
    if (k == 1) {
      m.clearcoat.factor = 1.f;
      m.clearcoat.roughness = 0.3f;
    }
    Scene scene = plane_scene(m);
    scene.materials.push_back(test::emitter_material(Vec3f(le)));
    Mesh light = make_quad(to_light * light_distance, -to_light, light_size);
    light.material = 1;
    scene.meshes.push_back(std::move(light));
    scene.environment.kind = Environment::Kind::None;
    Camera cam;
    cam.yfov = 2.f * kPi / 180.f;
    cam.camera_to_world = Mat4::look_at(to_camera * 2.f, {0, 0, 0}, {0, 1, 0});
    RenderSettings rs;
    rs.width = rs.height = 8;
    rs.spp = 64;
    rs.progress = false;
    rs.path.max_depth = 1;
    const Film film = render(scene, cam, rs);
    for (int y = 3; y <= 4; ++y)
      for (int x = 3; x <= 4; ++x) centre[k] += film.radiance.at(x, y, 1) / 4;
    BsdfParams p;
    p.base_color = Vec3f(0.3f);
    p.metallic = 0;
    p.roughness = 1;
    p.specular = 0;
    if (k == 1) p.layers.clearcoat = ClearcoatParams{1.f, 0.3f, {0, 0, 1}};
    float pdf;
    const Vec3f f = surface_bsdf_eval_pdf(p, ShadingNormalModel{}, to_camera, to_light, &pdf);
    exact[k] = le * light_size * light_size / (light_distance * light_distance) * f.y * to_light.z;
  }
  std::printf("centre pixel: base %.4f (exact %.4f), coated %.4f (exact %.4f)\n", centre[0], exact[0], centre[1], exact[1]);
  EXPECT_NEAR(centre[0], exact[0], 0.08 * exact[0]);
  EXPECT_NEAR(centre[1], exact[1], 0.08 * exact[1]);
  EXPECT_GT(centre[1], 3.0 * centre[0]);
}

// A coated, sheened, normal-mapped sphere under a white sky in every shading-normal mode: every
// pixel finite, none above 1 (a convex object under radiance 1 shows its albedo, ≤ 1 for this white
// base), the sphere's centre not black.
TEST(LayeredMaterial, LayeredSphereUnderSkyIsFiniteAndAtMostOne) {
  for (ShadingNormalMode mode : kAllShadingNormalModes) {
    Scene scene;
    Material m = test::diffuse_material(Vec3f(1.f));
    m.normal_texture.texture = 0;
    m.clearcoat.factor = 1.f;
    m.clearcoat.roughness = 0.4f;
    m.sheen.color = Vec3f(1.f);
    m.sheen.roughness = 0.5f;
    scene.materials.push_back(m);
    scene.textures.push_back(make_texture(normal_map_from_height(64, [](float x, float y) {
      return 0.02f * std::sin(6.2832f * 4 * x) * std::sin(6.2832f * 2 * y); }, 1.f), TextureRole::Normal, "bumps"));
    Mesh sphere = make_uv_sphere({0, 0, 0}, 1.f, 64, 32);
    sphere.material = 0;
    scene.meshes.push_back(std::move(sphere));
    scene.environment.kind = Environment::Kind::Constant;
    scene.environment.color = Vec3f(1.f);
    Camera cam;
    cam.yfov = 40.f * kPi / 180.f;
    cam.camera_to_world = Mat4::look_at({0, 0, 3.5f}, {0, 0, 0}, {0, 1, 0});
    RenderSettings rs;
    rs.width = rs.height = 32;
    rs.spp = 64;
    rs.progress = false;
    rs.path.shading.shading_normals = mode;
    const Film film = render(scene, cam, rs);
    double brightest = 0, mean_centre = 0;
    for (int y = 0; y < 32; ++y)
      for (int x = 0; x < 32; ++x)
        for (int c = 0; c < 3; ++c) {
          const float v = film.radiance.at(x, y, c);
          ASSERT_TRUE(std::isfinite(v)) << shading_normal_mode_name(mode);
          brightest = std::max(brightest, double(v));
          if (x >= 14 && x < 18 && y >= 14 && y < 18) mean_centre += v / 48.0;
        }
    std::printf("%s: brightest %.4f, centre %.4f\n", shading_normal_mode_name(mode), brightest, mean_centre);
    // 64 spp: a pixel's noise is a few %; 1.1 bounds it well above the albedo (≤ 1).
    EXPECT_LT(brightest, 1.1) << shading_normal_mode_name(mode);
    EXPECT_GT(mean_centre, 0.8) << shading_normal_mode_name(mode);
  }
}
