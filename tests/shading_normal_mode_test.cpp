// The --shading-normals modes: parsing, the settings hash, the CLI flag and `relief furnace`, and
// the Chiang / Conty Estevez shadowing terms (src/relief/shading/shadow_terminator.*).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <set>

#include "relief/error.h"
#include "relief/render/renderer.h"
#include "relief/scene/demo_scene.h"
#include "relief/shading/shading_normal_mode.h"
#include "relief/shading/shadow_terminator.h"
#include "relief/shading/surface_bsdf.h"
#include "test_support.h"

using namespace relief;

namespace {
constexpr auto& kModes = kAllShadingNormalModes;
Vec3f tilted(float angle) { return {std::sin(angle), 0.f, std::cos(angle)}; }
std::string read_binary_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}
}  // namespace

TEST(ShadingNormalMode, ParsesNamesAndRejectsOthers) {
  for (ShadingNormalMode m : kModes) EXPECT_EQ(parse_shading_normal_mode(shading_normal_mode_name(m)), m);
  try {
    parse_shading_normal_mode("bump");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "--shading-normals: unknown mode 'bump' (known: matte|schussler|flip|chiang|estevez)");
  }
  EXPECT_EQ(parse_shading_normal_mode("microfacet"), ShadingNormalMode::Schussler);  // the former name
  EXPECT_STREQ(shading_normal_mode_name(ShadingNormalMode::Schussler), "schussler");
  EXPECT_EQ(RenderSettings{}.path.shading.shading_normals, ShadingNormalMode::Matte);  // the default
  EXPECT_EQ(kAllShadingNormalModes[0], kDefaultShadingNormalMode);
}

TEST(ShadingNormalMode, IsPartOfTheSettingsHash) {
  Scene scene = make_demo_scene();
  std::set<uint64_t> hashes;
  for (ShadingNormalMode m : kModes) {
    RenderSettings s;
    s.path.shading.shading_normals = m;
    hashes.insert(render_settings_hash(scene, scene.cameras[0], s));
  }
  EXPECT_EQ(hashes.size(), std::size(kModes));
}

TEST(ShadingNormalModeCli, FlagAndFurnace) {
  test::TempDir dir;
  // (48x32: at 24x16 no pixel of the demo saw the tangent facet's escaping light, where matte and
  // schussler differ.)
  const std::string common = "render --width 48 --height 32 --spp 2 -q ";
  std::set<std::string> images;
  for (ShadingNormalMode m : kModes) {
    const std::string out = dir.file(std::string(shading_normal_mode_name(m)) + ".exr");
    ASSERT_EQ(test::run_cli(common + "--shading-normals " + shading_normal_mode_name(m) + " -o " + out).exit_code, 0);
    images.insert(read_binary_file(out));
  }
  EXPECT_EQ(images.size(), std::size(kModes));  // the demo is normal-mapped: every mode looks different
  test::CommandResult bad = test::run_cli(common + "--shading-normals bump -o " + dir.file("x.png"));
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.output.find("relief: error: --shading-normals: unknown mode 'bump'"), std::string::npos) << bad.output;
  test::CommandResult f = test::run_cli("furnace --shading-normals microfacet --spp 4");
  EXPECT_EQ(f.exit_code, 0);
  EXPECT_NE(f.output.find("mean "), std::string::npos) << f.output;
  EXPECT_NE(f.output.find("p5 "), std::string::npos);
  EXPECT_NE(f.output.find("off>2% "), std::string::npos);
  EXPECT_NE(f.output.find("furnace: schussler,"), std::string::npos) << f.output;  // the former name's mode
  // Without --shading-normals (all): every mode, a row each.
  test::CommandResult all = test::run_cli("furnace --spp 1 --threads 2");
  EXPECT_EQ(all.exit_code, 0);
  for (ShadingNormalMode m : kModes)
    EXPECT_NE(all.output.find(std::string("\n") + shading_normal_mode_name(m) + (m == kDefaultShadingNormalMode ? " (default)" : " ")),
              std::string::npos) << all.output;
  test::CommandResult bad_furnace = test::run_cli("furnace --shading-normals bump --spp 1");
  EXPECT_NE(bad_furnace.exit_code, 0);
  EXPECT_NE(bad_furnace.output.find("--shading-normals: unknown mode 'bump'"), std::string::npos) << bad_furnace.output;
}

