// Renders of the Khronos normal-map test models in tests/data/gltf, face-on.
//
// Measure: NormalTangentMirrorTest has 5 rows × 2 sets × 4 tiles; in each row and set the first
// tile is real geometry (a hemispherical bump) and the other three fake it with a normal map
// (plain, V-mirrored and U-mirrored UVs). We render the shading-normal AOV face-on, find the 40
// tiles as connected regions of hit pixels, and compare every normal-mapped tile pixel by pixel
// (aligned at the tiles' top-left corners to ±1 pixel, a 3-pixel border dropped) with the geometry
// tile of its row: the mean angle between the two normals must be under kMeanAngleLimitDeg = 5°.
// With correct tangent handling the means measured 1.8-4.4° (the baked map and the tessellated
// bump differ a little, most on the left set); a flipped green channel or an ignored tangent sign
// tilts half of every bump the wrong way and gives ~24°, which the negative controls below check
// (they must exceed 10°), so the limit sits between the two with room on both sides.
// The positive tests run in every --shading-normals mode: the mode changes how the normal acts on
// the BSDF, never the normal itself (the AOV is the mapped normal before any rule).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numeric>
#include <tuple>

#include "gltf_variants.h"
#include "relief/mesh/mesh_tangents.h"
#include "relief/render/camera_rays.h"
#include "relief/render/renderer.h"
#include "relief/scene/load_scene.h"
#include "test_support.h"

using namespace relief;

namespace {

constexpr double kMeanAngleLimitDeg = 5.0;

struct Tile {
  int x0, y0, x1, y1;  // inclusive bounds
  int area;
  float cx() const { return 0.5f * (x0 + x1); }
  float cy() const { return 0.5f * (y0 + y1); }
};

Vec3f normal_at(const Image& img, int x, int y) { return {img.at(x, y, 0), img.at(x, y, 1), img.at(x, y, 2)}; }

std::vector<Tile> find_tiles(const Image& normals) {
  const int w = normals.width, h = normals.height;
  std::vector<int> label(size_t(w) * h, -1);
  std::vector<Tile> regions;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (label[size_t(y) * w + x] >= 0 || length(normal_at(normals, x, y)) < 0.5f) continue;
      Tile t{x, y, x, y, 0};
      std::vector<std::pair<int, int>> stack{{x, y}};
      label[size_t(y) * w + x] = int(regions.size());
      while (!stack.empty()) {
        auto [px, py] = stack.back();
        stack.pop_back();
        ++t.area;
        t.x0 = std::min(t.x0, px), t.x1 = std::max(t.x1, px), t.y0 = std::min(t.y0, py), t.y1 = std::max(t.y1, py);
        const int nx[4] = {px + 1, px - 1, px, px}, ny[4] = {py, py, py + 1, py - 1};
        for (int k = 0; k < 4; ++k) {
          if (nx[k] < 0 || ny[k] < 0 || nx[k] >= w || ny[k] >= h) continue;
          size_t i = size_t(ny[k]) * w + nx[k];
          if (label[i] >= 0 || length(normal_at(normals, nx[k], ny[k])) < 0.5f) continue;
          label[i] = int(regions.size());
          stack.push_back({nx[k], ny[k]});
        }
      }
      regions.push_back(t);
    }
  // Tiles are the large, nearly square regions (labels and the "Front" plate are wide and thin).
  std::vector<Tile> tiles;
  for (const Tile& t : regions) {
    int tw = t.x1 - t.x0 + 1, th = t.y1 - t.y0 + 1;
    if (tw > 10 && th > 10 && std::abs(tw - th) <= 3) tiles.push_back(t);
  }
  return tiles;
}

// Mean angle (degrees) between the normals of two equally sized tiles, `b` shifted by (dx, dy).
double mean_angle_deg(const Image& n, const Tile& a, const Tile& b, int dx, int dy) {
  const int border = 3;
  int w = std::min(a.x1 - a.x0, b.x1 - b.x0) + 1 - 2 * border, h = std::min(a.y1 - a.y0, b.y1 - b.y0) + 1 - 2 * border;
  double sum = 0;
  int count = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      Vec3f na = normalize(normal_at(n, a.x0 + border + x, a.y0 + border + y));
      Vec3f nb = normalize(normal_at(n, b.x0 + border + x + dx, b.y0 + border + y + dy));
      sum += std::acos(std::clamp(dot(na, nb), -1.f, 1.f)) * 180.0 / kPi;
      ++count;
    }
  return count ? sum / count : 180.0;
}

