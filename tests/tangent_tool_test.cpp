// `relief tangents`: --dump reproduces the reference vectors byte for byte, --check measures the
// Khronos model's supplied tangents, -o writes a self-contained GLB with TANGENT, and bad input is
// a one-line error.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include <tiny_gltf.h>

#include "relief/scene/load_scene.h"
#include "relief/tools/tangent_tool.h"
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
  std::string root = test::test_data_dir();
  ASSERT_TEST_DATA(root + "/mikktspace");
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
  std::string root = test::test_data_dir();
  ASSERT_TEST_DATA(root + "/gltf");
  auto r = run_cli("tangents " + root + "/gltf/NormalTangentMirrorTest/NormalTangentMirrorTest.gltf --check");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::printf("%s", r.output.c_str());
  int disagreements = -1;
  double max_angle = -1;
  parse_check(r.output, &disagreements, &max_angle);
  EXPECT_EQ(disagreements, 0);  // the exporter used MikkTSpace: signs agree everywhere
  EXPECT_LT(max_angle, 0.1);
}

// check_file_tangents (what relief view reports) holds the figures --check prints.
TEST(TangentTool, CheckAsDataHasThePrintedFigures) {
  const std::string path = test::test_data("gltf/NormalTangentMirrorTest/NormalTangentMirrorTest.gltf");
  ASSERT_TEST_DATA(path);
  auto r = run_cli("tangents " + path + " --check");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ostringstream notes;
  const TangentCheck c = check_file_tangents(path, LoadOptions{}, notes);
  EXPECT_CONTAINS(r.output, std::to_string(c.corners) + " corners compared");
  EXPECT_EQ(c.corners, 15720u);
  EXPECT_CONTAINS(r.output, "sign disagreements: " + std::to_string(c.sign_disagreements));
  char line[200];
  std::snprintf(line, sizeof line, "median %.4f, 90%% %.4f, 99%% %.4f, max %.4f", c.median_deg, c.p90_deg, c.p99_deg, c.max_deg);
  EXPECT_CONTAINS(r.output, line);
  EXPECT_GT(c.max_deg, 0);
  // A file without TANGENT: nothing compared.
  const TangentCheck none = check_file_tangents(test::test_data("gltf/NormalTangentTest/NormalTangentTest.glb"), LoadOptions{}, notes);
  EXPECT_EQ(none.corners, 0u);
}

