// relief view's pixel inspector (tools/view/pixel_inspector.h): the accumulated radiance, sample
// count and AOVs it reports for a pixel are, after their trip through JSON (%.9g), the floats
// `relief render --aov ...` writes to its EXR for the same scene, camera, size, seed and spp; and
// the centre ray's record is consistent with itself and with the renderer's own functions.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>

#include "relief/error.h"
#include "relief/image/image.h"
#include "relief/shading/shading_frame.h"
#include "relief/tools/view/view_session.h"
#include "test_support.h"

using namespace relief;
using nlohmann::json;
using relief::test::run_cli;
using relief::test::TempDir;

namespace {

constexpr const char* kAllAovs = "normal,geometric_normal,tangent,bitangent,uv,albedo,depth";

// A JSON number as the float it was printed from (%.9g reads back exactly).
float f(const json& v) {
  EXPECT_TRUE(v.is_number()) << v.dump();
  return float(v.get<double>());
}
Vec3f v3(const json& v) { return {f(v[0]), f(v[1]), f(v[2])}; }

bool wait_complete(ViewSession& s) {
  return s.wait_until([](const ViewProgress& p) { return !p.running && p.spp == p.target_spp && p.frame > 0; },
                      std::chrono::seconds(120));
}

struct Case {
  std::string scene;  // empty: the demo
  std::string look_from, look_at;
  float fov;
  int width, height, spp;
  int64_t seed;
};

// Renders the case with the CLI to an EXR and in a session, and compares every accumulated field of
// the inspector at `pixels` with the EXR's channels. Returns the session's inspections.
std::vector<json> compare_with_cli(const Case& c, const std::vector<std::pair<int, int>>& pixels) {
  TempDir dir;
  std::string args = c.scene.empty() ? "render" : "render '" + c.scene + "'";
  args += " --width " + std::to_string(c.width) + " --height " + std::to_string(c.height) + " --spp " +
          std::to_string(c.spp) + " --seed " + std::to_string(c.seed) + " --look-from " + c.look_from + " --look-at " +
          c.look_at + " --fov " + std::to_string(c.fov) + " --aov " + kAllAovs + " -q -o " + dir.file("cli.exr");
  const auto r = run_cli(args);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  const ExrChannels exr = read_exr_channels(dir.file("cli.exr"));

  RenderOptions o;
  o.scene = c.scene;
  o.width = c.width;
  o.height = c.height;
  o.spp = c.spp;
  o.seed = c.seed;
  o.look_from = c.look_from;
  o.look_at = c.look_at;
  o.fov = c.fov;
  ViewSession session(o, std::cerr);
  EXPECT_TRUE(wait_complete(session));
  std::vector<json> out;
  for (auto [x, y] : pixels) {
    const json p = json::parse(pixel_inspection_json(session.inspect(x, y)));
    const size_t i = size_t(y) * size_t(c.width) + size_t(x);
    auto channel = [&](const std::string& name) { return exr.channels.at(name).at(i); };
    EXPECT_EQ(p["samples"].get<int>(), c.spp);
    EXPECT_EQ(exr.attributes.at("relief:spp"), std::to_string(c.spp));
    const char* rgb[] = {"R", "G", "B"};
    for (int k = 0; k < 3; ++k) EXPECT_EQ(f(p["radiance"][k]), channel(rgb[k])) << "radiance " << rgb[k] << " at " << x << "," << y;
    for (const char* aov : {"normal", "geometric_normal", "tangent", "bitangent", "albedo"})
      for (int k = 0; k < 3; ++k)
        EXPECT_EQ(f(p["aovs"][aov][k]), channel(std::string(aov) + "." + rgb[k])) << aov << " at " << x << "," << y;
    EXPECT_EQ(f(p["aovs"]["uv"][0]), channel("uv.U")) << x << "," << y;
    EXPECT_EQ(f(p["aovs"]["uv"][1]), channel("uv.V")) << x << "," << y;
    EXPECT_EQ(f(p["aovs"]["depth"]), channel("depth")) << x << "," << y;
    out.push_back(p);
  }
  return out;
}

// The centre-ray fields of a hit agree with each other and with shading/shading_frame.h.
void expect_consistent_centre_ray(const json& p, const Scene* scene = nullptr) {
  ASSERT_TRUE(p["hit"].get<bool>()) << p.dump();
  const Vec3f n = v3(p["normal"]), t = v3(p["tangent"]), b = v3(p["bitangent"]);
  const float w = f(p["sign"]);
  EXPECT_TRUE(w == 1 || w == -1) << w;
  EXPECT_NEAR(length(n), 1, 1e-6);
  EXPECT_NEAR(length(t), 1, 1e-6);
  EXPECT_NEAR(dot(n, t), 0, 1e-6);
  const Vec3f expect_b = cross(n, t) * w;
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(b[k], expect_b[k], 1e-6) << "B = w cross(N, T), component " << k;
  const Vec3f bary = v3(p["barycentrics"]);
  EXPECT_NEAR(bary.x + bary.y + bary.z, 1, 1e-6);
  for (int k = 0; k < 3; ++k) EXPECT_GE(bary[k], -1e-6f);
  EXPECT_NEAR(length(v3(p["geometric_normal"])), 1, 1e-6);
  EXPECT_NEAR(length(v3(p["shading_normal"])), 1, 1e-5);
  EXPECT_GE(f(p["uv_footprint"]), 0);
  EXPECT_GE(f(p["mip_level"]), 0);
  if (!p["normal_map"].is_null()) {
    const json& m = p["normal_map"];
    const json& tx = m["texel"];
    const Vec4f texel{f(tx[0]), f(tx[1]), f(tx[2]), f(tx[3])};
    const bool y_down = m["convention"] == "directx";
    EXPECT_TRUE(m["convention"] == "opengl" || y_down);
    const Vec3f decoded = v3(m["decoded"]);
    // The texel of a normal map as lookups return it (Z reconstructed for two-channel maps) is
    // decoded by the renderer's own rule to exactly the reported normal.
    for (int channels : {3}) {
      const Vec3f again = decode_normal_texel(texel, channels, f(m["scale"]), y_down);
      for (int k = 0; k < 3; ++k) EXPECT_EQ(decoded[k], again[k]) << "decoded[" << k << "] of " << tx.dump();
    }
    EXPECT_NEAR(length(decoded), 1, 1e-6);
  }
  if (scene) {
    // The position is the triangle's corners weighted by the barycentrics.
    const std::string name = p["primitive"] == "0" ? p["mesh"].get<std::string>()
                                                   : p["mesh"].get<std::string>() + " #" + p["primitive"].get<std::string>();
    const Mesh* mesh = nullptr;
    for (const Mesh& m : scene->meshes)
      if (m.name == name) mesh = &m;
    ASSERT_NE(mesh, nullptr) << name;
    const uint32_t tri = p["triangle"].get<uint32_t>();
    ASSERT_LT(tri, mesh->triangle_count());
    const Vec3f q = mesh->vertex(tri, 0) * bary.x + mesh->vertex(tri, 1) * bary.y + mesh->vertex(tri, 2) * bary.z;
    const Vec3f pos = v3(p["position"]);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(pos[k], q[k], 1e-5) << k;
    EXPECT_EQ(p["material"], scene->materials[size_t(mesh->material)].name);
  }
}

}  // namespace