// The tiles' corners are found to ±1 pixel, so the best alignment within ±1 pixel is used.
double best_mean_angle_deg(const Image& n, const Tile& a, const Tile& b) {
  double best = 180;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) best = std::min(best, mean_angle_deg(n, a, b, dx, dy));
  return best;
}

struct TileComparison {
  int tiles_found = 0;
  double worst_mean_angle = 0;
  std::vector<double> angles;  // per normal-mapped tile
};

// Layout: 5 rows; each row has `sets` groups of `per_set` tiles, the first of each group geometry.
TileComparison compare_tiles(const Scene& scene, int sets, int per_set,
                             ShadingNormalMode mode = kDefaultShadingNormalMode) {
  RenderSettings rs;
  rs.path.shading.shading_normals = mode;
  rs.width = 640;
  rs.height = 512;
  rs.spp = 4;
  rs.seed = 7;
  rs.progress = false;
  rs.path.max_depth = 0;  // only the AOV matters
  rs.aovs = {Aov::Normal};
  Camera cam = default_camera(scene.bounds(), float(rs.width) / rs.height);
  Film film = render(scene, cam, rs);
  const Image& n = film.aovs[0];
  std::vector<Tile> tiles = find_tiles(n);
  TileComparison result;
  result.tiles_found = int(tiles.size());
  const int per_row = sets * per_set;
  if (int(tiles.size()) != 5 * per_row) return result;
  // Rows from top to bottom, then tiles left to right.
  std::sort(tiles.begin(), tiles.end(), [](const Tile& a, const Tile& b) { return a.cy() < b.cy(); });
  for (int row = 0; row < 5; ++row) {
    auto begin = tiles.begin() + row * per_row;
    std::sort(begin, begin + per_row, [](const Tile& a, const Tile& b) { return a.cx() < b.cx(); });
    for (int set = 0; set < sets; ++set) {
      const Tile& geometry = begin[set * per_set];
      for (int col = 1; col < per_set; ++col) {
        double a = best_mean_angle_deg(n, geometry, begin[set * per_set + col]);
        result.angles.push_back(a);
        result.worst_mean_angle = std::max(result.worst_mean_angle, a);
      }
    }
  }
  return result;
}

constexpr auto& kAllModes = kAllShadingNormalModes;

// Under a uniform white sky, the mean radiance of every normal-mapped tile of NormalTangentMirrorTest
// relative to its geometry tile's: |mapped / geometry - 1| per tile, worst and mean.
struct RadianceComparison {
  double worst = 0, mean = 0;
  int tiles = 0;
};
RadianceComparison compare_tile_radiance(const Scene& scene_in, ShadingNormalMode mode) {
  Scene scene = scene_in;
  scene.environment.kind = Environment::Kind::Constant;
  scene.environment.color = Vec3f(1.f);
  RenderSettings rs;
  rs.width = 640;
  rs.height = 512;
  rs.spp = 8;
  rs.seed = 7;
  rs.progress = false;
  rs.path.shading.shading_normals = mode;
  rs.aovs = {Aov::Normal};
  Camera cam = default_camera(scene.bounds(), float(rs.width) / rs.height);
  Film film = render(scene, cam, rs);
  std::vector<Tile> tiles = find_tiles(film.aovs[0]);
  RadianceComparison r;
  if (tiles.size() != 40) return r;
  auto tile_mean = [&](const Tile& t) {
    double sum = 0;
    int n = 0;
    for (int y = t.y0 + 3; y <= t.y1 - 3; ++y)
      for (int x = t.x0 + 3; x <= t.x1 - 3; ++x, ++n)
        sum += film.radiance.at(x, y, 0) + film.radiance.at(x, y, 1) + film.radiance.at(x, y, 2);
    return sum / std::max(n, 1);
  };
  std::sort(tiles.begin(), tiles.end(), [](const Tile& a, const Tile& b) { return a.cy() < b.cy(); });
  for (int row = 0; row < 5; ++row) {
    auto begin = tiles.begin() + row * 8;
    std::sort(begin, begin + 8, [](const Tile& a, const Tile& b) { return a.cx() < b.cx(); });
    for (int set = 0; set < 2; ++set) {
      const double g = tile_mean(begin[set * 4]);
      for (int col = 1; col < 4; ++col) {
        const double d = std::fabs(tile_mean(begin[set * 4 + col]) / g - 1);
        r.worst = std::max(r.worst, d);
        r.mean += d;
        ++r.tiles;
      }
    }
  }
  r.mean /= std::max(r.tiles, 1);
  return r;
}

