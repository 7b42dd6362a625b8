// The KHR_materials_* extensions as the glTF loader reads them (scene/gltf_material_extensions.*):
// every member into its Material field, each extension's JSON types checked with the loader's
// policy (an error when the extension is required, else a warning and the extension ignored),
// values outside the texts' ranges clamped or refused, texture errors, `relief info`'s lines,
// KHR_materials_variants (--variant), and KHR_materials_specular's textures applied when shading.
#include <gtest/gtest.h>
#include <stb_image_write.h>

#include <cstring>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "relief/error.h"
#include "relief/film/accumulation.h"
#include "relief/scene/load_scene.h"
#include "relief/tools/render_job.h"
#include "test_support.h"

namespace relief {
namespace {

using nlohmann::json;
using test::TempDir;

// A square (two triangles, normal +Z, TEXCOORD_0 and _1) with material 0 = `material`; texture 0
// is image 0, a 2x1 RGBA PNG with the given texels (t.png beside the file). `change` edits the
// document before it is written.
std::string square_gltf(const TempDir& dir, const json& material, const std::function<void(json&)>& change = {},
                        const std::vector<unsigned char>& texels = {255, 128, 0, 64, 0, 255, 255, 192},
                        const std::string& name = "m.gltf") {
  stbi_write_png(dir.file("t.png").c_str(), 2, 1, 4, texels.data(), 8);
  const std::vector<float> data = {-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0,  // POSITION
                                   0,  0,  1, 0, 0,  1, 0, 0, 1, 0,  0, 1,  // NORMAL
                                   0,  1,  1, 1, 1,  0, 0, 0};              // TEXCOORD_0 (= _1)
  const std::vector<uint16_t> indices = {0, 1, 2, 0, 2, 3};
  std::vector<unsigned char> bin(data.size() * 4 + indices.size() * 2);
  std::memcpy(bin.data(), data.data(), data.size() * 4);
  std::memcpy(bin.data() + data.size() * 4, indices.data(), indices.size() * 2);
  json doc = {
      {"asset", {{"version", "2.0"}}},
      {"buffers", {{{"byteLength", bin.size()}, {"uri", "data:application/octet-stream;base64," + test::base64(bin)}}}},
      {"bufferViews",
       {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 48}},
        {{"buffer", 0}, {"byteOffset", 48}, {"byteLength", 48}},
        {{"buffer", 0}, {"byteOffset", 96}, {"byteLength", 32}},
        {{"buffer", 0}, {"byteOffset", 128}, {"byteLength", 12}}}},
      {"accessors",
       {{{"bufferView", 0}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"}, {"min", {-1, -1, 0}}, {"max", {1, 1, 0}}},
        {{"bufferView", 1}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"}},
        {{"bufferView", 2}, {"componentType", 5126}, {"count", 4}, {"type", "VEC2"}},
        {{"bufferView", 3}, {"componentType", 5123}, {"count", 6}, {"type", "SCALAR"}}}},
      {"images", {{{"uri", "t.png"}}}},
      {"textures", {{{"source", 0}}}},
      {"materials", {material}},
      {"meshes",
       {{{"primitives",
          {{{"attributes", {{"POSITION", 0}, {"NORMAL", 1}, {"TEXCOORD_0", 2}, {"TEXCOORD_1", 2}}},
            {"indices", 3},
            {"material", 0}}}}}}},
      {"nodes", {{{"mesh", 0}}}},
      {"scenes", {{{"nodes", {0}}}}},
      {"scene", 0}};
  json used = json::array();
  const json extensions = material.value("extensions", json::object());
  for (auto it = extensions.begin(); it != extensions.end(); ++it) used.push_back(it.key());
  if (!used.empty()) doc["extensionsUsed"] = used;
  if (change) change(doc);
  const std::string path = dir.file(name);
  test::write_text_file(path, doc.dump(1));
  return path;
}

json material_with(const std::string& extension, const json& value) {
  return {{"name", "M"}, {"extensions", {{extension, value}}}};
}

template <typename F>
std::string warnings_of(F f) {
  return test::stderr_of(f);
}

void expect_near(Vec3f a, Vec3f b, float eps = 1e-6f) {
  EXPECT_NEAR(a.x, b.x, eps);
  EXPECT_NEAR(a.y, b.y, eps);
  EXPECT_NEAR(a.z, b.z, eps);
}

json tex(int index, int texcoord = 0) { return {{"index", index}, {"texCoord", texcoord}}; }

// --- Every member read ------------------------------------------------------------------------------

TEST(GltfMaterialExtensions, EveryMemberIsReadIntoItsField) {
  TempDir dir;
  json transformed = tex(0, 1);
  transformed["extensions"]["KHR_texture_transform"] = {{"offset", {0.25, 0.5}}, {"rotation", 0.5}, {"scale", {2, 3}}};
  json normal = tex(0);
  normal["scale"] = 0.7;
  const json m = {
      {"name", "All"},
      {"extensions",
       {{"KHR_materials_clearcoat",
         {{"clearcoatFactor", 0.8}, {"clearcoatTexture", transformed}, {"clearcoatRoughnessFactor", 0.3},
          {"clearcoatRoughnessTexture", tex(0)}, {"clearcoatNormalTexture", normal}}},
        {"KHR_materials_sheen",
         {{"sheenColorFactor", {0.1, 0.2, 0.3}}, {"sheenColorTexture", tex(0)}, {"sheenRoughnessFactor", 0.4},
          {"sheenRoughnessTexture", tex(0, 1)}}},
        {"KHR_materials_transmission", {{"transmissionFactor", 0.9}, {"transmissionTexture", tex(0)}}},
        {"KHR_materials_volume",
         {{"thicknessFactor", 2.5}, {"thicknessTexture", tex(0)}, {"attenuationDistance", 0.75},
          {"attenuationColor", {0.9, 0.8, 0.7}}}},
        {"KHR_materials_ior", {{"ior", 1.33}}},
        {"KHR_materials_specular",
         {{"specularFactor", 0.6}, {"specularTexture", tex(0)}, {"specularColorFactor", {2, 1, 0.5}},
          {"specularColorTexture", tex(0)}}},
        {"KHR_materials_anisotropy", {{"anisotropyStrength", 0.55}, {"anisotropyRotation", 1.25}, {"anisotropyTexture", tex(0)}}},
        {"KHR_materials_iridescence",
         {{"iridescenceFactor", 0.65}, {"iridescenceTexture", tex(0)}, {"iridescenceIor", 1.8},
          {"iridescenceThicknessMinimum", 150}, {"iridescenceThicknessMaximum", 600}, {"iridescenceThicknessTexture", tex(0)}}},
        {"KHR_materials_diffuse_transmission",
         {{"diffuseTransmissionFactor", 0.35}, {"diffuseTransmissionTexture", tex(0)},
          {"diffuseTransmissionColorFactor", {0.5, 0.6, 0.7}}, {"diffuseTransmissionColorTexture", tex(0)}}}}}};
  Scene s;
  const std::string path = square_gltf(dir, m);
  EXPECT_EQ(warnings_of([&] { s = load_scene(path); }), "");
  const Material& mat = s.materials.at(0);
  EXPECT_FLOAT_EQ(mat.clearcoat.factor, 0.8f);
  EXPECT_FLOAT_EQ(mat.clearcoat.roughness, 0.3f);
  EXPECT_FLOAT_EQ(mat.clearcoat.normal_scale, 0.7f);
  ASSERT_TRUE(mat.clearcoat.texture.valid());
  EXPECT_EQ(mat.clearcoat.texture.texcoord, 1);
  EXPECT_FLOAT_EQ(mat.clearcoat.texture.transform.offset.x, 0.25f);
  EXPECT_FLOAT_EQ(mat.clearcoat.texture.transform.offset.y, 0.5f);
  EXPECT_FLOAT_EQ(mat.clearcoat.texture.transform.rotation, 0.5f);
  EXPECT_FLOAT_EQ(mat.clearcoat.texture.transform.scale.y, 3.f);
  EXPECT_TRUE(mat.clearcoat.roughness_texture.valid());
  ASSERT_TRUE(mat.clearcoat.normal_texture.valid());
  expect_near(mat.sheen.color, {0.1f, 0.2f, 0.3f});
  EXPECT_FLOAT_EQ(mat.sheen.roughness, 0.4f);
  EXPECT_EQ(mat.sheen.roughness_texture.texcoord, 1);
  EXPECT_FLOAT_EQ(mat.transmission.factor, 0.9f);
  EXPECT_TRUE(mat.transmission.texture.valid());
  EXPECT_FLOAT_EQ(mat.volume.thickness, 2.5f);
  EXPECT_FLOAT_EQ(mat.volume.attenuation_distance, 0.75f);
  expect_near(mat.volume.attenuation_color, {0.9f, 0.8f, 0.7f});
  EXPECT_TRUE(mat.volume.thickness_texture.valid());
  EXPECT_FLOAT_EQ(mat.ior, 1.33f);
  EXPECT_FLOAT_EQ(mat.specular, 0.6f);
  expect_near(mat.specular_color, {2, 1, 0.5f});
  EXPECT_TRUE(mat.specular_texture.valid());
  EXPECT_FLOAT_EQ(mat.anisotropy.strength, 0.55f);
  EXPECT_FLOAT_EQ(mat.anisotropy.rotation, 1.25f);
  EXPECT_TRUE(mat.anisotropy.texture.valid());
  EXPECT_FLOAT_EQ(mat.iridescence.factor, 0.65f);
  EXPECT_FLOAT_EQ(mat.iridescence.ior, 1.8f);
  EXPECT_FLOAT_EQ(mat.iridescence.thickness_min, 150.f);
  EXPECT_FLOAT_EQ(mat.iridescence.thickness_max, 600.f);
  EXPECT_TRUE(mat.iridescence.texture.valid() && mat.iridescence.thickness_texture.valid());
  EXPECT_FLOAT_EQ(mat.diffuse_transmission.factor, 0.35f);
  expect_near(mat.diffuse_transmission.color, {0.5f, 0.6f, 0.7f});
  EXPECT_TRUE(mat.diffuse_transmission.texture.valid() && mat.diffuse_transmission.color_texture.valid());

  // Roles: the colour textures decode sRGB, the others are linear data, the coat's normal map a
  // normal map; the one image in three roles is three textures.
  auto texture = [&](const TextureRef& r) -> const Texture& { return s.textures.at(size_t(r.texture)); };
  for (const TextureRef* r : {&mat.sheen.color_texture, &mat.specular_color_texture, &mat.diffuse_transmission.color_texture}) {
    EXPECT_TRUE(texture(*r).srgb_source);
    EXPECT_EQ(texture(*r).role, TextureRole::Color);
  }
  for (const TextureRef* r : {&mat.specular_texture, &mat.clearcoat.texture, &mat.transmission.texture, &mat.anisotropy.texture,
                              &mat.sheen.roughness_texture, &mat.diffuse_transmission.texture}) {
    EXPECT_FALSE(texture(*r).srgb_source);
    EXPECT_EQ(texture(*r).role, TextureRole::Data);
  }
  EXPECT_EQ(texture(mat.clearcoat.normal_texture).role, TextureRole::Normal);
  EXPECT_EQ(s.textures.size(), 3u);
  EXPECT_EQ(mat.specular_texture.texture, mat.clearcoat.texture.texture);  // one decode per role
  // `relief info`'s record: every extension, as rendered.
  ASSERT_EQ(mat.extensions_used.size(), 9u);
  for (const MaterialExtensionUse& e : mat.extensions_used) EXPECT_EQ(e.what.rfind("rendered: ", 0), 0u) << e.extension;
}

TEST(GltfMaterialExtensions, EmptyExtensionsTakeTheirDefaults) {
  TempDir dir;
  json ext = json::object();
  for (const char* name : {"KHR_materials_clearcoat", "KHR_materials_sheen", "KHR_materials_transmission", "KHR_materials_volume",
                           "KHR_materials_ior", "KHR_materials_specular", "KHR_materials_anisotropy",
                           "KHR_materials_iridescence", "KHR_materials_diffuse_transmission"})
    ext[name] = json::object();
  const Scene s = load_scene(square_gltf(dir, {{"extensions", ext}}));
  const Material& m = s.materials.at(0);
  EXPECT_FALSE(m.clearcoat.present() || m.sheen.present() || m.transmission.present() || m.volume.present() ||
               m.anisotropy.present() || m.iridescence.present() || m.diffuse_transmission.present());
  EXPECT_FLOAT_EQ(m.ior, 1.5f);
  EXPECT_FLOAT_EQ(m.specular, 1.f);
  expect_near(m.specular_color, {1, 1, 1});
  EXPECT_FLOAT_EQ(m.volume.attenuation_distance, 0.f);  // infinite
  expect_near(m.volume.attenuation_color, {1, 1, 1});
  EXPECT_FLOAT_EQ(m.iridescence.ior, 1.3f);
  EXPECT_FLOAT_EQ(m.iridescence.thickness_min, 100.f);
  EXPECT_FLOAT_EQ(m.iridescence.thickness_max, 400.f);
  expect_near(m.diffuse_transmission.color, {1, 1, 1});
  EXPECT_FLOAT_EQ(m.clearcoat.normal_scale, 1.f);
}

// --- Types, ranges, textures --------------------------------------------------------------------------

TEST(GltfMaterialExtensions, MemberOfTheWrongTypeIsAnErrorWhenRequiredElseAWarningAndIgnored) {
  TempDir dir;
  struct Case {
    std::string extension;
    json value;
    std::string problem;  // after "material 0 (M) EXTENSION "
  } cases[] = {
      {"KHR_materials_clearcoat", {{"clearcoatFactor", "1"}}, "clearcoatFactor is \"1\", not a finite number"},
      {"KHR_materials_clearcoat", {{"clearcoatNormalTexture", {{"index", 0}, {"scale", true}}}},
       "clearcoatNormalTexture scale is true, not a finite number"},
      {"KHR_materials_clearcoat", {{"clearcoatRoughnessTexture", 0}}, "clearcoatRoughnessTexture is 0, not an object"},
      {"KHR_materials_sheen", {{"sheenColorFactor", {1, 1}}}, "sheenColorFactor is [1,1], not three finite numbers"},
      {"KHR_materials_sheen", {{"sheenRoughnessFactor", nullptr}}, "sheenRoughnessFactor is null, not a finite number"},
      {"KHR_materials_transmission", {{"transmissionTexture", "t"}}, "transmissionTexture is \"t\", not an object"},
      {"KHR_materials_volume", {{"attenuationColor", 1}}, "attenuationColor is 1, not three finite numbers"},
      {"KHR_materials_volume", {{"thicknessFactor", {1}}}, "thicknessFactor is [1], not a finite number"},
      {"KHR_materials_ior", {{"ior", "1.5"}}, "ior is \"1.5\", not a finite number"},
      {"KHR_materials_specular", {{"specularTexture", {1}}}, "specularTexture is [1], not an object"},
      {"KHR_materials_anisotropy", {{"anisotropyRotation", false}}, "anisotropyRotation is false, not a finite number"},
      {"KHR_materials_iridescence", {{"iridescenceThicknessMaximum", "400"}},
       "iridescenceThicknessMaximum is \"400\", not a finite number"},
      {"KHR_materials_diffuse_transmission", {{"diffuseTransmissionColorFactor", {1, 1, "1"}}},
       "diffuseTransmissionColorFactor is [1,1,\"1\"], not three finite numbers"},
      // Values the texts refuse (not clamped: there is no nearest meaning).
      {"KHR_materials_ior", {{"ior", 0.5}}, "ior is 0.5, not 0 or a number >= 1"},
      {"KHR_materials_volume", {{"thicknessFactor", 1}, {"attenuationDistance", 0}}, "attenuationDistance is 0, not a number > 0"},
      {"KHR_materials_iridescence", {{"iridescenceFactor", 1}, {"iridescenceIor", 0.9}}, "iridescenceIor is 0.9, not a number >= 1"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.extension + " " + c.problem);
    const std::string problem = "material 0 (M) " + c.extension + " " + c.problem;
    const std::string required = square_gltf(dir, material_with(c.extension, c.value),
                                             [&](json& d) { d["extensionsRequired"] = {c.extension}; });
    EXPECT_EQ(test::load_error(required), required + ": " + problem + " (" + c.extension + " is in extensionsRequired)");
    const std::string used = square_gltf(dir, material_with(c.extension, c.value));
    Scene s;
    EXPECT_EQ(warnings_of([&] { s = load_scene(used); }),
              "warning: " + used + ": " + problem + "; ignoring " + c.extension + " there\n");
    // Ignored as a whole: the layer is absent, and `relief info` says why.
    const Material& m = s.materials.at(0);
    EXPECT_FALSE(m.clearcoat.present() || m.transmission.present() || m.volume.present() || m.iridescence.present());
    EXPECT_FLOAT_EQ(m.ior, 1.5f);
    ASSERT_EQ(m.extensions_used.size(), 1u);
    EXPECT_EQ(m.extensions_used[0].what, "ignored: a member is invalid (see the warning)");
  }
}

TEST(GltfMaterialExtensions, ValuesOutsideTheirRangesAreClampedWithAWarning) {
  TempDir dir;
  const json m = {{"name", "M"},
                  {"extensions",
                   {{"KHR_materials_clearcoat", {{"clearcoatFactor", 1.5}, {"clearcoatRoughnessFactor", -0.25}}},
                    {"KHR_materials_sheen", {{"sheenColorFactor", {0.5, 2, -1}}}},
                    {"KHR_materials_volume", {{"thicknessFactor", -3}}},
                    {"KHR_materials_specular", {{"specularFactor", 1.25}, {"specularColorFactor", {3, -1, 1}}}}}}};
  const std::string path = square_gltf(dir, m);
  Scene s;
  const std::string w = warnings_of([&] { s = load_scene(path); });
  const Material& mat = s.materials.at(0);
  EXPECT_FLOAT_EQ(mat.clearcoat.factor, 1.f);
  EXPECT_FLOAT_EQ(mat.clearcoat.roughness, 0.f);
  expect_near(mat.sheen.color, {0.5f, 1, 0});
  EXPECT_FLOAT_EQ(mat.volume.thickness, 0.f);
  EXPECT_FLOAT_EQ(mat.specular, 1.f);
  expect_near(mat.specular_color, {3, 0, 1});  // specularColorFactor: >= 0, no upper bound
  const std::string prefix = "warning: " + path + ": material 0 (M) ";
  EXPECT_NE(w.find(prefix + "KHR_materials_clearcoat clearcoatFactor 1.5 is outside [0, 1]; clamped to 1\n"), std::string::npos) << w;
  EXPECT_NE(w.find(prefix + "KHR_materials_sheen sheenColorFactor[2] -1 is outside [0, 1]; clamped to 0\n"), std::string::npos) << w;
  EXPECT_NE(w.find(prefix + "KHR_materials_volume thicknessFactor -3 is outside [0, inf]; clamped to 0\n"), std::string::npos) << w;
  EXPECT_NE(w.find(prefix + "KHR_materials_specular specularColorFactor[1] -1 is outside [0, inf]; clamped to 0\n"),
            std::string::npos) << w;
  EXPECT_EQ(test::line_count(w), 7);  // one per clamped value
}

TEST(GltfMaterialExtensions, IorZeroIsAllowed) {
  // KHR_materials_ior: "a value of 0 is allowed" (infinite IOR, Fresnel 1).
  TempDir dir;
  Scene s;
  const std::string path = square_gltf(dir, material_with("KHR_materials_ior", {{"ior", 0}}));
  EXPECT_EQ(warnings_of([&] { s = load_scene(path); }), "");
  EXPECT_FLOAT_EQ(s.materials.at(0).ior, 0.f);
}

TEST(GltfMaterialExtensions, MissingTexturesAreErrors) {
  TempDir dir;
  const std::string missing = square_gltf(dir, material_with("KHR_materials_sheen", {{"sheenColorTexture", tex(4)}}));
  EXPECT_EQ(test::load_error(missing),
            missing + ": material 0 (M) KHR_materials_sheen sheenColorTexture uses texture 4 but the file has only 1");
  const std::string no_index =
      square_gltf(dir, material_with("KHR_materials_transmission", {{"transmissionTexture", {{"texCoord", 0}}}}));
  EXPECT_EQ(test::load_error(no_index),
            no_index + ": material 0 (M) KHR_materials_transmission transmissionTexture has no texture index");
  const std::string bad_index = square_gltf(dir, material_with("KHR_materials_clearcoat", {{"clearcoatTexture", {{"index", -1}}}}));
  EXPECT_EQ(test::load_error(bad_index),
            bad_index + ": material 0 (M) clearcoatTexture index is -1, not a non-negative integer");
  // A texture coordinate set the primitive lacks, as for the core textures.
  const std::string set = square_gltf(dir, material_with("KHR_materials_anisotropy", {{"anisotropyTexture", tex(0, 1)}}),
                                      [](json& d) { d["meshes"][0]["primitives"][0]["attributes"].erase("TEXCOORD_1"); });
  EXPECT_NE(test::load_error(set).find("material 0 (M) KHR_materials_anisotropy anisotropyTexture uses TEXCOORD_1"),
            std::string::npos);
}

TEST(GltfMaterialExtensions, DispersionIsReportedAsNotSupported) {
  TempDir dir;
  const std::string path = square_gltf(dir, material_with("KHR_materials_dispersion", {{"dispersion", 0.1}}));
  Scene s;
  EXPECT_EQ(warnings_of([&] { s = load_scene(path); }),
            "warning: " + path +
                ": ignoring KHR_materials_dispersion: dispersion needs spectral transport (a wavelength per path), which "
                "relief does not have; the image will differ from viewers that support it\n");
  ASSERT_EQ(s.materials.at(0).extensions_used.size(), 1u);
  EXPECT_EQ(s.materials.at(0).extensions_used[0].what.rfind("ignored: dispersion needs spectral transport", 0), 0u);
  const std::string required = square_gltf(dir, material_with("KHR_materials_dispersion", {{"dispersion", 0.1}}),
                                           [](json& d) { d["extensionsRequired"] = {"KHR_materials_dispersion"}; });
  EXPECT_EQ(test::load_error(required), required + ": unsupported required extension KHR_materials_dispersion");
  EXPECT_FALSE(gltf_extension_supported("KHR_materials_dispersion"));
  for (const char* name : {"KHR_materials_clearcoat", "KHR_materials_sheen", "KHR_materials_transmission", "KHR_materials_volume",
                           "KHR_materials_ior", "KHR_materials_specular", "KHR_materials_anisotropy",
                           "KHR_materials_iridescence", "KHR_materials_diffuse_transmission", "KHR_materials_variants"})
    EXPECT_TRUE(gltf_extension_supported(name)) << name;
}

TEST(GltfMaterialExtensions, InfoPrintsEachExtensionAndWhatReliefDoesWithIt) {
  TempDir dir;
  const json m = {{"name", "Paint"},
                  {"extensions",
                   {{"KHR_materials_clearcoat", {{"clearcoatFactor", 1}, {"clearcoatNormalTexture", tex(0)}}},
                    {"KHR_materials_dispersion", {{"dispersion", 0.5}}},
                    {"EXT_made_up", json::object()}}}};
  const std::string path = square_gltf(dir, m);
  const test::CommandResult r = test::run_cli("info " + path);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("\n    EXT_made_up: ignored: relief does not implement it\n"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("\n    KHR_materials_clearcoat: rendered: GGX dielectric coat (IOR 1.5) over the base, factor 1, "
                          "roughness 0, its own normal map\n"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("\n    KHR_materials_dispersion: ignored: dispersion needs spectral transport"), std::string::npos)
      << r.output;
}

// --- KHR_materials_variants ---------------------------------------------------------------------------

// Materials 0 "Default", 1 "Red", 2 "Blue"; variants "red" (1) and "blue" (2), mapped on the primitive.
std::string variants_gltf(const TempDir& dir, const std::function<void(json&)>& change = {}) {
  return square_gltf(dir, {{"name", "Default"}}, [&](json& d) {
    d["materials"].push_back({{"name", "Red"}, {"pbrMetallicRoughness", {{"baseColorFactor", {1, 0, 0, 1}}}}});
    d["materials"].push_back({{"name", "Blue"}, {"pbrMetallicRoughness", {{"baseColorFactor", {0, 0, 1, 1}}}}});
    d["extensionsUsed"] = {"KHR_materials_variants"};
    d["extensions"]["KHR_materials_variants"]["variants"] = {{{"name", "red"}}, {{"name", "blue"}}};
    d["meshes"][0]["primitives"][0]["extensions"]["KHR_materials_variants"]["mappings"] = {
        {{"material", 1}, {"variants", {0}}}, {{"material", 2}, {"variants", {1}}}};
    if (change) change(d);
  });
}

TEST(GltfMaterialVariants, TheChosenVariantsMaterialIsUsed) {
  TempDir dir;
  const std::string path = variants_gltf(dir);
  const Scene plain = load_scene(path);
  EXPECT_EQ(plain.variants, (std::vector<std::string>{"red", "blue"}));
  EXPECT_EQ(plain.active_variant, -1);
  EXPECT_EQ(plain.materials.at(size_t(plain.meshes.at(0).material)).name, "Default");
  for (auto [name, material] : {std::pair{"red", "Red"}, std::pair{"blue", "Blue"}}) {
    LoadOptions o;
    o.variant = name;
    const Scene s = load_scene(path, o);
    EXPECT_EQ(s.variants[size_t(s.active_variant)], name);
    EXPECT_EQ(s.materials.at(size_t(s.meshes.at(0).material)).name, material);
  }
}

TEST(GltfMaterialVariants, UnknownNamesAndFilesWithoutVariantsAreErrors) {
  TempDir dir;
  const std::string path = variants_gltf(dir);
  LoadOptions o;
  o.variant = "green";
  try {
    load_scene(path, o);
    ADD_FAILURE() << "loaded";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), path + ": variant 'green' is not one of the file's variants: 'red', 'blue'");
  }
  const std::string none = square_gltf(dir, {{"name", "M"}}, {}, {255, 255, 255, 255, 255, 255, 255, 255}, "none.gltf");
  const test::CommandResult r = test::run_cli("render " + none + " --variant red --width 4 --height 4 --spp 1 -q -o " +
                                              dir.file("x.png"));
  test::expect_one_line_error(r, {none, "variant 'red' asked for, but the file has no KHR_materials_variants"});
  const test::CommandResult bad = test::run_cli("render " + path + " --variant green --width 4 --height 4 --spp 1 -q -o " +
                                                dir.file("x.png"));
  test::expect_one_line_error(bad, {path, "'green' is not one of the file's variants: 'red', 'blue'"});
  // A mapping naming a variant or material the file lacks.
  const std::string wrong_variant = variants_gltf(dir, [](json& d) {
    d["meshes"][0]["primitives"][0]["extensions"]["KHR_materials_variants"]["mappings"][1]["variants"] = {5};
  });
  EXPECT_EQ(test::load_error(wrong_variant),
            wrong_variant + ": mesh 0 primitive 0 KHR_materials_variants mappings[1] names variant 5 but the file has 2");
  const std::string wrong_material = variants_gltf(dir, [](json& d) {
    d["meshes"][0]["primitives"][0]["extensions"]["KHR_materials_variants"]["mappings"][0]["material"] = 9;
  });
  EXPECT_EQ(test::load_error(wrong_material),
            wrong_material + ": mesh 0 primitive 0 KHR_materials_variants mappings[0] uses material 9 but the file has only 3");
}

TEST(GltfMaterialVariants, MembersOfTheWrongTypeFollowTheExtensionPolicy) {
  TempDir dir;
  const std::string root = variants_gltf(dir, [](json& d) { d["extensions"]["KHR_materials_variants"]["variants"] = {"red"}; });
  Scene s;
  EXPECT_EQ(warnings_of([&] { s = load_scene(root); }),
            "warning: " + root +
                ": root KHR_materials_variants variants[0] is \"red\", not an object with a string name; ignoring "
                "KHR_materials_variants there\n");
  EXPECT_TRUE(s.variants.empty());
  const std::string mapping = variants_gltf(dir, [](json& d) {
    d["extensionsRequired"] = {"KHR_materials_variants"};
    d["meshes"][0]["primitives"][0]["extensions"]["KHR_materials_variants"]["mappings"][0]["variants"] = {"0"};
  });
  EXPECT_EQ(test::load_error(mapping),
            mapping + ": mesh 0 primitive 0 KHR_materials_variants mappings[0] variants is [\"0\"], not an array of "
                      "non-negative integers (KHR_materials_variants is in extensionsRequired)");
}

TEST(GltfMaterialVariants, InfoListsTheVariants) {
  TempDir dir;
  const std::string path = variants_gltf(dir);
  const test::CommandResult r = test::run_cli("info " + path + " --variant blue");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("variants: 2\n  variant 0 'red'\n  variant 1 'blue' (active)\n"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("material 2, normals supplied"), std::string::npos) << r.output;  // the mesh takes Blue
}

// --- KHR_materials_specular's textures in shading -----------------------------------------------------

// The radiance sums of a small render of `path` under a white environment.
std::vector<float> render_radiance(const std::string& path) {
  RenderOptions o;
  o.scene = path;
  o.width = 12;
  o.height = 12;
  o.spp = 4;
  o.seed = 3;
  o.threads = 2;
  o.env = "1,1,1";
  o.look_from = "0.3,0.4,2";
  o.look_at = "0,0,0";
  o.quiet = true;
  const RenderJob job = prepare_render_job(o);
  Accumulation acc(job.settings.width, job.settings.height, job.settings.aovs, job.settings_hash);
  EXPECT_TRUE(render_progressive(job.scene, job.camera, job.settings, acc, RenderControl{}));
  return acc.radiance;
}

TEST(GltfMaterialExtensions, SpecularTexturesMultiplyTheirFactors) {
  // A texture of alpha 0 (specularTexture) or black RGB (specularColorTexture) zeroes its factor at
  // every texel and every mip level, so the image is bit-identical to a factor of 0 — and differs
  // from the material without the extension (a dielectric's specular lobe is visible).
  TempDir dir;
  const std::vector<unsigned char> clear = {255, 255, 255, 0, 255, 255, 255, 0};
  const std::vector<unsigned char> black = {0, 0, 0, 255, 0, 0, 0, 255};
  const json dielectric = {{"metallicFactor", 0}, {"roughnessFactor", 0.3}};
  auto spec = [&](const json& ext) { return json{{"pbrMetallicRoughness", dielectric}, {"extensions", {{"KHR_materials_specular", ext}}}}; };
  const auto plain = render_radiance(square_gltf(dir, {{"pbrMetallicRoughness", dielectric}}, {}, clear, "plain.gltf"));
  const auto alpha0 = render_radiance(square_gltf(dir, spec({{"specularTexture", tex(0)}}), {}, clear, "a.gltf"));
  const auto factor0 = render_radiance(square_gltf(dir, spec({{"specularFactor", 0}}), {}, clear, "f.gltf"));
  const auto color0 = render_radiance(square_gltf(dir, spec({{"specularColorTexture", tex(0)}}), {}, black, "c.gltf"));
  const auto color_factor0 = render_radiance(square_gltf(dir, spec({{"specularColorFactor", {0, 0, 0}}}), {}, black, "cf.gltf"));
  EXPECT_EQ(alpha0, factor0);
  EXPECT_EQ(color0, color_factor0);
  EXPECT_NE(plain, factor0);
  EXPECT_NE(plain, color_factor0);
}

}  // namespace
}  // namespace relief
