// Adaptive sampling (film/adaptive_sampling.h): flat regions stop at the minimum and edges sample to
// the cap, stopped pixels are divided by their own counts, threshold 0 is the non-adaptive render
// bit for bit, the decisions are the same for any thread count and after a resume, and the CLI's
// --noise-threshold, --min-spp, --aov spp and the refusal with --passes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include "relief/error.h"
#include "relief/film/adaptive_sampling.h"
#include "relief/image/exr_layers.h"
#include "relief/render/renderer.h"
#include "relief/scene/demo_scene.h"
#include "relief/scene/mesh_shapes.h"
#include "test_support.h"

using namespace relief;
using relief::test::expect_one_line_error;
using relief::test::run_cli;
using relief::test::TempDir;

namespace {

constexpr int kW = 32, kH = 24;
constexpr int kEdgeColumn = 16;  // the column the emitter's edge crosses (see half_emitter_scene)

// A black world with an emitter of radiance 1 (black base colour: it reflects nothing) covering
// the image left of x = 0.0583, seen head-on by front_camera: pixel columns < 16 see only the
// emitter (every sample exactly 1), columns > 16 only the black world (every sample 0); column 16
// is cut in half by the edge (a pixel spans 2·3·tan 25° / 24 = 0.1166 units there).
Scene half_emitter_scene() {
  Scene s;
  Mesh quad = make_quad({-10.f + 0.0583f, 0, 0}, {0, 0, 1}, 20.f);
  quad.material = 0;
  s.meshes.push_back(std::move(quad));
  s.materials.push_back(test::emitter_material(Vec3f(1)));
  s.environment.kind = Environment::Kind::Constant;
  s.environment.color = Vec3f(0);
  return s;
}

// The camera of half_emitter_scene: 3 units in front of the emitter, looking at it, 50° vertical.
Camera front_camera() {
  Camera c;
  c.camera_to_world = Mat4::look_at({0, 0, 3}, {0, 0, 0}, {0, 1, 0});
  c.yfov = 50.f * kPi / 180.f;
  return c;
}

RenderSettings adaptive_settings(int spp, float threshold, int min_spp) {
  RenderSettings rs;
  rs.width = kW;
  rs.height = kH;
  rs.spp = spp;
  rs.seed = 77;
  rs.progress = false;
  rs.adaptive.noise_threshold = threshold;
  rs.adaptive.min_spp = min_spp;
  return rs;
}

Accumulation render_acc(const Scene& scene, const Camera& cam, const RenderSettings& rs) {
  Accumulation acc(rs.width, rs.height, rs.aovs, render_settings_hash(scene, cam, rs));
  EXPECT_TRUE(render_progressive(scene, cam, rs, acc, RenderControl{}));
  return acc;
}

}  // namespace

TEST(AdaptiveSampling, MinimumSamplesAndChecks) {
  EXPECT_EQ(adaptive_min_samples({0.01f, 0}), 64u);  // ceil(16 / 0.01^0.3) = 64
  EXPECT_EQ(adaptive_min_samples({0.1f, 0}), 32u);   // ceil(31.9)
  EXPECT_EQ(adaptive_min_samples({0.01f, 5}), 8u);   // rounded up to a check
  EXPECT_EQ(adaptive_min_samples({0.01f, 1}), kAdaptiveCheckStep);
  EXPECT_FALSE(AdaptiveSettings{}.enabled());
}

TEST(AdaptiveSampling, ErrorIsHalfTheDifferenceOfTheHalvesOverSqrtBrightness) {
  // Four samples (even 0.2, 0.6; odd 0.4, 1.0 in every channel): m = 0.55, b = 0.7,
  // e = 3 |0.55 - 0.7| / (1e-4 + sqrt(3 * 0.55)).
  Accumulation acc(1, 1, {}, 0);
  acc.start_adaptive();
  acc.samples_done = 4;
  acc.pixel_samples[0] = 4;
  for (int c = 0; c < 3; ++c) acc.radiance[c] = 2.2f, acc.odd_radiance[c] = 1.4f;
  EXPECT_NEAR(adaptive_pixel_error(acc, 0), 3 * 0.15 / (1e-4 + std::sqrt(1.65)), 1e-6);
  // Both halves equal: no error seen.
  for (int c = 0; c < 3; ++c) acc.odd_radiance[c] = 1.1f;
  EXPECT_NEAR(adaptive_pixel_error(acc, 0), 0.0, 1e-7);
}