std::string mirror_test_path() { return test::test_data("gltf/NormalTangentMirrorTest/NormalTangentMirrorTest.gltf"); }

}  // namespace

TEST(KhronosRender, MirrorTestNormalMappedTilesMatchGeometryTiles) {
  std::string path = mirror_test_path();
  ASSERT_TEST_DATA(path);
  Scene scene = load_scene(path);
  for (ShadingNormalMode mode : kAllModes) {
    TileComparison c = compare_tiles(scene, 2, 4, mode);
    ASSERT_EQ(c.tiles_found, 40);
    std::printf("NormalTangentMirrorTest (%s): mean angle to the geometry tile per mapped tile (deg):",
                shading_normal_mode_name(mode));
    for (double a : c.angles) std::printf(" %.2f", a);
    std::printf("\n  worst %.2f deg (limit %.1f)\n", c.worst_mean_angle, kMeanAngleLimitDeg);
    EXPECT_LT(c.worst_mean_angle, kMeanAngleLimitDeg) << shading_normal_mode_name(mode);
  }
}

TEST(KhronosRender, MirrorTestFlippedGreenChannelIsCaught) {
  std::string path = mirror_test_path();
  ASSERT_TEST_DATA(path);
  Scene scene = load_scene(path);
  for (Material& m : scene.materials) m.normal_map_y_down = true;  // the DirectX mistake
  TileComparison c = compare_tiles(scene, 2, 4);
  ASSERT_EQ(c.tiles_found, 40);
  std::printf("flipped green: worst mean angle %.2f deg\n", c.worst_mean_angle);
  EXPECT_GT(c.worst_mean_angle, 2 * kMeanAngleLimitDeg);
}

TEST(KhronosRender, MirrorTestIgnoredTangentSignIsCaught) {
  std::string path = mirror_test_path();
  ASSERT_TEST_DATA(path);
  Scene scene = load_scene(path);
  for (Mesh& m : scene.meshes)
    for (Vec4f& t : m.tangents) t.w = 1;  // pretend every bitangent is cross(N, T)
  TileComparison c = compare_tiles(scene, 2, 4);
  ASSERT_EQ(c.tiles_found, 40);
  std::printf("ignored sign: worst mean angle %.2f deg\n", c.worst_mean_angle);
  EXPECT_GT(c.worst_mean_angle, 2 * kMeanAngleLimitDeg);
}

TEST(KhronosRender, NormalTangentTestWithMikkTSpaceMatchesGeometryTiles) {
  std::string root = test::test_data_dir();
  ASSERT_TEST_DATA(root + "/gltf/NormalTangentTest/NormalTangentTest.glb");
  // The file has no TANGENT: relief generates MikkTSpace tangents (the default, --tangents file).
  Scene scene = load_scene(root + "/gltf/NormalTangentTest/NormalTangentTest.glb");
  prepare_tangents(scene, TangentSource::File);
  ASSERT_FALSE(scene.meshes[0].tangents.empty());
  EXPECT_TRUE(scene.meshes[0].tangents_generated);
  // 5 rows × 3 sets of (geometry, normal-mapped).
  for (ShadingNormalMode mode : kAllModes) {
    TileComparison c = compare_tiles(scene, 3, 2, mode);
    ASSERT_EQ(c.tiles_found, 30);
    std::printf("NormalTangentTest (MikkTSpace tangents, %s): worst mean angle %.2f deg\n",
                shading_normal_mode_name(mode), c.worst_mean_angle);
    EXPECT_LT(c.worst_mean_angle, kMeanAngleLimitDeg) << shading_normal_mode_name(mode);
  }

  // For comparison: the per-triangle UV-derivative fallback.
  Scene fallback = load_scene(root + "/gltf/NormalTangentTest/NormalTangentTest.glb");
  prepare_tangents(fallback, TangentSource::UvDerivative);
  TileComparison f = compare_tiles(fallback, 3, 2);
  std::printf("NormalTangentTest (UV-derivative tangents): worst mean angle %.2f deg\n", f.worst_mean_angle);
}

