// A frame rendered in parts (film/render_parts.h): the parts use exactly the whole render's
// random numbers, their merge equals the single-machine render within the stated float-rounding
// bound (bit-identical for one part), and every inconsistency between parts is a one-line error
// naming the file (CLI-level, `relief render --passes` and `relief merge`).
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "relief/error.h"
#include "relief/image/image.h"
#include "relief/film/render_parts.h"
#include "relief/tools/render_job.h"
#include "merge_bound.h"
#include "test_support.h"

using namespace relief;
using relief::test::expect_one_line_error;
using relief::test::run_cli;
using relief::test::TempDir;

namespace {

// The demo at a small size, with AOVs whose sample values are bounded (unit normals: |x| ≤ 1) or
// non-negative (depth): what the bound needs to know of Σ|x|.
RenderJob small_job(SamplerKind sampler, int spp) {
  RenderOptions o;
  o.width = 40;
  o.height = 28;
  o.spp = spp;
  o.seed = 7;
  o.threads = 2;
  o.aovs = "normal,depth";
  o.sampler = sampler == SamplerKind::Sobol ? "sobol" : "independent";
  o.quiet = true;
  return prepare_render_job(o);
}

Accumulation render_full(const RenderJob& job) {
  Accumulation acc(job.settings.width, job.settings.height, job.settings.aovs, job.settings_hash);
  EXPECT_TRUE(render_progressive(job.scene, job.camera, job.settings, acc, RenderControl{}));
  return acc;
}

RenderPart render_part(const RenderJob& job, PassRange range) {
  const RenderSettings& s = job.settings;
  RenderPart part{start_render_part(s.width, s.height, s.aovs, job.settings_hash, range), uint32_t(s.spp)};
  RenderControl control;
  control.stop_at_samples = range.end();
  render_progressive(job.scene, job.camera, s, part.acc, control);
  EXPECT_EQ(part.acc.samples_done, range.end());
  EXPECT_EQ(part.acc.first_sample, range.first);
  return part;
}

std::vector<std::string> names_for(size_t n) {
  std::vector<std::string> names;
  for (size_t i = 0; i < n; ++i) names.push_back("part" + std::to_string(i) + ".exr");
  return names;
}

bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](float x, float y) {
           return std::bit_cast<uint32_t>(x) == std::bit_cast<uint32_t>(y);
         });
}

// Every value of radiance, normal and depth against the bound (tests/merge_bound.h).
test::MergeBoundCheck compare_films(const Film& merged, const Film& single, uint32_t n) {
  test::MergeBoundCheck c;
  auto check = [&](const std::string& name, const Image& m, const Image& s, test::SampleSign sign) {
    EXPECT_EQ(m.pixels.size(), s.pixels.size());
    test::check_merge_values(name, m.pixels.data(), s.pixels.data(), std::min(m.pixels.size(), s.pixels.size()), n, sign, c);
  };
  check("radiance", merged.radiance, single.radiance, test::SampleSign::NonNegative);
  for (size_t a = 0; a < single.aovs.size(); ++a)
    check(aov_name(single.aov_kinds[a]), merged.aovs[a], single.aovs[a],
          single.aov_kinds[a] == Aov::Depth ? test::SampleSign::NonNegative : test::SampleSign::UnitBounded);
  return c;
}

}  // namespace

// One-pass parts, summed in float in pass order as the single render sums, give the single
// render's sums bit for bit: each part's samples are exactly the whole render's samples of those
// passes (same seed, and the Sobol' budget of the whole render's 6 spp, i.e. 8, not 1's).
TEST(RenderParts, OnePassPartsHoldTheWholeRendersSamples) {
  for (SamplerKind sampler : {SamplerKind::Sobol, SamplerKind::Independent}) {
    const uint32_t n = sampler == SamplerKind::Sobol ? 6 : 3;
    const RenderJob job = small_job(sampler, int(n));
    const Accumulation full = render_full(job);
    Accumulation sum(full.width, full.height, full.aov_kinds, full.settings_hash);
    for (uint32_t pass = 0; pass < n; ++pass) {
      const RenderPart p = render_part(job, {pass, 1});
      EXPECT_EQ(p.acc.sample_budget_log2, full.sample_budget_log2);
      for (size_t i = 0; i < sum.radiance.size(); ++i) sum.radiance[i] += p.acc.radiance[i];
      for (size_t a = 0; a < sum.aovs.size(); ++a)
        for (size_t i = 0; i < sum.aovs[a].size(); ++i) sum.aovs[a][i] += p.acc.aovs[a][i];
    }
    EXPECT_TRUE(same_bits(sum.radiance, full.radiance));
    for (size_t a = 0; a < sum.aovs.size(); ++a) EXPECT_TRUE(same_bits(sum.aovs[a], full.aovs[a]));
  }
}

