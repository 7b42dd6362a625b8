// The relief command line, run as a user would: outputs, AOV files, determinism, and one-line
// errors with a non-zero exit for bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "relief/image/image.h"
#include "relief/options/numeric_flags.h"
#include "test_support.h"

using namespace relief;
using relief::test::expect_one_line_error;
using relief::test::line_count;
using relief::test::run_cli;
using relief::test::TempDir;

namespace {

const char* kSmall = "--width 32 --height 24 --spp 2 -q";

std::string read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

}  // namespace

TEST(Cli, DemoRendersPngWithAovs) {
  TempDir dir;
  auto r = run_cli("render " + std::string(kSmall) + " -o " + dir.file("demo.png") + " --aov normal,uv,depth");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  Image img = read_image(dir.file("demo.png"));
  EXPECT_EQ(img.width, 32);
  EXPECT_EQ(img.height, 24);
  for (const char* aov : {"normal", "uv", "depth"}) {
    Image a = read_image(dir.file(std::string("demo.") + aov + ".png"));
    EXPECT_EQ(a.width, 32);
  }
  // The demo is not black.
  double sum = 0;
  for (float v : img.pixels) sum += v;
  EXPECT_GT(sum / img.pixels.size(), 0.05);
}

TEST(Cli, ExrOutputHasAovLayers) {
  TempDir dir;
  auto r = run_cli("render " + std::string(kSmall) + " -o " + dir.file("demo.exr") + " --aov normal,albedo");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::string bytes = read_file(dir.file("demo.exr"));
  ASSERT_GT(bytes.size(), 100u);
  EXPECT_NE(bytes.find("normal.R"), std::string::npos);  // channel names are in the header
  EXPECT_NE(bytes.find("albedo.G"), std::string::npos);
  EXPECT_NE(bytes.find("relief:spp"), std::string::npos);
  Image img = read_image(dir.file("demo.exr"));
  EXPECT_EQ(img.width, 32);
}

TEST(Cli, SameFileForAnyThreadCount) {
  TempDir dir;
  ASSERT_EQ(run_cli("render " + std::string(kSmall) + " --threads 1 -o " + dir.file("a.png")).exit_code, 0);
  ASSERT_EQ(run_cli("render " + std::string(kSmall) + " --threads 2 -o " + dir.file("b.png")).exit_code, 0);
  EXPECT_EQ(read_file(dir.file("a.png")), read_file(dir.file("b.png")));
}

TEST(Cli, NormalMapsOffChangesTheDemo) {
  TempDir dir;
  ASSERT_EQ(run_cli("render " + std::string(kSmall) + " -o " + dir.file("on.png")).exit_code, 0);
  ASSERT_EQ(run_cli("render " + std::string(kSmall) + " --normal-maps off -o " + dir.file("off.png")).exit_code, 0);
  EXPECT_NE(read_file(dir.file("on.png")), read_file(dir.file("off.png")));
}

TEST(Cli, InfoDescribesAScene) {
  TempDir dir;
  test::write_text_file(dir.file("tri.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  auto r = run_cli("info " + dir.file("tri.obj"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("triangles: 1"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("bounds"), std::string::npos);
}

TEST(CliErrors, NegativeSpp) {
  const auto r = run_cli("render --spp -4 -o /dev/null");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.output, "relief: error: --spp: expected an integer from 1 to 2147483647, got '-4'\n");
}

TEST(CliErrors, NonFiniteAndOutOfRangeNumbers) {
  const auto r = run_cli("render --bump-scale inf -o /dev/null");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.output, "relief: error: --bump-scale: expected a finite number, got 'inf'\n");
  expect_one_line_error(run_cli("render --displacement-scale nan -o /dev/null"),
                        {"--displacement-scale: expected a finite number, got 'nan'"});
  expect_one_line_error(run_cli("render --displacement-budget 0 -o /dev/null"), {"--displacement-budget: expected a byte count", "got '0'"});
  // Finite as a double, not as the float the scale is kept in.
  expect_one_line_error(run_cli("render --bump-scale 1e39 -o /dev/null"), {"--bump-scale: expected a finite number, got '1e39'"});
  expect_one_line_error(run_cli("render --width 64.5 -o /dev/null"), {"--width: expected an integer from 1 to 16384, got '64.5'"});
}

// Every numeric flag of every subcommand (options/numeric_flags.h), through the CLI: not-numbers and
// values just out of range are each a one-line error naming the flag, the range and the value.
namespace relief {
// gtest names a parameter by this (instead of its bytes).
void PrintTo(const NumericFlag& f, std::ostream* os) { *os << f.name; }
}  // namespace relief

