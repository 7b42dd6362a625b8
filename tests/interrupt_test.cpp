// Renders that survive interruption: checkpoints resume to the bit-identical image, SIGINT writes
// the image so far and exits non-zero, and a kill never leaves a half-written output file.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <regex>
#include <thread>

#include "relief/error.h"
#include "relief/image/image.h"
#include "relief/render/renderer.h"
#include "relief/scene/demo_scene.h"
#include "test_support.h"

extern char** environ;

using namespace relief;
using relief::test::TempDir;

namespace {

std::string read_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

// Starts the CLI in the background, stdout and stderr to `log` (discarded by default); returns its pid.
pid_t spawn_cli(const std::string& args, const std::string& log = "/dev/null") {
  std::string cmd = std::string("exec '") + RELIEF_CLI_PATH + "' " + args + " >'" + log + "' 2>&1";
  const char* argv[] = {"/bin/sh", "-c", cmd.c_str(), nullptr};
  pid_t pid = -1;
  if (posix_spawn(&pid, "/bin/sh", nullptr, nullptr, const_cast<char**>(argv), environ) != 0) return -1;
  return pid;
}

int wait_exit_code(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

RenderSettings small(int spp) {
  RenderSettings s;
  s.width = 40;
  s.height = 30;
  s.spp = spp;
  s.seed = 5;
  s.progress = false;
  s.aovs = {Aov::Normal, Aov::Depth};
  return s;
}

}  // namespace

TEST(Checkpoint, ResumedRenderIsBitIdentical) {
  TempDir dir;
  Scene scene = make_demo_scene();
  const Camera cam = scene.cameras[0];
  // Uninterrupted: 6 samples per pixel.
  Film full = render(scene, cam, small(6));
  // Interrupted after 2 of the 6 samples (saved), then resumed from the file to 6.
  RenderSettings first = small(6);
  Accumulation acc(first.width, first.height, first.aovs, render_settings_hash(scene, cam, first));
  RenderControl stop_early;
  stop_early.stop_at_samples = 2;
  ASSERT_FALSE(render_progressive(scene, cam, first, acc, stop_early));
  save_checkpoint(dir.file("ck"), acc);
  Accumulation loaded = load_checkpoint(dir.file("ck"));
  EXPECT_EQ(loaded.samples_done, 2u);
  EXPECT_EQ(loaded.settings_hash, acc.settings_hash);
  EXPECT_EQ(loaded.sample_budget_log2, 3u);  // Sobol' laid out for 6 → 8 samples per pixel
  ASSERT_TRUE(render_progressive(scene, cam, small(6), loaded, RenderControl{}));
  Film resumed = loaded.to_film();
  EXPECT_EQ(resumed.radiance.pixels, full.radiance.pixels);
  EXPECT_EQ(resumed.aovs[0].pixels, full.aovs[0].pixels);
  EXPECT_EQ(resumed.aovs[1].pixels, full.aovs[1].pixels);
}

TEST(Checkpoint, FinishedRenderContinuesToMoreSamples) {
  // A finished 2-spp render continued to 6: accepted (spp is not in the settings hash), the Sobol'
  // budget of the first render is kept, so samples 2..5 are new epochs of independently scrambled
  // 2-sample sets; the image is a valid 6-spp estimate, close to (not identical with) a fresh one.
  Scene scene = make_demo_scene();
  const Camera cam = scene.cameras[0];
  RenderSettings two = small(2);
  two.aovs.clear();
  Accumulation acc(two.width, two.height, two.aovs, render_settings_hash(scene, cam, two));
  ASSERT_TRUE(render_progressive(scene, cam, two, acc, RenderControl{}));
  RenderSettings six = two;
  six.spp = 6;
  ASSERT_EQ(render_settings_hash(scene, cam, six), acc.settings_hash);
  ASSERT_TRUE(render_progressive(scene, cam, six, acc, RenderControl{}));
  EXPECT_EQ(acc.samples_done, 6u);
  EXPECT_EQ(acc.sample_budget_log2, 1u);
  const Film continued = acc.to_film(), fresh = render(scene, cam, six);
  double diff = 0, mean = 0;
  for (size_t i = 0; i < fresh.radiance.pixels.size(); ++i) {
    diff += std::fabs(double(continued.radiance.pixels[i]) - fresh.radiance.pixels[i]);
    mean += fresh.radiance.pixels[i];
  }
  EXPECT_NE(continued.radiance.pixels, fresh.radiance.pixels);
  EXPECT_LT(std::fabs(diff), 0.5 * mean);  // two 6-spp estimates of one image: same scale
}

TEST(Checkpoint, CancelStopsBetweenPassesAndSaves) {
  TempDir dir;
  Scene scene = make_demo_scene();
  RenderSettings s = small(50);
  Accumulation acc(s.width, s.height, s.aovs, 1);
  std::atomic<bool> cancel{true};  // already set: no pass runs
  RenderControl control;
  control.cancel = &cancel;
  control.checkpoint_path = dir.file("ck");
  EXPECT_FALSE(render_progressive(scene, scene.cameras[0], s, acc, control));
  EXPECT_EQ(acc.samples_done, 0u);
  EXPECT_TRUE(std::filesystem::exists(dir.file("ck")));  // saved when stopping early
}

TEST(Checkpoint, BrokenFilesAreErrors) {
  TempDir dir;
  test::write_text_file(dir.file("junk"), "not a checkpoint at all");
  try {
    load_checkpoint(dir.file("junk"));
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(dir.file("junk")), std::string::npos);
  }
  Accumulation acc(8, 8, {Aov::Uv}, 42);
  save_checkpoint(dir.file("ck"), acc);
  std::string bytes = read_bytes(dir.file("ck"));
  for (size_t cut : {size_t(4), size_t(20), bytes.size() / 2, bytes.size() - 1}) {
    test::write_text_file(dir.file("cut"), bytes.substr(0, cut));
    EXPECT_THROW(load_checkpoint(dir.file("cut")), Error) << "cut at " << cut;
  }
  EXPECT_THROW(load_checkpoint(dir.file("missing")), Error);
}

