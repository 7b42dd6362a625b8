// Alpha coverage (render/alpha_coverage.*) and COLOR_0: MASK cut-outs and BLEND's stochastic
// transparency for camera and shadow rays, on plain and instanced meshes; COLOR_0 read in each
// component type, kept by the mesh operations that rebuild vertex arrays, and multiplying the base
// colour; the glTF loader's errors for bad alphaMode, alphaCutoff and COLOR_0.
//
// Tolerances of the rendered fractions: each sample's value is L0 · X with X ∈ {0, 1} (the ray
// passes or not) and L0 the unoccluded value, so the image mean over N samples estimates L0 · f
// with a standard deviation of at most L0 · sqrt(f (1 - f) / N) (Bernoulli; the stratified Sobol'
// samples only do better), and the tests allow 4 such deviations. Fixed seeds throughout.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "relief/displacement/displacement.h"
#include "relief/mesh/mesh_tangents.h"
#include "relief/render/accel.h"
#include "relief/render/alpha_coverage.h"
#include "relief/render/renderer.h"
#include "relief/scene/load_scene.h"
#include "relief/scene/scene_info.h"
#include "relief/scene/scene_instances.h"
#include "test_support.h"

namespace relief {
namespace {

using nlohmann::json;
using test::ortho_camera;

// A parallelogram p0, p0 + du, p0 + du + dv, p0 + dv with UVs (0,0) .. (1,1), front = du × dv.
Mesh quad(Vec3f p0, Vec3f du, Vec3f dv, int material) {
  Mesh m;
  m.name = "quad";
  m.positions = {p0, p0 + du, p0 + du + dv, p0 + dv};
  m.uv0 = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  m.indices = {0, 1, 2, 0, 2, 3};
  m.material = material;
  return m;
}

// A black surface (no reflection, no emission) whose coverage is `mode` with factor alpha.
Material cutout(AlphaMode mode, float alpha, float cutoff = 0.5f) {
  Material m = test::diffuse_material(Vec3f(0.f));
  m.alpha_mode = mode;
  m.alpha = alpha;
  m.alpha_cutoff = cutoff;
  return m;
}

// An RGBA texture whose alpha at texel (x, y) is a(x, y), colour white (linear floats).
int add_alpha_texture(Scene& s, int size, Filter filter, float (*a)(int, int)) {
  Image img(size, size, 4);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      for (int c = 0; c < 3; ++c) img.at(x, y, c) = 1;
      img.at(x, y, 3) = a(x, y);
    }
  Texture t = make_texture(img, TextureRole::Color, "alpha");
  t.filter = filter;
  s.textures.push_back(std::move(t));
  return int(s.textures.size()) - 1;
}

// 2×2 tiles of alphas {0.1, 0.4; 0.6, 0.9}, one per texel (nearest filtering).
float four_levels(int x, int y) {
  static const float alpha[4] = {0.1f, 0.4f, 0.6f, 0.9f};
  return alpha[(x & 1) + 2 * (y & 1)];
}
// A checker of 0 and 1 (bilinear: the region where it is below 0.5 is exactly half, by its symmetry
// f(1 - s, t) = 1 - f(s, t) within each cell between texel centres).
float checker(int x, int y) { return float((x + y) & 1); }

RenderSettings settings(int size, int spp, int threads = 0) {
  RenderSettings s;
  s.width = s.height = size;
  s.spp = spp;
  s.seed = 7;
  s.threads = threads;
  s.progress = false;
  s.path.max_depth = 2;
  return s;
}

double mean_radiance(const Film& f) {
  double sum = 0;
  for (size_t i = 0; i < f.radiance.pixels.size(); i += 3) sum += f.radiance.pixels[i];
  return sum / double(f.radiance.pixels.size() / 3);
}

double bernoulli_tolerance(double f, int size, int spp) {
  return 4 * std::sqrt(std::max(f * (1 - f), 1e-4) / (double(size) * size * spp));
}

// Camera rays: an emitter of radiance 1 at z = 0 behind the coverage quad at z = 1, which fills
// the orthographic view exactly; the image mean is the fraction of camera rays let through.
Scene camera_scene(const Material& occluder, bool instanced = false) {
  Scene s;
  s.materials = {test::emitter_material({1, 1, 1}), occluder};
  s.meshes.push_back(quad({-2, -2, 0}, {4, 0, 0}, {0, 4, 0}, 0));
  if (!instanced) {
    s.meshes.push_back(quad({-1, -1, 1}, {2, 0, 0}, {0, 2, 0}, 1));
  } else {
    // The same quad in object space around the origin, placed by an instance.
    Mesh m = quad({-1, -1, 0}, {2, 0, 0}, {0, 2, 0}, 1);
    m.instanced = true;
    s.meshes.push_back(m);
    s.instances.push_back(make_instance(1, Mat4::translate({0, 0, 1})));
  }
  return s;
}
const Camera kCamera = ortho_camera({0, 0, 5}, {0, 0, 0}, {0, 1, 0}, 1);

double camera_fraction(const Scene& s, int size = 32, int spp = 8) {
  return mean_radiance(render(s, kCamera, settings(size, spp)));
}

// Shadow rays: a white Lambertian receiver at z = 0 (the whole view) under a directional light
// that arrives along (-2, 0, -1)/√5; the coverage quad at z = 1 over x ∈ [1, 3] is where every
// receiver point's shadow ray crosses z = 1, outside the view's vertical camera rays (x < 1). The
// light is a delta light, reached by shadow rays only; the ratio to the render without the quad
// is the fraction of shadow rays let through.
Scene shadow_scene(const Material* occluder) {
  Scene s;
  s.materials = {test::diffuse_material({1, 1, 1})};
  s.meshes.push_back(quad({-1, -1, 0}, {2, 0, 0}, {0, 2, 0}, 0));
  if (occluder) {
    s.materials.push_back(*occluder);
    s.meshes.push_back(quad({1, -1, 1}, {2, 0, 0}, {0, 2, 0}, 1));
  }
  PunctualLight sun;
  sun.type = PunctualLight::Type::Directional;
  sun.direction = normalize(Vec3f(-2, 0, -1));
  sun.intensity = 3;
  s.lights.push_back(sun);
  return s;
}

double shadow_fraction(const Material& occluder, int size = 32, int spp = 8) {
  const double open = mean_radiance(render(shadow_scene(nullptr), kCamera, settings(size, spp)));
  EXPECT_GT(open, 0.1);
  return mean_radiance(render(shadow_scene(&occluder), kCamera, settings(size, spp))) / open;
}

TEST(AlphaCoverage, SurfaceAlphaMultipliesFactorTextureAndVertexAlpha) {
  Scene s = camera_scene(cutout(AlphaMode::Mask, 0.5f));
  Material& mat = s.materials[1];
  mat.base_color_texture.texture = add_alpha_texture(s, 2, Filter::Nearest, [](int, int) { return 0.5f; });
  Mesh& m = s.meshes[1];
  m.colors.assign(4, Vec4f(1, 1, 1, 0.5f));
  EXPECT_FLOAT_EQ(surface_alpha(s, m, mat, 0, 0.3f, 0.2f), 0.125f);
  m.colors.clear();
  EXPECT_FLOAT_EQ(surface_alpha(s, m, mat, 1, 0.3f, 0.2f), 0.25f);
  // An opaque material, and a constant alpha that cannot fall below its cutoff, need no filter.
  m.colors.assign(4, Vec4f(1, 1, 1, 1));
  Material plain = cutout(AlphaMode::Mask, 0.7f, 0.6f);
  EXPECT_FALSE(needs_coverage_filter(s, m, plain));
  plain.alpha_cutoff = 0.8f;
  EXPECT_TRUE(needs_coverage_filter(s, m, plain));
  plain.alpha_mode = AlphaMode::Opaque;
  EXPECT_FALSE(needs_coverage_filter(s, m, plain));
  EXPECT_FALSE(needs_coverage_filter(s, m, cutout(AlphaMode::Blend, 1.f)));
  EXPECT_TRUE(needs_coverage_filter(s, m, mat));  // its texture has an alpha channel
}

// The checker-alpha MASK quad: with nearest texels the pass fraction is the share of texels below
// the cutoff (alphas 0.1, 0.4, 0.6, 0.9: cutoff 0.5 passes half, 0.7 three quarters, 0.05 none).
// Texel edges fall on pixel edges, so the fractions are exact; the bilinear 0/1 checker's curved
// boundaries cut pixels, and its exact half is reached within the estimator's error.
TEST(AlphaCoverage, MaskQuadLetsTheExpectedFractionThroughCameraRays) {
  for (const auto& [cutoff, expected] : {std::pair{0.5f, 0.5}, {0.7f, 0.75}, {0.05f, 0.0}}) {
    Scene s = camera_scene(cutout(AlphaMode::Mask, 1, cutoff));
    s.materials[1].base_color_texture.texture = add_alpha_texture(s, 8, Filter::Nearest, four_levels);
    EXPECT_NEAR(camera_fraction(s), expected, 1e-6) << "cutoff " << cutoff;
  }
  Scene s = camera_scene(cutout(AlphaMode::Mask, 1, 0.5f));
  s.materials[1].base_color_texture.texture = add_alpha_texture(s, 8, Filter::Bilinear, checker);
  EXPECT_NEAR(camera_fraction(s, 48, 16), 0.5, bernoulli_tolerance(0.5, 48, 16));
  // The same through an instance of the quad.
  Scene inst = camera_scene(cutout(AlphaMode::Mask, 1, 0.7f), true);
  inst.materials[1].base_color_texture.texture = add_alpha_texture(inst, 8, Filter::Nearest, four_levels);
  EXPECT_NEAR(camera_fraction(inst), 0.75, 1e-6);
}

TEST(AlphaCoverage, MaskQuadLetsTheExpectedFractionThroughShadowRays) {
  for (const auto& [cutoff, expected] : {std::pair{0.5f, 0.5}, {0.7f, 0.75}}) {
    Material occluder = cutout(AlphaMode::Mask, 1, cutoff);
    occluder.base_color_texture.texture = 0;
    Scene open = shadow_scene(nullptr), shut = shadow_scene(&occluder);
    add_alpha_texture(open, 8, Filter::Nearest, four_levels);
    add_alpha_texture(shut, 8, Filter::Nearest, four_levels);
    const double lit = mean_radiance(render(open, kCamera, settings(32, 8)));
    // The shadow of a texel on the receiver is a texel-sized square shifted by 2 along x: the
    // view's pixel grid again, so the fraction is exact here too.
    // (A sample within rounding of a texel edge may go either way: 1e-3 allows 8 of 8192.)
    EXPECT_NEAR(mean_radiance(render(shut, kCamera, settings(32, 8))) / lit, expected, 1e-3) << "cutoff " << cutoff;
  }
}

// Vertex alpha (COLOR_0.a) decides MASK coverage as the texture's does.
TEST(AlphaCoverage, VertexAlphaCutsOut) {
  Scene s = camera_scene(cutout(AlphaMode::Mask, 1, 0.5f));
  s.meshes[1].colors.assign(4, Vec4f(1, 1, 1, 0.2f));
  EXPECT_NEAR(camera_fraction(s), 1.0, 1e-6);
  s.meshes[1].colors.assign(4, Vec4f(1, 1, 1, 0.8f));
  EXPECT_NEAR(camera_fraction(s), 0.0, 1e-6);
}

TEST(AlphaCoverage, BlendQuarterAlphaLetsThreeQuartersThrough) {
  const Material blend = cutout(AlphaMode::Blend, 0.25f);
  const int size = 32, spp = 16;
  const double tol = bernoulli_tolerance(0.75, size, spp);
  EXPECT_NEAR(camera_fraction(camera_scene(blend), size, spp), 0.75, tol);
  EXPECT_NEAR(camera_fraction(camera_scene(blend, true), size, spp), 0.75, tol);
  EXPECT_NEAR(shadow_fraction(blend, size, spp), 0.75, tol);
  // Two such layers are independent trials: (3/4)² passes.
  Scene two = camera_scene(blend);
  two.meshes.push_back(quad({-1, -1, 1.5f}, {2, 0, 0}, {0, 2, 0}, 1));
  EXPECT_NEAR(camera_fraction(two, size, spp), 0.5625, bernoulli_tolerance(0.5625, size, spp));
}

TEST(AlphaCoverage, BlendIsDeterministicForAnyThreadCountAndSampler) {
  const Scene s = camera_scene(cutout(AlphaMode::Blend, 0.4f));
  for (SamplerKind kind : {SamplerKind::Sobol, SamplerKind::Independent}) {
    RenderSettings one = settings(24, 4, 1), two = settings(24, 4, 2);
    one.sampler = two.sampler = kind;
    const Film a = render(s, kCamera, one), b = render(s, kCamera, two);
    ASSERT_EQ(a.radiance.pixels.size(), b.radiance.pixels.size());
    EXPECT_EQ(std::memcmp(a.radiance.pixels.data(), b.radiance.pixels.data(), a.radiance.pixels.size() * sizeof(float)), 0);
    const double m = mean_radiance(a);
    EXPECT_GT(m, 0.4);  // neither all passing nor none
    EXPECT_LT(m, 0.8);
    RenderSettings other = one;
    other.seed = 8;  // another seed, other decisions
    EXPECT_NE(mean_radiance(render(s, kCamera, other)), m);
  }
}

// An emitter with coverage lights a receiver as much as its covered part: next-event estimation
// weights its light samples by the coverage (light_sample_coverage) as the filters weight the rays
// that reach it. The receiver (white, z = 0) is seen from below the emitter (z = 1, facing down).
Scene lit_by(const Material& lamp) {
  Scene s;
  s.materials = {test::diffuse_material({1, 1, 1}), lamp};
  s.meshes.push_back(quad({-2, -2, 0}, {4, 0, 0}, {0, 4, 0}, 0));
  s.meshes.push_back(quad({-2, -2, 1}, {0, 4, 0}, {4, 0, 0}, 1));
  return s;
}

// The image mean and the standard deviation of that mean, from the spread of the pixels (each an
// independent estimate; their differing expectations only widen the spread, so it bounds the error).
std::pair<double, double> mean_and_error(const Film& f) {
  const size_t n = f.radiance.pixels.size() / 3;
  double sum = 0, sq = 0;
  for (size_t i = 0; i < n; ++i) {
    const double v = f.radiance.pixels[3 * i];
    sum += v, sq += v * v;
  }
  const double mean = sum / double(n);
  return {mean, std::sqrt(std::max(0.0, sq / double(n) - mean * mean) / double(n))};
}

TEST(AlphaCoverage, EmittersLightOnlyWhereTheyAreCovered) {
  const Camera below = ortho_camera({0, 0, 0.5f}, {0, 0, 0}, {0, 1, 0}, 1);
  Material lamp = cutout(AlphaMode::Mask, 1, 0.5f);
  lamp.emissive = {1, 1, 1};
  Scene cut = lit_by(lamp);
  EXPECT_GT(mean_radiance(render(cut, below, settings(16, 4))), 0.1);  // present: it lights
  cut.meshes[1].colors.assign(4, Vec4f(1, 1, 1, 0.2f));               // cut out everywhere
  EXPECT_EQ(mean_radiance(render(cut, below, settings(16, 4))), 0.0);

  Material half = cutout(AlphaMode::Blend, 0.5f);
  half.emissive = {2, 2, 2};
  Material opaque = test::emitter_material({1, 1, 1});
  const auto [a, ea] = mean_and_error(render(lit_by(half), below, settings(32, 16)));
  const auto [b, eb] = mean_and_error(render(lit_by(opaque), below, settings(32, 16)));
  EXPECT_GT(b, 0.1);
  EXPECT_NEAR(a, b, 4 * std::sqrt(ea * ea + eb * eb));
}

// The renderer traces camera rays in packets: each lane, with its key, must decide as the same ray
// traced alone with that key.
TEST(AlphaCoverage, PacketLanesDecideAsSingleRays) {
  const Scene s = camera_scene(cutout(AlphaMode::Blend, 0.5f));
  const Accel accel(s);
  ASSERT_TRUE(accel.stochastic_coverage());
  test::UniformRng rng(3);
  int through = 0, stopped = 0;
  for (int p = 0; p < 64; ++p) {
    Ray rays[Accel::kPacketSize];
    uint32_t keys[Accel::kPacketSize];
    RayHit out[Accel::kPacketSize];
    for (int k = 0; k < Accel::kPacketSize; ++k) {
      rays[k] = Ray{{rng.next() * 1.8f - 0.9f, rng.next() * 1.8f - 0.9f, 5}, {0, 0, -1}};
      keys[k] = uint32_t(rng.gen());
    }
    accel.intersect_packet(rays, Accel::kPacketSize, out, keys);
    for (int k = 0; k < Accel::kPacketSize; ++k) {
      const RayHit single = accel.intersect(rays[k], keys[k]);
      ASSERT_EQ(out[k].hit, single.hit);
      EXPECT_EQ(out[k].mesh, single.mesh);
      (single.mesh == 0 ? through : stopped)++;
      EXPECT_EQ(accel.occluded(Ray{rays[k].origin, rays[k].dir, 4.5f}, keys[k]), single.mesh == 1);
    }
  }
  EXPECT_GT(through, 100);
  EXPECT_GT(stopped, 100);
}

// --- COLOR_0 -------------------------------------------------------------------------------------

// A glTF quad (z = 0, facing +z) whose COLOR_0 is `color_bytes` as accessor (component type,
// type, normalized); material base colour (0.5, 0.8, 1) with alphaMode / alphaCutoff from `material`.
std::string quad_gltf(const std::vector<uint8_t>& color_bytes, int component_type, const char* type, bool normalized,
                      json material = json::object(), size_t color_count = 4) {
  const float pos[] = {-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0};
  const uint16_t idx[] = {0, 1, 2, 0, 2, 3};
  std::vector<uint8_t> bin(sizeof pos + sizeof idx);
  std::memcpy(bin.data(), pos, sizeof pos);
  std::memcpy(bin.data() + sizeof pos, idx, sizeof idx);
  while (bin.size() % 4) bin.push_back(0);
  const size_t color_at = bin.size();
  bin.insert(bin.end(), color_bytes.begin(), color_bytes.end());
  material["pbrMetallicRoughness"] = {{"baseColorFactor", {0.5, 0.8, 1.0, 1.0}}, {"metallicFactor", 0}};
  json color = {{"bufferView", 2}, {"componentType", component_type}, {"count", color_count}, {"type", type}};
  if (normalized) color["normalized"] = true;
  json doc = {
      {"asset", {{"version", "2.0"}}},
      {"buffers", {{{"byteLength", bin.size()}, {"uri", "data:application/octet-stream;base64," + test::base64(bin)}}}},
      {"bufferViews",
       {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", sizeof pos}},
        {{"buffer", 0}, {"byteOffset", sizeof pos}, {"byteLength", sizeof idx}},
        {{"buffer", 0}, {"byteOffset", color_at}, {"byteLength", color_bytes.size()}}}},
      {"accessors",
       {{{"bufferView", 0}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"}, {"min", {-1, -1, 0}}, {"max", {1, 1, 0}}},
        {{"bufferView", 1}, {"componentType", 5123}, {"count", 6}, {"type", "SCALAR"}},
        color}},
      {"materials", {material}},
      {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}, {"COLOR_0", 2}}}, {"indices", 1}, {"material", 0}}}}}}},
      {"nodes", {{{"mesh", 0}}}},
      {"scenes", {{{"nodes", {0}}}}},
      {"scene", 0}};
  return doc.dump();
}

