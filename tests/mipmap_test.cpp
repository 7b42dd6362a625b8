// Mip chains (box filter; normal maps average vectors without renormalising, Toksvig 2005),
// trilinear lookups with wrap modes at every level, ray footprints (pbrt-v4 §10.1), and normal-map
// antialiasing in a render against a converged reference.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "relief/render/renderer.h"
#include "relief/render/shading_point.h"
#include "relief/texture/ray_footprint.h"
#include "relief/texture/texture.h"

using namespace relief;

namespace {

// size x size random unit normals within `max_tilt` of +Z, 8-bit RGB.
RawImage random_normals(int size, float max_tilt, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  RawImage r;
  r.width = r.height = size;
  r.channels = 3;
  r.format = PixelFormat::U8;
  for (int i = 0; i < size * size; ++i) {
    const float phi = 2 * kPi * u(rng), theta = max_tilt * std::sqrt(u(rng));
    const Vec3f n{std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
    for (int c = 0; c < 3; ++c) r.data.push_back(uint8_t(std::lround((0.5f * n[c] + 0.5f) * 255)));
  }
  return r;
}

double mean_length(const Texture& t, int level) {
  const TexelLevel& L = t.levels[size_t(level)];
  double sum = 0;
  for (int y = 0; y < L.height; ++y)
    for (int x = 0; x < L.width; ++x) {
      const Vec4f v = t.texel(x, y, level);
      sum += length(Vec3f(2 * v.x - 1, 2 * v.y - 1, 2 * v.z - 1));
    }
  return sum / (double(L.width) * L.height);
}

}  // namespace

TEST(Mipmap, RandomNormalMapChainHasDecreasingMeanLength) {
  Texture t = make_texture(random_normals(64, 1.2f, 3), TextureRole::Normal, "random");
  ASSERT_EQ(t.levels.size(), 7u);  // 64, 32, ..., 1
  EXPECT_EQ(t.levels[6].width, 1);
  EXPECT_EQ(t.levels[1].channels, 3);  // levels >= 1 keep the length: three channels
  // Independent random normals: the mean of n of them shortens toward the population's mean
  // length (about 0.66 here) like sqrt(mean² + variance / n). The first levels drop clearly; past
  // 256 texels per level-texel the drop is below the 8-bit storage step (1/255 in length), where
  // the chain may only stay level.
  double prev = mean_length(t, 0);
  EXPECT_GT(prev, 0.99);
  for (int l = 1; l < 7; ++l) {
    const double m = mean_length(t, l);
    if (l <= 3) EXPECT_LT(m, prev - 0.005) << "level " << l;
    else EXPECT_LT(m, prev + 1.0 / 255) << "level " << l;
    prev = m;
  }
  EXPECT_LT(prev, 0.7);
  EXPECT_LT(mean_length(t, 6), mean_length(t, 2));
  // A flat map keeps unit length at every level: it is spread, not averaging, that shortens.
  RawImage flat = random_normals(16, 0.f, 1);
  Texture f = make_texture(flat, TextureRole::Normal, "flat");
  for (size_t l = 0; l < f.levels.size(); ++l) EXPECT_GT(mean_length(f, int(l)), 0.99) << l;
}

TEST(Mipmap, ColourLevelsAverageInLinearLight) {
  RawImage r;
  r.width = r.height = 2;
  r.channels = 1;
  r.format = PixelFormat::U8;
  r.data = {0, 255, 255, 0};  // black/white checker in sRGB
  Texture t = make_texture(r, TextureRole::Color, "checker");
  ASSERT_EQ(t.levels.size(), 2u);
  // Linear mean 0.5, stored as the 8-bit sRGB code nearest linear_to_srgb(0.5) = 0.7354 (188).
  EXPECT_NEAR(t.texel(0, 0, 1).x, srgb_to_linear(188 / 255.f), 1e-6f);
  EXPECT_NEAR(t.texel(0, 0, 1).x, 0.5f, 0.004f);
}

TEST(Mipmap, TrilinearBlendsLevelsAndWrapsAtEveryLevel) {
  Image img(8, 8, 1);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) img.at(x, y, 0) = x < 4 ? 0.f : 1.f;  // left half 0, right half 1
  Texture t = make_texture(img, TextureRole::Data, "halves");
  ASSERT_EQ(t.levels.size(), 4u);
  EXPECT_FLOAT_EQ(t.texel(0, 0, 2).x, 0.f);  // level 2 is 2x2: left texel 0, right texel 1
  EXPECT_FLOAT_EQ(t.texel(1, 0, 2).x, 1.f);
  // At the left edge (u = 0) of level 2 the bilinear footprint straddles the wrap: repeat blends
  // in the right column (0.5), clamp does not (0).
  t.wrap_s = Wrap::Repeat;
  EXPECT_NEAR(sample_texture(t, {0.f, 0.5f}, 2.f).x, 0.5f, 1e-5f);
  t.wrap_s = Wrap::ClampToEdge;
  EXPECT_NEAR(sample_texture(t, {0.f, 0.5f}, 2.f).x, 0.f, 1e-5f);
  t.wrap_s = Wrap::MirroredRepeat;
  EXPECT_NEAR(sample_texture(t, {0.f, 0.5f}, 2.f).x, 0.f, 1e-5f);
  // Between levels: the linear blend of the two bilinear lookups.
  t.wrap_s = Wrap::Repeat;
  const Vec2f uv{0.3f, 0.4f};
  const float a = sample_texture(t, uv, 1.f).x, b = sample_texture(t, uv, 2.f).x;
  const float w = (0.5f - 0.15f) / 0.7f;  // trilinear_weight(0.5)
  EXPECT_FLOAT_EQ(trilinear_weight(0.5f), w);
  EXPECT_NEAR(sample_texture(t, uv, 1.5f).x, (1 - w) * a + w * b, 1e-6f);
  EXPECT_EQ(sample_texture(t, uv, 1.1f).x, a);  // within 0.15 of a level: that level alone
  EXPECT_EQ(sample_texture(t, uv, 1.9f).x, b);
  EXPECT_EQ(trilinear_weight(0.15f), 0.f);  // continuous at both ends
  EXPECT_NEAR(trilinear_weight(0.85f), 1.f, 1e-6f);
  EXPECT_NE(a, b);
  // Beyond the last level: the 1x1 average; lod <= 0: level 0.
  EXPECT_NEAR(sample_texture(t, uv, 10.f).x, 0.5f, 1e-6f);
  EXPECT_EQ(sample_texture(t, uv, -1.f).x, sample_texture(t, uv).x);
}