TEST(AdaptiveSampling, FlatRegionStopsAtTheMinimumAndTheEdgeSamplesToTheCap) {
  const Scene scene = half_emitter_scene();
  RenderSettings rs = adaptive_settings(64, 1e-3f, 16);
  rs.sampler = SamplerKind::Independent;
  rs.aovs = {Aov::Spp};
  const Accumulation acc = render_acc(scene, front_camera(), rs);
  ASSERT_TRUE(acc.adaptive());
  const Film film = acc.to_film();
  int edge_pixels = 0, edge_at_cap = 0;
  double edge_samples = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const size_t p = size_t(y) * kW + x;
      const uint32_t n = acc.pixel_samples[p];
      EXPECT_EQ(film.aovs[0].pixels[p], float(n)) << "the spp AOV is the pixel's count";
      if (std::abs(x - kEdgeColumn) >= 2) {
        // Every sample of a flat pixel is the same (1 or 0), so both halves agree exactly, e = 0
        // in its whole 3x3 window: it stops at the first check, and its value is its own sum
        // divided by its own count, exactly 1 or 0.
        EXPECT_EQ(n, 16u) << x << "," << y;
        EXPECT_EQ(film.radiance.pixels[p * 3], x < kEdgeColumn ? 1.f : 0.f) << x << "," << y;
      } else {
        ++edge_pixels;
        edge_at_cap += n == 64;
        edge_samples += n;
      }
    }
  // The edge column and its neighbours (whose 3x3 window holds it). Each edge sample is 1 with
  // probability f = 1/2 (independent sampler), so an edge pixel's two halves of n/2 samples have
  // e < 1e-3 only when their hit counts are equal (one hit apart is e ≈ 3.5/n): a binomial tie,
  // of probability about 1/sqrt(π n f (1-f)) = 0.2 at n = 16, 0.1 at 64. A pixel stops only when
  // every edge pixel of its window (three; two in the top and bottom rows) ties at one check,
  // independently: about 0.2^3 = 0.008 at the first check, 0.04 summed over the 13 checks (0.13
  // in the top and bottom rows). So the expected share of edge-window pixels reaching the cap is
  // above 0.94; 0.8 is more than five standard deviations below it (72 pixels, correlated in
  // threes: the standard deviation of the share is below 0.05).
  ASSERT_EQ(edge_pixels, 3 * kH);
  EXPECT_GE(edge_at_cap, int(0.8 * edge_pixels));
  EXPECT_GE(edge_samples / edge_pixels, 0.8 * 64);
  EXPECT_EQ(acc.samples_done, 64u);
  EXPECT_EQ(adaptive_total_samples(acc), uint64_t(kH) * (kW - 3) * 16 + uint64_t(edge_samples));
}

TEST(AdaptiveSampling, EveryPixelStoppedEndsTheRenderEarly) {
  // The black world alone: every pixel has e = 0 at the first check, so the render completes
  // there, with 8 of the 64 passes.
  Scene scene = half_emitter_scene();
  scene.meshes.clear();
  scene.materials.clear();
  const RenderSettings rs = adaptive_settings(64, 0.01f, 8);
  RenderStats stats;
  Accumulation acc(rs.width, rs.height, rs.aovs, render_settings_hash(scene, front_camera(), rs));
  EXPECT_TRUE(render_progressive(scene, front_camera(), rs, acc, RenderControl{}, &stats));
  EXPECT_EQ(acc.samples_done, 8u);
  EXPECT_EQ(stats.samples, uint64_t(kW) * kH * 8);
}

TEST(AdaptiveSampling, EachPixelEqualsTheNonAdaptiveRenderAtItsOwnCount) {
  // With the independent sampler a pixel's samples do not depend on the planned count, so a pixel
  // that took n samples has the sums of the non-adaptive n-spp render, bit for bit (its packets
  // held fewer lanes, which changes no hit): stopping drops samples and changes none.
  const Scene scene = half_emitter_scene();
  RenderSettings rs = adaptive_settings(64, 1e-3f, 8);
  rs.sampler = SamplerKind::Independent;
  const Accumulation acc = render_acc(scene, front_camera(), rs);
  const Film adaptive = acc.to_film();
  std::map<uint32_t, Film> plain_at;
  for (uint32_t n : acc.pixel_samples)
    if (!plain_at.count(n)) {
      RenderSettings plain = rs;
      plain.adaptive = {};
      plain.spp = int(n);
      plain_at.emplace(n, render(scene, front_camera(), plain));
    }
  EXPECT_GE(plain_at.size(), 2u);  // pixels stopped at different counts
  for (size_t p = 0; p < acc.pixel_samples.size(); ++p)
    for (int c = 0; c < 3; ++c)
      EXPECT_EQ(adaptive.radiance.pixels[p * 3 + c], plain_at.at(acc.pixel_samples[p]).radiance.pixels[p * 3 + c]) << p;
}

