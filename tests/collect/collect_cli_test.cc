// The collect executable end to end: determinism, bad input, interrupt and resume, shards.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "../cli_runner.h"
#include "../kill_resume.h"
#include "core/registry.h"
#include "core/sequences_io.h"
#include "core/sha256.h"

namespace fs = std::filesystem;
using namespace dcuprl;
using namespace dcuprl::testing;

namespace {

// Short sequences in stage1 keep each run to a second or two.
std::string collect_args(const std::string& dir, const std::string& out, int sequences, int length, int seed,
                         const std::string& extra = "") {
  return "--world stage1 --sequences " + std::to_string(sequences) + " --length " + std::to_string(length) +
         " --seed " + std::to_string(seed) + " --out " + dir + "/" + out + " --registry " + dir + "/registry.sqlite " +
         extra;
}

void expect_same_sequences(const std::string& a_path, const std::string& b_path) {
  SequencesReader a(a_path), b(b_path);
  ASSERT_EQ(a.names(), b.names());
  for (const std::string& name : a.names()) {
    const Sequence x = a.read(name), y = b.read(name);
    EXPECT_EQ(x.rgb, y.rgb) << name;
    EXPECT_EQ(x.depth, y.depth) << name;
    EXPECT_EQ(x.pose, y.pose) << name;
    EXPECT_EQ(x.action, y.action) << name;
    EXPECT_EQ(x.clearance, y.clearance) << name;
    EXPECT_EQ(x.seed, y.seed) << name;
  }
}

}  // namespace

TEST(CollectCli, SameSeedSameArraysDifferentSeedsDiffer) {
  const std::string dir = fresh_dir("collect_determinism");
  ASSERT_EQ(run_tool("collect", collect_args(dir, "a.h5", 3, 12, 5, "--threads 2")).exit_code, 0);
  ASSERT_EQ(run_tool("collect", collect_args(dir, "b.h5", 3, 12, 5, "--threads 1")).exit_code, 0);
  ASSERT_EQ(run_tool("collect", collect_args(dir, "c.h5", 3, 12, 6)).exit_code, 0);
  expect_same_sequences(dir + "/a.h5", dir + "/b.h5");
  EXPECT_EQ(sha256_file(dir + "/a.h5"), sha256_file(dir + "/b.h5")) << "the same data should give the same bytes";
  SequencesReader a(dir + "/a.h5"), c(dir + "/c.h5");
  EXPECT_NE(a.read("seq_000000").pose, c.read("seq_000000").pose);
  EXPECT_NE(a.read("seq_000000").rgb, c.read("seq_000000").rgb);
  // The run and its artifact are in the registry.
  Registry reg(dir + "/registry.sqlite");
  const auto runs = reg.runs("collect");
  ASSERT_EQ(runs.size(), 3u);
  EXPECT_EQ(runs[0].status, "finished");
  ASSERT_EQ(reg.artifacts(runs[0].id).size(), 1u);
  EXPECT_EQ(reg.artifacts(runs[0].id)[0].sha256.size(), 64u);
}

TEST(CollectCli, ShardsMergeIntoTheWholeRun) {
  const std::string dir = fresh_dir("collect_shards");
  ASSERT_EQ(run_tool("collect", collect_args(dir, "whole.h5", 5, 8, 3)).exit_code, 0);
  ASSERT_EQ(run_tool("collect", collect_args(dir, "s0.h5", 5, 8, 3, "--shard 0/2")).exit_code, 0);
  ASSERT_EQ(run_tool("collect", collect_args(dir, "s1.h5", 5, 8, 3, "--shard 1/2")).exit_code, 0);
  CommandResult merge = run_tool("dataset_merge", "--out " + dir + "/merged.h5 " + dir + "/s0.h5 " + dir + "/s1.h5");
  ASSERT_EQ(merge.exit_code, 0) << merge.output;
  expect_same_sequences(dir + "/whole.h5", dir + "/merged.h5");
  // Joining a shard twice would duplicate names: refused.
  CommandResult dup = run_tool("dataset_merge", "--out " + dir + "/dup.h5 " + dir + "/s0.h5 " + dir + "/s0.h5");
  EXPECT_EQ(dup.exit_code, 2);
  EXPECT_NE(dup.output.find("seq_000000"), std::string::npos) << dup.output;
}