TEST(RayFootprint, DifferentialsOnAPlane) {
  // Plane z = 0 with u along +x and v along -y, one unit of uv per unit of length.
  const Vec3f dpdu{1, 0, 0}, dpdv{0, -1, 0}, n{0, 0, 1};
  UvFootprint head_on = uv_footprint({0, 0, -1}, n, 0.01f, dpdu, dpdv);
  ASSERT_TRUE(head_on.valid);
  EXPECT_NEAR(std::hypot(head_on.duvdx.x, head_on.duvdx.y), 0.01f, 1e-6f);
  EXPECT_NEAR(std::hypot(head_on.duvdy.x, head_on.duvdy.y), 0.01f, 1e-6f);
  // 60° from the normal: the footprint stretches by 1 / cos 60° = 2 along the slant.
  const Vec3f dir = normalize(Vec3f(0, std::sin(kPi / 3), -std::cos(kPi / 3)));
  UvFootprint oblique = uv_footprint(dir, n, 0.01f, dpdu, dpdv);
  const float lx = std::hypot(oblique.duvdx.x, oblique.duvdx.y), ly = std::hypot(oblique.duvdy.x, oblique.duvdy.y);
  EXPECT_NEAR(std::max(lx, ly), 0.02f, 1e-5f);
  EXPECT_NEAR(std::min(lx, ly), 0.01f, 1e-5f);
  // Filter width in texels -> lod: 256 texels, footprint 1/64 of the texture -> 4 texels -> lod 2.
  Image img(256, 256, 1);
  Texture t = make_texture(img, TextureRole::Data, "t");
  UvFootprint fp = uv_footprint({0, 0, -1}, n, 1.f / 64, dpdu, dpdv);
  EXPECT_NEAR(texture_lod(t, fp, TextureTransform{}), 2.f, 1e-4f);
  TextureTransform scaled;
  scaled.scale = {4, 4};  // KHR_texture_transform scale 4: four times the texels per footprint
  EXPECT_NEAR(texture_lod(t, fp, scaled), 4.f, 1e-4f);
  // Triangle derivatives.
  Vec3f du, dv;
  ASSERT_TRUE(triangle_uv_derivatives({0, 0, 0}, {2, 0, 0}, {0, 3, 0}, {0, 0}, {1, 0}, {0, 1}, &du, &dv));
  EXPECT_NEAR(du.x, 2.f, 1e-6f);
  EXPECT_NEAR(dv.y, 3.f, 1e-6f);
  EXPECT_FALSE(triangle_uv_derivatives({0, 0, 0}, {2, 0, 0}, {0, 3, 0}, {0, 0}, {0, 0}, {0, 0}, &du, &dv));
}