TEST(AdaptiveSampling, ThresholdZeroIsTheNonAdaptiveRenderBitForBit) {
  Scene scene = make_demo_scene();
  const Camera cam = scene.cameras[0];
  RenderSettings rs = adaptive_settings(6, 0.f, 0);
  rs.aovs = {Aov::Normal, Aov::Spp};
  RenderSettings plain = rs;
  plain.adaptive = {};
  EXPECT_EQ(render_settings_hash(scene, cam, rs), render_settings_hash(scene, cam, plain));
  rs.adaptive.min_spp = 12;  // a minimum without a threshold changes nothing either
  EXPECT_EQ(render_settings_hash(scene, cam, rs), render_settings_hash(scene, cam, plain));
  const Accumulation acc = render_acc(scene, cam, rs);
  EXPECT_FALSE(acc.adaptive());
  const Film a = acc.to_film(), b = render(scene, cam, plain);
  EXPECT_EQ(a.radiance.pixels, b.radiance.pixels);
  EXPECT_EQ(a.aovs[0].pixels, b.aovs[0].pixels);
  EXPECT_EQ(a.aovs[1].pixels, std::vector<float>(size_t(kW) * kH, 6.f));  // every pixel took every sample
  rs.adaptive.noise_threshold = 0.01f;
  EXPECT_NE(render_settings_hash(scene, cam, rs), render_settings_hash(scene, cam, plain));
}

TEST(AdaptiveSampling, SameImageAndCountsForOneAndTwoThreads) {
  Scene scene = make_demo_scene();
  const Camera cam = scene.cameras[0];
  RenderSettings rs = adaptive_settings(48, 0.05f, 8);
  rs.aovs = {Aov::Spp};
  rs.threads = 1;
  const Accumulation one = render_acc(scene, cam, rs);
  rs.threads = 2;
  const Accumulation two = render_acc(scene, cam, rs);
  EXPECT_EQ(one.pixel_samples, two.pixel_samples);
  EXPECT_EQ(one.radiance, two.radiance);
  EXPECT_EQ(one.to_film().radiance.pixels, two.to_film().radiance.pixels);
  // The test means something: some pixels stopped early and some ran to the cap.
  const auto [lo, hi] = std::minmax_element(one.pixel_samples.begin(), one.pixel_samples.end());
  EXPECT_LT(*lo, 48u);
  EXPECT_EQ(*hi, 48u);
}

TEST(AdaptiveSampling, ResumedRenderIsBitIdentical) {
  TempDir dir;
  Scene scene = make_demo_scene();
  const Camera cam = scene.cameras[0];
  RenderSettings rs = adaptive_settings(40, 0.05f, 8);
  rs.aovs = {Aov::Normal, Aov::Spp};
  const Accumulation full = render_acc(scene, cam, rs);
  // Stopped after pass 10 (between the checks at 8 and 12, so pixels have stopped already and the
  // next decision is made after the resume), saved, loaded, continued.
  Accumulation acc(rs.width, rs.height, rs.aovs, render_settings_hash(scene, cam, rs));
  RenderControl stop_early;
  stop_early.stop_at_samples = 10;
  ASSERT_FALSE(render_progressive(scene, cam, rs, acc, stop_early));
  ASSERT_LT(*std::min_element(acc.pixel_samples.begin(), acc.pixel_samples.end()), 10u);
  save_checkpoint(dir.file("ck"), acc);
  Accumulation loaded = load_checkpoint(dir.file("ck"));
  EXPECT_EQ(loaded.pixel_samples, acc.pixel_samples);
  EXPECT_EQ(loaded.odd_radiance, acc.odd_radiance);
  ASSERT_TRUE(render_progressive(scene, cam, rs, loaded, RenderControl{}));
  EXPECT_EQ(loaded.pixel_samples, full.pixel_samples);
  const Film a = loaded.to_film(), b = full.to_film();
  EXPECT_EQ(a.radiance.pixels, b.radiance.pixels);
  EXPECT_EQ(a.aovs[0].pixels, b.aovs[0].pixels);
  EXPECT_EQ(a.aovs[1].pixels, b.aovs[1].pixels);
}