// The merge against the single-machine render: one part [0, n) bit-identical; four parts (and
// uneven ones, named in any order) within merge_error_bound for every pixel value of radiance,
// normal and depth, yet not bit-identical (so the bound is what is being tested); and a merge
// missing a part lies outside the bound, so the comparison can tell a wrong merge.
TEST(RenderParts, MergeEqualsSingleRenderWithinTheRoundingBound) {
  const uint32_t n = 12;
  const RenderJob job = small_job(SamplerKind::Sobol, int(n));
  const Accumulation full = render_full(job);
  const Film single = full.to_film();

  const MergedRender one = merge_render_parts({render_part(job, {0, n})}, names_for(1));
  EXPECT_TRUE(one.missing.empty());
  EXPECT_EQ(one.acc.sample_count(), n);
  EXPECT_TRUE(same_bits(one.acc.radiance, full.radiance));
  for (size_t a = 0; a < full.aovs.size(); ++a) EXPECT_TRUE(same_bits(one.acc.aovs[a], full.aovs[a]));

  std::vector<RenderPart> four;
  for (uint32_t k = 0; k < 4; ++k) four.push_back(render_part(job, {3 * k, 3}));
  const MergedRender merged = merge_render_parts(four, names_for(4));
  EXPECT_TRUE(merged.missing.empty());
  const test::MergeBoundCheck c = compare_films(merged.acc.to_film(), single, n);
  EXPECT_EQ(c.outside, 0u) << "of " << c.values << ", first " << c.first_outside;
  EXPECT_GT(c.differing, 0u) << "the 4-part merge happens to be bit-identical: the bound is not exercised";
  std::printf("4-part merge: %zu of %zu values differ from the single render, worst |diff|/bound = %.3f\n", c.differing,
              c.values, c.worst_ratio);

  // Uneven ranges, named out of order: the same pixels whatever the order of the names.
  std::vector<RenderPart> uneven{render_part(job, {6, 6}), render_part(job, {0, 5}), render_part(job, {5, 1})};
  const MergedRender u1 = merge_render_parts(uneven, names_for(3));
  std::swap(uneven[0], uneven[2]);
  const MergedRender u2 = merge_render_parts(uneven, names_for(3));
  EXPECT_TRUE(same_bits(u1.acc.radiance, u2.acc.radiance));
  EXPECT_EQ(compare_films(u1.acc.to_film(), single, n).outside, 0u);

  // Three of the four parts: 9 samples averaged, not 12 — far outside the bound.
  const MergedRender partial = merge_render_parts({four[0], four[1], four[3]}, names_for(3));
  ASSERT_EQ(partial.missing.size(), 1u);
  EXPECT_EQ(partial.missing[0].first, 6u);
  EXPECT_EQ(partial.missing[0].count, 3u);
  EXPECT_GT(compare_films(partial.acc.to_film(), single, n).outside, 0u);
}

// A part survives its EXR round trip bit for bit, with its range, planned spp, budget and AOVs.
TEST(RenderParts, PartExrRoundTrip) {
  const RenderJob job = small_job(SamplerKind::Sobol, 5);
  const RenderPart p = render_part(job, {2, 2});
  TempDir dir;
  write_render_part(dir.file("p.exr"), p.acc, p.planned_spp);
  const RenderPart q = read_render_part(dir.file("p.exr"));
  EXPECT_EQ(q.planned_spp, 5u);
  EXPECT_EQ(q.range().first, 2u);
  EXPECT_EQ(q.range().count, 2u);
  EXPECT_EQ(q.acc.settings_hash, p.acc.settings_hash);
  EXPECT_EQ(q.acc.sample_budget_log2, p.acc.sample_budget_log2);
  EXPECT_EQ(q.acc.aov_kinds, p.acc.aov_kinds);
  EXPECT_TRUE(same_bits(q.acc.radiance, p.acc.radiance));
  for (size_t a = 0; a < p.acc.aovs.size(); ++a) EXPECT_TRUE(same_bits(q.acc.aovs[a], p.acc.aovs[a]));
  EXPECT_THROW(save_checkpoint(dir.file("p.ckpt"), p.acc), Error);  // the checkpoint format holds no range
}

// A part stopped early (as SIGTERM stops it: cancel between passes) holds the passes it finished,
// which are the whole render's; the merge then names the rest as missing.
TEST(RenderParts, StoppedPartKeepsItsFinishedPasses) {
  const RenderJob job = small_job(SamplerKind::Sobol, 8);
  const RenderSettings& s = job.settings;
  Accumulation acc = start_render_part(s.width, s.height, s.aovs, job.settings_hash, {2, 5});
  std::atomic<bool> stop{false};
  RenderControl control;
  control.cancel = &stop;
  control.stop_at_samples = 7;
  control.on_pass = [&](uint32_t done, uint32_t) { stop = done == 4; };
  EXPECT_FALSE(render_progressive(job.scene, job.camera, s, acc, control));
  EXPECT_EQ(acc.first_sample, 2u);
  EXPECT_EQ(acc.samples_done, 4u);
  EXPECT_TRUE(same_bits(acc.radiance, render_part(job, {2, 2}).acc.radiance));
  const MergedRender m = merge_render_parts({render_part(job, {0, 2}), RenderPart{acc, 8}}, names_for(2));
  ASSERT_EQ(m.missing.size(), 1u);
  EXPECT_EQ(describe_ranges(m.missing), "4:4");
}