// Chiang 2019: G = min(1, <ng,wi> / (<ns,wi> <ns,ng>)), then -G³ + G² + G.
TEST(ShadowTerminator, ChiangTerm) {
  EXPECT_FLOAT_EQ(chiang_shadowing({0, 0, 1}, tilted(1.2f)), 1.f);  // ns == ng
  // ng tilted 30° away from the light at 60°: <ng,wi> = cos 90° = 0 -> fully shadowed.
  EXPECT_NEAR(chiang_shadowing(tilted(-0.5236f), tilted(1.0472f)), 0.f, 1e-5f);
  // ng tilted 20° away, light at 40°: G = cos 60° / (cos 40° cos 20°).
  const float g = std::cos(1.0472f) / (std::cos(0.6981f) * std::cos(0.3491f));
  EXPECT_NEAR(chiang_shadowing(tilted(-0.3491f), tilted(0.6981f)), -g * g * g + g * g + g, 1e-5f);
  // ng tilted toward the light: G clamps at 1.
  EXPECT_FLOAT_EQ(chiang_shadowing(tilted(0.3f), tilted(0.6f)), 1.f);
}

// Conty Estevez 2019: α² = tan²θd / 8, G1 = 2 / (1 + sqrt(1 + α² tan²θi)).
TEST(ShadowTerminator, EstevezTerm) {
  EXPECT_FLOAT_EQ(estevez_shadowing({0, 0, 1}, tilted(1.2f)), 1.f);
  const float td = std::tan(0.5f), ti = std::tan(1.1f);
  EXPECT_NEAR(estevez_shadowing(tilted(0.5f), tilted(1.1f)), 2.f / (1.f + std::sqrt(1.f + td * td / 8 * ti * ti)), 1e-5f);
  // Monotone: grazing light is shadowed more.
  EXPECT_LT(estevez_shadowing(tilted(0.5f), tilted(1.4f)), estevez_shadowing(tilted(0.5f), tilted(0.7f)));
}

// chiang scales only the diffuse lobe, estevez the whole BSDF; sampling keeps the flip directions
// and pdf and puts the term into the value.
TEST(ShadowTerminator, ModesScaleTheRightLobes) {
  BsdfParams p;
  p.base_color = {0.7f, 0.5f, 0.3f};
  p.roughness = 0.4f;
  ShadingNormalModel flip, chiang, estevez;
  flip.mode = ShadingNormalMode::Flip;
  chiang.mode = ShadingNormalMode::Chiang;
  estevez.mode = ShadingNormalMode::Estevez;
  chiang.ng = estevez.ng = tilted(-0.6f);
  const Vec3f wo = tilted(-0.3f), wi = tilted(1.2f);
  float pf, pc, pe;
  const Vec3f f = surface_bsdf_eval_pdf(p, flip, wo, wi, &pf);
  const Vec3f fc = surface_bsdf_eval_pdf(p, chiang, wo, wi, &pc);
  const Vec3f fe = surface_bsdf_eval_pdf(p, estevez, wo, wi, &pe);
  EXPECT_EQ(pf, pc);
  EXPECT_EQ(pf, pe);
  Vec3f diffuse;
  float pd;
  bsdf_eval_pdf_diffuse(p, wo, wi, &pd, &diffuse);
  const float gc = chiang_shadowing(chiang.ng, wi), ge = estevez_shadowing(estevez.ng, wi);
  ASSERT_LT(gc, 0.99f);
  ASSERT_LT(ge, 0.99f);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(fc[c], f[c] - diffuse[c] * (1 - gc), 1e-6f);
    EXPECT_NEAR(fe[c], f[c] * ge, 1e-6f);
  }
  auto s = surface_bsdf_sample(p, chiang, wo, {0.9f, 0.3f, 0.6f}, {0, 0});  // a diffuse sample
  ASSERT_TRUE(s);
  float q;
  const Vec3f fs = surface_bsdf_eval_pdf(p, chiang, wo, s->wi, &q);
  EXPECT_FLOAT_EQ(s->pdf, q);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(s->value[c], fs[c] * s->wi.z / q, 1e-5f);
}