// The Khronos normal-map test (2048² maps, MikkTSpace tangents generated): hits on the spheres and
// the background plate, and a corner.
TEST(ViewInspector, AccumulatedValuesAreTheCliExrsOnAGltf) {
  const std::string scene = test::test_data("gltf/NormalTangentTest/NormalTangentTest.glb");
  ASSERT_TEST_DATA(scene);
  const Case c{scene, "0.2,0.1,2.6", "0,0,0", 38, 56, 40, 5, 77};
  const std::vector<json> p = compare_with_cli(c, {{10, 2}, {28, 4}, {45, 10}, {12, 18}, {30, 26}, {47, 30}, {0, 0}, {2, 20}});
  int hits = 0, mapped = 0;
  for (const json& q : p) {
    if (!q["hit"].get<bool>()) continue;
    ++hits;
    mapped += !q["normal_map"].is_null();
    expect_consistent_centre_ray(q);
  }
  EXPECT_GE(hits, 5);
  EXPECT_GE(mapped, 5);
  EXPECT_FALSE(p[6]["hit"].get<bool>()) << p[6].dump();
}

// The demo: a miss (sky) and hits on each object, with the default camera overridden.
TEST(ViewInspector, AccumulatedValuesAreTheCliExrsOnTheDemo) {
  const Case c{"", "0,1.7,5.2", "0,0.6,0", 40, 64, 48, 4, 3};
  const std::vector<json> p = compare_with_cli(c, {{32, 30}, {20, 26}, {46, 25}, {32, 45}, {2, 2}, {63, 47}});
  int hits = 0;
  for (const json& q : p) hits += q["hit"].get<bool>();
  EXPECT_GE(hits, 4);
  EXPECT_FALSE(p[4]["hit"].get<bool>()) << "the top-left corner should see the sky: " << p[4].dump();
  EXPECT_TRUE(p[4]["normal"].is_null());
  for (const json& q : p)
    if (q["hit"].get<bool>()) expect_consistent_centre_ray(q);
}