TEST(KhronosRender, MirrorTestMikkTSpaceAgreesWithSuppliedTangents) {
  std::string path = mirror_test_path();
  ASSERT_TEST_DATA(path);
  // Regenerating the tangents of the mirror test with MikkTSpace renders the tiles as well as the
  // exporter's own tangents do.
  Scene scene = load_scene(path);
  prepare_tangents(scene, TangentSource::MikkTSpace);
  TileComparison c = compare_tiles(scene, 2, 4);
  ASSERT_EQ(c.tiles_found, 40);
  std::printf("NormalTangentMirrorTest (MikkTSpace regenerated): worst mean angle %.2f deg\n", c.worst_mean_angle);
  EXPECT_LT(c.worst_mean_angle, kMeanAngleLimitDeg);
}

// The tiles also match in radiance: under a uniform white sky each normal-mapped tile's mean is
// close to its geometry tile's, in every mode.
TEST(KhronosRender, MirrorTestTileRadianceUnderWhiteSkyPerMode) {
  std::string path = mirror_test_path();
  ASSERT_TEST_DATA(path);
  Scene scene = load_scene(path);
  for (ShadingNormalMode mode : kAllModes) {
    RadianceComparison c = compare_tile_radiance(scene, mode);
    ASSERT_EQ(c.tiles, 30);
    std::printf("NormalTangentMirrorTest under a white sky (%s): |mapped/geometry - 1| mean %.3f worst %.3f\n",
                shading_normal_mode_name(mode), c.mean, c.worst);
    // Measured (8 spp; a tile mean's noise is below 0.5%): matte 0.033 / 0.052, schussler 0.030 /
    // 0.048 (0.034 / 0.050 when first measured), flip 0.015 / 0.023, chiang 0.033 / 0.059, estevez
    // 0.026 / 0.037. A white tangent-facet mirror (the paper's) gave 0.094 / 0.137 and fails.
    EXPECT_LT(c.mean, 0.05) << shading_normal_mode_name(mode);
    EXPECT_LT(c.worst, 0.08) << shading_normal_mode_name(mode);
  }
}

// The same tile comparison on the models as pipelines ship them (tests/gltf_variants.*): quantized
// (gltfpack's defaults, 14-bit positions, 12-bit texture coordinates, 8-bit normals and tangents),
// meshopt-compressed with the octahedral filter (gltfpack -cc), Draco-compressed
// (draco_transcoder's defaults, 11/10/8/8 bits) and with lossy WebP textures (cwebp -q 80). Each
// normal-mapped tile must still match its geometry tile within kMeanAngleLimitDeg.
TEST(KhronosRender, QuantizedAndCompressedVariantsMatchGeometryTiles) {
  test::TempDir dir;
  const std::string mirror = test::copy_mirror_test(dir), normal_tangent = test::copy_normal_tangent_test(dir);
  struct Variant {
    std::string what, path;
    int sets, per_set;
  };
  std::vector<Variant> variants;
  for (const auto& [model, sets, per_set] : {std::tuple{mirror, 2, 4}, std::tuple{normal_tangent, 3, 2}}) {
    const std::string ext = std::filesystem::path(model).extension().string(), stem = std::filesystem::path(model).stem().string();
    variants.push_back({stem + " gltfpack", test::gltfpack(model, dir.file(stem + "_q" + ext), ""), sets, per_set});
    variants.push_back({stem + " gltfpack -cc", test::gltfpack(model, dir.file(stem + "_cc" + ext), "-cc"), sets, per_set});
    variants.push_back({stem + " draco_transcoder", test::draco_transcoder(model, dir.file(stem + "_draco" + ext), ""), sets, per_set});
    variants.push_back({stem + " lossy WebP", test::webp_variant(model, dir.file(stem + "_webp" + ext), false, true), sets, per_set});
  }
  for (const Variant& v : variants) {
    ASSERT_FALSE(v.path.empty()) << v.what;
    Scene scene = load_scene(v.path);
    prepare_tangents(scene, TangentSource::File);
    TileComparison c = compare_tiles(scene, v.sets, v.per_set);
    ASSERT_EQ(c.tiles_found, 5 * v.sets * v.per_set) << v.what;
    std::printf("%s: worst mean angle %.2f deg (limit %.1f)\n", v.what.c_str(), c.worst_mean_angle, kMeanAngleLimitDeg);
    EXPECT_LT(c.worst_mean_angle, kMeanAngleLimitDeg) << v.what;
  }
}
