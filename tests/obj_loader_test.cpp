// OBJ + MTL loader tests; every input is written in code into a temporary folder.
#include <gtest/gtest.h>
#include <stb_image_write.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "relief/error.h"
#include "relief/image/image.h"
#include "relief/scene/load_scene.h"
#include "test_support.h"

namespace relief {
namespace {

using test::TempDir;
using test::write_text_file;

void write_png(const std::string& path, int w, int h, int channels, const std::vector<uint8_t>& pixels) {
  ASSERT_NE(stbi_write_png(path.c_str(), w, h, channels, pixels.data(), w * channels), 0);
}

using test::load_error;

void expect_near(Vec3f a, Vec3f b, float eps = 1e-5f) {
  EXPECT_NEAR(a.x, b.x, eps);
  EXPECT_NEAR(a.y, b.y, eps);
  EXPECT_NEAR(a.z, b.z, eps);
}

TEST(ObjLoader, QuadsStayQuadsAndCornersAreWelded) {
  TempDir dir;
  write_text_file(dir.file("quad.obj"),
                  "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\n"
                  "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.5 0.25\n"
                  "vn 0 0 2\n"
                  "f 1/1/1 2/2/1 3/3/1 4/4/1\n"
                  "f 2/2/1 5/5/1 3/3/1\n"      // shares two corners with the quad
                  "f 2/5/1 5/5/1 3/3/1\n");    // vertex 2 with another vt: a new vertex
  Scene scene = load_scene(dir.file("quad.obj"));
  ASSERT_EQ(scene.meshes.size(), 1u);
  const Mesh& m = scene.meshes[0];
  EXPECT_EQ(m.positions.size(), 6u);  // 4 quad corners + vertex 5 + (2, vt 5)
  EXPECT_EQ(m.face_sizes, (std::vector<uint8_t>{4, 3, 3}));
  ASSERT_EQ(m.indices.size(), 12u);
  // Quad (a,b,c,d) -> (a,b,c), (a,c,d).
  EXPECT_EQ(std::vector<uint32_t>(m.indices.begin(), m.indices.begin() + 6), (std::vector<uint32_t>{0, 1, 2, 0, 2, 3}));
  EXPECT_EQ(m.indices[6], 1u);  // welded with the quad's second corner
  EXPECT_EQ(m.indices[8], 2u);
  EXPECT_NE(m.indices[9], 1u);  // same v, different vt
  expect_near(m.positions[m.indices[9]], {1, 0, 0});
  // OBJ v up -> glTF v down: vt (1, 1) becomes uv (1, 0), vt (0.5, 0.25) becomes (0.5, 0.75).
  ASSERT_EQ(m.uv0.size(), m.positions.size());
  EXPECT_FLOAT_EQ(m.uv0[2].x, 1.f);
  EXPECT_FLOAT_EQ(m.uv0[2].y, 0.f);
  EXPECT_FLOAT_EQ(m.uv0[0].y, 1.f);
  EXPECT_FLOAT_EQ(m.uv0[m.indices[9]].y, 0.75f);
  ASSERT_EQ(m.normals.size(), m.positions.size());
  expect_near(m.normals[0], {0, 0, 1});  // normalised
}

TEST(ObjLoader, PolygonsAreFanTriangulatedAndMissingAttributesStayEmpty) {
  TempDir dir;
  write_text_file(dir.file("penta.obj"), "v 0 0 0\nv 2 0 0\nv 3 1 0\nv 1 2 0\nv -1 1 0\nf 1 2 3 4 5\n");
  Scene scene = load_scene(dir.file("penta.obj"));
  ASSERT_EQ(scene.meshes.size(), 1u);
  const Mesh& m = scene.meshes[0];
  EXPECT_EQ(m.face_sizes, (std::vector<uint8_t>{3, 3, 3}));
  EXPECT_EQ(m.indices, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3, 0, 3, 4}));
  EXPECT_TRUE(m.normals.empty());
  EXPECT_TRUE(m.uv0.empty());
  EXPECT_TRUE(m.tangents.empty());
  ASSERT_EQ(scene.materials.size(), 1u);  // the default material
  EXPECT_EQ(m.material, 0);
}