TEST(NormalMapAa, ToksvigWidensOnlyShortNormals) {
  EXPECT_FLOAT_EQ(toksvig_roughness(0.3f, 1.f, 1.f), 0.3f);
  EXPECT_FLOAT_EQ(toksvig_roughness(0.3f, 0.996f, 1.f), 0.3f);  // within quantisation slack
  const float r = toksvig_roughness(0.3f, 0.8f, 1.f);
  // sigma² = 0.25 - 1/128; alpha'² = 0.09² + 2 sigma²
  const float sigma2 = 0.25f - 1.f / 128;
  EXPECT_NEAR(r, std::pow(0.0081f + 2 * sigma2, 0.25f), 1e-5f);
  EXPECT_LT(toksvig_roughness(0.3f, 0.8f, 0.5f), r);  // a smaller normal scale spreads less
  EXPECT_LE(toksvig_roughness(0.3f, 0.1f, 1.f), 1.f);
}

namespace {

// A large glossy metal ground (y = 0) tiled 200 times with a random-bump normal map, seen from far
// and low, with a directional light placed so its highlight sits in the middle of the image.
Scene far_glossy_plane() {
  Scene s;
  s.source = "far glossy plane";
  s.textures.push_back(make_texture(random_normals(32, 0.5f, 11), TextureRole::Normal, "bumps"));
  Material m;
  m.base_color = {0.9f, 0.9f, 0.9f};
  m.metallic = 1;
  m.roughness = 0.15f;
  m.normal_texture.texture = 0;
  m.double_sided = true;
  s.materials.push_back(m);
  Mesh mesh;
  const float L = 40, S = 200;
  mesh.positions = {{-L, 0, -L}, {-L, 0, L}, {L, 0, L}, {L, 0, -L}};
  mesh.normals = {{0, 1, 0}, {0, 1, 0}, {0, 1, 0}, {0, 1, 0}};
  mesh.uv0 = {{0, 0}, {0, S}, {S, S}, {S, 0}};
  mesh.indices = {0, 1, 2, 0, 2, 3};
  s.meshes.push_back(mesh);
  PunctualLight light;
  light.type = PunctualLight::Type::Directional;
  light.direction = normalize(Vec3f(0, -4, 12));
  light.intensity = 4;
  s.lights.push_back(light);
  s.environment.kind = Environment::Kind::Constant;
  s.environment.color = Vec3f(0.05f);
  return s;
}

Film render_plane(const Scene& s, int spp, bool mipmaps, bool aa, uint64_t seed) {
  Camera cam;
  cam.yfov = 0.5f;
  cam.camera_to_world = Mat4::look_at({0, 4, 12}, {0, 0, 0}, {0, 1, 0});
  RenderSettings rs;
  rs.width = rs.height = 24;
  rs.spp = spp;
  rs.seed = seed;
  rs.progress = false;
  rs.path.max_depth = 1;
  rs.path.shading.mipmaps = mipmaps;
  rs.path.shading.normal_map_aa = aa;
  return render(s, cam, rs);
}

double rmse(const Film& a, const Film& b) {
  double sum = 0;
  for (size_t i = 0; i < a.radiance.pixels.size(); ++i) {
    const double d = double(a.radiance.pixels[i]) - b.radiance.pixels[i];
    sum += d * d;
  }
  return std::sqrt(sum / double(a.radiance.pixels.size()));
}

}  // namespace

