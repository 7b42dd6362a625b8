// relief bake (tools/bake/): analytic pairs (a fine sphere onto a coarse one; a plane of flat-faced
// pyramids onto a quad), the round trip through the renderer across a mirrored-UV seam, cage and
// distance bakes agreeing, overlapping UVs reported, thread-count determinism, and bad input as
// one-line errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>

#include "relief/image/image.h"
#include "relief/mesh/mesh_tangents.h"
#include "relief/scene/load_scene.h"
#include "relief/scene/mesh_shapes.h"
#include "relief/tools/bake/bake.h"
#include "relief/tools/bake/baked_map_images.h"
#include "test_support.h"

using namespace relief;
using relief::test::expect_one_line_error;
using relief::test::run_cli;
using relief::test::TempDir;
using relief::test::write_text_file;

namespace {

Scene scene_of(std::vector<Mesh> meshes) {
  Scene s;
  s.materials.push_back(Material{});
  for (Mesh& m : meshes) s.meshes.push_back(std::move(m));
  return s;
}

// LOW as `relief bake` prepares it (MikkTSpace tangents of UV set 0).
Scene prepared_low(Scene low) {
  bake::prepare_low_for_bake(low, 0, "LOW");
  return low;
}

// The settings of a bake of size x size texels (the other fields at their defaults).
bake::BakeSettings settings_of_size(int size) {
  bake::BakeSettings s;
  s.size = size;
  return s;
}

double angle_deg(Vec3f a, Vec3f b) {
  return std::acos(std::clamp(double(dot(normalize(a), normalize(b))), -1.0, 1.0)) * 180.0 / M_PI;
}

// The world normal the renderer rebuilds from a map texel: normalize(T x + B y + N z).
Vec3f world_of(const bake::LowPoint& lp, Vec3f n_ts) { return normalize(lp.t * n_ts.x + lp.b * n_ts.y + lp.n * n_ts.z); }

// An 8-bit code value of a [-1, 1] component, as the PNG stores it.
int code8(float v) { return int(std::lround(std::clamp(v * 0.5f + 0.5f, 0.f, 1.f) * 255.f)); }

// LOW's point at the centre of every covered texel, from the same rasteriser the bake uses.
template <class F>
void for_each_texel_centre(const Scene& low, int size, F&& f) {
  const bake::UvBands bands = bake::bin_uv_triangles(low, 0, size, 8);
  const std::vector<Vec2f> centre = bake::texel_sample_offsets(1);
  std::vector<bake::UvSample> samples;
  for (int band = 0; band < int(bands.triangles.size()); ++band) {
    uint64_t overlaps = 0;
    bake::rasterize_band(low, 0, bands, band, centre, &samples, &overlaps);
    for (size_t i = 0; i < samples.size(); ++i)
      if (samples[i].mesh >= 0) f(size_t(band) * 8 * size_t(size) + i, bake::low_point_at(low, samples[i], 0));
  }
}

void write_obj(const std::string& path, const Mesh& m, bool with_uv = true) {
  std::ofstream o(path);
  const bool uv = with_uv && !m.uv0.empty();
  char line[160];
  for (Vec3f p : m.positions) std::snprintf(line, sizeof line, "v %.9g %.9g %.9g\n", p.x, p.y, p.z), o << line;
  if (uv)
    for (Vec2f t : m.uv0) std::snprintf(line, sizeof line, "vt %.9g %.9g\n", t.x, 1.0 - t.y), o << line;  // OBJ: v up
  for (Vec3f n : m.normals) std::snprintf(line, sizeof line, "vn %.9g %.9g %.9g\n", n.x, n.y, n.z), o << line;
  for (size_t t = 0; t < m.triangle_count(); ++t) {
    o << "f";
    for (int c = 0; c < 3; ++c) {
      const uint32_t i = m.indices[3 * t + size_t(c)] + 1;
      o << ' ' << i;
      if (uv) o << '/' << i;
      if (!m.normals.empty()) o << (uv ? "/" : "//") << i;
    }
    o << "\n";
  }
}

// y = pyramid(x, z) over [0,1]²: a grid of square pyramids of `cells` per side and height `a`, as
// flat triangles (four per pyramid, no vertex normals), so the analytic surface is the mesh itself.
Mesh pyramid_plane(int cells, float a) {
  Mesh m;
  const float w = 1.f / float(cells);
  for (int j = 0; j < cells; ++j)
    for (int i = 0; i < cells; ++i) {
      const float x0 = i * w, z0 = j * w;
      const uint32_t base = uint32_t(m.positions.size());
      m.positions.insert(m.positions.end(), {{x0, 0, z0}, {x0 + w, 0, z0}, {x0 + w, 0, z0 + w}, {x0, 0, z0 + w},
                                             {x0 + w / 2, a, z0 + w / 2}});
      for (uint32_t k = 0; k < 4; ++k) {  // counter-clockwise seen from +y: (corner k+1, corner k, apex)
        m.indices.insert(m.indices.end(), {base + (k + 1) % 4, base + k, base + 4});
      }
    }
  for (size_t t = 0; t < m.triangle_count(); ++t)
    if (m.geometric_normal(uint32_t(t)).y < 0) std::swap(m.indices[3 * t + 1], m.indices[3 * t + 2]);
  return m;
}

// The unit quad y = 0 over [0,1]² seen from +y, u = x, v = z (v = 0 at the top row: z = 0).
Mesh flat_quad() {
  Mesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 0, 1}, {0, 0, 1}};
  m.normals.assign(4, Vec3f(0, 1, 0));
  m.uv0 = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  m.indices = {0, 2, 1, 0, 3, 2};
  return m;
}