// Positions and names against the scene itself (loaded the way the session loads it).
TEST(ViewInspector, CentreRayRecordMatchesTheScene) {
  RenderOptions o;
  o.scene = test::test_data("gltf/NormalTangentMirrorTest/NormalTangentMirrorTest.gltf");
  ASSERT_TEST_DATA(o.scene);
  o.width = 48;
  o.height = 48;
  o.spp = 1;
  o.quiet = true;
  const RenderJob job = prepare_render_job(o);
  ViewSession session(o, std::cerr);
  ASSERT_TRUE(wait_complete(session));
  int hits = 0;
  std::pair<int, int> a_hit{-1, -1};
  for (int y = 10; y < 38; y += 3)
    for (int x = 6; x < 42; x += 3) {
      const json p = json::parse(pixel_inspection_json(session.inspect(x, y)));
      if (!p["hit"].get<bool>()) continue;
      ++hits;
      a_hit = {x, y};
      expect_consistent_centre_ray(p, &job.scene);
      EXPECT_FALSE(p["normal_map"].is_null()) << "every material of the test has a normal map";
    }
  EXPECT_GE(hits, 40);
  // The tangent check ran on the file (its TANGENT against MikkTSpace), the normal maps were measured.
  ASSERT_TRUE(session.wait_for_diagnostics(std::chrono::seconds(60)));
  const json status = json::parse(session.status_json());
  EXPECT_TRUE(status["diagnostics_ready"].get<bool>());
  ASSERT_FALSE(status["tangent_check"].is_null()) << status.dump();
  EXPECT_GT(status["tangent_check"]["corners"].get<int>(), 0);
  ASSERT_EQ(status["normal_maps"].size(), 1u);
  EXPECT_EQ(status["normal_maps"][0]["convention_in_use"], "opengl");
  EXPECT_EQ(status["normal_maps"][0]["guess"], "opengl") << status["normal_maps"].dump();
  EXPECT_FALSE(status["normal_maps"][0]["disagrees"].get<bool>());
  // Overriding the convention makes the guess disagree, and the decode follows the override.
  session.update_state(R"({"normal_map_convention": "directx"})");
  ASSERT_TRUE(wait_complete(session));
  const json s2 = json::parse(session.status_json());
  EXPECT_EQ(s2["normal_maps"][0]["convention_in_use"], "directx");
  EXPECT_TRUE(s2["normal_maps"][0]["disagrees"].get<bool>());
  const json p = json::parse(pixel_inspection_json(session.inspect(a_hit.first, a_hit.second)));
  ASSERT_TRUE(p["hit"].get<bool>());
  EXPECT_EQ(p["normal_map"]["convention"], "directx");
}

TEST(ViewInspector, PixelsOutsideTheImageAreRefused) {
  RenderOptions o;
  o.width = 16;
  o.height = 8;
  o.spp = 1;
  ViewSession session(o, std::cerr);
  for (auto [x, y] : std::vector<std::pair<int, int>>{{-1, 0}, {0, -1}, {16, 0}, {0, 8}, {1 << 30, 3}}) {
    try {
      session.inspect(x, y);
      ADD_FAILURE() << x << "," << y << " was inspected";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("outside the 16x8 image"), std::string::npos) << e.what();
    }
  }
  EXPECT_NO_THROW(session.inspect(15, 7));
}
