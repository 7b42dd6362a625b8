// Instanced meshes: glTF nodes that share a mesh, and EXT_mesh_gpu_instancing, loaded as one
// object-space mesh with instances (LoadOptions::keep_instances) must hit, shade and render as
// the flattened world-space copies do; a mirroring instance keeps relief's tangent-sign rule (the
// bitangent sign flips, as transform_mesh_to_world does to a flattened copy); malformed
// EXT_mesh_gpu_instancing input is a one-line error naming the file.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "relief/displacement/displacement.h"
#include "relief/error.h"
#include "relief/mesh/mesh_tangents.h"
#include "relief/render/accel.h"
#include "relief/render/renderer.h"
#include "relief/render/surface_hit.h"
#include "relief/scene/load_scene.h"
#include "relief/scene/scene_info.h"
#include "relief/scene/scene_instances.h"
#include "gltf_variants.h"
#include "test_support.h"

namespace relief {
namespace {

// A placement: translation, rotation quaternion (x, y, z, w), scale.
struct Trs {
  float t[3];
  float r[4];
  float s[3];
};
// Four placements: plain, rotated, non-uniformly scaled, mirrored (scale x = -1).
const Trs kPlacements[4] = {
    {{-1.5f, 0, 0}, {0, 0, 0, 1}, {1, 1, 1}},
    {{1.5f, 0, 0}, {0.f, 0.2418448f, 0.2418448f, 0.9396926f}, {1, 1, 1}},
    {{0, 1.5f, 0}, {0, 0, 0, 1}, {1.3f, 0.7f, 1.f}},
    {{0, -1.5f, 0}, {0, 0, 0, 1}, {-1, 1, 1}},
};
constexpr int kMirrored = 3;

// Bytes of a little-endian buffer with accessors appended to it.
struct Buffer {
  std::vector<unsigned char> bytes;
  std::string views, accessors;
  int count = 0;
  int add(const void* data, size_t size, size_t n, const char* type, int component, bool minmax = false,
          const float* lo = nullptr, const float* hi = nullptr) {
    while (bytes.size() % 4) bytes.push_back(0);
    const size_t offset = bytes.size();
    bytes.insert(bytes.end(), static_cast<const unsigned char*>(data), static_cast<const unsigned char*>(data) + size);
    if (count) views += ",", accessors += ",";
    views += "{\"buffer\":0,\"byteOffset\":" + std::to_string(offset) + ",\"byteLength\":" + std::to_string(size) + "}";
    accessors += "{\"bufferView\":" + std::to_string(count) + ",\"componentType\":" + std::to_string(component) +
                 ",\"count\":" + std::to_string(n) + ",\"type\":\"" + type + "\"";
    if (minmax)
      accessors += ",\"min\":[" + std::to_string(lo[0]) + "," + std::to_string(lo[1]) + "," + std::to_string(lo[2]) +
                   "],\"max\":[" + std::to_string(hi[0]) + "," + std::to_string(hi[1]) + "," + std::to_string(hi[2]) + "]";
    accessors += "}";
    return count++;
  }
  int floats(const std::vector<float>& v, const char* type, size_t components) {
    return add(v.data(), v.size() * 4, v.size() / components, type, 5126);
  }
};

// A UV sphere of radius 0.6 with normals, UVs and TANGENT (w = +1: dP/du, right-handed).
void add_sphere(Buffer& b, int* pos, int* nrm, int* tan, int* uv, int* idx) {
  const int nlat = 10, nlon = 20;
  std::vector<float> p, n, t, st;
  std::vector<uint32_t> ix;
  for (int i = 0; i <= nlat; ++i)
    for (int j = 0; j <= nlon; ++j) {
      const float th = float(kPi) * (0.02f + 0.96f * float(i) / nlat), ph = 2 * float(kPi) * float(j) / nlon;
      const float x = std::sin(th) * std::cos(ph), y = std::cos(th), z = -std::sin(th) * std::sin(ph);
      p.insert(p.end(), {0.6f * x, 0.6f * y, 0.6f * z});
      n.insert(n.end(), {x, y, z});
      t.insert(t.end(), {-std::sin(ph), 0.f, -std::cos(ph), 1.f});
      st.insert(st.end(), {float(j) / nlon, float(i) / nlat});
    }
  for (int i = 0; i < nlat; ++i)
    for (int j = 0; j < nlon; ++j) {
      const uint32_t a = uint32_t(i * (nlon + 1) + j), c = a + uint32_t(nlon + 1);
      ix.insert(ix.end(), {a, c, a + 1, a + 1, c, c + 1});
    }
  const float lo[3] = {-0.6f, -0.6f, -0.6f}, hi[3] = {0.6f, 0.6f, 0.6f};
  *pos = b.add(p.data(), p.size() * 4, p.size() / 3, "VEC3", 5126, true, lo, hi);
  *nrm = b.floats(n, "VEC3", 3);
  *tan = b.floats(t, "VEC4", 4);
  *uv = b.floats(st, "VEC2", 2);
  *idx = b.add(ix.data(), ix.size() * 4, ix.size(), "SCALAR", 5125);
}

std::string trs_json(const Trs& p) {
  auto f = [](const float* v, int n) {
    std::string s = "[";
    for (int i = 0; i < n; ++i) s += (i ? "," : "") + std::to_string(v[i]);
    return s + "]";
  };
  return "\"translation\":" + f(p.t, 3) + ",\"rotation\":" + f(p.r, 4) + ",\"scale\":" + f(p.s, 3);
}

// The parent node's transform, composed with every placement (glTF §3.5.3; the extension's
// instances are in the node's local space).
const char* kParent = "\"translation\":[0.25,0.1,0],\"rotation\":[0,0.0871557,0,0.9961947]";

enum class Form { Nodes, GpuInstancing };

// What to break in the EXT_mesh_gpu_instancing attributes.
enum class Fault { None, CountMismatch, WrongType, NonFinite, ZeroRotation, NoAccessor };

std::string scene_json(Form form, Fault fault = Fault::None) {
  Buffer b;
  int pos, nrm, tan, uv, idx;
  add_sphere(b, &pos, &nrm, &tan, &uv, &idx);
  std::string nodes;
  std::string used = "";
  if (form == Form::Nodes) {
    nodes = "{" + std::string(kParent) + ",\"children\":[1,2,3,4]}";
    for (const Trs& p : kPlacements) nodes += ",{\"mesh\":0," + trs_json(p) + "}";
  } else {
    std::vector<float> t, r, s;
    for (const Trs& p : kPlacements) {
      t.insert(t.end(), p.t, p.t + 3);
      r.insert(r.end(), p.r, p.r + 4);
      s.insert(s.end(), p.s, p.s + 3);
    }
    if (fault == Fault::NonFinite) t[4] = NAN;
    if (fault == Fault::ZeroRotation) r.assign(r.size(), 0.f);
    if (fault == Fault::CountMismatch) s.resize(9);
    const int ta = b.floats(t, "VEC3", 3), ra = b.floats(r, "VEC4", 4), sa = b.floats(s, "VEC3", 3);
    const int t_used = fault == Fault::WrongType ? ra : fault == Fault::NoAccessor ? 99 : ta;
    nodes = "{\"mesh\":0," + std::string(kParent) + ",\"extensions\":{\"EXT_mesh_gpu_instancing\":{\"attributes\":{" +
            "\"TRANSLATION\":" + std::to_string(t_used) + ",\"ROTATION\":" + std::to_string(ra) +
            ",\"SCALE\":" + std::to_string(sa) + "}}}}";
    used = ",\"extensionsUsed\":[\"EXT_mesh_gpu_instancing\"]";
  }
  return "{\"asset\":{\"version\":\"2.0\"}" + used + ",\"scene\":0,\"scenes\":[{\"nodes\":[0]}],\"nodes\":[" + nodes +
         "],\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(pos) +
         ",\"NORMAL\":" + std::to_string(nrm) + ",\"TANGENT\":" + std::to_string(tan) +
         ",\"TEXCOORD_0\":" + std::to_string(uv) + "},\"indices\":" + std::to_string(idx) +
         "}]}],\"buffers\":[{\"byteLength\":" + std::to_string(b.bytes.size()) +
         ",\"uri\":\"data:application/octet-stream;base64," + test::base64(b.bytes) + "\"}],\"bufferViews\":[" + b.views +
         "],\"accessors\":[" + b.accessors + "]}";
}

Scene load(Form form, bool keep_instances) {
  const std::string json = scene_json(form);
  LoadOptions o;
  o.keep_instances = keep_instances;
  return load_gltf_from_memory(reinterpret_cast<const unsigned char*>(json.data()), json.size(), "instances.gltf", o);
}

Camera test_camera() {
  Camera c;
  c.camera_to_world = Mat4::look_at({0.3f, 0.4f, 6}, {0, 0, 0}, {0, 1, 0});
  c.yfov = 0.9f;
  return c;
}

std::vector<Ray> camera_grid(int n) {
  const Camera c = test_camera();
  std::vector<Ray> rays;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const float u = (x + 0.5f) / n * 2 - 1, v = 1 - (y + 0.5f) / n * 2;
      const float h = std::tan(c.yfov / 2);
      rays.push_back({c.camera_to_world.point({0, 0, 0}), normalize(c.camera_to_world.vector({u * h, v * h, -1}))});
    }
  return rays;
}

// Which placement a hit is on: the flattened copy's mesh index, or the instance's index (both in
// the order the file places them).
uint32_t placement_of(const RayHit& h) { return h.instance != kNoInstance ? h.instance : h.mesh; }

Vec3f unit(Vec3f v) { return normalize(v); }

// Instanced and flattened hits agree: same placement, and p, Ng, T within float rounding of
// the two orders of the same arithmetic (object-space interpolation then transform, or transform
// then interpolation); tangent signs and sides exactly. The interpolated normal is the exception
// under the non-uniform scale: the flattened copy normalises each transformed vertex normal
// before interpolating, the instance transforms the interpolated one, which differ at second
// order in the triangle's size (about 1° on this coarse sphere); under the similarity transforms
// they agree to rounding. A ray grazing a silhouette may hit one and miss the other: at most 1 %
// of the rays. `sign` is the bitangent sign the unmirrored placements have.
constexpr int kNonUniform = 2;
void expect_same_hits(const Scene& a, const Scene& b, int* mirrored_hits, float sign = 1) {
  const Accel accel_a(a), accel_b(b);
  int disagree = 0, hits = 0;
  *mirrored_hits = 0;
  const std::vector<Ray> rays = camera_grid(64);
  for (const Ray& ray : rays) {
    const RayHit ha = accel_a.intersect(ray), hb = accel_b.intersect(ray);
    if (ha.hit != hb.hit || (ha.hit && placement_of(ha) != placement_of(hb))) {
      ++disagree;
      continue;
    }
    if (!ha.hit) continue;
    ++hits;
    EXPECT_NEAR(ha.t, hb.t, 1e-4f * ha.t);
    const SurfaceHit sa = make_surface_hit(a, ray, ha), sb = make_surface_hit(b, ray, hb);
    EXPECT_LT(length(sa.p - sb.p), 1e-4f);
    EXPECT_GT(dot(sa.n, sb.n), placement_of(ha) == kNonUniform ? 0.999f : 0.99999f);
    EXPECT_GT(dot(sa.ng, sb.ng), 0.9999f);
    EXPECT_GT(dot(unit(sa.tangent.xyz()), unit(sb.tangent.xyz())), 0.999f);
    EXPECT_EQ(sa.tangent.w, sb.tangent.w);
    EXPECT_EQ(sa.front_face, sb.front_face);
    // Only the mirrored placement flips the sign.
    const bool mirrored = placement_of(ha) == kMirrored;
    EXPECT_EQ(sa.tangent.w, mirrored ? -sign : sign);
    *mirrored_hits += mirrored;
  }
  EXPECT_GT(hits, 400);
  EXPECT_LE(disagree, int(rays.size()) / 100);
}

TEST(Instancing, SharedMeshLoadsAsOneMeshWithFourInstances) {
  const Scene inst = load(Form::Nodes, true), flat = load(Form::Nodes, false);
  ASSERT_EQ(inst.meshes.size(), 1u);
  EXPECT_TRUE(inst.meshes[0].instanced);
  ASSERT_EQ(inst.instances.size(), 4u);
  EXPECT_TRUE(inst.instances[kMirrored].mirrored);
  EXPECT_FALSE(inst.instances[0].mirrored);
  ASSERT_EQ(flat.meshes.size(), 4u);
  EXPECT_TRUE(flat.instances.empty());
  EXPECT_EQ(drawn_triangle_count(inst), unique_triangle_count(flat));
  EXPECT_EQ(4 * unique_triangle_count(inst), unique_triangle_count(flat));
  const std::string info = describe_scene(inst);
  EXPECT_NE(info.find("instances: 4 of 1 instanced mesh(es); triangles: 400 unique, 1600 drawn"), std::string::npos)
      << info;
}

TEST(Instancing, FlattenInstancesGivesTheLoadersFlattenedMeshesBitForBit) {
  Scene inst = load(Form::Nodes, true);
  const Scene flat = load(Form::Nodes, false);
  flatten_instances(inst);
  ASSERT_EQ(inst.meshes.size(), flat.meshes.size());
  EXPECT_TRUE(inst.instances.empty());
  for (size_t i = 0; i < flat.meshes.size(); ++i) {
    const Mesh &a = inst.meshes[i], &b = flat.meshes[i];
    EXPECT_FALSE(a.instanced);
    ASSERT_EQ(a.positions.size(), b.positions.size());
    EXPECT_EQ(0, std::memcmp(a.positions.data(), b.positions.data(), a.positions.size() * sizeof(Vec3f))) << i;
    EXPECT_EQ(0, std::memcmp(a.normals.data(), b.normals.data(), a.normals.size() * sizeof(Vec3f))) << i;
    EXPECT_EQ(0, std::memcmp(a.tangents.data(), b.tangents.data(), a.tangents.size() * sizeof(Vec4f))) << i;
    EXPECT_EQ(a.indices, b.indices) << i;
  }
}

TEST(Instancing, InstancedHitsMatchFlattenedHitsAndMirroredInstancesFlipTheTangentSign) {
  int mirrored = 0;
  expect_same_hits(load(Form::Nodes, true), load(Form::Nodes, false), &mirrored);
  EXPECT_GT(mirrored, 50);  // the mirrored placement was hit and checked
}

TEST(Instancing, GeneratedTangentsAreMadeOncePerMeshAndKeepTheSignRule) {
  Scene inst = load(Form::Nodes, true), flat = load(Form::Nodes, false);
  for (Scene* s : {&inst, &flat}) {
    for (Mesh& m : s->meshes) m.tangents.clear();  // as a file without TANGENT
    s->materials[0].normal_texture.texture = 0;    // tangents are made for normal-mapped meshes
  }
  prepare_tangents(inst, TangentSource::MikkTSpace);
  prepare_tangents(flat, TangentSource::MikkTSpace);
  EXPECT_EQ(inst.meshes.size(), 1u);
  EXPECT_TRUE(inst.meshes[0].tangents_generated);
  ASSERT_FALSE(inst.meshes[0].tangents.empty());
  // MikkTSpace's sign on the object-space mesh (u runs with φ, v with θ): every vertex the same.
  const float sign = inst.meshes[0].tangents[0].w;
  for (const Vec4f& t : inst.meshes[0].tangents) EXPECT_EQ(t.w, sign);
  int mirrored = 0;
  expect_same_hits(inst, flat, &mirrored, sign);
  EXPECT_GT(mirrored, 50);
}

TEST(Instancing, GpuInstancingMatchesTheSameTransformsAsNodes) {
  const Scene gpu = load(Form::GpuInstancing, true);
  ASSERT_EQ(gpu.instances.size(), 4u);
  int mirrored = 0;
  expect_same_hits(gpu, load(Form::Nodes, false), &mirrored);
  EXPECT_GT(mirrored, 50);
  // Flattened, the extension gives the same four copies.
  EXPECT_EQ(load(Form::GpuInstancing, false).meshes.size(), 4u);
}

// The rendered images: the same rays, the same random numbers; the hit points differ by float
// rounding only (see expect_same_hits), which moves a path's later vertices by as little and can
// flip a ray grazing a silhouette. Bound: the mean absolute difference is below 0.2 % of the mean
// pixel, and fewer than 2 % of the pixel values differ by more than 1 % (measured on this
// machine: 1.6e-4 of the mean, 13 of the 4800 values; the properties are in the test's XML/JSON).
Image render_scene(Scene s) {
    s.materials[0].base_color = {0.7f, 0.6f, 0.5f};
    s.materials[0].metallic = 0;
    s.materials[0].roughness = 0.5f;
    s.environment.kind = Environment::Kind::Constant;
    s.environment.color = {1, 1, 1};
    s.lights.push_back(PunctualLight{PunctualLight::Type::Directional, "sun", {}, normalize(Vec3f(-1, -2, -1)), {3, 3, 3}});
    RenderSettings rs;
    rs.width = rs.height = 40;
    rs.spp = 8;
    rs.progress = false;
    return render(s, test_camera(), rs).radiance;
}

void expect_same_image(const Image& flat, const Image& other) {
  {
    double sum = 0, diff = 0;
    int off = 0;
    for (size_t i = 0; i < flat.pixels.size(); ++i) {
      sum += flat.pixels[i];
      const double d = std::fabs(double(flat.pixels[i]) - other.pixels[i]);
      diff += d;
      off += d > 0.01 * std::max(0.05, double(flat.pixels[i]));
    }
    ::testing::Test::RecordProperty("relative_mean_abs_diff", std::to_string(diff / sum));
    ::testing::Test::RecordProperty("pixels_off_by_1pct", off);
    EXPECT_LT(diff / sum, 0.002) << "mean abs diff / mean " << diff / sum << ", pixels off " << off;
    EXPECT_LT(off, int(flat.pixels.size()) / 50) << "mean abs diff / mean " << diff / sum;
  }
}

TEST(Instancing, InstancedAndFlattenedScenesRenderTheSameImage) {
  const Image flat = render_scene(load(Form::Nodes, false));
  expect_same_image(flat, render_scene(load(Form::Nodes, true)));
  expect_same_image(flat, render_scene(load(Form::GpuInstancing, true)));
}

// gltfpack -mi (Debian's meshoptimizer tools) turns the four nodes into one node's
// EXT_mesh_gpu_instancing (the mirrored one as a negative scale). Its file, instanced, renders as
// its own flattened load within the bound above. Against the original nodes it differs more:
// gltfpack stores ROTATION as normalized shorts even with -noq (each component within 1/65534,
// about 1e-4 rad), which turns the rotated copy and every path off it a little; that comparison
// bounds the mean only, at 0.5 % (measured 0.24 %).
TEST(Instancing, GltfpackInstancedFileRendersAsTheFlattenedNodes) {
  test::TempDir dir;
  const std::string in = dir.file("nodes.gltf");
  test::write_text_file(in, scene_json(Form::Nodes));
  const std::string out = test::gltfpack(in, dir.file("packed.gltf"), "-mi -noq");
  ASSERT_FALSE(out.empty()) << "gltfpack failed";
  ASSERT_NE(test::read_json(out).dump().find("EXT_mesh_gpu_instancing"), std::string::npos);
  LoadOptions o;
  o.keep_instances = true;
  const Scene packed = load_scene(out, o);
  ASSERT_EQ(packed.instances.size(), 4u);
  int mirrored = 0;
  for (const MeshInstance& i : packed.instances) mirrored += i.mirrored;
  EXPECT_EQ(mirrored, 1);
  o.keep_instances = false;
  expect_same_image(render_scene(load_scene(out, o)), render_scene(packed));
  const Image original = render_scene(load(Form::Nodes, false)), mine = render_scene(packed);
  double sum = 0, diff = 0;
  for (size_t i = 0; i < original.pixels.size(); ++i)
    sum += original.pixels[i], diff += std::fabs(double(original.pixels[i]) - mine.pixels[i]);
  EXPECT_LT(diff / sum, 0.005);
}

TEST(Instancing, TriangleCapCountsAnInstancedMeshOnce) {
  const std::string json = scene_json(Form::Nodes);
  LoadOptions o;
  o.max_triangles = 400;  // one sphere
  o.keep_instances = true;
  EXPECT_EQ(load_gltf_from_memory(reinterpret_cast<const unsigned char*>(json.data()), json.size(), "i.gltf", o)
                .instances.size(),
            4u);
  o.keep_instances = false;
  EXPECT_THROW(load_gltf_from_memory(reinterpret_cast<const unsigned char*>(json.data()), json.size(), "i.gltf", o),
               Error);
}

TEST(Instancing, BoundsSeeThroughInstances) {
  const Bounds3f a = load(Form::Nodes, true).bounds(), b = load(Form::Nodes, false).bounds();
  // Exact for the unrotated placements; the rotated one's transformed box is conservative, by at
  // most (√3 - 1) × the sphere's radius 0.6 = 0.44 per side.
  for (int c = 0; c < 3; ++c) {
    EXPECT_LE(a.lo[c], b.lo[c] + 1e-5f);
    EXPECT_GE(a.hi[c], b.hi[c] - 1e-5f);
    EXPECT_LT(b.lo[c] - a.lo[c], 0.45f);
    EXPECT_LT(a.hi[c] - b.hi[c], 0.45f);
  }
}

std::string gpu_error(Fault fault) {
  const std::string json = scene_json(Form::GpuInstancing, fault);
  try {
    load_gltf_from_memory(reinterpret_cast<const unsigned char*>(json.data()), json.size(), "bad.gltf");
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "loaded";
  return "";
}

TEST(Instancing, MalformedGpuInstancingIsAOneLineError) {
  struct Case {
    Fault fault;
    std::vector<std::string> fragments;
  };
  const Case cases[] = {
      {Fault::CountMismatch, {"bad.gltf: node 0 EXT_mesh_gpu_instancing", "SCALE accessor", "3 elements", "has 4"}},
      {Fault::WrongType, {"bad.gltf: node 0 EXT_mesh_gpu_instancing", "TRANSLATION accessor", "is not VEC3"}},
      {Fault::NonFinite, {"bad.gltf:", "TRANSLATION of node 0 EXT_mesh_gpu_instancing", "non-finite"}},
      {Fault::ZeroRotation, {"bad.gltf: node 0 EXT_mesh_gpu_instancing", "ROTATION of instance 0", "not a rotation"}},
      {Fault::NoAccessor, {"bad.gltf: node 0 EXT_mesh_gpu_instancing", "TRANSLATION names no accessor"}},
  };
  for (const Case& c : cases) {
    const std::string msg = gpu_error(c.fault);
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    for (const std::string& f : c.fragments) EXPECT_NE(msg.find(f), std::string::npos) << msg << " lacks " << f;
  }
}

// A displaced mesh's micro-mesh is made per placement (the edge metric is the camera's): an
// instanced mesh with a displacing material becomes its world-space copies first, each then
// displaced; the copies are the loader's flattened meshes before displacement.
TEST(Instancing, DisplacedInstancedMeshIsFlattenedAndDisplacedPerPlacement) {
  Scene s = load(Form::Nodes, true);
  Image height(8, 8, 1);
  for (float& v : height.pixels) v = 0.75f;
  s.textures.push_back(make_texture(height, TextureRole::Data, "height"));
  s.materials[0].height_texture.texture = 0;
  s.materials[0].height_mode = HeightMode::Displacement;
  s.materials[0].displacement_scale = 0.1f;
  DisplacementSettings ds;
  ds.width = ds.height = 32;
  const DisplacementStats stats = displace_scene(s, test_camera(), ds);
  EXPECT_TRUE(s.instances.empty());
  ASSERT_EQ(s.meshes.size(), 4u);
  EXPECT_EQ(stats.meshes, 4u);
  for (const Mesh& m : s.meshes) EXPECT_FALSE(m.instanced);
  EXPECT_EQ(stats.base_triangles, unique_triangle_count(load(Form::Nodes, false)));
}

// The command line: `relief info` reports the instances and both triangle counts, `relief render`
// logs the peak bytes per unique triangle, and a bad --bvh-quality is a one-line error.
TEST(Instancing, InfoAndRenderLogReportInstances) {
  test::TempDir dir;
  const std::string file = dir.file("instances.gltf");
  test::write_text_file(file, scene_json(Form::GpuInstancing));
  const test::CommandResult info = test::run_cli("info " + file);
  EXPECT_EQ(info.exit_code, 0) << info.output;
  EXPECT_NE(info.output.find("instances: 4 of 1 instanced mesh(es); triangles: 400 unique, 1600 drawn"), std::string::npos)
      << info.output;
  EXPECT_NE(info.output.find(", instanced"), std::string::npos) << info.output;
  const test::CommandResult r =
      test::run_cli("render " + file + " --width 16 --height 16 --spp 1 --bvh-quality high -o " + dir.file("i.png"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("relief: 400 triangles (1600 drawn, 4 instances)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("bytes/triangle"), std::string::npos) << r.output;
  test::expect_one_line_error(test::run_cli("render " + file + " --bvh-quality fast -o " + dir.file("j.png")),
                              {"--bvh-quality", "expected auto, low, medium or high", "'fast'"});
}

}  // namespace
}  // namespace relief
