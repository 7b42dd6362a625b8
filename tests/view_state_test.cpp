// relief view's state (tools/view/view_state.h): the JSON merge takes what docs/view_api.md says
// and refuses anything else with one line naming the field, changing nothing; and the command line
// a state prints renders, through `relief render`, the very image the session shows at the same
// spp (every pixel's code; save.png and its EXR byte for byte and float for float), also after
// display changes, a restart, a stop and a continue.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <fstream>
#include <iterator>
#include <sstream>

#include "relief/error.h"
#include "relief/image/image.h"
#include "relief/tools/view/view_session.h"
#include "relief/tools/view/view_state.h"
#include "test_support.h"

using namespace relief;
using relief::test::run_cli;
using relief::test::TempDir;

namespace {

// The relief::Error message of merging `json` into `state` ("" when it merges).
std::string merge_error(ViewState& state, const std::string& json) {
  try {
    merge_view_state(state, json);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

bool same(Vec3f a, Vec3f b) { return a.x == b.x && a.y == b.y && a.z == b.z; }

std::string read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

// The 8-bit codes of a PNG (from bytes or a file), exactly: decoded floats are code / 255.
std::vector<float> png_pixels(const std::vector<unsigned char>& bytes) {
  const Image img = decode_image(bytes.data(), bytes.size(), "frame.png");
  std::vector<float> p = img.pixels;
  p.push_back(float(img.width));
  p.push_back(float(img.height));
  p.push_back(float(img.channels));
  return p;
}
std::vector<float> png_pixels(const std::string& path) {
  const std::string b = read_file(path);
  return png_pixels(std::vector<unsigned char>(b.begin(), b.end()));
}

// Whether a frame shows exactly the pixels of a PNG file.
bool frame_is_file(const ViewSession::Frame& f, const std::string& path) {
  return f.png && png_pixels(*f.png) == png_pixels(path);
}

// The command's arguments after "relief ", without its "-o view.png" (the test names the output).
std::string command_args(const std::string& command) {
  const std::string prefix = "relief ", suffix = " -o view.png";
  EXPECT_EQ(command.rfind(prefix, 0), 0u) << command;
  EXPECT_GE(command.size(), suffix.size());
  EXPECT_EQ(command.substr(command.size() - suffix.size()), suffix) << command;
  return command.substr(prefix.size(), command.size() - prefix.size() - suffix.size());
}

bool wait_complete(ViewSession& s, int seconds = 60) {
  return s.wait_until([](const ViewProgress& p) { return !p.running && p.spp == p.target_spp && p.frame > 0; },
                      std::chrono::seconds(seconds));
}

}  // namespace

TEST(ViewState, MergesASubsetAndKeepsTheRest) {
  ViewState s;
  merge_view_state(s, R"({"look_from": [1, 2, 3], "fov": 30.5, "spp": 7, "env": "0.5,0.25,1", "aov": "tangent",
                          "preview": true, "tonemap": "aces", "exposure": -1.5, "shading_normals": "flip",
                          "normal_maps": "off", "normal_map_convention": "directx"})");
  EXPECT_TRUE(same(s.look_from, {1, 2, 3}));
  EXPECT_TRUE(same(s.look_at, ViewState().look_at));
  EXPECT_EQ(s.fov, 30.5f);
  EXPECT_EQ(s.spp, 7);
  EXPECT_EQ(s.env, "0.5,0.25,1");
  EXPECT_EQ(s.aov, "tangent");
  EXPECT_TRUE(s.preview);
  EXPECT_EQ(s.tonemap, "aces");
  EXPECT_EQ(s.exposure, -1.5f);
  EXPECT_EQ(s.shading_normals, "flip");
  EXPECT_EQ(s.normal_maps, "off");
  EXPECT_EQ(s.normal_map_convention, "directx");
  // An empty object changes nothing.
  const ViewState before = s;
  merge_view_state(s, "{}");
  EXPECT_EQ(view_state_json(s), view_state_json(before));
}

TEST(ViewState, JsonRoundTripsEveryFieldExactly) {
  ViewState s;
  s.look_from = {0.1f, -2.7182817f, 1e-7f};
  s.look_at = {3.14159274f, 0, -1};
  s.up = {0, 0.70710677f, 0.70710677f};
  s.fov = 33.3333321f;
  s.spp = 123;
  s.env = "white";
  s.aov = "depth";
  s.exposure = 0.1f;
  ViewState t;
  merge_view_state(t, view_state_json(s));
  EXPECT_EQ(view_state_json(t), view_state_json(s));
  EXPECT_TRUE(same(t.look_from, s.look_from) && same(t.look_at, s.look_at) && same(t.up, s.up));
  EXPECT_EQ(t.fov, s.fov);
  EXPECT_EQ(t.exposure, s.exposure);
}

TEST(ViewState, BadUpdatesAreOneLineErrorsAndChangeNothing) {
  const struct {
    const char* json;
    const char* message;
  } cases[] = {
      {"", "state: not JSON"},
      {"{\"fov\": 30", "state: not JSON"},
      {"[1, 2]", "state: expected a JSON object"},
      {"\"fov\"", "state: expected a JSON object"},
      {R"({"fov": 30, "colour": 1})", "state: unknown field \"colour\""},
      {R"({"fov": 0})", "state: fov: expected degrees > 0 and < 180, got 0"},
      {R"({"fov": 180})", "state: fov: expected degrees > 0 and < 180, got 180"},
      {R"({"fov": "30"})", "state: fov: expected a number, got \"30\""},
      {R"({"fov": 1e300})", "state: fov: expected a finite number"},
      {R"({"look_from": [1, 2]})", "state: look_from: expected [x, y, z] (three numbers), got [1,2]"},
      {R"({"look_at": [1, "2", 3]})", "state: look_at: expected a number"},
      {R"({"up": {"x": 1}})", "state: up: expected [x, y, z]"},
      {R"({"look_from": [0, 0, 0], "look_at": [0, 0, 0]})", "state: look_from and look_at must differ"},
      {R"({"spp": 0})", "state: spp: expected an integer from 1 to 2147483647, got 0"},
      {R"({"spp": 2.5})", "state: spp: expected an integer"},
      {R"({"spp": 3000000000})", "state: spp: expected an integer"},
      {R"({"spp": -1})", "state: spp: expected an integer"},
      {R"({"normal_maps": true})", "state: normal_maps: expected on or off, got true"},
      {R"({"normal_map_convention": "OpenGL"})", "state: normal_map_convention: expected file, opengl or directx"},
      {R"({"shading_normals": "bent"})", "state: shading_normals: expected matte, schussler, flip, chiang or estevez"},
      {R"({"env": "/etc/passwd"})", "state: env: expected scene, sky, white or \"r,g,b\""},
      {R"({"env": "sky.hdr"})", "state: env: expected scene, sky, white"},
      {R"({"env": "1,1,-1"})", "state: env: expected"},
      {R"({"env": "1,1,nan"})", "state: env: expected"},
      {R"({"env": [1, 1, 1]})", "state: env: expected"},
      {R"({"preview": "yes"})", "state: preview: expected true or false"},
      {R"({"aov": "shininess"})", "state: aov: expected beauty, normal, geometric_normal"},
      {R"({"exposure": null})", "state: exposure: expected a number, got null"},
      {R"({"tonemap": "filmic"})", "state: tonemap: expected clamp, aces or reinhard"},
      {"[[[[[[[[[[[[[[[[[[[[1]]]]]]]]]]]]]]]]]]]", "state: JSON nested deeper than a state is"},
      {R"({"fov": 30, "fov": 40, "spp": "many"})", "state: spp"},
  };
  for (const auto& c : cases) {
    ViewState s;
    s.fov = 12;
    const std::string before = view_state_json(s);
    const std::string m = merge_error(s, c.json);
    EXPECT_NE(m.find(c.message), std::string::npos) << c.json << " -> '" << m << "'";
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    EXPECT_EQ(view_state_json(s), before) << c.json << " changed the state";
  }
}

TEST(ViewState, OnlyNonDisplayFieldsRestart) {
  const ViewState a;
  for (const char* display : {R"({"aov": "normal"})", R"({"exposure": 2})", R"({"tonemap": "reinhard"})"}) {
    ViewState b = a;
    merge_view_state(b, display);
    EXPECT_FALSE(view_restarts(a, b)) << display;
  }
  for (const char* field : {R"({"look_from": [0, 0, 2]})", R"({"look_at": [0, 1, 0]})", R"({"up": [1, 0, 0]})",
                            R"({"fov": 20})", R"({"normal_maps": "off"})", R"({"normal_map_convention": "opengl"})",
                            R"({"shading_normals": "estevez"})", R"({"spp": 3})", R"({"env": "sky"})",
                            R"({"preview": true})"}) {
    ViewState b = a;
    merge_view_state(b, field);
    EXPECT_TRUE(view_restarts(a, b)) << field;
  }
}

TEST(ViewState, CommandLineNamesTheStateAndQuotesForTheShell) {
  RenderOptions base;
  base.scene = "my scene's.glb";
  base.width = 100;
  base.height = 50;
  base.seed = 9;
  base.max_depth = 3;
  ViewState s;
  merge_view_state(s, R"({"look_from": [1, 2, 3], "look_at": [0, 0.5, 0], "up": [0, 1, 0], "fov": 35, "spp": 16,
                          "env": "white", "normal_map_convention": "directx", "shading_normals": "chiang",
                          "aov": "bitangent", "exposure": 1, "tonemap": "aces"})");
  EXPECT_EQ(view_render_command(base, s),
            "relief render 'my scene'\\''s.glb' --width 100 --height 50 --spp 16 --max-depth 3 --seed 9 --look-from 1,2,3 "
            "--look-at 0,0.5,0 --up 0,1,0 --fov 35 --normal-map-convention directx --shading-normals chiang --env 1,1,1 "
            "--aov bitangent --exposure 1 --tonemap aces -o view.png");
  // "scene" keeps the command line's --env, "file" drops the convention.
  base.env = "0.2,0.2,0.2";
  merge_view_state(s, R"({"env": "scene", "normal_map_convention": "file", "aov": "beauty"})");
  const std::string c = view_render_command(base, s);
  EXPECT_NE(c.find("--env 0.2,0.2,0.2"), std::string::npos) << c;
  EXPECT_EQ(c.find("--normal-map-convention"), std::string::npos) << c;
  EXPECT_EQ(c.find("--aov"), std::string::npos) << c;
  // The command line's displacement method carries over (the default is left out).
  EXPECT_EQ(c.find("--displacement-method"), std::string::npos) << c;
  base.displacement_method = "direct";
  EXPECT_NE(view_render_command(base, s).find(" --displacement-method direct "), std::string::npos);
}