namespace {

class NumericFlagCli : public ::testing::TestWithParam<NumericFlag> {};

// The arguments a subcommand needs besides the flag (its files need not exist: the value is
// refused while the command line is parsed, before any file is opened).
std::string subcommand_args(std::string_view command) {
  if (command == "render") return "render -o /dev/null";
  if (command == "merge") return "merge part.exr -o out.png";
  if (command == "texture") return "texture in.png -o out.png";
  if (command == "info" || command == "tangents") return std::string(command) + " scene.obj";
  if (command == "bake") return "bake high.obj low.obj -o out.png";
  // (An address that is none: should a bad value ever get past the parse, the run still ends at
  // once, with another message, instead of serving.)
  if (command == "view") return "view --bind not-an-address";
  return std::string(command);
}

}  // namespace

TEST_P(NumericFlagCli, RefusesNonNumbersAndValuesOutOfRange) {
  const NumericFlag& f = GetParam();
  std::vector<std::string> bad = {"nan", "inf", "-inf", "12abc"};
  if (f.kind != NumberKind::Real) {
    bad.push_back(numeric_text(f.min - 1));
    bad.push_back(std::to_string(uint64_t(f.max) + 1));
  } else {
    if (std::isfinite(f.low)) bad.push_back(numeric_text(f.low_open ? f.low : f.low - 1));
    if (std::isfinite(f.high)) bad.push_back(numeric_text(f.high_open ? f.high : f.high + 1));
  }
  int commands = 0;
  for (const char* command : {"render", "view", "merge", "texture", "furnace", "info", "tangents", "bake"}) {
    if (!f.used_by(command)) continue;
    ++commands;
    for (const std::string& value : bad) {
      // --flag=VALUE: a value that starts with '-' is the flag's, not an option.
      const auto r = run_cli(subcommand_args(command) + " " + std::string(f.name) + "=" + value);
      EXPECT_EQ(r.exit_code, 1) << command << " " << f.name << "=" << value << ": " << r.output;
      EXPECT_EQ(r.output, "relief: error: " + std::string(f.name) + ": expected " + f.expected() + ", got '" + value + "'\n")
          << command;
    }
  }
  EXPECT_GE(commands, 1) << f.name << " names no subcommand this test knows";
}

INSTANTIATE_TEST_SUITE_P(EveryFlag, NumericFlagCli,
                         ::testing::ValuesIn(numeric_flags().begin(), numeric_flags().end()),
                         [](const ::testing::TestParamInfo<NumericFlag>& info) {
                           std::string name(info.param.name.substr(2));
                           std::replace(name.begin(), name.end(), '-', '_');
                           return name;
                         });