TEST(ObjLoader, MaterialsTexturesAndOneMeshPerShapeMaterial) {
  TempDir dir;
  std::filesystem::create_directories(dir.path / "lib" / "tex");
  // Textures live next to the MTL (lib/), not next to the OBJ.
  write_png(dir.file("lib/tex/albedo.png"), 1, 1, 3, {128, 0, 255});
  write_png(dir.file("lib/tex/normal.png"), 1, 1, 3, {128, 128, 255});
  write_png(dir.file("lib/glow.png"), 1, 1, 3, {255, 128, 0});
  write_text_file(dir.file("lib/scene.mtl"),
                  "newmtl red\nKd 0.8 0.1 0.1\nKs 0 0 0\nNs 98\nmap_Kd tex/albedo.png\nnorm tex/normal.png\n"
                  "newmtl shiny\nKd 0.2 0.2 0.2\nKs 0.5 0.5 0.5\nPr 0\nPm 1\nbump -bm 0.5 tex/normal.png\n"
                  "newmtl lamp\nKd 0 0 0\nKe 2 3 4\nNs 0\nd 0.5\nmap_Ke glow.png\n");
  write_text_file(dir.file("scene.obj"),
                  "mtllib lib/scene.mtl\n"
                  "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                  "o first\nusemtl red\nf 1 2 3\nusemtl shiny\nf 1 3 4\nusemtl red\nf 1 2 4\n"
                  "o second\nusemtl lamp\nf 1 2 3 4\n");
  Scene scene = load_scene(dir.file("scene.obj"));
  ASSERT_EQ(scene.meshes.size(), 3u);  // (first, red), (first, shiny), (second, lamp)
  EXPECT_EQ(scene.meshes[0].triangle_count(), 2u);
  EXPECT_EQ(scene.meshes[1].triangle_count(), 1u);
  EXPECT_EQ(scene.meshes[2].face_sizes, (std::vector<uint8_t>{4}));
  ASSERT_EQ(scene.materials.size(), 3u);
  const Material& red = scene.materials[scene.meshes[0].material];
  const Material& shiny = scene.materials[scene.meshes[1].material];
  const Material& lamp = scene.materials[scene.meshes[2].material];
  EXPECT_EQ(red.name, "red");
  expect_near(red.base_color, {0.8f, 0.1f, 0.1f});
  EXPECT_FLOAT_EQ(red.metallic, 0.f);
  EXPECT_NEAR(red.roughness, std::sqrt(2.f / 100.f), 1e-6f);  // from Ns 98
  EXPECT_FLOAT_EQ(red.specular, 0.f);                          // Ks 0: no highlight
  ASSERT_TRUE(red.base_color_texture.valid());
  ASSERT_TRUE(red.normal_texture.valid());
  const Texture& albedo = scene.textures[red.base_color_texture.texture];
  const Texture& normal = scene.textures[red.normal_texture.texture];
  EXPECT_TRUE(albedo.srgb_source);
  EXPECT_NEAR(albedo.texel(0, 0).x, srgb_to_linear(128 / 255.f), 1e-5f);
  EXPECT_FALSE(normal.srgb_source);
  EXPECT_NEAR(normal.texel(0, 0).x, 128 / 255.f, 1e-5f);

  EXPECT_FLOAT_EQ(shiny.roughness, 0.f);  // explicit Pr 0 wins over Ns
  EXPECT_FLOAT_EQ(shiny.metallic, 1.f);
  EXPECT_FLOAT_EQ(shiny.specular, 1.f);
  // `bump` is a height map (not a normal map), -bm its scale. It names the same file as red's
  // `norm`, but a height map is stored as plain data and a normal map as a normal map
  // (texture/texture.h TextureRole), so the file gives two textures.
  EXPECT_FALSE(shiny.normal_texture.valid());
  ASSERT_TRUE(shiny.height_texture.valid());
  EXPECT_NE(shiny.height_texture.texture, red.normal_texture.texture);
  EXPECT_EQ(scene.textures[shiny.height_texture.texture].name, normal.name);
  EXPECT_EQ(shiny.height_mode, HeightMode::Bump);
  EXPECT_FLOAT_EQ(shiny.bump_scale, 0.5f);

  expect_near(lamp.emissive, {2, 3, 4});
  EXPECT_FLOAT_EQ(lamp.alpha, 0.5f);
  EXPECT_EQ(lamp.alpha_mode, AlphaMode::Blend);  // d 0.5: BLEND's stochastic coverage
  EXPECT_EQ(red.alpha_mode, AlphaMode::Opaque);
  EXPECT_FLOAT_EQ(lamp.roughness, 1.f);  // Ns 0 -> sqrt(2/2)
  ASSERT_TRUE(lamp.emissive_texture.valid());
  EXPECT_TRUE(scene.textures[lamp.emissive_texture.texture].srgb_source);
  EXPECT_TRUE(scene.has_emitters());
  EXPECT_EQ(scene.textures.size(), 4u);
}