// Part headers that relief would never write are refused, naming the file and the problem, by
// the header-only read (what merge checks before any pixel) and by the full read alike.
TEST(RenderParts, MalformedPartHeadersAreRefused) {
  TempDir dir;
  const Image rgb(2, 2, 3), normal(2, 2, 3);
  const std::vector<std::pair<std::string, std::string>> good{
      {"relief:part", "1"},           {"relief:settings_hash", "00000000000000ff"}, {"relief:pass_first", "1"},
      {"relief:pass_count", "2"},     {"relief:planned_spp", "4"},                  {"relief:sample_budget_log2", "2"},
      {"relief:aovs", "normal"}};
  auto with = [&](const std::string& key, const std::string& value) {
    auto attrs = good;
    for (auto& [k, v] : attrs)
      if (k == key) v = value;
    return attrs;
  };
  const std::string path = dir.file("p.exr");
  write_exr(path, {{"", &rgb}, {"normal", &normal}}, 0, good);
  EXPECT_EQ(read_render_part_header(path).range.count, 2u);
  EXPECT_EQ(read_render_part(path).acc.sample_count(), 2u);
  const std::pair<std::vector<std::pair<std::string, std::string>>, std::string> bad[] = {
      {with("relief:part", "2"), "unsupported render part version"},
      {with("relief:settings_hash", "ff"), "settings hash"},
      {with("relief:settings_hash", "00000000000000fg"), "settings hash"},
      {with("relief:pass_count", "0"), "outside its planned spp"},
      {with("relief:pass_first", "3"), "outside its planned spp"},
      {with("relief:pass_first", "-1"), "relief:pass_first is not a number"},
      {with("relief:sample_budget_log2", "33"), "sample budget"},
      {with("relief:aovs", "normal,fur"), "AOV list"},
      {with("relief:aovs", "normal,depth"), "no channel depth"},
  };
  for (const auto& [attrs, problem] : bad) {
    write_exr(path, {{"", &rgb}, {"normal", &normal}}, 0, attrs);
    for (int full = 0; full < 2; ++full) {
      try {
        full ? (void)read_render_part(path) : (void)read_render_part_header(path);
        ADD_FAILURE() << "accepted: " << problem;
      } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find(path + ": "), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find(problem), std::string::npos) << e.what();
      }
    }
  }
  write_exr(path, {{"", &rgb}}, 0, good);  // the normal layer its AOV list names is not there
  EXPECT_THROW(read_render_part_header(path), Error);
}

TEST(RenderParts, PassRangeParsing) {
  EXPECT_EQ(parse_pass_range("--passes", "3:5", 8).first, 3u);
  EXPECT_EQ(parse_pass_range("--passes", "3:5", 8).count, 5u);
  for (const char* bad : {"3", "3:", ":5", "-1:2", "a:b", "3:5:1", " 3:5", "3:0", "4:5", "0:9", "4294967295:2"})
    EXPECT_THROW(parse_pass_range("--passes", bad, 8), Error) << bad;
}

// ---- the command line

namespace {

const std::string kArgs = "--width 24 --height 16 -q --aov normal";

void render_ok(const std::string& args) {
  const auto r = run_cli("render " + kArgs + " " + args);
  ASSERT_EQ(r.exit_code, 0) << args << ": " << r.output;
}

}  // namespace