TEST(AdaptiveSampling, CheckpointCountsAreCheckedAndAdaptivityMustMatch) {
  TempDir dir;
  Scene scene = make_demo_scene();
  const Camera cam = scene.cameras[0];
  RenderSettings rs = adaptive_settings(16, 0.05f, 8);
  Accumulation acc(rs.width, rs.height, rs.aovs, render_settings_hash(scene, cam, rs));
  RenderControl stop_early;
  stop_early.stop_at_samples = 4;
  ASSERT_FALSE(render_progressive(scene, cam, rs, acc, stop_early));
  acc.pixel_samples[3] = 5;  // more than the 4 samples done: corrupt
  save_checkpoint(dir.file("bad"), acc);
  try {
    load_checkpoint(dir.file("bad"));
    FAIL() << "a count above the samples done was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(dir.file("bad")), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("corrupt"), std::string::npos) << e.what();
  }
  // An adaptive accumulation continued by a non-adaptive render is refused (the settings hash
  // already keeps such a checkpoint from --resume).
  acc.pixel_samples[3] = 4;
  RenderSettings plain = rs;
  plain.adaptive = {};
  EXPECT_THROW(render_progressive(scene, cam, plain, acc, RenderControl{}), Error);
}

TEST(AdaptiveSamplingCli, SppLayerAndSummary) {
  TempDir dir;
  const auto r = run_cli("render --width 32 --height 24 --spp 16 --noise-threshold 0.05 --min-spp 4 --aov spp -o " +
                         dir.file("a.exr"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("relief: adaptive: "), std::string::npos) << r.output;
  const std::vector<NamedImage> layers = read_exr_layers(dir.file("a.exr"));
  const auto spp = std::find_if(layers.begin(), layers.end(), [](const NamedImage& l) { return l.name == "spp"; });
  ASSERT_NE(spp, layers.end());
  const auto [lo, hi] = std::minmax_element(spp->image.pixels.begin(), spp->image.pixels.end());
  EXPECT_GE(*lo, 4.f);
  EXPECT_LE(*hi, 16.f);
  EXPECT_LT(*lo, *hi);  // the demo has flat sky and noisy surfaces
}

TEST(AdaptiveSamplingCli, PassesWithAThresholdIsRefused) {
  TempDir dir;
  expect_one_line_error(run_cli("render --width 8 --height 8 --spp 4 --passes 0:2 --noise-threshold 0.01 -o " +
                                dir.file("p.exr")),
                        {"--passes: cannot be combined with --noise-threshold"});
  EXPECT_FALSE(std::filesystem::exists(dir.file("p.exr")));
  // Threshold 0 is off: the part renders.
  EXPECT_EQ(run_cli("render --width 8 --height 8 --spp 4 --passes 0:2 --noise-threshold 0 -q -o " + dir.file("p.exr"))
                .exit_code,
            0);
}

TEST(AdaptiveSamplingCli, BadValuesAreRefused) {
  expect_one_line_error(run_cli("render --noise-threshold -0.1 -o /dev/null"),
                        {"--noise-threshold: expected a finite number >= 0 and <= 1, got '-0.1'"});
  expect_one_line_error(run_cli("render --min-spp -1 -o /dev/null"),
                        {"--min-spp: expected an integer from 0 to 2147483647, got '-1'"});
  expect_one_line_error(run_cli("render --aov sp -o /dev/null"), {"--aov", "unknown AOV 'sp'", "spp"});
}

TEST(AdaptiveSampling, VersionTwoCheckpointsStillLoad) {
  // A non-adaptive checkpoint written as version 3, rewritten as version 2 was (no flags word after
  // the AOV kinds), loads to the same sums.
  TempDir dir;
  Accumulation acc(4, 3, {Aov::Depth}, 99);
  acc.samples_done = 2;
  for (size_t i = 0; i < acc.radiance.size(); ++i) acc.radiance[i] = float(i) * 0.25f;
  acc.aovs[0][5] = 7.f;
  save_checkpoint(dir.file("v3"), acc);
  std::string bytes;
  {
    std::ifstream in(dir.file("v3"), std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  // magic 8, version 4, w 4, h 4, samples 4, hash 8, budget 4, AOV count 4, 1 kind 4: the flags word at 44.
  ASSERT_EQ(bytes[8], 3);
  bytes[8] = 2;
  bytes.erase(44, 4);
  {
    std::ofstream out(dir.file("v2"), std::ios::binary);
    out << bytes;
  }
  const Accumulation loaded = load_checkpoint(dir.file("v2"));
  EXPECT_FALSE(loaded.adaptive());
  EXPECT_EQ(loaded.samples_done, 2u);
  EXPECT_EQ(loaded.radiance, acc.radiance);
  EXPECT_EQ(loaded.aovs[0], acc.aovs[0]);
  // The same bytes kept as version 3 (flags word missing) are refused as broken.
  bytes[8] = 3;
  {
    std::ofstream out(dir.file("bad3"), std::ios::binary);
    out << bytes;
  }
  EXPECT_THROW(load_checkpoint(dir.file("bad3")), Error);
}