// The session's image at its target spp is the image of the command it prints: PNG bytes and EXR
// floats equal, for the demo seen from its own camera (the state the session derives from it).
TEST(ViewState, CommandRendersTheSessionsImage) {
  TempDir dir;
  RenderOptions o;
  o.width = 48;
  o.height = 36;
  o.spp = 6;
  o.seed = 11;
  ViewSession session(o, std::cerr);
  ASSERT_TRUE(wait_complete(session));
  nlohmann::json status = nlohmann::json::parse(session.status_json());
  const std::string command = status["command"];
  const auto r = run_cli(command_args(command) + " -q -o " + dir.file("cli.png"));
  ASSERT_EQ(r.exit_code, 0) << command << "\n" << r.output;
  const ViewSession::Frame f = session.frame();
  ASSERT_TRUE(f.png);
  EXPECT_EQ(f.spp, 6u);
  EXPECT_TRUE(frame_is_file(f, dir.file("cli.png"))) << "the frame's pixels differ from " << command;
  // The saved PNG is the command's file byte for byte; the saved EXR's radiance is the command's EXR.
  const std::vector<unsigned char> saved = session.save("png");
  EXPECT_TRUE(std::string(saved.begin(), saved.end()) == read_file(dir.file("cli.png")));
  ASSERT_EQ(run_cli(command_args(command) + " -q -o " + dir.file("cli.exr")).exit_code, 0);
  const std::vector<unsigned char> exr = session.save("exr");
  const ExrChannels a = decode_exr_channels(exr.data(), exr.size(), "save.exr");
  const ExrChannels b = read_exr_channels(dir.file("cli.exr"));
  for (const char* c : {"R", "G", "B"}) EXPECT_TRUE(a.channels.at(c) == b.channels.at(c)) << c;
  EXPECT_EQ(a.attributes.at("relief:spp"), "6");
}

