// Normal-map conventions: OpenGL (+Y up, glTF's) and DirectX (-Y, N.y = -N.y), reachable from
// every input (glTF default, MTL `-convention`, --normal-map-convention), and printed by info.
#include <gtest/gtest.h>

#include <cmath>

#include "relief/options/option_values.h"
#include "relief/error.h"
#include "relief/image/image.h"
#include "relief/mesh/mesh_tangents.h"
#include "relief/render/accel.h"
#include "relief/render/shading_point.h"
#include "relief/render/surface_hit.h"
#include "relief/scene/demo_scene.h"
#include "relief/scene/load_scene.h"
#include "relief/scene/scene_info.h"
#include "test_support.h"

using namespace relief;
using relief::test::TempDir;
using relief::test::write_text_file;

namespace {

// An OpenGL-convention map with slopes in both directions, and its DirectX twin (green = 1 - green).
Image gl_map() {
  return normal_map_from_height(32, [](float x, float y) { return 0.05f * std::sin(6.2832f * x) * std::cos(6.2832f * 2 * y) + 0.03f * x * y; }, 1.f);
}
Image flip_green(Image img) {
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) img.at(x, y, 1) = 1.f - img.at(x, y, 1);
  return img;
}

// A unit quad in z = 0 facing +Z with OBJ uvs (v up), material from `mtl_line`.
std::string write_quad(const TempDir& dir, const std::string& name, const std::string& mtl_body) {
  write_text_file(dir.file(name + ".mtl"), "newmtl m\nKd 0.5 0.5 0.5\nKs 1 1 1\nPr 0.3\n" + mtl_body + "\n");
  write_text_file(dir.file(name + ".obj"), "mtllib " + name + ".mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                                           "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\nusemtl m\nf 1/1/1 2/2/1 3/3/1 4/4/1\n");
  return dir.file(name + ".obj");
}

// Shading normals at a grid of points on the quad, seen from +Z.
std::vector<Vec3f> shading_normals(Scene scene) {
  prepare_tangents(scene, TangentSource::File);
  Accel accel(scene);
  std::vector<Vec3f> out;
  for (int j = 0; j < 9; ++j)
    for (int i = 0; i < 9; ++i) {
      Ray r{{0.05f + 0.1f * i + 0.013f * j, 0.05f + 0.1f * j, 2.f}, {0, 0, -1}, INFINITY};
      RayHit rh = accel.intersect(r);
      EXPECT_TRUE(rh.hit);
      if (!rh.hit) continue;
      SurfaceHit hit = make_surface_hit(scene, r, rh);
      out.push_back(make_shading_point(scene, hit, -r.dir, ShadingOptions{}).normal_aov);
    }
  return out;
}

void expect_same_normals(const std::vector<Vec3f>& a, const std::vector<Vec3f>& b, float tol) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(a[i].x, b[i].x, tol) << i;
    EXPECT_NEAR(a[i].y, b[i].y, tol) << i;
    EXPECT_NEAR(a[i].z, b[i].z, tol) << i;
  }
}

float max_tilt(const std::vector<Vec3f>& v) {
  float m = 0;
  for (Vec3f n : v) m = std::max(m, std::acos(std::min(1.f, n.z)));
  return m;
}

}  // namespace

TEST(NormalConvention, MtlDirectXMapGivesTheOpenGlNormals) {
  TempDir dir;
  write_png(dir.file("gl.png"), gl_map());
  write_png(dir.file("dx.png"), flip_green(gl_map()));
  const auto gl = shading_normals(load_scene(write_quad(dir, "gl", "norm gl.png")));
  const auto dx = shading_normals(load_scene(write_quad(dir, "dx", "norm -convention directx dx.png")));
  const auto dx_wrong = shading_normals(load_scene(write_quad(dir, "dxw", "norm dx.png")));
  ASSERT_GT(max_tilt(gl), 0.2f);  // the map really tilts the normals
  // 8-bit g and 255 - g decode to exactly opposite values: same normals up to rounding.
  expect_same_normals(gl, dx, 1e-5f);
  // Without the setting the DirectX map is read as OpenGL: its y tilts the other way.
  float worst = 0;
  for (size_t i = 0; i < gl.size(); ++i) worst = std::max(worst, std::fabs(gl[i].y - dx_wrong[i].y));
  EXPECT_GT(worst, 0.1f);
  Scene s = load_scene(dir.file("dx.obj"));
  EXPECT_TRUE(s.materials[0].normal_map_y_down);
  EXPECT_EQ(s.materials[0].normal_map_convention_source, Material::ConventionSource::File);
  EXPECT_EQ(s.materials[0].normal_texture.texture >= 0, true);
}

TEST(NormalConvention, OverrideAppliesToEveryMaterial) {
  TempDir dir;
  write_png(dir.file("gl.png"), gl_map());
  write_png(dir.file("dx.png"), flip_green(gl_map()));
  const auto gl = shading_normals(load_scene(write_quad(dir, "gl", "norm -convention opengl gl.png")));
  Scene dx = load_scene(write_quad(dir, "dx", "norm dx.png"));
  EXPECT_FALSE(dx.materials[0].normal_map_y_down);
  apply_normal_map_convention(dx, "directx");
  EXPECT_TRUE(dx.materials[0].normal_map_y_down);
  expect_same_normals(gl, shading_normals(dx), 1e-5f);
  apply_normal_map_convention(dx, "");  // empty: unchanged
  EXPECT_TRUE(dx.materials[0].normal_map_y_down);
  apply_normal_map_convention(dx, "OpenGL");
  EXPECT_FALSE(dx.materials[0].normal_map_y_down);
  EXPECT_THROW(apply_normal_map_convention(dx, "vulkan"), Error);
}

TEST(NormalConvention, BadMtlValueIsAOneLineError) {
  TempDir dir;
  write_png(dir.file("gl.png"), gl_map());
  const std::string obj = write_quad(dir, "bad", "norm -convention upsidedown gl.png");
  const std::string msg = relief::test::load_error(obj);
  EXPECT_CONTAINS(msg, obj + ": material library 'bad.mtl': line 5: -convention must be opengl or directx, got 'upsidedown'");
}

TEST(NormalConvention, InfoPrintsTheConventionAndWhereItCameFrom) {
  TempDir dir;
  write_png(dir.file("dx.png"), flip_green(gl_map()));
  const std::string obj = write_quad(dir, "dx", "norm -convention directx dx.png");
  auto r = relief::test::run_cli("info " + obj);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_CONTAINS(r.output, "DirectX (-Y) convention (set by the file)");
  r = relief::test::run_cli("info " + obj + " --normal-map-convention opengl");
  EXPECT_CONTAINS(r.output, "OpenGL (+Y up, glTF) convention (--normal-map-convention)");
  r = relief::test::run_cli("info " + write_quad(dir, "gl", "norm dx.png"));
  EXPECT_CONTAINS(r.output, "OpenGL (+Y up, glTF) convention (format default)");
  r = relief::test::run_cli("info " + obj + " --normal-map-convention sideways");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_CONTAINS(r.output, "--normal-map-convention: expected opengl or directx, got 'sideways'");
}
