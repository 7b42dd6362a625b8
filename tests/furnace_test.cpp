// White furnaces of the shading-normal modes (src/relief/tools/furnace_tool.*): an albedo-1 surface
// with a steep bump map under a uniform white sky, whose exact pixel value is 1.
//
// Tolerances come from the estimator's variance: a 1-spp render of the same scene gives the
// per-pixel single-sample spread σ₁ (measured over the region's pixels); at N spp a pixel's
// standard error is σ₁/√N. The 5th percentile of pixels that are all exactly 1 in expectation sits
// about 1.645 σ₁/√N below 1, so N is chosen (a power of two, from σ₁) to put it at most 0.025 below:
// p5 ≥ 0.95 then leaves 0.025 for bias, and a mode that loses energy on bump flanks (flip loses
// 14% on average here) fails it. The mean's standard error σ₁/√(N·P) over P ≈ 6600 pixels is
// below 1e-3, so "within 1%" is a statement about bias.
#include "relief/tools/furnace_tool.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <sstream>
#include <string>

using namespace relief;

namespace {

double single_sample_sigma(FurnaceOptions o) {
  o.spp = 1;
  o.seed = 99;
  FurnaceResult r = run_furnace(o);
  double s = 0, s2 = 0;
  for (float v : r.values) s += v, s2 += double(v) * v;
  const double m = s / r.values.size();
  return std::sqrt(std::max(s2 / r.values.size() - m * m, 1e-12));
}

int spp_for(double sigma1) {
  const double n = std::pow(1.645 * sigma1 / 0.025, 2);
  int spp = 16;
  while (spp < n && spp < 1024) spp *= 2;
  return spp;
}

FurnaceResult checked_furnace(FurnaceOptions o, const char* what) {
  const double sigma1 = single_sample_sigma(o);
  o.spp = spp_for(sigma1);
  FurnaceResult r = run_furnace(o);
  std::printf("%s (%s): sigma1 %.3f -> %d spp: mean %.4f p5 %.4f min %.4f off>2%% %.1f%%\n", what,
              shading_normal_mode_name(o.mode), sigma1, o.spp, r.mean, r.p5, r.min, 100 * r.fraction_off);
  return r;
}

}  // namespace

// The default (matte) and Schüssler's mode: both conserve energy (the matte lobe carries exactly
// the energy of the mirror it replaces, matte_normal_mapping.h).
constexpr ShadingNormalMode kConservingModes[] = {kDefaultShadingNormalMode, ShadingNormalMode::Schussler};
static_assert(kDefaultShadingNormalMode == ShadingNormalMode::Matte);

TEST(Furnace, DefaultAndSchusslerSphereConserveEnergy) {
  for (ShadingNormalMode mode : kConservingModes) {
    FurnaceOptions o;
    EXPECT_EQ(o.mode, kDefaultShadingNormalMode);
    o.mode = mode;
    FurnaceResult r = checked_furnace(o, "sphere");
    ASSERT_GT(r.pixels, 5000);
    EXPECT_NEAR(r.mean, 1.0, 0.01) << shading_normal_mode_name(mode);
    EXPECT_GE(r.p5, 0.95) << shading_normal_mode_name(mode);
  }
}

TEST(Furnace, DefaultAndSchusslerPlaneConserveEnergy) {
  for (ShadingNormalMode mode : kConservingModes) {
    FurnaceOptions o;
    o.mode = mode;
    o.shape = FurnaceShape::Plane;
    FurnaceResult r = checked_furnace(o, "plane");
    ASSERT_GT(r.pixels, 5000);
    EXPECT_NEAR(r.mean, 1.0, 0.01) << shading_normal_mode_name(mode);
    EXPECT_GE(r.p5, 0.95) << shading_normal_mode_name(mode);
  }
}

// `relief furnace` with no mode (--shading-normals all): a row per mode, the default first and marked.
TEST(Furnace, AllModesPrintsARowPerMode) {
  FurnaceOptions o;
  o.spp = 1;
  o.size = 32;
  std::ostringstream out;
  run_furnace_all_modes(o, out);
  const std::string text = out.str();
  size_t last = 0;
  for (ShadingNormalMode mode : kAllShadingNormalModes) {
    const std::string row = std::string("\n") + shading_normal_mode_name(mode) +
                            (mode == kDefaultShadingNormalMode ? " (default)" : " ");
    const size_t at = text.find(row);
    ASSERT_NE(at, std::string::npos) << row << " in\n" << text;
    EXPECT_GT(at, last) << "rows in kAllShadingNormalModes order";
    last = at;
  }
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 2 + int(std::size(kAllShadingNormalModes)));
}