TEST(CollectCli, KilledRunResumesWithEverySequenceOnceAndIdentical) {
  const std::string dir = fresh_dir("collect_resume");
  const std::string extra = "--threads 1 --set collect.block_sequences=2";
  ASSERT_EQ(run_tool("collect", collect_args(dir, "ref.h5", 12, 30, 9, extra)).exit_code, 0);

  const pid_t pid = start_tool("collect", collect_args(dir, "run.h5", 12, 30, 9, extra), dir + "/run.log");
  // Kill it once at least one block is complete and before the run ends.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  bool killed = false;
  while (std::chrono::steady_clock::now() < deadline) {
    if (fs::exists(dir + "/run.h5.d/block_0001.h5")) {
      ::kill(pid, SIGKILL);
      killed = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const int code = wait_tool(pid);
  ASSERT_TRUE(killed) << "collect finished before a block appeared; make the test run longer";
  ASSERT_EQ(code, 128 + SIGKILL);
  ASSERT_FALSE(fs::exists(dir + "/run.h5")) << "the output must not appear before the run completes";

  // Without --resume the leftovers are protected.
  CommandResult again = run_tool("collect", collect_args(dir, "run.h5", 12, 30, 9, extra));
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_NE(again.output.find("--resume"), std::string::npos) << again.output;

  CommandResult resumed = run_tool("collect", collect_args(dir, "run.h5", 12, 30, 9, extra + " --resume"));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_NE(resumed.output.find("resuming"), std::string::npos) << resumed.output;
  expect_same_sequences(dir + "/ref.h5", dir + "/run.h5");
  EXPECT_EQ(sha256_file(dir + "/ref.h5"), sha256_file(dir + "/run.h5"));
  EXPECT_FALSE(fs::exists(dir + "/run.h5.d"));
  // The resumed run continued its registry row.
  Registry reg(dir + "/registry.sqlite");
  EXPECT_EQ(reg.runs("collect").size(), 2u);  // ref and run
  EXPECT_EQ(reg.runs("collect").back().status, "finished");
}

// Six sequences in blocks of two: three block files and the joined one.
static KillResumeStage collect_stage() {
  KillResumeStage stage;
  stage.program = "collect";
  stage.args = [](const std::string& dir) {
    return "--world stage1 --sequences 6 --length 8 --seed 9 --threads 1 --set collect.block_sequences=2 --out " + dir + "/run.h5";
  };
  stage.outputs = [](const std::string& dir) {
    std::string out = sha256_file(dir + "/run.h5") + "\n";
    out += folder_listing(dir);  // no leftovers
    return out;
  };
  stage.timing_keys = {"frames_per_s"};
  return stage;
}

// Killed at each of its commits (every block, the joined file) and resumed: the same file and registry rows.
TEST(CollectCli, KilledAtEveryCommitResumesToTheUninterruptedRun) {
  EXPECT_GE(check_kill_at_every_rename("collect_kill", collect_stage()), 4);  // 3 blocks and the joined file
}

// A disk that fills after the first block (each is about 0.45 MB), then a read-only folder.
TEST(CollectCli, FullDiskFailsCleanlyAndResumesOnceThereIsSpace) {
  check_full_disk("collect_full", collect_stage(), 700 * 1024, {"run.h5"});
}
TEST(CollectCli, ReadOnlyFolderFailsCleanly) { check_full_disk("collect_ro", collect_stage(), 1 << 20, {"run.h5"}, true); }

// Starts collect (12 sequences of 30 frames into dir/run.h5), sends SIGINT as soon as `path` appears (or
// after 60 s) and returns its exit code.
static int interrupt_collect_at(const std::string& dir, const std::string& extra, const std::string& path) {
  const pid_t pid = start_tool("collect", collect_args(dir, "run.h5", 12, 30, 4, extra), dir + "/run.log");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline && !fs::exists(path)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ::kill(pid, SIGINT);
  return wait_tool(pid);
}

TEST(CollectCli, SigintStopsCleanlyWithExit130AndResumes) {
  const std::string dir = fresh_dir("collect_sigint");
  const std::string extra = "--threads 1 --set collect.block_sequences=2";
  ASSERT_EQ(interrupt_collect_at(dir, extra, dir + "/run.h5.d/block_0000.h5"), 130);
  Registry reg(dir + "/registry.sqlite");
  EXPECT_EQ(reg.runs("collect").back().status, "interrupted");
  ASSERT_EQ(run_tool("collect", collect_args(dir, "run.h5", 12, 30, 4, extra + " --resume")).exit_code, 0);
  SequencesReader r(dir + "/run.h5");
  EXPECT_EQ(r.names().size(), 12u);
}

TEST(CollectCli, StoppedBeforeItsFirstBlockItLeavesNothingThatDemandsResume) {
  const std::string dir = fresh_dir("collect_early_stop");
  const std::string extra = "--threads 1 --set collect.block_sequences=12";
  ASSERT_EQ(interrupt_collect_at(dir, extra, dir + "/run.h5.d"), 130);
  EXPECT_FALSE(fs::exists(dir + "/run.h5.d")) << "an empty block folder";
  const CommandResult again = run_tool("collect", collect_args(dir, "run.h5", 12, 30, 4, extra));
  EXPECT_EQ(again.exit_code, 0) << again.output;
}

TEST(CollectCli, AResumeAfterAKillPastTheFinalRenameFinishesTheRegistryRow) {
  const std::string dir = fresh_dir("collect_settle");
  ASSERT_EQ(run_tool("collect", collect_args(dir, "run.h5", 2, 6, 3)).exit_code, 0);
  {  // what a kill just after the rename leaves: the output, its blocks, a row still running, no artifact
    Registry reg(dir + "/registry.sqlite");
    reg.exec("UPDATE runs SET status='running', finished_at=NULL; DELETE FROM artifacts;");
  }
  fs::create_directories(dir + "/run.h5.d");
  const CommandResult again = run_tool("collect", collect_args(dir, "run.h5", 2, 6, 3, "--resume"));
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_NE(again.output.find("already complete"), std::string::npos) << again.output;
  EXPECT_FALSE(fs::exists(dir + "/run.h5.d"));
  Registry reg(dir + "/registry.sqlite");
  ASSERT_EQ(reg.runs("collect").size(), 1u);
  EXPECT_EQ(reg.runs("collect")[0].status, "finished");
  const auto artifacts = reg.artifacts(reg.runs("collect")[0].id);
  ASSERT_EQ(artifacts.size(), 1u);
  EXPECT_EQ(artifacts[0].sha256, sha256_file(dir + "/run.h5"));
}

TEST(CollectCli, BadInputExitsTwoNamingTheCulprit) {
  const std::string dir = fresh_dir("collect_bad_input");
  CommandResult r = run_tool("collect", "--world stage7 --sequences 1 --length 2 --out " + dir + "/x.h5 --registry " +
                                            dir + "/r.sqlite");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("stage7"), std::string::npos) << r.output;

  std::ofstream(dir + "/typo.yaml") << "collect:\n  length: 5\n  sped_scale: 2\n";
  r = run_tool("collect", "--config " + dir + "/typo.yaml --world stage1 --sequences 1 --out " + dir + "/y.h5");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("typo.yaml"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("collect.sped_scale"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir + "/y.h5"));

  // A world whose mesh is missing.
  fs::create_directories(dir + "/w");
  std::ofstream(dir + "/w/world.yaml") << "format: dcuprl.world\nversion: 1\nname: w\nmeshes:\n"
                                          "  - {name: box, file: meshes/box.obj, obstacle: true}\n";
  r = run_tool("collect", "--world " + dir + "/w --sequences 1 --length 2 --out " + dir + "/z.h5 --registry " + dir +
                              "/r.sqlite");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("meshes/box.obj"), std::string::npos) << r.output;

  // An existing output is never overwritten.
  ASSERT_EQ(run_tool("collect", collect_args(dir, "keep.h5", 1, 3, 1)).exit_code, 0);
  const auto before = fs::last_write_time(dir + "/keep.h5");
  r = run_tool("collect", collect_args(dir, "keep.h5", 1, 3, 2));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(fs::last_write_time(dir + "/keep.h5"), before);

  r = run_tool("collect", "--world stage1 --sequences 1 --length 2 --shard 3/2 --out " + dir + "/s.h5 --registry " +
                              dir + "/r.sqlite");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--shard"), std::string::npos) << r.output;

  // Counts are positive, numbers finite: a negative flag is not the default, .nan is not a speed.
  r = run_tool("collect", "--world stage1 --sequences -5 --length 2 --out " + dir + "/n.h5 --registry " + dir + "/r.sqlite");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--sequences"), std::string::npos) << r.output;
  r = run_tool("collect", "--world stage1 --sequences 1 --length 2 --set collect.forward_mean=3 --out " + dir +
                              "/range.h5 --registry " + dir + "/r.sqlite");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("collect.forward_mean: must be in [-1, 1], found 3"), std::string::npos) << r.output;
  r = run_tool("collect", "--world stage1 --sequences 1 --length 2 --set collect.speed_scale=.nan --out " + dir +
                              "/n.h5 --registry " + dir + "/r.sqlite");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("collect.speed_scale"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("finite"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir + "/n.h5"));
}

TEST(CollectCli, HelpAndPrintConfig) {
  CommandResult help = run_tool("collect", "--help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.output.find("--resume"), std::string::npos);
  CommandResult cfg = run_tool("collect", "--world stage1 --print-config --set collect.speed_scale=2.5");
  EXPECT_EQ(cfg.exit_code, 0) << cfg.output;
  EXPECT_NE(cfg.output.find("speed_scale: 2.5"), std::string::npos) << cfg.output;
  EXPECT_NE(cfg.output.find("block_sequences: 16"), std::string::npos) << cfg.output;
  // A profile's `threads` key and the --threads flag together (the flag wins; the key is still known).
  CommandResult both = run_tool("collect", "--world stage1 --print-config --threads 1 --config " +
                                               std::string(DCUPRL_SOURCE_DIR) + "/assets/configs/quick.yaml");
  EXPECT_EQ(both.exit_code, 0) << both.output;
}