TEST(TangentTool, WritesSelfContainedGlbWithTangents) {
  std::string root = test::test_data_dir();
  ASSERT_TEST_DATA(root + "/gltf");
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

// Two quads side by side whose shared edge is a UV mirror (u runs 0→1→0), so MikkTSpace splits the
// two shared vertices; one morph target moves vertex i by (0, 0, 0.1·(i+1)), a second (when asked)
// carries TANGENT deltas.
std::string write_morph_gltf(const TempDir& dir, bool tangent_deltas) {
  const std::vector<float> pos = {0, 0, 0, 1, 0, 0, 2, 0, 0, 0, 1, 0, 1, 1, 0, 2, 1, 0};
  const std::vector<float> nrm = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
  const std::vector<float> uv = {0, 1, 1, 1, 0, 1, 0, 0, 1, 0, 0, 0};
  std::vector<float> dpos;
  for (int i = 0; i < 6; ++i) dpos.insert(dpos.end(), {0.f, 0.f, 0.1f * float(i + 1)});
  const std::vector<float> dtan(24, 0.01f);
  const std::vector<uint16_t> idx = {0, 1, 4, 0, 4, 3, 1, 2, 5, 1, 5, 4};
  std::vector<unsigned char> bin;
  std::string views, accessors;
  int n = 0;
  auto add = [&](const void* data, size_t bytes, const std::string& accessor_tail) {
    const size_t offset = bin.size();
    bin.insert(bin.end(), static_cast<const unsigned char*>(data), static_cast<const unsigned char*>(data) + bytes);
    while (bin.size() % 4) bin.push_back(0);
    views += std::string(n ? "," : "") + "{\"buffer\":0,\"byteOffset\":" + std::to_string(offset) +
             ",\"byteLength\":" + std::to_string(bytes) + "}";
    accessors += std::string(n ? "," : "") + "{\"bufferView\":" + std::to_string(n) + "," + accessor_tail + "}";
    return n++;
  };
  const std::string vec3 = "\"componentType\":5126,\"count\":6,\"type\":\"VEC3\"";
  int p = add(pos.data(), pos.size() * 4, vec3 + ",\"min\":[0,0,0],\"max\":[2,1,0]");
  int nn = add(nrm.data(), nrm.size() * 4, vec3);
  int t = add(uv.data(), uv.size() * 4, "\"componentType\":5126,\"count\":6,\"type\":\"VEC2\"");
  int d = add(dpos.data(), dpos.size() * 4, vec3 + ",\"min\":[0,0,0.1],\"max\":[0,0,0.6]");
  int dt = add(dtan.data(), dtan.size() * 4, vec3);
  int i = add(idx.data(), idx.size() * 2, "\"componentType\":5123,\"count\":12,\"type\":\"SCALAR\"");
  std::string targets = "[{\"POSITION\":" + std::to_string(d) + "}" +
                        (tangent_deltas ? ",{\"TANGENT\":" + std::to_string(dt) + "}" : std::string()) + "]";
  const std::string json =
      "{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
      "\"materials\":[{\"normalTexture\":{\"index\":0}}],\"textures\":[{\"source\":0}],"
      "\"images\":[{\"uri\":\"data:image/png;base64,iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAIAAACQd1PeAAAADElEQVR4nGNoaPgPAAODAgAApfuJAAAAAElFTkSuQmCC\"}],"
      "\"meshes\":[{\"weights\":[0.5" + std::string(tangent_deltas ? ",0" : "") + "],\"primitives\":[{\"attributes\":{\"POSITION\":" +
      std::to_string(p) + ",\"NORMAL\":" + std::to_string(nn) + ",\"TEXCOORD_0\":" + std::to_string(t) +
      "},\"indices\":" + std::to_string(i) + ",\"material\":0,\"targets\":" + targets + "}]}],"
      "\"bufferViews\":[" + views + "],\"accessors\":[" + accessors + "],"
      "\"buffers\":[{\"byteLength\":" + std::to_string(bin.size()) +
      ",\"uri\":\"data:application/octet-stream;base64," + test::base64(bin) + "\"}]}";
  const std::string path = dir.file(tangent_deltas ? "morph_tangent.gltf" : "morph.gltf");
  test::write_text_file(path, json);
  return path;
}

// The floats of a dense float accessor of a loaded model.
std::vector<float> accessor_floats(const tinygltf::Model& m, int index) {
  const tinygltf::Accessor& a = m.accessors[size_t(index)];
  const tinygltf::BufferView& v = m.bufferViews[size_t(a.bufferView)];
  const size_t comps = size_t(tinygltf::GetNumComponentsInType(a.type));
  const size_t stride = v.byteStride ? v.byteStride : comps * 4;
  std::vector<float> out;
  for (size_t e = 0; e < a.count; ++e)
    for (size_t c = 0; c < comps; ++c) {
      float f;
      std::memcpy(&f, m.buffers[size_t(v.buffer)].data.data() + v.byteOffset + a.byteOffset + e * stride + c * 4, 4);
      out.push_back(f);
    }
  return out;
}

TEST(TangentTool, MorphTargetsAreSplitWithTheVertices) {
  TempDir dir;
  const std::string in = write_morph_gltf(dir, false), out = dir.file("morph.glb");
  auto r = run_cli("tangents " + in + " -o " + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  tinygltf::Model m;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  ASSERT_TRUE(loader.LoadBinaryFromFile(&m, &err, &warn, out)) << err;
  ASSERT_EQ(m.meshes.size(), 1u);
  const tinygltf::Primitive& prim = m.meshes[0].primitives[0];
  ASSERT_EQ(prim.targets.size(), 1u) << "the morph target was dropped";
  ASSERT_EQ(m.meshes[0].weights.size(), 1u);
  const std::vector<float> pos = accessor_floats(m, prim.attributes.at("POSITION"));
  const std::vector<float> delta = accessor_floats(m, prim.targets[0].at("POSITION"));
  const size_t vertices = pos.size() / 3;
  EXPECT_EQ(vertices, 8u);  // the two mirror-seam vertices were split
  ASSERT_EQ(delta.size(), pos.size());
  ASSERT_EQ(accessor_floats(m, prim.attributes.at("TANGENT")).size(), vertices * 4);
  // Each output vertex keeps its source vertex's delta: vertex at (x, y) was index y·3 + x.
  for (size_t v = 0; v < vertices; ++v) {
    const int source = int(std::lround(pos[3 * v + 1])) * 3 + int(std::lround(pos[3 * v]));
    EXPECT_FLOAT_EQ(delta[3 * v + 2], 0.1f * float(source + 1)) << "vertex " << v;
    EXPECT_EQ(delta[3 * v], 0.f);
  }
  // relief itself still loads the result.
  EXPECT_NO_THROW(load_scene(out));
}

TEST(TangentToolErrors, MorphTargetWithTangentDeltasIsRefused) {
  TempDir dir;
  const std::string in = write_morph_gltf(dir, true), out = dir.file("x.glb");
  auto r = run_cli("tangents " + in + " -o " + out);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  EXPECT_NE(r.output.find(in + ": mesh 0 primitive 0: morph target 1 has TANGENT deltas"), std::string::npos)
      << r.output;
  EXPECT_FALSE(std::filesystem::exists(out));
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