TEST(Bake, FineSphereOntoCoarseSphereGivesTheAnalyticNormal) {
  const Scene high = scene_of({make_uv_sphere({0, 0, 0}, 1.f, 256, 128)});
  const Scene low = prepared_low(scene_of({make_uv_sphere({0, 0, 0}, 1.f, 16, 8)}));
  bake::BakeSettings s = settings_of_size(128);
  s.padding = 0;
  const bake::BakeMaps maps = bake::bake_maps(high, low, nullptr, s);
  ASSERT_GT(maps.texels_covered, 10000u);
  double worst = 0;
  size_t checked = 0;
  for_each_texel_centre(low, s.size, [&](size_t texel, const bake::LowPoint& lp) {
    if (maps.miss[texel]) return;
    // HIGH's shading normal at the hit is the sphere's radial direction there (its vertex normals are
    // radial, so their barycentric blend points at the blend of its vertices): the analytic normal.
    const Vec3f hit = lp.p + lp.n * maps.height[texel];
    const Vec3f n = maps.tangent_normal[texel];
    const Vec3f decoded = normalize(Vec3f(code8(n.x), code8(n.y), code8(n.z)) * (2.f / 255.f) - Vec3f(1.f));
    worst = std::max(worst, angle_deg(world_of(lp, decoded), hit));
    ++checked;
  });
  EXPECT_GT(checked, 10000u);
  EXPECT_LT(worst, 0.5) << "8-bit baked normal vs the analytic normal";
  // The coarse sphere lies inside the fine one: every height is outward and below the sagitta of a
  // face (two chords' worth at its centre).
  EXPECT_GT(maps.height_min, -1e-4f);
  EXPECT_LT(maps.height_max, 2 * (1.f - std::cos(float(M_PI) / 16.f)) + 1e-3f);  // a face centre
}

TEST(Bake, PyramidPlaneOntoQuadGivesTheAnalyticNormalAndHeightMaps) {
  const int size = 128, cells = 8;  // a pyramid is 16 texels wide
  const float a = 0.02f;
  const Scene high = scene_of({pyramid_plane(cells, a)});
  const Scene low = prepared_low(scene_of({flat_quad()}));
  bake::BakeSettings s = settings_of_size(size);
  s.max_front = 0.05f;
  s.max_back = 0.01f;
  const bake::BakeMaps maps = bake::bake_maps(high, low, nullptr, s);
  ASSERT_EQ(maps.texels_covered, uint64_t(size) * size);
  ASSERT_EQ(maps.texels_missed, 0u);
  const bake::HeightEncoding enc = bake::height_encoding(maps);
  const Image height = bake::height_image(maps, enc);
  const float slope = 2 * a * float(cells);  // rise over half a cell
  int normal_off = 0, height_off = 0;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const float px = (x + 0.5f) / size, pz = (y + 0.5f) / size;
      const float dx = px * cells - std::floor(px * cells) - 0.5f, dz = pz * cells - std::floor(pz * cells) - 0.5f;
      const float h = a * (1 - 2 * std::max(std::fabs(dx), std::fabs(dz)));
      // The facet's normal in world space, then in the quad's frame: T = +x, B = -z (v runs down +z),
      // N = +y. On a diagonal (|dx| = |dz|) either facet is right.
      std::vector<Vec3f> facets;
      if (std::fabs(dx) >= std::fabs(dz)) facets.push_back(normalize(Vec3f(dx > 0 ? slope : -slope, 1, 0)));
      if (std::fabs(dz) >= std::fabs(dx)) facets.push_back(normalize(Vec3f(0, 1, dz > 0 ? slope : -slope)));
      const Vec3f got = maps.tangent_normal[size_t(y) * size + size_t(x)];
      bool match = false;
      for (Vec3f w : facets) {
        const Vec3f want{w.x, -w.z, w.y};
        match |= std::abs(code8(got.x) - code8(want.x)) <= 1 && std::abs(code8(got.y) - code8(want.y)) <= 1 &&
                 std::abs(code8(got.z) - code8(want.z)) <= 1;
      }
      normal_off += !match;
      const long want_code = std::lround((h / enc.scale + enc.midlevel) * 65535.f);
      const long got_code = std::lround(height.pixels[size_t(y) * size + size_t(x)] * 65535.f);
      height_off += std::abs(want_code - got_code) > 1;
    }
  EXPECT_EQ(normal_off, 0) << "texels more than one 8-bit code value from the analytic normal map";
  EXPECT_EQ(height_off, 0) << "texels more than one 16-bit code value from the analytic height map";
  // The encoding spans the heights at the texel centres: the apex row and the base row.
  EXPECT_NEAR(maps.height_max, a * (1 - 2 * 0.5f / 16.f * cells / 8.f), 1e-5f);
  EXPECT_NEAR(maps.height_min, a * (1 - 2 * 7.5f / 16.f), 1e-5f);
}