// relief render --passes + relief merge of one part [0, n) writes the single render's EXR pixels
// exactly; a 2-part merge's EXR records the spp; --allow-missing records the passes present.
TEST(RenderPartsCli, MergeOfPartsWritesTheImage) {
  TempDir dir;
  render_ok("--spp 6 -o " + dir.file("full.exr"));
  render_ok("--spp 6 --passes 0:6 -o " + dir.file("all.exr"));
  ASSERT_EQ(run_cli("merge -q " + dir.file("all.exr") + " -o " + dir.file("one.exr")).exit_code, 0);
  const Image full = read_image(dir.file("full.exr")), one = read_image(dir.file("one.exr"));
  EXPECT_TRUE(same_bits(full.pixels, one.pixels));

  render_ok("--spp 6 --passes 0:4 -o " + dir.file("a.exr"));
  render_ok("--spp 6 --passes 4:2 -o " + dir.file("b.exr"));
  const auto r = run_cli("merge " + dir.file("b.exr") + " " + dir.file("a.exr") + " -o " + dir.file("m.png"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("wrote " + dir.file("m.normal.png")), std::string::npos) << r.output;
  EXPECT_EQ(read_image(dir.file("m.png")).width, 24);
  ASSERT_EQ(run_cli("merge -q " + dir.file("a.exr") + " " + dir.file("b.exr") + " -o " + dir.file("m.exr")).exit_code, 0);
  EXPECT_EQ(read_exr_channels(dir.file("m.exr")).attributes.at("relief:spp"), "6");

  const auto partial = run_cli("merge --allow-missing " + dir.file("a.exr") + " -o " + dir.file("p.exr"));
  ASSERT_EQ(partial.exit_code, 0) << partial.output;
  EXPECT_NE(partial.output.find("warning: passes 4:2"), std::string::npos) << partial.output;
  const ExrChannels p = read_exr_channels(dir.file("p.exr"));
  EXPECT_EQ(p.attributes.at("relief:spp"), "4");
  EXPECT_TRUE(p.channels.count("normal.R"));
}

TEST(RenderPartsCli, PassesFlagErrors) {
  TempDir dir;
  const std::string out = " -o " + dir.file("p.exr");
  expect_one_line_error(run_cli("render " + kArgs + " --spp 4 --passes 2" + out), {"--passes", "FIRST:COUNT"});
  expect_one_line_error(run_cli("render " + kArgs + " --spp 4 --passes 1:0" + out), {"--passes", "COUNT"});
  expect_one_line_error(run_cli("render " + kArgs + " --spp 4 --passes 3:2" + out), {"--passes", "outside", "4 samples"});
  expect_one_line_error(run_cli("render " + kArgs + " --spp 4 --passes 0:2 -o " + dir.file("p.png")),
                        {dir.file("p.png"), "must end in .exr"});
  expect_one_line_error(run_cli("render " + kArgs + " --spp 4 --passes 0:2 --checkpoint " + dir.file("c") + out),
                        {"--passes", "--checkpoint"});
  expect_one_line_error(run_cli("render " + kArgs + " --spp 4 --passes 0:2 --resume " + dir.file("c") + out),
                        {"--passes", "--resume"});
  EXPECT_FALSE(std::filesystem::exists(dir.file("p.exr")));
}

TEST(RenderPartsCli, MergeErrorsNameTheFile) {
  TempDir dir;
  render_ok("--spp 4 --passes 0:2 -o " + dir.file("a.exr"));
  render_ok("--spp 4 --passes 2:2 -o " + dir.file("b.exr"));
  render_ok("--spp 4 --passes 1:2 -o " + dir.file("overlap.exr"));
  render_ok("--spp 4 --seed 3 --passes 2:2 -o " + dir.file("seed3.exr"));
  render_ok("--spp 8 --passes 2:2 -o " + dir.file("spp8.exr"));
  render_ok("--spp 4 -o " + dir.file("image.exr"));
  const std::string a = dir.file("a.exr"), b = dir.file("b.exr"), o = " -o " + dir.file("m.exr");
  expect_one_line_error(run_cli("merge " + a + " " + dir.file("seed3.exr") + o), {dir.file("seed3.exr"), "settings hash", a});
  expect_one_line_error(run_cli("merge " + a + " " + dir.file("spp8.exr") + o), {dir.file("spp8.exr"), "planned spp", a});
  expect_one_line_error(run_cli("merge " + a + " " + b + " " + dir.file("overlap.exr") + o),
                        {dir.file("overlap.exr"), "overlap", "1:2", a});
  expect_one_line_error(run_cli("merge " + b + o), {"passes 0:2", "in no part", "--allow-missing"});
  expect_one_line_error(run_cli("merge " + a + " " + dir.file("image.exr") + o), {dir.file("image.exr"), "not a relief render part"});
  expect_one_line_error(run_cli("merge " + a + " " + dir.file("none.exr") + o), {dir.file("none.exr"), "no such file"});
  test::write_text_file(dir.file("text.exr"), "not an image");
  expect_one_line_error(run_cli("merge " + dir.file("text.exr") + o), {dir.file("text.exr"), "not an EXR"});
  // A part cut short: OpenEXR's error, on one line, naming the file.
  {
    std::ifstream in(b, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(dir.file("cut.exr"), std::ios::binary) << bytes.substr(0, bytes.size() * 2 / 3);
  }
  expect_one_line_error(run_cli("merge " + a + " " + dir.file("cut.exr") + o), {dir.file("cut.exr")});
  expect_one_line_error(run_cli("merge " + a + " " + b + " -o " + dir.file("m.tif")), {dir.file("m.tif"), "unknown output format"});
  EXPECT_FALSE(std::filesystem::exists(dir.file("m.exr")));
}