// Distant glossy normal-mapped metal: the reference integrates the full-resolution normals (1024
// spp, level 0, no AA). At 4 spp, mip filtering alone flattens the normals into a too-sharp
// highlight; with Toksvig AA the lobe widens toward the reference's duller look.
TEST(NormalMapAa, FarGlossyPlaneAt4SppIsCloserToTheReferenceWithAa) {
  const Scene s = far_glossy_plane();
  const Film reference = render_plane(s, 1024, false, false, 99);
  const Film with_aa = render_plane(s, 4, true, true, 1);
  const Film without_aa = render_plane(s, 4, true, false, 1);
  const Film sparkle = render_plane(s, 4, false, false, 1);
  const double e_aa = rmse(with_aa, reference), e_no = rmse(without_aa, reference), e_sp = rmse(sparkle, reference);
  std::printf("  rmse vs 1024-spp reference: AA %.4f, mip without AA %.4f, no mips %.4f\n", e_aa, e_no, e_sp);
  EXPECT_LT(e_aa, 0.75 * e_no);
  EXPECT_LT(e_aa, e_sp);
  // The same with other seeds (not a lucky draw).
  for (uint64_t seed : {2u, 3u}) EXPECT_LT(rmse(render_plane(s, 4, true, true, seed), reference),
                                           rmse(render_plane(s, 4, true, false, seed), reference)) << seed;
}

TEST(Mipmap, AnisotropicFootprintKeepsDetailAcrossTheShortAxis) {
  // 64x64 columns alternating 0/1 every 4 texels (constant down each column).
  Image img(64, 64, 1);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) img.at(x, y, 0) = (x / 4) % 2 ? 1.f : 0.f;
  Texture t = make_texture(img, TextureRole::Data, "stripes");
  const Vec2f uv{10.5f / 64.f, 0.5f};  // texel 10: stripe 2 (black), two texels from its edges
  // Footprint 1 texel across the stripes, 4 along them: four taps at level 0 keep the stripe
  // sharp, where a round 4-texel filter (level 2) blurs in the next stripe.
  const float aniso = sample_texture(t, uv, Vec2f{1 / 64.f, 0}, Vec2f{0, 4 / 64.f}).x;
  const float iso = sample_texture(t, uv, 2.f).x;
  EXPECT_LT(aniso, 0.01f);
  EXPECT_GT(iso, 0.1f);
  // Past the tap limit (16:1) the level follows the long axis / 4 (level 2), as GPUs do.
  EXPECT_NEAR(sample_texture(t, uv, Vec2f{1 / 64.f, 0}, Vec2f{0, 16 / 64.f}).x, iso, 1e-5f);
  // The footprint turned across the stripes (16 texels long) averages them.
  EXPECT_NEAR(sample_texture(t, uv, Vec2f{16 / 64.f, 0}, Vec2f{0, 1 / 64.f}).x, 0.5f, 0.15f);
  // A round footprint is the trilinear lookup of its size; magnification is level 0.
  EXPECT_EQ(sample_texture(t, uv, Vec2f{4 / 64.f, 0}, Vec2f{0, 4 / 64.f}).x, sample_texture(t, uv, 2.f).x);
  EXPECT_EQ(sample_texture(t, uv, Vec2f{0.5f / 64, 0}, Vec2f{0, 0.5f / 64}).x, sample_texture(t, uv).x);
}