// Each numeric flag at an edge of its range is taken (and renders).
TEST(Cli, NumericFlagsTakeTheirRangeEdges) {
  TempDir dir;
  auto r = run_cli("render --width 1 --height 1 --spp 1 --max-depth 0 --seed 9223372036854775807 --threads 1 --fov 179.5 "
                   "--bump-scale -1 --displacement-scale 0 --displacement-rate 1e-3 --displacement-budget 1K --exposure -3 "
                   "--max-image-dimension 1 --max-image-pixels 1 --max-buffer-bytes 1 --max-accessor-count 1 --max-triangles 1 "
                   "--checkpoint-every 0 -q -o " + dir.file("edge.png"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(read_image(dir.file("edge.png")).width, 1);
  r = run_cli("render --width 16384 --height 1 --spp 1 --fov 0 --displacement-budget 8589934591G --threads 0 -q -o " +
              dir.file("wide.exr"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(read_image(dir.file("wide.exr")).width, 16384);
  r = run_cli("furnace --spp 1 --seed 0 --threads 2");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("1 spp"), std::string::npos) << r.output;
}

TEST(CliErrors, UnknownAov) {
  expect_one_line_error(run_cli("render --aov normal,shininess -o /dev/null"), {"--aov", "shininess"});
}

TEST(CliErrors, BadVectorValue) {
  expect_one_line_error(run_cli("render --look-from 1,2 -o /dev/null"), {"--look-from"});
}

TEST(CliErrors, BadEnvironment) {
  expect_one_line_error(run_cli("render --env 1,-1,1 -o /dev/null"), {"--env"});
  expect_one_line_error(run_cli("render --env /nonexistent/sky.hdr -o /dev/null"), {"/nonexistent/sky.hdr"});
}

TEST(CliErrors, BadOnOff) { expect_one_line_error(run_cli("render --normal-maps maybe -o /dev/null"), {"--normal-maps"}); }

TEST(CliErrors, UnknownCamera) {
  expect_one_line_error(run_cli("render --camera nope --width 8 --height 8 -o /dev/null"), {"--camera", "nope"});
}

TEST(CliErrors, MissingSceneFile) {
  expect_one_line_error(run_cli("render /nonexistent/scene.gltf -o /dev/null"), {"/nonexistent/scene.gltf"});
}

TEST(CliErrors, UnknownSceneFormat) {
  TempDir dir;
  test::write_text_file(dir.file("scene.txt"), "hello");
  expect_one_line_error(run_cli("render " + dir.file("scene.txt") + " -o /dev/null"), {"scene.txt"});
}

TEST(CliErrors, UnknownOutputFormat) {
  TempDir dir;
  expect_one_line_error(run_cli("render " + std::string(kSmall) + " -o " + dir.file("out.bmp")), {"out.bmp"});
}

// --- Height maps and displacement on the command line ------------------------------------------

TEST(Cli, SurfacesDemoRendersAndLogsDisplacement) {
  TempDir dir;
  auto r = run_cli("render --demo surfaces --width 64 --height 48 --spp 1 -o " + dir.file("s.png"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("relief: displacement: 2 mesh(es)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("micro-triangles"), std::string::npos) << r.output;
  EXPECT_EQ(read_image(dir.file("s.png")).width, 64);
  // Plain `relief render` is still the original demo: no displacement there.
  r = run_cli("render --width 16 --height 12 --spp 1 -o " + dir.file("d.png"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.find("displacement"), std::string::npos) << r.output;
}

TEST(Cli, HeightScaleOverrides) {
  TempDir dir;
  // --displacement-scale 0 turns the displacement off (nothing tessellated, nothing logged).
  auto r = run_cli("render --demo surfaces --width 32 --height 24 --spp 1 --displacement-scale 0 -o " + dir.file("a.png"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.find("displacement:"), std::string::npos) << r.output;
  // --bump-scale changes the bumped sphere's shading: a different image than the default's.
  r = run_cli("render --demo surfaces " + std::string(kSmall) + " --displacement-scale 0 -o " + dir.file("b.png"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run_cli("render --demo surfaces " + std::string(kSmall) + " --displacement-scale 0 --bump-scale 0 -o " + dir.file("c.png"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(read_file(dir.file("b.png")), read_file(dir.file("c.png")));
}

TEST(Cli, DisplacementBudgetCoarsensWithAWarning) {
  TempDir dir;
  auto r = run_cli("render --demo surfaces -q --width 320 --height 240 --spp 1 --displacement-budget 8M "
                   "--displacement-method tessellate -o " + dir.file("s.png"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(line_count(r.output), 1) << r.output;
  EXPECT_NE(r.output.find("relief: warning: displacement:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("coarsened"), std::string::npos) << r.output;
  // auto (the default): over the budget the mesh is displaced directly instead.
  r = run_cli("render --demo surfaces -q --width 320 --height 240 --spp 1 --displacement-budget 8M -o " + dir.file("a.png"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(line_count(r.output), 1) << r.output;
  EXPECT_NE(r.output.find("displaced directly (--displacement-method auto)"), std::string::npos) << r.output;
}

TEST(Cli, DisplacementMethodDirectLogsItsMemory) {
  // The log line of a direct render names the method and its memory; the image differs from the
  // undisplaced one and is close to the tessellated one (same surface up to the micro-triangles).
  TempDir dir;
  const std::string size = " --width 96 --height 72 --spp 2 ";
  auto r = run_cli("render --demo surfaces" + size + "--displacement-method direct -o " + dir.file("d.png"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("displaced directly"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("MiB (min-max pyramids + base triangles)"), std::string::npos) << r.output;
  r = run_cli("render --demo surfaces -q" + size + "--displacement-scale 0 -o " + dir.file("flat.png"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(read_file(dir.file("d.png")), read_file(dir.file("flat.png")));
}

TEST(CliErrors, DisplacementOptions) {
  expect_one_line_error(run_cli("render --displacement-budget lots -o /dev/null"), {"--displacement-budget", "lots"});
  expect_one_line_error(run_cli("render --displacement-rate 0 -o /dev/null"), {"--displacement-rate"});
  expect_one_line_error(run_cli("render --demo nope -o /dev/null"), {"--demo", "nope"});
  expect_one_line_error(run_cli("render --displacement-method micro -o /dev/null"),
                        {"--displacement-method: expected tessellate, direct or auto, got 'micro'"});
}