template <typename T>
std::vector<uint8_t> bytes_of(const std::vector<T>& v) {
  std::vector<uint8_t> out(v.size() * sizeof(T));
  std::memcpy(out.data(), v.data(), out.size());
  return out;
}

Scene load_text(const std::string& text) {
  return load_gltf_from_memory(reinterpret_cast<const unsigned char*>(text.data()), text.size(), "quad.gltf");
}

// Every component type glTF allows for COLOR_0, as VEC3 and VEC4: the decoded colours, and the
// albedo AOV of a render, base colour × COLOR_0.
TEST(VertexColor, EveryComponentTypeMultipliesTheBaseColour) {
  struct Case {
    const char* what;
    std::vector<uint8_t> bytes;
    int type;
    const char* kind;
    Vec4f want;
  };
  const std::vector<Case> cases = {
      {"float VEC3", bytes_of(std::vector<float>(12, 0.25f)), 5126, "VEC3", {0.25f, 0.25f, 0.25f, 1}},
      {"float VEC4", bytes_of(std::vector<float>{0.5f, 0.25f, 1, 0.75f, 0.5f, 0.25f, 1, 0.75f, 0.5f, 0.25f, 1, 0.75f,
                                                 0.5f, 0.25f, 1, 0.75f}),
       5126, "VEC4", {0.5f, 0.25f, 1, 0.75f}},
      {"unorm8 VEC3", std::vector<uint8_t>{51, 102, 255, 51, 102, 255, 51, 102, 255, 51, 102, 255}, 5121, "VEC3",
       {0.2f, 0.4f, 1, 1}},
      {"unorm8 VEC4", std::vector<uint8_t>(16, 204), 5121, "VEC4", {0.8f, 0.8f, 0.8f, 0.8f}},
      {"unorm16 VEC3", bytes_of(std::vector<uint16_t>(12, 13107)), 5123, "VEC3", {0.2f, 0.2f, 0.2f, 1}},
      {"unorm16 VEC4", bytes_of(std::vector<uint16_t>(16, 65535)), 5123, "VEC4", {1, 1, 1, 1}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    const Scene s = load_text(quad_gltf(c.bytes, c.type, c.kind, c.type != 5126));
    ASSERT_EQ(s.meshes.size(), 1u);
    ASSERT_EQ(s.meshes[0].colors.size(), 4u);
    for (const Vec4f& got : s.meshes[0].colors) {
      EXPECT_NEAR(got.x, c.want.x, 1e-6f);
      EXPECT_NEAR(got.y, c.want.y, 1e-6f);
      EXPECT_NEAR(got.z, c.want.z, 1e-6f);
      EXPECT_NEAR(got.w, c.want.w, 1e-6f);
    }
    RenderSettings rs = settings(4, 1);
    rs.aovs = {Aov::Albedo};
    const Film f = render(s, kCamera, rs);
    const Vec3f want = Vec3f(0.5f, 0.8f, 1.f) * c.want.xyz();
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(f.aovs[0].at(1, 2, k), want[k], 1e-5f) << "channel " << k;
  }
}

// The mesh operations that rebuild vertex arrays carry the colours: MikkTSpace's vertex split, and
// displacement's micro-mesh (interpolated like the positions, whose x and y the flat height map
// leaves alone and which here equal the colours' R and G).
TEST(VertexColor, KeptByTangentSplitAndDisplacement) {
  Scene s;
  s.materials.push_back(test::diffuse_material({1, 1, 1}));
  Image flat(4, 4, 3);
  for (float& v : flat.pixels) v = 0.5f;
  s.textures.push_back(make_texture(flat, TextureRole::Normal, "normal"));
  s.materials[0].normal_texture.texture = 0;
  s.source = "test";
  // Two triangles whose UV maps have opposite handedness (the second one's v runs against y), so
  // MikkTSpace gives their shared corners 0 and 2 different tangent signs and splits them.
  Mesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  m.normals.assign(4, Vec3f(0, 0, 1));
  m.indices = {0, 1, 2, 0, 2, 3};
  m.uv0 = {{0, 0}, {1, 0}, {1, 1}, {0, -1}};
  for (const Vec3f& p : m.positions) m.colors.push_back({p.x, p.y, 0.25f, 1});
  s.meshes.push_back(m);
  prepare_tangents(s, TangentSource::File);
  const Mesh& t = s.meshes[0];
  ASSERT_GT(t.positions.size(), 4u);  // split
  ASSERT_EQ(t.colors.size(), t.positions.size());
  for (size_t i = 0; i < t.positions.size(); ++i) {
    EXPECT_FLOAT_EQ(t.colors[i].x, t.positions[i].x);
    EXPECT_FLOAT_EQ(t.colors[i].y, t.positions[i].y);
  }

  Scene d;
  d.meshes.push_back(m);
  Image height(8, 8, 1);
  d.textures.push_back(make_texture(height, TextureRole::Data, "height"));
  Material mat = test::diffuse_material({1, 1, 1});
  mat.height_texture.texture = 0;
  mat.height_mode = HeightMode::Displacement;
  mat.displacement_scale = 0.1f;
  d.materials.push_back(mat);
  const Camera cam = ortho_camera({0.5f, 0.5f, 5}, {0.5f, 0.5f, 0}, {0, 1, 0}, 1);
  const Mesh micro = displace_mesh(d.meshes[0], mat, d.textures[0], EdgeMetric(cam, 200, 200, 0.1f), 4, 64);
  ASSERT_GT(micro.positions.size(), 4u);
  ASSERT_EQ(micro.colors.size(), micro.positions.size());
  for (size_t i = 0; i < micro.positions.size(); ++i) {
    EXPECT_NEAR(micro.colors[i].x, micro.positions[i].x, 1e-5f);
    EXPECT_NEAR(micro.colors[i].y, micro.positions[i].y, 1e-5f);
    EXPECT_FLOAT_EQ(micro.colors[i].z, 0.25f);
  }
}

TEST(AlphaCoverageGltf, ModesAndCutoffAreRead) {
  const std::vector<uint8_t> white(16, 255);
  const Scene mask = load_text(quad_gltf(white, 5121, "VEC4", true, {{"alphaMode", "MASK"}, {"alphaCutoff", 0.3}}));
  EXPECT_EQ(mask.materials[0].alpha_mode, AlphaMode::Mask);
  EXPECT_FLOAT_EQ(mask.materials[0].alpha_cutoff, 0.3f);
  const Scene blend = load_text(quad_gltf(white, 5121, "VEC4", true, {{"alphaMode", "BLEND"}}));
  EXPECT_EQ(blend.materials[0].alpha_mode, AlphaMode::Blend);
  EXPECT_FLOAT_EQ(blend.materials[0].alpha_cutoff, 0.5f);
  EXPECT_NE(describe_scene(blend).find("alpha BLEND"), std::string::npos);
  const Scene opaque = load_text(quad_gltf(white, 5121, "VEC4", true));
  EXPECT_EQ(opaque.materials[0].alpha_mode, AlphaMode::Opaque);
}

TEST(AlphaCoverageGltf, BadInputIsAOneLineError) {
  const test::TempDir dir;
  auto error_of = [&](const std::string& text) {
    const std::string path = dir.file("bad.gltf");
    test::write_text_file(path, text);
    return test::load_error(path);
  };
  const std::vector<uint8_t> white(16, 255);
  struct Case {
    std::string text;
    std::vector<std::string> fragments;
  };
  const std::vector<Case> cases = {
      {quad_gltf(white, 5121, "VEC4", true, {{"alphaMode", "CUTOUT"}}), {"bad.gltf", "material 0", "alphaMode 'CUTOUT'"}},
      {quad_gltf(white, 5121, "VEC4", true, {{"alphaMode", 2}}), {"bad.gltf", "material 0", "alphaMode", "a string"}},
      {quad_gltf(white, 5121, "VEC4", true, {{"alphaCutoff", -0.25}}), {"bad.gltf", "material 0", "alphaCutoff -0.25"}},
      {quad_gltf(white, 5121, "VEC4", true, {{"alphaCutoff", "half"}}), {"bad.gltf", "alphaCutoff", "a finite number"}},
      {quad_gltf(std::vector<uint8_t>(8, 255), 5121, "VEC2", true), {"bad.gltf", "COLOR_0", "VEC2", "VEC3 or VEC4"}},
      {quad_gltf(white, 5121, "VEC4", false), {"bad.gltf", "COLOR_0", "normalized unsigned byte/short"}},
      {quad_gltf(std::vector<uint8_t>(16, 1), 5120, "VEC4", true), {"bad.gltf", "COLOR_0", "component type"}},
      {quad_gltf(std::vector<uint8_t>(12, 255), 5121, "VEC4", true, json::object(), 3),
       {"bad.gltf", "COLOR_0", "3 elements but POSITION has 4"}},
  };
  for (const Case& c : cases) {
    const std::string e = error_of(c.text);
    for (const std::string& f : c.fragments) EXPECT_CONTAINS(e, f);
  }
}

}  // namespace
}  // namespace relief