// The same after display changes and a restart into a state with every kind of field changed,
// rendered with a stop and a continue on the way.
TEST(ViewState, CommandRendersTheSessionsImageAfterChangesStopAndContinue) {
  TempDir dir;
  RenderOptions o;
  o.scene = test::test_data("gltf/NormalTangentMirrorTest/NormalTangentMirrorTest.gltf");
  ASSERT_TEST_DATA(o.scene);
  o.width = 40;
  o.height = 40;
  o.spp = 4;
  ViewSession session(o, std::cerr);
  session.update_state(R"({"look_from": [0.3, 0.4, 2.2], "look_at": [0, 0.1, 0], "up": [0.1, 1, 0], "fov": 41.5,
                           "spp": 12, "env": "0.8,0.9,1", "normal_map_convention": "directx",
                           "shading_normals": "estevez", "normal_maps": "on", "exposure": 0.5, "tonemap": "reinhard"})");
  ASSERT_TRUE(session.wait_until([](const ViewProgress& p) { return p.spp >= 2; }, std::chrono::seconds(60)));
  session.stop();
  ASSERT_TRUE(session.wait_until([](const ViewProgress& p) { return !p.running; }, std::chrono::seconds(60)));
  const uint32_t stopped_at = session.progress().spp;
  EXPECT_LT(stopped_at, 12u);
  session.resume();
  ASSERT_TRUE(wait_complete(session));
  for (const char* aov : {"beauty", "bitangent"}) {
    session.update_state(std::string(R"({"aov": ")") + aov + "\"}");
    EXPECT_EQ(session.progress().spp, 12u) << "a display change restarted the render";
    const std::string command = nlohmann::json::parse(session.status_json())["command"];
    const auto r = run_cli(command_args(command) + " -q -o " + dir.file("cli.png"));
    ASSERT_EQ(r.exit_code, 0) << command << "\n" << r.output;
    const std::string file = std::string(aov) == "beauty" ? "cli.png" : "cli.bitangent.png";
    EXPECT_TRUE(frame_is_file(session.frame(), dir.file(file))) << aov << ": " << command;
    const std::vector<unsigned char> saved = session.save("png");
    EXPECT_TRUE(std::string(saved.begin(), saved.end()) == read_file(dir.file(file))) << aov;
  }
}

