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
  // Interrupted after 2 samples (saved), then resumed from the file to 6.
  RenderSettings first = small(2);
  Accumulation acc(first.width, first.height, first.aovs, render_settings_hash(scene, cam, first));
  ASSERT_TRUE(render_progressive(scene, cam, first, acc, RenderControl{}));
  save_checkpoint(dir.file("ck"), acc);
  Accumulation loaded = load_checkpoint(dir.file("ck"));
  EXPECT_EQ(loaded.samples_done, 2u);
  EXPECT_EQ(loaded.settings_hash, acc.settings_hash);
  ASSERT_TRUE(render_progressive(scene, cam, small(6), loaded, RenderControl{}));
  Film resumed = loaded.to_film();
  EXPECT_EQ(resumed.radiance.pixels, full.radiance.pixels);
  EXPECT_EQ(resumed.aovs[0].pixels, full.aovs[0].pixels);
  EXPECT_EQ(resumed.aovs[1].pixels, full.aovs[1].pixels);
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
  // The interrupted render asks for far more samples than it can take before the signal, so it is
  // always interrupted; its first periodic checkpoint shows that rendering (and the handler) is on.
  const std::string common = "render --width 48 --height 36 --seed 3 -q ";
  pid_t pid = spawn_cli(common + "--spp 1000000 --checkpoint " + dir.file("ck") +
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
  EXPECT_LT(acc.samples_done, 1000000u);
  // Continue to a few passes more than were done, and compare with an uninterrupted render of that
  // many samples (spp is not part of the settings hash, so the checkpoint continues).
  const std::string target = "--spp " + std::to_string(acc.samples_done + 8) + " ";

  auto resumed = test::run_cli(common + target + "--resume " + dir.file("ck") + " -o " + dir.file("resumed.png"));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  auto full = test::run_cli(common + target + "-o " + dir.file("full.png"));
  ASSERT_EQ(full.exit_code, 0) << full.output;
  EXPECT_EQ(read_bytes(dir.file("resumed.png")), read_bytes(dir.file("full.png")));

  // A checkpoint from other settings is refused with a message naming it.
  auto other = test::run_cli("render --width 48 --height 36 --spp 400 --seed 4 -q --resume " + dir.file("ck") +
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