TEST(Bake, CageAndDistanceBakesAgreeWhereBothHit) {
  const Scene high = scene_of({make_uv_sphere({0, 0, 0}, 1.f, 128, 64)});
  Scene low = scene_of({make_uv_sphere({0, 0, 0}, 0.98f, 12, 6)});
  Scene cage = low;  // LOW pushed out along its vertex normals, before any vertex split
  for (size_t i = 0; i < cage.meshes[0].positions.size(); ++i)
    cage.meshes[0].positions[i] += cage.meshes[0].normals[i] * 0.1f;
  low = prepared_low(low);
  bake::BakeSettings s = settings_of_size(96);
  s.padding = 0;
  s.max_front = 0.2f;
  s.max_back = 0.2f;
  const bake::BakeMaps distance = bake::bake_maps(high, low, nullptr, s);
  const bake::BakeMaps caged = bake::bake_maps(high, low, &cage, s);
  size_t both = 0;
  double worst_angle = 0, worst_height = 0;
  for (size_t i = 0; i < distance.miss.size(); ++i) {
    if (!distance.covered[i] || distance.miss[i] || caged.miss[i]) continue;
    ++both;
    worst_angle = std::max(worst_angle, angle_deg(distance.tangent_normal[i], caged.tangent_normal[i]));
    worst_height = std::max(worst_height, double(std::fabs(distance.height[i] - caged.height[i])));
  }
  EXPECT_GT(both, 5000u);
  EXPECT_LT(worst_angle, 0.05);
  EXPECT_LT(worst_height, 1e-4);
}

TEST(Bake, SameMapsForAnyThreadCount) {
  const Scene high = scene_of({make_uv_sphere({0, 0, 0}, 1.f, 64, 32)});
  const Scene low = prepared_low(scene_of({make_uv_sphere({0, 0, 0}, 1.f, 10, 5)}));
  bake::BakeSettings s = settings_of_size(64);
  s.samples = 4;
  s.threads = 1;
  const bake::BakeMaps one = bake::bake_maps(high, low, nullptr, s);
  s.threads = 2;
  const bake::BakeMaps two = bake::bake_maps(high, low, nullptr, s);
  ASSERT_EQ(one.height.size(), two.height.size());
  EXPECT_EQ(0, std::memcmp(one.height.data(), two.height.data(), one.height.size() * sizeof(float)));
  EXPECT_EQ(0, std::memcmp(one.tangent_normal.data(), two.tangent_normal.data(), one.tangent_normal.size() * sizeof(Vec3f)));
}

TEST(Bake, PaddingFillsTheGutterAroundAnIsland) {
  const Scene high = scene_of({pyramid_plane(4, 0.02f)});
  Scene low = scene_of({flat_quad()});
  for (Vec2f& t : low.meshes[0].uv0) t = t * 0.5f + Vec2f(0.25f, 0.25f);  // an island in the middle
  low = prepared_low(low);
  bake::BakeSettings s = settings_of_size(64);
  s.max_front = 0.05f;
  s.padding = 3;
  const bake::BakeMaps maps = bake::bake_maps(high, low, nullptr, s);
  // The island covers texels 16..47; the padding reaches 13..50, and nothing beyond.
  auto at = [&](int x, int y) { return maps.tangent_normal[size_t(y) * 64 + size_t(x)]; };
  EXPECT_EQ(maps.texels_covered, 32u * 32u);
  // The first ring: the mean of its filled 8-neighbours, (16, 29..31), renormalised.
  const Vec3f ring1 = normalize(at(16, 29) + at(16, 30) + at(16, 31));
  EXPECT_NEAR(at(15, 30).x, ring1.x, 1e-6f);
  EXPECT_NEAR(at(15, 30).z, ring1.z, 1e-6f);
  EXPECT_LT(at(13, 30).z, 0.9999f) << "the third ring got the island's tilted normal";
  EXPECT_EQ(at(12, 30).z, 1.f) << "beyond the padding the map is flat";
  EXPECT_EQ(at(51, 30).z, 1.f);
}