// Levels >= 1 of an 8-bit sRGB texture store the code nearest (in encoded space) to the sRGB
// encoding of the linear box average, for every pair of codes: the table-driven encoder
// (texture_mips.cpp) must agree with round(linear_to_srgb(v) * 255) except at near-ties.
TEST(Mipmap, SrgbLevelsStoreTheNearestCodeOfTheLinearAverage) {
  std::mt19937 rng(5);
  int checked = 0;
  for (int pass = 0; pass < 64; ++pass) {
    RawImage r;
    r.width = 512;
    r.height = 1;
    r.channels = 1;
    r.format = PixelFormat::U8;
    r.data.resize(512);
    for (int i = 0; i < 512; ++i) r.data[size_t(i)] = uint8_t(pass < 2 ? (i / 2 + 128 * pass) % 256 : rng() % 256);
    Texture t = make_texture(r, TextureRole::Color, "pairs");
    ASSERT_GE(t.levels.size(), 2u);
    const TexelLevel& L1 = t.levels[1];
    ASSERT_EQ(L1.width, 256);
    for (int x = 0; x < 256; ++x) {
      const float avg = 0.5f * (srgb_to_linear(r.data[size_t(2 * x)] / 255.f) + srgb_to_linear(r.data[size_t(2 * x + 1)] / 255.f));
      const float e = linear_to_srgb(avg) * 255.f;
      if (std::fabs(e - std::floor(e) - 0.5f) < 1e-3f) continue;  // a near-tie: either code is right
      ASSERT_EQ(int(L1.data[size_t(x)]), int(std::lround(e))) << "codes " << int(r.data[size_t(2 * x)]) << ", "
                                                              << int(r.data[size_t(2 * x + 1)]);
      ++checked;
    }
  }
  EXPECT_GT(checked, 16000);
}

// The bilinear and trilinear lookups are the formulas of texture.h bit for bit (the lookup's floor
// by corrected truncation and its four-wide blends must not round differently): a random 16x16
// four-channel float texture, 500 random points, u and v from just left of the first texel
// centre's half-texel border (texel coordinate -0.98, where the floor of a negative matters and
// repeat reads the last column) to 1; the expected values are built from texel() here.
TEST(Mipmap, BilinearAndTrilinearLookupsEqualTheirFormulasBitForBit) {
  constexpr int kSize = 16;
  Image img(kSize, kSize, 4);
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> value(0.f, 1.f), coord(-0.03f, 1.f);
  for (float& p : img.pixels) p = value(rng);
  Texture t = make_texture(img, TextureRole::Data, "random");
  t.wrap_s = t.wrap_t = Wrap::Repeat;
  ASSERT_GT(t.levels.size(), 2u);
  auto bilinear = [&](int level, Vec2f uv) {
    const int n = t.levels[size_t(level)].width;
    const float fx = uv.x * float(n) - 0.5f, fy = uv.y * float(n) - 0.5f;
    const float flx = std::floor(fx), fly = std::floor(fy);
    const float tx = fx - flx, ty = fy - fly;
    const int x0 = (int(flx) + n) % n, x1 = (int(flx) + 1 + n) % n, y0 = (int(fly) + n) % n, y1 = (int(fly) + 1 + n) % n;
    const Vec4f a = t.texel(x0, y0, level), b = t.texel(x1, y0, level), c = t.texel(x0, y1, level), e = t.texel(x1, y1, level);
    const float wa = (1 - tx) * (1 - ty), wb = tx * (1 - ty), wc = (1 - tx) * ty, wd = tx * ty;
    return Vec4f{a.x * wa + b.x * wb + c.x * wc + e.x * wd, a.y * wa + b.y * wb + c.y * wc + e.y * wd,
                 a.z * wa + b.z * wb + c.z * wc + e.z * wd, a.w * wa + b.w * wb + c.w * wc + e.w * wd};
  };
  auto same = [](Vec4f p, Vec4f q) { return p.x == q.x && p.y == q.y && p.z == q.z && p.w == q.w; };
  int bilinear_mismatches = 0, trilinear_mismatches = 0, negative_points = 0;
  const float lod = 1.5f, f = trilinear_weight(0.5f);
  for (int i = 0; i < 500; ++i) {
    const Vec2f uv{coord(rng), coord(rng)};
    negative_points += uv.x * kSize - 0.5f < 0 || uv.y * kSize - 0.5f < 0;
    bilinear_mismatches += !same(sample_texture(t, uv), bilinear(0, uv));
    const Vec4f a = bilinear(1, uv), b = bilinear(2, uv);
    const Vec4f expected{a.x + (b.x - a.x) * f, a.y + (b.y - a.y) * f, a.z + (b.z - a.z) * f, a.w + (b.w - a.w) * f};
    trilinear_mismatches += !same(sample_texture(t, uv, lod), expected);
  }
  EXPECT_EQ(bilinear_mismatches, 0);
  EXPECT_EQ(trilinear_mismatches, 0);
  EXPECT_GT(negative_points, 20);  // the negative-floor case was exercised
}