// env "sky" is spelled --env sky in the command, and renders what the session rendered.
TEST(ViewState, SkyEnvironmentRoundTrips) {
  TempDir dir;
  RenderOptions o;
  o.width = 32;
  o.height = 24;
  o.spp = 2;
  ViewSession session(o, std::cerr);
  session.update_state(R"({"env": "sky", "normal_maps": "off"})");
  ASSERT_TRUE(wait_complete(session));
  const std::string command = nlohmann::json::parse(session.status_json())["command"];
  EXPECT_NE(command.find("--env sky"), std::string::npos) << command;
  EXPECT_NE(command.find("--normal-maps off"), std::string::npos) << command;
  ASSERT_EQ(run_cli(command_args(command) + " -q -o " + dir.file("cli.png")).exit_code, 0);
  EXPECT_TRUE(frame_is_file(session.frame(), dir.file("cli.png"))) << command;
}

// A displaced scene is tessellated for its camera: the session re-tessellates for each new
// full-resolution view, so its image is still the command's (not the first view's tessellation).
TEST(ViewState, DisplacedSceneFollowsTheCameraLikeTheCommand) {
  TempDir dir;
  RenderOptions o;
  o.demo = "surfaces";
  o.width = 40;
  o.height = 30;
  o.spp = 1;
  o.quiet = true;
  std::ostringstream notes;
  ViewSession session(o, notes);
  for (const char* change : {"{}", R"({"look_from": [1.5, 2.5, 6], "look_at": [0.5, 0.3, 0], "fov": 30})"}) {
    session.update_state(change);
    ASSERT_TRUE(wait_complete(session)) << change;
    const std::string command = nlohmann::json::parse(session.status_json())["command"];
    EXPECT_NE(command.find("--demo surfaces"), std::string::npos) << command;
    ASSERT_EQ(run_cli(command_args(command) + " -q -o " + dir.file("cli.png")).exit_code, 0) << command;
    EXPECT_TRUE(frame_is_file(session.frame(), dir.file("cli.png"))) << change << ": " << command;
  }
}