// A quad whose right half is the left half mirrored in UV (u flipped, its own region of the
// atlas): the bake, rendered, matches HIGH on both sides of the seam at x = 0.5.
TEST(BakeCli, MirroredHalvesRenderWithoutASeam) {
  TempDir dir;
  // HIGH: smooth bumps y = a sin(2π k x) sin(2π k z), finely tessellated, analytic normals.
  const float a = 0.01f, k = 3;
  Mesh high = make_parametric_mesh(
      [&](float u, float v) {
        return Vec3f(u, a * std::sin(2 * float(M_PI) * k * u) * std::sin(2 * float(M_PI) * k * v), v);
      },
      240, 240);
  for (size_t i = 0; i < high.indices.size(); i += 3)
    if (high.geometric_normal(uint32_t(i / 3)).y < 0) std::swap(high.indices[i + 1], high.indices[i + 2]);
  for (Vec3f& n : high.normals)
    if (n.y < 0) n = -n;
  write_obj(dir.file("high.obj"), high);
  // LOW: two quads, x in [0, 0.5] with u = 0.05 + 0.8 x and x in [0.5, 1] with u = 0.95 - 0.8 (x - 0.5)... mirrored.
  Mesh low;
  low.positions = {{0, 0, 0}, {0.5f, 0, 0}, {0.5f, 0, 1}, {0, 0, 1}, {0.5f, 0, 0}, {1, 0, 0}, {1, 0, 1}, {0.5f, 0, 1}};
  low.normals.assign(8, Vec3f(0, 1, 0));
  low.uv0 = {{0.05f, 0.05f}, {0.45f, 0.05f}, {0.45f, 0.95f}, {0.05f, 0.95f},
             {0.95f, 0.05f}, {0.55f, 0.05f}, {0.55f, 0.95f}, {0.95f, 0.95f}};
  low.indices = {0, 2, 1, 0, 3, 2, 4, 6, 5, 4, 7, 6};
  write_obj(dir.file("low.obj"), low);
  const auto bake = run_cli("bake " + dir.file("high.obj") + " " + dir.file("low.obj") + " -o " + dir.file("b.png") +
                            " --size 512 --max-front 0.03 --max-back 0.03 -q --output-asset " + dir.file("low_baked.glb"));
  ASSERT_EQ(bake.exit_code, 0) << bake.output;
  const std::string view = " --look-from 0.5,2,0.5001 --look-at 0.5,0,0.5 --fov 28 --width 160 --height 160 --spp 1 --aov normal -q --env 1,1,1 -o ";
  ASSERT_EQ(run_cli("render " + dir.file("high.obj") + view + dir.file("high.exr")).exit_code, 0);
  ASSERT_EQ(run_cli("render " + dir.file("low_baked.glb") + view + dir.file("low.exr")).exit_code, 0);
  ASSERT_EQ(run_cli("render " + dir.file("low.obj") + view + dir.file("flat.exr")).exit_code, 0);
  const ExrChannels h = read_exr_channels(dir.file("high.exr")), l = read_exr_channels(dir.file("low.exr")),
                    f = read_exr_channels(dir.file("flat.exr"));
  auto normal = [](const ExrChannels& e, size_t i) {
    return Vec3f(e.channels.at("normal.R")[i], e.channels.at("normal.G")[i], e.channels.at("normal.B")[i]);
  };
  std::vector<double> seam, all, flat;
  for (int y = 10; y < 150; ++y)
    for (int x = 10; x < 150; ++x) {
      const size_t i = size_t(y) * 160 + size_t(x);
      const double d = angle_deg(normal(h, i), normal(l, i));
      all.push_back(d);
      flat.push_back(angle_deg(normal(h, i), normal(f, i)));
      if (std::abs(x - 80) <= 3) seam.push_back(d);  // the seam x = 0.5 is the middle column
    }
  auto pct = [](std::vector<double> v, double p) {
    std::sort(v.begin(), v.end());
    return v[size_t(p * double(v.size() - 1))];
  };
  EXPECT_LT(pct(all, 0.5), 0.5);
  EXPECT_LT(pct(all, 0.99), 3.0);
  EXPECT_LT(pct(seam, 0.99), 3.0) << "a seam where the halves meet";
  EXPECT_GT(pct(flat, 0.5), 3.0) << "without the map the bumps are missing (the comparison can fail)";
}

