// `relief tangents`: --dump reproduces the reference vectors byte for byte, --check measures the
// Khronos model's supplied tangents, -o writes a self-contained GLB with TANGENT, and bad input is
// a one-line error.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>

#include "relief/scene/load_scene.h"
#include "test_support.h"

using namespace relief;
using relief::test::run_cli;
using relief::test::TempDir;

namespace {

std::string read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

// "sign disagreements: N" and the max angle from --check output.
void parse_check(const std::string& out, int* disagreements, double* max_angle) {
  std::smatch m;
  ASSERT_TRUE(std::regex_search(out, m, std::regex("sign disagreements: ([0-9]+)"))) << out;
  *disagreements = std::stoi(m[1]);
  ASSERT_TRUE(std::regex_search(out, m, std::regex("max ([0-9.]+)"))) << out;
  *max_angle = std::stod(m[1]);
}

}  // namespace

TEST(TangentTool, DumpMatchesEveryReferenceVectorByteForByte) {
  std::string root = test::shared_testdata();
  if (root.empty()) GTEST_SKIP() << "SKIPPED: ../shared/testdata is absent, no reference vectors";
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(root + "/mikktspace")) {
    if (e.path().extension() != ".obj") continue;
    std::string expected_path = e.path().parent_path() / (e.path().stem().string() + ".tangents.txt");
    auto r = run_cli("tangents '" + e.path().string() + "' --dump 2>/dev/null");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(r.output, read_file(expected_path)) << e.path();
    ++files;
  }
  std::printf("relief tangents --dump: %d reference files compared byte for byte\n", files);
  EXPECT_GE(files, 10);
}

TEST(TangentTool, CheckMirrorTestSuppliedTangents) {
  std::string root = test::shared_testdata();
  if (root.empty()) GTEST_SKIP() << "SKIPPED: ../shared/testdata is absent";
  auto r = run_cli("tangents " + root + "/gltf/NormalTangentMirrorTest/NormalTangentMirrorTest.gltf --check");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::printf("%s", r.output.c_str());
  int disagreements = -1;
  double max_angle = -1;
  parse_check(r.output, &disagreements, &max_angle);
  EXPECT_EQ(disagreements, 0);  // the exporter used MikkTSpace: signs agree everywhere
  EXPECT_LT(max_angle, 0.1);
}

TEST(TangentTool, WritesSelfContainedGlbWithTangents) {
  std::string root = test::shared_testdata();
  if (root.empty()) GTEST_SKIP() << "SKIPPED: ../shared/testdata is absent";
  TempDir dir;
  const std::string out = dir.file("with_tangents.glb");
  auto r = run_cli("tangents " + root + "/gltf/NormalTangentTest/NormalTangentTest.glb -o " + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  Scene s = load_scene(out);
  ASSERT_EQ(s.meshes.size(), 1u);
  EXPECT_EQ(s.meshes[0].tangents.size(), s.meshes[0].positions.size());
  EXPECT_EQ(s.meshes[0].triangle_count(), 7774u);
  EXPECT_FALSE(s.textures.empty());  // images travelled into the GLB
  auto c = run_cli("tangents " + out + " --check");
  ASSERT_EQ(c.exit_code, 0) << c.output;
  int disagreements = -1;
  double max_angle = -1;
  parse_check(c.output, &disagreements, &max_angle);
  EXPECT_EQ(disagreements, 0);
  EXPECT_LT(max_angle, 1e-3);  // what was written is what MikkTSpace computes

  // A .gltf with external .bin and textures becomes one GLB that loads from anywhere.
  const std::string out2 = dir.file("mirror.glb");
  auto w = run_cli("tangents " + root + "/gltf/NormalTangentMirrorTest/NormalTangentMirrorTest.gltf -o " + out2);
  ASSERT_EQ(w.exit_code, 0) << w.output;
  Scene m = load_scene(out2);
  EXPECT_EQ(m.meshes[0].triangle_count(), 5240u);
  EXPECT_EQ(m.textures.size(), 3u);
}

TEST(TangentTool, ObjWithoutNormalsGetsFlatNormalsAndSaysSo) {
  TempDir dir;
  test::write_text_file(dir.file("q.obj"), "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3 4/4\n");
  auto r = run_cli("tangents " + dir.file("q.obj") + " --dump");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("computed flat face normals"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("0 3 1 0 0 1"), std::string::npos) << r.output;  // quad corner 3: +X, sign +1
}

TEST(TangentToolErrors, BadInputsAreOneLineErrors) {
  TempDir dir;
  test::write_text_file(dir.file("penta.obj"),
                        "v 0 0 0\nv 1 0 0\nv 2 1 0\nv 1 2 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\nf 1/1/1 2/1/1 3/1/1 4/1/1 5/1/1\n");
  test::write_text_file(dir.file("nouv.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\n");
  test::write_text_file(dir.file("nan.obj"), "v 0 0 0\nv 1e999 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\nf 1/1/1 2/1/1 3/1/1\n");
  struct Case {
    std::string args, fragment;
  } cases[] = {
      {"tangents " + dir.file("penta.obj") + " --dump", "5 corners"},
      {"tangents " + dir.file("nouv.obj") + " --dump", "UVs"},
      {"tangents " + dir.file("nan.obj") + " --dump", "finite"},
      {"tangents " + dir.file("missing.obj") + " --dump", "missing.obj"},
      {"tangents " + dir.file("penta.obj"), "--dump"},
      {"tangents " + dir.file("nouv.obj") + " -o " + dir.file("x.glb"), "x.glb"},
  };
  for (const Case& c : cases) {
    auto r = run_cli(c.args);
    EXPECT_NE(r.exit_code, 0) << c.args;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    EXPECT_NE(r.output.find(c.fragment), std::string::npos) << c.args << " -> " << r.output;
  }
}