// The same measure catches the energy the classic rule loses: shows the test above can fail.
TEST(Furnace, FlipLosesEnergyAndIsCaught) {
  // (64 spp: σ₁ ≈ 0.37 gives a pixel standard error of 0.046; flip's p5 measured 0.74 at 1024 spp,
  // so noise cannot lift it to 0.95.)
  FurnaceOptions o;
  o.mode = ShadingNormalMode::Flip;
  o.spp = 64;
  FurnaceResult r = run_furnace(o);
  std::printf("sphere (flip, 64 spp): mean %.4f p5 %.4f\n", r.mean, r.p5);
  EXPECT_LT(r.p5, 0.95);
  EXPECT_LT(r.mean, 0.99);
}

// A rough conductor with F = 1 loses energy to GGX's single scattering, but the bump map must not
// change how much: the normal-mapped mean stays within 2% of the unmapped one. Both means have
// standard errors below 1e-3 at these spp (same derivation), so 2% is about the model. (Measured
// ratios 0.999, 0.997, 1.000 at roughness 0.2, 0.3, 0.4; above that the lossless mirror facet
// outweighs GGX's single-scattering loss: 1.019 at 0.5, 1.065 at 0.6.)
TEST(Furnace, MicrosurfaceConductorMatchesUnmappedConductor) {
  for (ShadingNormalMode mode : kConservingModes)
  for (float roughness : {0.2f, 0.3f, 0.4f}) {
    FurnaceOptions o;
    o.mode = mode;
    o.material = FurnaceMaterial::Conductor;
    o.roughness = roughness;
    o.spp = 64;
    FurnaceResult mapped = run_furnace(o);
    o.normal_map = false;
    FurnaceResult plain = run_furnace(o);
    std::printf("conductor (%s) roughness %.1f: mapped mean %.4f, unmapped %.4f (ratio %.4f)\n",
                shading_normal_mode_name(mode), roughness, mapped.mean, plain.mean, mapped.mean / plain.mean);
    EXPECT_NEAR(mapped.mean / plain.mean, 1.0, 0.02) << "roughness " << roughness;
  }
}

TEST(Furnace, SummaryStatistics) {
  std::vector<float> v;
  for (int i = 0; i < 100; ++i) v.push_back(0.9005f + 0.002f * i);  // 0.9005 ... 1.0985, none on 0.98 or 1.02
  FurnaceResult r = summarise_furnace(v);
  EXPECT_EQ(r.pixels, 100);
  EXPECT_NEAR(r.mean, 0.9995, 1e-5);
  EXPECT_FLOAT_EQ(r.min, 0.9005f);
  EXPECT_NEAR(r.p5, 0.9085, 1e-5);  // index floor(0.05 · 99) = 4
  // |v - 1| > 0.02: i <= 39 (v <= 0.9785) or i >= 60 (v >= 1.0205).
  EXPECT_NEAR(r.fraction_off, 0.80, 1e-9);
}

// No NaN or Inf in any pixel or AOV at grazing angles, in every mode: the bump-mapped plane seen
// at 1° above its surface (and the sphere, whose silhouette is grazing everywhere), rough
// conductor and Lambertian, every AOV.
TEST(Furnace, NoNanOrInfAtGrazingAngles) {
  for (ShadingNormalMode mode : kAllShadingNormalModes) {
    for (FurnaceShape shape : {FurnaceShape::Plane, FurnaceShape::Sphere}) {
      for (FurnaceMaterial material : {FurnaceMaterial::Diffuse, FurnaceMaterial::Conductor}) {
        FurnaceOptions o;
        o.mode = mode;
        o.shape = shape;
        o.material = material;
        o.roughness = 0.05f;
        const Scene scene = make_furnace_scene(o);
        Camera cam = furnace_camera(o);
        if (shape == FurnaceShape::Plane) cam.camera_to_world = Mat4::look_at({0, -2.9f, 0.05f}, {0, 0, 0}, {0, 0, 1});
        RenderSettings rs;
        rs.width = rs.height = 48;
        rs.spp = 4;
        rs.progress = false;
        rs.path.shading.shading_normals = mode;
        rs.aovs = {Aov::Normal, Aov::GeometricNormal, Aov::Tangent, Aov::Bitangent, Aov::Albedo, Aov::Uv, Aov::Depth};
        const Film f = render(scene, cam, rs);
        for (float v : f.radiance.pixels) ASSERT_TRUE(std::isfinite(v) && v >= 0) << shading_normal_mode_name(mode);
        for (const Image& a : f.aovs)
          for (float v : a.pixels) ASSERT_TRUE(std::isfinite(v)) << shading_normal_mode_name(mode);
      }
    }
  }
}