TEST(BakeCli, StackedMirroredHalvesAreReported) {
  TempDir dir;
  write_obj(dir.file("high.obj"), pyramid_plane(4, 0.02f));
  Mesh low = flat_quad();
  low.positions = {{0, 0, 0}, {0.5f, 0, 0}, {0.5f, 0, 1}, {0, 0, 1}, {0.5f, 0, 0}, {1, 0, 0}, {1, 0, 1}, {0.5f, 0, 1}};
  low.normals.assign(8, Vec3f(0, 1, 0));
  low.uv0 = {{0, 0}, {1, 0}, {1, 1}, {0, 1}, {1, 0}, {0, 0}, {0, 1}, {1, 1}};  // the right half on top of the left
  low.indices = {0, 2, 1, 0, 3, 2, 4, 6, 5, 4, 7, 6};
  write_obj(dir.file("low.obj"), low);
  const auto r = run_cli("bake " + dir.file("high.obj") + " " + dir.file("low.obj") + " -o " + dir.file("b.png") +
                         " --size 64 --max-front 0.05");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("warning: 4096 texel sample(s) of LOW's UV layout are covered by more than one triangle"),
            std::string::npos)
      << r.output;
}

TEST(BakeCli, BadInputIsAOneLineError) {
  TempDir dir;
  write_obj(dir.file("high.obj"), pyramid_plane(2, 0.02f));
  write_obj(dir.file("low.obj"), flat_quad());
  write_obj(dir.file("nouv.obj"), flat_quad(), false);
  write_text_file(dir.file("empty.obj"), "# nothing\n");
  const std::string pair = dir.file("high.obj") + " " + dir.file("low.obj") + " -o " + dir.file("b.png");
  expect_one_line_error(run_cli("bake " + dir.file("high.obj") + " " + dir.file("nouv.obj") + " -o " + dir.file("b.png")),
                        {"nouv.obj", "TEXCOORD_0"});
  expect_one_line_error(run_cli("bake " + dir.file("empty.obj") + " " + dir.file("low.obj") + " -o " + dir.file("b.png")),
                        {"empty.obj"});
  expect_one_line_error(run_cli("bake " + pair + " --max-front nan"), {"--max-front"});
  expect_one_line_error(run_cli("bake " + pair + " --max-back -1"), {"--max-back"});
  expect_one_line_error(run_cli("bake " + pair + " --max-front inf"), {"--max-front"});
  expect_one_line_error(run_cli("bake " + pair + " --size 0"), {"--size"});
  expect_one_line_error(run_cli("bake " + pair + " --size 100000"), {"--size"});
  expect_one_line_error(run_cli("bake " + pair + " --samples 0"), {"--samples"});
  expect_one_line_error(run_cli("bake " + pair + " --bits 12"), {"--bits: expected 8 or 16, got '12'"});
  expect_one_line_error(run_cli("bake " + pair + " --maps normal,gloss"), {"--maps", "gloss"});
  expect_one_line_error(run_cli("bake " + dir.file("high.obj") + " " + dir.file("low.obj") + " -o " + dir.file("b.tga")),
                        {"b.tga", ".png or .dds"});
  expect_one_line_error(run_cli("bake " + pair + " --cage " + dir.file("high.obj")), {"high.obj", "topology"});
}

}  // namespace

namespace {

// Where HIGH's flat parts lie exactly on LOW (a panel modelled flat on both), the surface at
// distance 0 must be found, not lost to rounding at the ray origin.
TEST(Bake, HighCoincidingWithLowIsFound) {
  Mesh high = flat_quad();
  high.normals.clear();
  const Scene high_scene = scene_of({high});
  const Scene low = prepared_low(scene_of({flat_quad()}));
  bake::BakeSettings s = settings_of_size(64);
  s.max_front = 0.01f;
  s.max_back = 0.01f;
  const bake::BakeMaps maps = bake::bake_maps(high_scene, low, nullptr, s);
  EXPECT_EQ(maps.texels_covered, 64u * 64u);
  EXPECT_EQ(maps.texels_missed, 0u);
  EXPECT_LT(std::max(std::fabs(maps.height_min), std::fabs(maps.height_max)), 1e-6f);
}

}  // namespace