TEST(ObjLoaderErrors, MissingFile) {
  TempDir dir;
  std::string path = dir.file("none.obj");
  std::string msg = load_error(path);
  EXPECT_CONTAINS(msg, path + ": no such file");
}

TEST(ObjLoaderErrors, IndexOutOfRange) {
  TempDir dir;
  std::string path = dir.file("bad.obj");
  write_text_file(path, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n");
  std::string msg = load_error(path);
  EXPECT_CONTAINS(msg, path + ": ");
  EXPECT_CONTAINS(msg, "vertex index 7");
  EXPECT_CONTAINS(msg, "out of range");

  write_text_file(path, "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/4\n");
  msg = load_error(path);
  EXPECT_CONTAINS(msg, path + ": ");
  EXPECT_CONTAINS(msg, "texture coordinate index 4");
}

TEST(ObjLoaderErrors, MissingTexture) {
  TempDir dir;
  write_text_file(dir.file("m.mtl"), "newmtl m\nKd 1 1 1\nmap_Kd nowhere.png\n");
  std::string path = dir.file("tex.obj");
  write_text_file(path, "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl m\nf 1 2 3\n");
  std::string msg = load_error(path);
  EXPECT_CONTAINS(msg, path + ": material 'm' map_Kd: ");
  EXPECT_CONTAINS(msg, dir.file("nowhere.png"));
}

TEST(ObjLoaderErrors, NonFiniteVertex) {
  TempDir dir;
  std::string path = dir.file("inf.obj");
  // tinyobjloader reads the words "nan" and "inf" (and any other unparsable field) as 0 without a
  // word; relief checks every number field before it and names the line.
  for (const char* bad : {"1e999", "-1e999", "nan", "inf", "zzz", "1.5x", "--1"}) {
    write_text_file(path, std::string("v 0 0 0\nv ") + bad + " 0 0\nv 0 1 0\nf 1 2 3\n");
    std::string msg = load_error(path);
    EXPECT_CONTAINS(msg, path + ": line 2: vertex field '" + bad + "' is not a finite number") << bad;
  }
}

TEST(ObjLoaderErrors, UnparsableNormalUvOrMissingFieldNamesTheLine) {
  TempDir dir;
  std::string path = dir.file("bad.obj");
  const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  write_text_file(path, tri + "vn nan 0 1\nf 1//1 2//1 3//1\n");
  EXPECT_CONTAINS(load_error(path), path + ": line 4: normal field 'nan' is not a finite number");
  write_text_file(path, tri + "vt 0.5 zzz\nf 1/1 2/1 3/1\n");
  EXPECT_CONTAINS(load_error(path), path + ": line 4: texture coordinate field 'zzz' is not a finite number");
  write_text_file(path, "v 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  EXPECT_CONTAINS(load_error(path), path + ": line 1: vertex has 2 numbers, needs 3");
  // Valid forms still load: signs, exponents, tabs, CRLF, a w coordinate, vertex colours, comments.
  write_text_file(path, "v +0 -0 0e0\r\nv\t1.0\t0\t0 1\nv 0 1 0 0.5 0.5 0.5 # colour\nvt .5 1e-1\nf 1 2 3\n");
  Scene scene = load_scene(path);
  ASSERT_EQ(scene.meshes.size(), 1u);
  EXPECT_EQ(scene.meshes[0].positions.size(), 3u);
}

TEST(ObjLoaderErrors, NoTriangles) {
  TempDir dir;
  std::string path = dir.file("empty.obj");
  write_text_file(path, "v 0 0 0\nv 1 0 0\nl 1 2\n");
  EXPECT_CONTAINS(load_error(path), path + ": no triangle meshes");
}

// --- Untrusted paths ---------------------------------------------------------------------------

TEST(ObjLoaderPaths, TextureOutsideTheFolderIsRefused) {
  TempDir dir;
  std::filesystem::create_directories(dir.path / "asset");
  write_png(dir.file("x.png"), 1, 1, 3, {0, 255, 0});
  write_text_file(dir.file("asset/m.mtl"), "newmtl m\nKd 1 1 1\nmap_Kd ../x.png\n");
  std::string path = dir.file("asset/m.obj");
  write_text_file(path, "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl m\nf 1 2 3\n");
  EXPECT_CONTAINS(load_error(path), path + ": material 'm' map_Kd '../x.png' points outside the asset folder "
                                           "(use --allow-external-paths)");
  LoadOptions allow;
  allow.allow_external_paths = true;
  Scene scene = load_scene(path, allow);
  ASSERT_EQ(scene.textures.size(), 1u);
  // Absolute texture paths too.
  write_text_file(dir.file("asset/m.mtl"), "newmtl m\nKd 1 1 1\nmap_Kd " + dir.file("x.png") + "\n");
  EXPECT_CONTAINS(load_error(path), "points outside the asset folder");
  EXPECT_EQ(load_scene(path, allow).textures.size(), 1u);
}

TEST(ObjLoaderPaths, MaterialLibraryOutsideTheFolderIsRefused) {
  TempDir dir;
  std::filesystem::create_directories(dir.path / "asset");
  write_text_file(dir.file("outside.mtl"), "newmtl m\nKd 1 0 0\n");
  std::string path = dir.file("asset/m.obj");
  write_text_file(path, "mtllib ../outside.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl m\nf 1 2 3\n");
  EXPECT_CONTAINS(load_error(path), path + ": material library '../outside.mtl' points outside the asset folder");
  LoadOptions allow;
  allow.allow_external_paths = true;
  Scene scene = load_scene(path, allow);
  ASSERT_FALSE(scene.materials.empty());
  EXPECT_FLOAT_EQ(scene.materials[0].base_color.x, 1.f);
  // A symlinked library that points out of the folder.
  write_text_file(path, "mtllib link.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl m\nf 1 2 3\n");
  std::filesystem::create_symlink(dir.path / "outside.mtl", dir.path / "asset" / "link.mtl");
  EXPECT_CONTAINS(load_error(path), path + ": material library 'link.mtl' points outside the asset folder");
}

TEST(ObjLoaderLimits, TriangleCapAndFromMemory) {
  LoadOptions tris;
  tris.max_triangles = 1;
  const std::string obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n";
  try {
    load_obj_from_memory(obj, "mem.obj", tris);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_CONTAINS(e.what(), "mem.obj: the scene has more than 1 triangles");
  }
  Scene scene = load_obj_from_memory(obj, "mem.obj");
  ASSERT_EQ(scene.meshes.size(), 1u);
  EXPECT_EQ(scene.meshes[0].triangle_count(), 2u);
  // Material libraries from memory.
  Scene with_mtl = load_obj_from_memory("mtllib a.mtl\nusemtl m\n" + obj, "mem.obj", {},
                                        [](const std::string& name, std::string* text) {
                                          if (name != "a.mtl") return false;
                                          *text = "newmtl m\nKd 0 0 1\n";
                                          return true;
                                        });
  ASSERT_FALSE(with_mtl.materials.empty());
  EXPECT_FLOAT_EQ(with_mtl.materials[0].base_color.z, 1.f);
}

// --- Height maps: bump / map_Bump and disp -------------------------------------------------------

std::string height_obj(const TempDir& dir, const std::string& mtl_lines) {
  write_text_file(dir.file("h.mtl"), "newmtl m\nKd 0.5 0.5 0.5\n" + mtl_lines);
  write_text_file(dir.file("h.obj"), "mtllib h.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nusemtl m\nf 1/1 2/2 3/3\n");
  return dir.file("h.obj");
}

TEST(ObjHeight, BumpDispAndBoth) {
  TempDir dir;
  write_png(dir.file("h.png"), 1, 1, 3, {200, 200, 200});
  write_png(dir.file("n.png"), 1, 1, 3, {128, 128, 255});
  {
    Scene s = load_scene(height_obj(dir, "map_Bump -bm 0.02 h.png\nnorm n.png\n"));
    const Material& m = s.materials.at(0);
    ASSERT_TRUE(m.height_texture.valid());
    ASSERT_TRUE(m.normal_texture.valid());  // `norm` stays the normal map
    EXPECT_NE(m.height_texture.texture, m.normal_texture.texture);
    EXPECT_EQ(m.height_mode, HeightMode::Bump);
    EXPECT_FLOAT_EQ(m.bump_scale, 0.02f);
    EXPECT_NEAR(s.textures[m.height_texture.texture].texel(0, 0).x, 200 / 255.f, 1e-6f);  // linear
  }
  {
    Scene s = load_scene(height_obj(dir, "disp -bm 0.1 h.png\n"));
    const Material& m = s.materials.at(0);
    EXPECT_EQ(m.height_mode, HeightMode::Displacement);
    EXPECT_FLOAT_EQ(m.displacement_scale, 0.1f);
    EXPECT_FLOAT_EQ(m.height_midlevel, 0.f);
  }
  {
    Scene s = load_scene(height_obj(dir, "bump -bm 0.5 h.png\ndisp -bm 0.1 h.png\n"));
    const Material& m = s.materials.at(0);
    EXPECT_EQ(m.height_mode, HeightMode::Both);
    EXPECT_FLOAT_EQ(m.bump_scale, 0.5f);
    EXPECT_FLOAT_EQ(m.displacement_scale, 0.1f);
  }
}

TEST(ObjHeight, Errors) {
  TempDir dir;
  write_png(dir.file("h.png"), 1, 1, 3, {200, 200, 200});
  write_png(dir.file("g.png"), 1, 1, 3, {100, 100, 100});
  write_text_file(dir.file("corrupt.png"), "not a png at all");
  std::string path = height_obj(dir, "bump h.png\ndisp g.png\n");
  EXPECT_CONTAINS(load_error(path), path + ": material 'm' has bump 'h.png' and disp 'g.png': relief uses one height map");
  path = height_obj(dir, "bump missing.png\n");
  EXPECT_CONTAINS(load_error(path), path + ": material 'm' bump: ");
  EXPECT_CONTAINS(load_error(path), "missing.png");
  path = height_obj(dir, "disp corrupt.png\n");
  EXPECT_CONTAINS(load_error(path), path + ": material 'm' disp: ");
}


// --- Texture options (tinyobjloader took an unparsable value for a default) ----------------------

TEST(ObjTextureOptions, ValueThatIsNotANumberIsAnErrorNamingTheLine) {
  TempDir dir;
  write_png(dir.file("h.png"), 1, 1, 3, {200, 200, 200});
  const std::string mtl = dir.file("h.mtl");  // line 1 newmtl, line 2 Kd, line 3 the texture
  struct Case {
    const char* line;
    const char* problem;
  } cases[] = {
      {"map_Bump -bm abc h.png", "map_Bump option -bm: expected a number, got 'abc'"},
      {"bump -bm 2x h.png", "bump option -bm: expected a number, got '2x'"},
      {"map_Kd -o 1 x 2 h.png", "map_Kd option -o: expected a number, got 'x'"},
      {"map_Kd -s 2 2 h.png", "map_Kd option -s: expected a number, got 'h.png'"},  // -s reads three
      {"map_Kd -t 0 0 nan h.png", "map_Kd option -t: expected a number, got 'nan'"},
      {"map_Kd -mm 0", "map_Kd option -mm: expected a number, got the end of the line"},
      {"map_Kd -mm 0 1", "map_Kd names no texture file"},  // tinyobjloader drops the texture
      {"map_Kd -boost 1e99 h.png", "map_Kd option -boost: expected a number, got '1e99'"},
      {"map_Kd -clamp maybe h.png", "map_Kd option -clamp: expected on or off, got 'maybe'"},
      {"map_Ka -blendu onward h.png", "map_Ka option -blendu: expected on or off, got 'onward'"},
      {"map_Ks -texres 1.5 h.png", "map_Ks option -texres: expected an integer, got '1.5'"},
      {"norm -imfchan q h.png", "norm option -imfchan: expected one of r, g, b, m, l, z, got 'q'"},
      {"refl -type cube h.png", "refl option -type: expected sphere or cube_top"},
      // A later option on the line, after a good one.
      {"disp -clamp on -bm 0.1.2 h.png", "disp option -bm: expected a number, got '0.1.2'"},
  };
  for (const Case& c : cases) {
    const std::string path = height_obj(dir, std::string(c.line) + "\n");
    const std::string msg = load_error(path);
    EXPECT_EQ(msg.rfind(mtl + ": line 3: " + c.problem, 0), 0u) << c.line << " -> " << msg;
  }
  // On the command line: one line, non-zero exit.
  const std::string path = height_obj(dir, "map_Bump -bm abc h.png\n");
  test::expect_one_line_error(test::run_cli("info " + path),
                              {"relief: error: " + mtl + ": line 3: map_Bump option -bm: expected a number, got 'abc'"});
  // Line numbers count CR, CRLF and LF line ends as tinyobjloader does.
  write_text_file(dir.file("h.mtl"), "newmtl m\r\nKd 0.5 0.5 0.5\rmap_Kd -s 1 1 1 h.png\nbump -bm z h.png\n");
  EXPECT_CONTAINS(load_error(path), mtl + ": line 4: bump option -bm: expected a number, got 'z'");
}

TEST(ObjTextureOptions, EveryOptionWithGoodValuesLoads) {
  TempDir dir;
  write_png(dir.file("h.png"), 1, 1, 3, {200, 200, 200});
  Scene s = load_scene(height_obj(dir,
                                  "map_Kd -blendu on -blendv off -boost +1.5 -mm 0 1 -o 0 0.5 0 -s 1 1 1 -t 0 0 0 "
                                  "-texres 512 -imfchan r -type sphere -colorspace sRGB -clamp on h.png\n"
                                  "bump -bm -0.25 -imfchan l h.png\n"
                                  "map_Ks\n"));  // names no texture, here as in any viewer
  const Material& m = s.materials.at(0);
  ASSERT_TRUE(m.base_color_texture.valid());
  EXPECT_EQ(s.textures[m.base_color_texture.texture].wrap_s, Wrap::ClampToEdge);  // -clamp on was read
  EXPECT_FLOAT_EQ(m.bump_scale, -0.25f);
}

}  // namespace
}  // namespace relief