// Waits until `path` exists (the render is under way), at most `seconds`.
bool wait_for_file(const std::string& path, double seconds) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!std::filesystem::exists(path)) {
    if (std::chrono::steady_clock::now() > until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

TEST(Interrupt, SigintWritesImageSoFarAndResumeMatches) {
  TempDir dir;
  // 2500 spp of 32×24 pixels take about a second on two cores, many times the ~0.15 s after which
  // the signal comes: the first periodic checkpoint shows that rendering (and the handler) is on.
  const std::string common = "render --width 32 --height 24 --spp 2500 --max-depth 2 --seed 3 -q ";
  pid_t pid = spawn_cli(common + "--checkpoint " + dir.file("ck") +
                        " --checkpoint-every 0.05 -o " + dir.file("part.exr"));
  ASSERT_GT(pid, 0);
  ASSERT_TRUE(wait_for_file(dir.file("ck"), 60)) << "no checkpoint appeared";
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  kill(pid, SIGINT);
  int code = wait_exit_code(pid);
  EXPECT_EQ(code, 128 + SIGINT);
  ASSERT_TRUE(std::filesystem::exists(dir.file("part.exr")));
  EXPECT_NE(read_bytes(dir.file("part.exr")).find("relief:spp"), std::string::npos);
  ASSERT_TRUE(std::filesystem::exists(dir.file("ck")));
  Accumulation acc = load_checkpoint(dir.file("ck"));
  EXPECT_GT(acc.samples_done, 0u);
  EXPECT_LT(acc.samples_done, 2500u);

  auto resumed = test::run_cli(common + "--resume " + dir.file("ck") + " -o " + dir.file("resumed.png"));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  auto full = test::run_cli(common + "-o " + dir.file("full.png"));
  ASSERT_EQ(full.exit_code, 0) << full.output;
  EXPECT_EQ(read_bytes(dir.file("resumed.png")), read_bytes(dir.file("full.png")));

  // A checkpoint from other settings is refused with a message naming it.
  auto other = test::run_cli("render --width 32 --height 24 --spp 2500 --max-depth 2 --seed 4 -q --resume " + dir.file("ck") +
                             " -o " + dir.file("x.png"));
  EXPECT_NE(other.exit_code, 0);
  EXPECT_NE(other.output.find(dir.file("ck")), std::string::npos) << other.output;
}

TEST(Interrupt, SigintAnswersWithinASecondAt4K) {
  // A 4K pass takes seconds; the stop is honoured between 16×16 tiles, so the process must exit
  // within 1 s of the signal, dropping the partial pass. Without tile-level stopping the exit waits
  // for the pass in flight (about 4 s per pass at 3840×2160 on two cores, more with sanitizers).
  TempDir dir;
  const std::string log = dir.file("log.txt");
  pid_t pid = spawn_cli("render --width 3840 --height 2160 --spp 1000 -o " + dir.file("4k.exr"), log);
  ASSERT_GT(pid, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));  // scene set up, first pass running
  const auto t0 = std::chrono::steady_clock::now();
  kill(pid, SIGINT);
  const int code = wait_exit_code(pid);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string output = read_bytes(log);
  EXPECT_EQ(code, 128 + SIGINT) << output;
  // The handler ran (not the default action, which would also exit at once): relief says so.
  EXPECT_NE(output.find("interrupted by signal 2 after"), std::string::npos) << output;
  std::printf("4K render: exited %.3f s after SIGINT (%s)\n", seconds, output.c_str());
  EXPECT_LT(seconds, 1.0);
  // Whole passes only: the pass in flight was dropped, and an image was written iff a pass completed.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(output, m, std::regex("after ([0-9]+) of 1000"))) << output;
  EXPECT_EQ(std::filesystem::exists(dir.file("4k.exr")), std::stoi(m[1]) > 0);
}

TEST(Interrupt, KilledRenderNeverLeavesHalfWrittenImage) {
  // SIGKILL at spread-out moments, including while the (large) PNG is being written: afterwards the
  // output name holds either nothing or a complete, decodable image.
  TempDir dir;
  const std::string out = dir.file("big.png");
  const std::string args = "render --width 1200 --height 1200 --spp 1 --max-depth 0 -q -o " + out;
  auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(test::run_cli(args).exit_code, 0);
  const double full_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::filesystem::remove(out);
  int complete = 0, absent = 0;
  for (int i = 0; i < 10; ++i) {
    pid_t pid = spawn_cli(args);
    ASSERT_GT(pid, 0);
    std::this_thread::sleep_for(std::chrono::microseconds(int64_t(full_ms * 1000 * (0.5 + 0.08 * i))));
    kill(pid, SIGKILL);
    wait_exit_code(pid);
    if (std::filesystem::exists(out)) {
      Image img = read_image(out);  // throws (fails the test) on a partial file
      EXPECT_EQ(img.width, 1200);
      ++complete;
      std::filesystem::remove(out);
    } else {
      ++absent;
    }
  }
  std::printf("killed renders: %d left a complete image, %d left none\n", complete, absent);
}
