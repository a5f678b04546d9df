// The depth_train executable end to end on a tiny collect: train, interrupt, resume, eval, predict.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "../cli_runner.h"
#include "../kill_resume.h"
#include "core/sha256.h"
#include "core/tensorboard_events.h"
#include "core/h5.h"
#include "core/registry.h"
#include "depth_train/depth_networks.h"
#include "depth_train/model_file.h"

namespace fs = std::filesystem;
using namespace dcuprl;
using namespace dcuprl::testing;

TEST(DepthTrainCli, TrainsResumesAfterSigintEvaluatesAndPredicts) {
  const std::string dir = fresh_dir("depth_train_cli");
  const std::string reg = " --registry " + dir + "/registry.sqlite";
  ASSERT_EQ(run_tool("collect", "--world stage1 --sequences 2 --length 12 --seed 4 --out " + dir + "/seq.h5" + reg).exit_code, 0);
  const std::string train = "pretrain --data " + dir + "/seq.h5 --out " + dir + "/m.pt --iterations 6 --batch-size 1" + reg +
                            " --set depth.checkpoint_every=2 --set depth.log_every=1 --set depth.calibration_frames=4";
  const pid_t pid = start_tool("depth_train", train, dir + "/train.log");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (std::chrono::steady_clock::now() < deadline && !fs::exists(dir + "/m.pt.ckpt/state.json")) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ::kill(pid, SIGINT);
  const int code = wait_tool(pid);
  if (code == 130) {
    EXPECT_FALSE(fs::exists(dir + "/m.pt"));
    CommandResult again = run_tool("depth_train", train);
    EXPECT_EQ(again.exit_code, 2) << again.output;  // the checkpoint is protected
    // What a kill inside the next save would leave between its two renames: the last complete set as
    // .old, no current one, and a half-written .partial. The resume takes the complete set.
    fs::rename(dir + "/m.pt.ckpt", dir + "/m.pt.ckpt.old");
    fs::create_directories(dir + "/m.pt.ckpt.partial");
    std::ofstream(dir + "/m.pt.ckpt.partial/state.json") << "{\"iteration\": 5}";
    CommandResult resumed = run_tool("depth_train", train + " --resume");
    ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
    EXPECT_NE(resumed.output.find("resuming"), std::string::npos) << resumed.output;
  } else {
    ASSERT_EQ(code, 0) << "the run finished before the signal";
  }
  ASSERT_TRUE(fs::exists(dir + "/m.pt"));
  EXPECT_FALSE(fs::exists(dir + "/m.pt.ckpt"));
  EXPECT_FALSE(fs::exists(dir + "/m.pt.ckpt.old"));
  EXPECT_FALSE(fs::exists(dir + "/m.pt.ckpt.partial"));
  EXPECT_TRUE(fs::exists(dir + "/m.pt.metrics.csv"));

  CommandResult eval = run_tool("depth_train", "eval --model " + dir + "/m.pt --data " + dir + "/seq.h5 --samples " + dir +
                                                   "/samples.png" + reg);
  ASSERT_EQ(eval.exit_code, 0) << eval.output;
  EXPECT_NE(eval.output.find("constant"), std::string::npos) << eval.output;
  EXPECT_NE(eval.output.find("AbsRel"), std::string::npos) << eval.output;
  EXPECT_TRUE(fs::exists(dir + "/samples.png"));

  ASSERT_EQ(run_tool("depth_train", "predict --model " + dir + "/m.pt --data " + dir + "/seq.h5 --out " + dir + "/pred.h5" + reg).exit_code, 0);
  h5::File pred = h5::File::open_read(dir + "/pred.h5");
  EXPECT_EQ(h5::read_attr_string(pred.id(), "format", "pred"), "dcuprl.depth_predictions");
  std::vector<hsize_t> dims;
  h5::Handle g = h5::open_group(pred.id(), "seq_000000", "pred");
  h5::read_dataset<float>(g.id(), "depth", &dims, "pred");
  EXPECT_EQ(dims, (std::vector<hsize_t>{12, 128, 160}));

  // --resume of the finished model trains nothing and says so (no "loss 0.0000 -> 0.0000").
  CommandResult again = run_tool("depth_train", train + " --resume");
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_NE(again.output.find("m.pt: already complete: 6 iterations"), std::string::npos) << again.output;

  Registry registry(dir + "/registry.sqlite");
  ASSERT_EQ(registry.runs("depth_pretrain").size(), 1u);
  EXPECT_EQ(registry.runs("depth_pretrain")[0].status, "finished");
  EXPECT_EQ(registry.runs("depth_eval").size(), 1u);
}

// metrics.csv without its iterations_per_s column (a rate).
std::string metrics_rows_without_rate(const std::string& path) {
  std::stringstream in(read_text(path));
  std::string line, out;
  while (std::getline(in, line)) {
    std::stringstream row(line);
    std::string cell;
    for (int c = 0; std::getline(row, cell, ','); ++c) out += c == 5 ? "," : cell + ",";
    out += "\n";
  }
  return out;
}

// The TensorBoard stream without the rate: scalars by value, images by their size.
std::string events_without_rate(const std::string& path) {
  std::string out;
  for (const EventRecord& e : read_event_file(path)) {
    if (e.tag == "metrics/iterations_per_s") continue;
    char line[160];
    std::snprintf(line, sizeof(line), "%lld %s %.9g %dx%d\n", static_cast<long long>(e.step), e.tag.c_str(), e.value,
                  e.image_width, e.image_height);
    out += line;
  }
  return out;
}

// Killed at each of its commits (every checkpoint file and folder, the model), resumed: the same model,
// metrics, TensorBoard stream and registry rows as an uninterrupted run.
static KillResumeStage depth_stage(const std::string& name) {
  const std::string data = fresh_dir(name + "_data") + "/seq.h5";
  EXPECT_EQ(run_tool("collect", "--world stage1 --sequences 2 --length 12 --seed 4 --out " + data + " --registry " +
                                    fs::path(data).parent_path().string() + "/registry.sqlite").exit_code, 0);
  KillResumeStage stage;
  stage.program = "depth_train";
  stage.args = [data](const std::string& dir) {
    return "pretrain --data " + data + " --out " + dir + "/m.pt --iterations 4 --batch-size 1 --threads 1"
           " --set depth.checkpoint_every=2 --set depth.log_every=1 --set depth.calibration_frames=4"
           " --set depth.width=64 --set depth.height=64";
  };
  stage.outputs = [](const std::string& dir) {
    std::string out = sha256_file(dir + "/m.pt") + "\n" + metrics_rows_without_rate(dir + "/m.pt.metrics.csv") +
                      events_without_rate(dir + "/tensorboard/m/" + kEventFileName);
    out += folder_listing(dir);  // no leftovers
    return out;
  };
  stage.timing_keys = {"iterations_per_s"};
  return stage;
}

TEST(DepthTrainCli, KilledAtEveryCommitResumesToTheUninterruptedRun) {
  EXPECT_GE(check_kill_at_every_rename("depth_kill", depth_stage("depth_kill"), 4), 4);
}

// A disk too small for the first checkpoint (LibTorch's own writer would end in std::terminate), a
// read-only folder.
TEST(DepthTrainCli, FullDiskFailsCleanlyAndResumesOnceThereIsSpace) {
  check_full_disk("depth_full", depth_stage("depth_full"), 3 << 20, {"m.pt", "m.pt.metrics.csv", "m.pt.ckpt"});
}
TEST(DepthTrainCli, ReadOnlyFolderFailsCleanly) { check_full_disk("depth_ro", depth_stage("depth_ro"), 1 << 20, {"m.pt"}, true); }

TEST(DepthTrainCli, BadInputExitsTwo) {
  const std::string dir = fresh_dir("depth_train_bad");
  CommandResult r = run_tool("depth_train", "pretrain --data " + dir + "/none.h5 --out " + dir + "/m.pt");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("none.h5"), std::string::npos) << r.output;
  r = run_tool("depth_train", "eval --model " + dir + "/missing.pt --data " + dir + "/none.h5");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("missing.pt"), std::string::npos) << r.output;
  EXPECT_EQ(run_tool("depth_train", "--help").exit_code, 0);
  r = run_tool("depth_train", "pretrain --data " + dir + "/none.h5 --out " + dir + "/m.pt --iterations -3");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--iterations"), std::string::npos) << r.output;
  // Numbers out of their stated range name the key, the range and the value.
  r = run_tool("depth_train", "pretrain --data " + dir + "/none.h5 --out " + dir + "/m.pt --set depth.pretrain.learning_rate=-1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("depth.pretrain.learning_rate: must be in (0, 1], found -1"), std::string::npos) << r.output;
  r = run_tool("depth_train", "pretrain --data " + dir + "/none.h5 --out " + dir + "/m.pt --set depth.smoothness_weight=1e9");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("depth.smoothness_weight"), std::string::npos) << r.output;
  // Every key and value on the command line is checked: an unknown key with no --config, a value a flag
  // then replaces, and a misspelt key of the other stage.
  r = run_tool("depth_train", "pretrain --data " + dir + "/none.h5 --out " + dir + "/m.pt --set depth.bogus=1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--set: unknown key 'depth.bogus'"), std::string::npos) << r.output;
  r = run_tool("depth_train", "pretrain --data " + dir + "/none.h5 --out " + dir + "/m.pt --set depth.pretrain.iterations=abc --iterations 1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("depth.pretrain.iterations"), std::string::npos) << r.output;
  r = run_tool("depth_train", "pretrain --data " + dir + "/none.h5 --out " + dir + "/m.pt --set depth.finetune.iteratons=3");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("unknown key 'depth.finetune.iteratons'"), std::string::npos) << r.output;
  r = run_tool("depth_train", "pretrain --data " + dir + "/none.h5 --out " + dir + "/m.pt --threads -3");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--threads"), std::string::npos) << r.output;
  // PoseNet skipped by a warm start that ends inside the stage would hand the warp to an untrained PoseNet.
  r = run_tool("depth_train", "pretrain --data " + dir + "/none.h5 --out " + dir + "/m.pt --iterations 10 --set "
                              "depth.pretrain.pose_warmup=5 --set depth.warmup_trains_pose_net=false");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--set: depth.warmup_trains_pose_net: false needs depth.pretrain.pose_warmup >= "
                          "depth.pretrain.iterations (10)"), std::string::npos) << r.output;

  // A failure at the first batch (labels asked of a KITTI folder, which has none) leaves no model, no
  // checkpoint and no metrics CSV: nothing that a later run would take for progress.
  const std::string reg = " --registry " + dir + "/registry.sqlite";
  ASSERT_EQ(run_tool("collect", "--world stage1 --sequences 2 --length 12 --seed 4 --out " + dir + "/seq.h5" + reg).exit_code, 0);
  ASSERT_EQ(run_tool("dataset_export", dir + "/seq.h5 --out " + dir + "/kitti --format kitti --val-fraction 0").exit_code, 0);
  r = run_tool("depth_train", "pretrain --data " + dir + "/kitti --out " + dir + "/k.pt --iterations 2 --batch-size 1" +
                                  reg + " --set depth.pretrain.supervision=1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("no ground-truth depth"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir + "/k.pt"));
  EXPECT_FALSE(fs::exists(dir + "/k.pt.ckpt"));
  EXPECT_FALSE(fs::exists(dir + "/k.pt.metrics.csv"));
  Registry registry(dir + "/registry.sqlite");
  ASSERT_EQ(registry.runs("depth_pretrain").size(), 1u);
  EXPECT_EQ(registry.runs("depth_pretrain")[0].status, "failed");
}

// --precision goes into the run's recorded configuration as what ran: bf16 where the CPU has it, fp32 with
// a message where it does not (forced here by DCUPRL_FORCE_NO_BF16); another name is bad input.
TEST(DepthTrainCli, PrecisionIsRecordedAsRunAndFallsBackWithAMessage) {
  const std::string dir = fresh_dir("depth_train_precision");
  const std::string reg = " --registry " + dir + "/registry.sqlite";
  ASSERT_EQ(run_tool("collect", "--world stage1 --sequences 2 --length 12 --seed 4 --out " + dir + "/seq.h5" + reg).exit_code, 0);
  const std::string train = "pretrain --data " + dir + "/seq.h5 --iterations 2 --batch-size 1 --set depth.calibration_frames=2" + reg;
  CommandResult r = run_tool("depth_train", train + " --out " + dir + "/half.pt --precision half");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("depth.precision: 'half': expected fp32 or bf16"), std::string::npos) << r.output;
  setenv("DCUPRL_FORCE_NO_BF16", "1", 1);
  r = run_tool("depth_train", train + " --out " + dir + "/fallback.pt --precision bf16");
  unsetenv("DCUPRL_FORCE_NO_BF16");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("precision bf16: this CPU has no native bfloat16"), std::string::npos) << r.output;
  r = run_tool("depth_train", train + " --out " + dir + "/bf16.pt --precision bf16");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  const bool native = r.output.find("no native bfloat16") == std::string::npos;
  Registry registry(dir + "/registry.sqlite");
  const auto runs = registry.runs("depth_pretrain");
  ASSERT_EQ(runs.size(), 2u);  // the bad name was refused before the run had a row
  auto recorded = [](const RunRecord& run) {
    return nlohmann::json::parse(run.config_json).at("depth").at("precision").get<std::string>();
  };
  EXPECT_EQ(recorded(runs[0]), "fp32");
  EXPECT_EQ(recorded(runs[1]), native ? "bf16" : "fp32");
}

// depth.pose_learning_rate_factor scales PoseNet's rate alone: at 0 two iterations from a model leave its
// PoseNet exactly as it was while DispResNet learns; at the default both learn.
// A 2 x 12-frame stage1 sequences file in dir, and depth_train's arguments for it (batch 1, 1 thread).
static std::string tiny_pretrain_args(const std::string& dir) {
  const std::string reg = " --registry " + dir + "/registry.sqlite";
  EXPECT_EQ(run_tool("collect", "--world stage1 --sequences 2 --length 12 --seed 4 --out " + dir + "/seq.h5" + reg).exit_code, 0);
  return " --data " + dir + "/seq.h5 --batch-size 1 --threads 1 --set depth.calibration_frames=2" + reg;
}

// A model file's DispResNet (ResNet18, one scale) and PoseResNet.
static std::pair<DispResNet, PoseResNet> networks_of(const std::string& path) {
  DispResNet disp(18, 1);
  PoseResNet pose;
  load_depth_model(path, disp, &pose);
  return {disp, pose};
}

// Every parameter of a equal to b's, bit for bit.
static bool same(const torch::nn::Module& a, const torch::nn::Module& b) {
  const auto pa = a.parameters(), pb = b.parameters();
  if (pa.size() != pb.size()) return false;
  for (size_t i = 0; i < pa.size(); ++i) {
    if (!torch::equal(pa[i], pb[i])) return false;
  }
  return true;
}

TEST(DepthTrainCli, PoseLearningRateFactorScalesPoseNetAlone) {
  const std::string dir = fresh_dir("depth_pose_lr");
  const std::string common = tiny_pretrain_args(dir) + " --iterations 2";
  ASSERT_EQ(run_tool("depth_train", "pretrain --out " + dir + "/start.pt" + common).exit_code, 0);
  const CommandResult frozen = run_tool("depth_train", "pretrain --init " + dir + "/start.pt --out " + dir + "/frozen.pt" + common +
                                                           " --set depth.pose_learning_rate_factor=0");
  ASSERT_EQ(frozen.exit_code, 0) << frozen.output;
  ASSERT_EQ(run_tool("depth_train", "pretrain --init " + dir + "/start.pt --out " + dir + "/both.pt" + common).exit_code, 0);
  const auto networks = [&](const std::string& name) { return networks_of(dir + "/" + name); };
  const auto [disp0, pose0] = networks("start.pt");
  const auto [disp_frozen, pose_frozen] = networks("frozen.pt");
  const auto [disp_both, pose_both] = networks("both.pt");
  EXPECT_TRUE(same(*pose_frozen, *pose0)) << "PoseNet moved at a factor of 0";
  EXPECT_FALSE(same(*disp_frozen, *disp0)) << "DispResNet did not learn";
  EXPECT_FALSE(same(*pose_both, *pose0)) << "PoseNet did not learn at the default factor";
  // depth.pose_head_learning_rate_factor: 0 holds PoseNet's last layer alone.
  const CommandResult head = run_tool("depth_train", "pretrain --init " + dir + "/start.pt --out " + dir + "/head.pt" + common +
                                                         " --set depth.pose_head_learning_rate_factor=0");
  ASSERT_EQ(head.exit_code, 0) << head.output;
  const auto [disp_head, pose_head] = networks("head.pt");
  const auto head_of = [](PoseResNet p) { return p->decoder[3]; };
  EXPECT_TRUE(same(*head_of(pose_head), *head_of(pose0))) << "the head moved at a factor of 0";
  EXPECT_FALSE(same(*pose_head->encoder, *pose0->encoder)) << "PoseNet's encoder did not learn";
}

// depth.pose_adam_reset: where PoseNet's gradient changes source (here the regression ends after 2 iterations
// and the warp's terms take over), its next Adam step is a fresh optimizer's first, which moves every weight by
// the learning rate (m / sqrt(v) is the gradient's sign; the terms weigh 1000 times their defaults so that
// Adam's epsilon, 1e-8, is small beside every gradient); the depth network's Adam goes on as it was.
TEST(DepthTrainCli, PoseAdamResetMakesPoseNetsStepAtTheHandoverAFreshAdamsFirst) {
  const std::string dir = fresh_dir("depth_pose_adam_reset");
  const double rate = 1e-3;
  const std::string common = tiny_pretrain_args(dir) + " --iterations 3 --set depth.snapshot_every=1" +
                             " --set depth.pretrain.learning_rate=" + std::to_string(rate) +
                             " --set depth.pretrain.pose_regression=2 --set depth.pose_regression_alone=true" +
                             " --set depth.photometric_weight=1000 --set depth.smoothness_weight=100 --set depth.geometry_weight=500";
  const CommandResult reset = run_tool("depth_train", "pretrain --out " + dir + "/reset.pt" + common + " --set depth.pose_adam_reset=true");
  ASSERT_EQ(reset.exit_code, 0) << reset.output;
  EXPECT_NE(reset.output.find("iteration 2: PoseNet's Adam moments cleared, its gradient now from the warp"), std::string::npos)
      << reset.output;
  ASSERT_EQ(run_tool("depth_train", "pretrain --out " + dir + "/kept.pt" + common).exit_code, 0);
  const auto networks = [&](const std::string& name) { return networks_of(dir + "/" + name); };
  const PoseResNet pose_reset_2 = networks("reset.pt.snapshots/it_000002.pt").second;
  const PoseResNet pose_kept_2 = networks("kept.pt.snapshots/it_000002.pt").second;
  const auto [disp_reset, pose_reset] = networks("reset.pt");
  const auto [disp_kept, pose_kept] = networks("kept.pt");
  ASSERT_TRUE(same(*pose_reset_2, *pose_kept_2)) << "the reset changed the iterations before it";
  EXPECT_TRUE(same(*disp_reset, *disp_kept)) << "the depth network's Adam was touched";
  EXPECT_FALSE(same(*pose_reset, *pose_kept)) << "PoseNet's step was the same without the reset";
  // The share of PoseNet's moved weights that moved by the rate (to 0.1 %), and the largest move in rates.
  const auto step_in_rates = [&](const PoseResNet& before, const PoseResNet& after) {
    const auto pb = before->parameters(), pa = after->parameters();
    int64_t moved = 0, at_rate = 0;
    double largest = 0;
    for (size_t i = 0; i < pb.size(); ++i) {
      const torch::Tensor ratio = (pa[i] - pb[i]).abs().to(torch::kDouble) / rate;
      const torch::Tensor nonzero = ratio.gt(0);
      moved += nonzero.sum().item<int64_t>();
      at_rate += (ratio - 1).abs().lt(1e-3).logical_and(nonzero).sum().item<int64_t>();
      largest = std::max(largest, ratio.max().item<double>());
    }
    return std::make_pair(static_cast<double>(at_rate) / static_cast<double>(std::max<int64_t>(moved, 1)), largest);
  };
  const auto [share_reset, largest_reset] = step_in_rates(pose_reset_2, pose_reset);
  const auto [share_kept, largest_kept] = step_in_rates(pose_kept_2, pose_kept);
  EXPECT_GT(share_reset, 0.9) << "largest " << largest_reset << " rates; without the reset " << share_kept << ", largest "
                              << largest_kept;
  EXPECT_LT(largest_reset, 1.001);
  EXPECT_LT(share_kept, 0.5) << "without the reset the step was a fresh Adam's too (largest " << largest_kept << " rates)";
}

// depth.snapshot_every writes a model file of each N-th iteration and leaves the training as it was.
TEST(DepthTrainCli, SnapshotsAreTheModelsOfTheirIterationsAndChangeNothing) {
  const std::string dir = fresh_dir("depth_snapshots");
  const std::string common = tiny_pretrain_args(dir);
  const CommandResult with = run_tool("depth_train", "pretrain --iterations 4 --out " + dir + "/with.pt" + common +
                                                         " --set depth.snapshot_every=2");
  ASSERT_EQ(with.exit_code, 0) << with.output;
  ASSERT_EQ(run_tool("depth_train", "pretrain --iterations 4 --out " + dir + "/without.pt" + common).exit_code, 0);
  ASSERT_EQ(run_tool("depth_train", "pretrain --iterations 2 --out " + dir + "/two.pt" + common).exit_code, 0);
  EXPECT_EQ(read_depth_model_meta(dir + "/with.pt.snapshots/it_000002.pt").iterations, 2);
  EXPECT_EQ(read_depth_model_meta(dir + "/with.pt.snapshots/it_000004.pt").iterations, 4);
  EXPECT_FALSE(fs::exists(dir + "/with.pt.snapshots/it_000001.pt"));
  const auto disp_of = [&](const std::string& name) {
    DispResNet disp(18, 1);
    load_depth_model(dir + "/" + name, disp, nullptr);
    return disp;
  };
  EXPECT_TRUE(same(*disp_of("with.pt"), *disp_of("without.pt"))) << "snapshots changed the training";
  EXPECT_TRUE(same(*disp_of("with.pt.snapshots/it_000004.pt"), *disp_of("with.pt")));
  EXPECT_TRUE(same(*disp_of("with.pt.snapshots/it_000002.pt"), *disp_of("two.pt")));
}

// depth.<stage>.pose_regression beyond the warm start: PoseNet's poses drive the warp and PoseNet is still
// regressed on the true ones (its L1 logged), so the depth learns otherwise than under the warm start. With
// depth.pose_regression_alone the poses drive the warp without a gradient back to PoseNet, so it learns exactly
// what the regression alone teaches it (every depth term at 0), while the depth network learns from the warp.
// Every run starts from the same seed's weights.
TEST(DepthTrainCli, PoseRegressionOutlastsTheWarmStartAndMayTeachPoseNetAlone) {
  const std::string dir = fresh_dir("depth_pose_regression");
  const std::string common = tiny_pretrain_args(dir) + " --iterations 2";
  const std::string regression = " --set depth.pretrain.pose_regression=2";
  const CommandResult regressed = run_tool("depth_train", "pretrain --out " + dir + "/regressed.pt" + common + regression);
  ASSERT_EQ(regressed.exit_code, 0) << regressed.output;
  EXPECT_NE(regressed.output.find("PoseNet's own poses drive the warp from iteration 0"), std::string::npos) << regressed.output;
  ASSERT_EQ(run_tool("depth_train", "pretrain --out " + dir + "/warm.pt" + common + " --set depth.pretrain.pose_warmup=2").exit_code, 0);
  ASSERT_EQ(run_tool("depth_train", "pretrain --out " + dir + "/plain.pt" + common).exit_code, 0);
  const CommandResult alone = run_tool("depth_train", "pretrain --out " + dir + "/alone.pt" + common + regression +
                                                          " --set depth.pose_regression_alone=true");
  ASSERT_EQ(alone.exit_code, 0) << alone.output;
  EXPECT_NE(alone.output.find("from that alone (depth.pose_regression_alone)"), std::string::npos) << alone.output;
  ASSERT_EQ(run_tool("depth_train", "pretrain --out " + dir + "/regression_only.pt" + common + regression +
                                        " --set depth.photometric_weight=0 --set depth.smoothness_weight=0 "
                                        "--set depth.geometry_weight=0").exit_code, 0);
  const auto pose_column = [&](const std::string& name) {
    std::ifstream in(dir + "/" + name + ".metrics.csv");
    std::string line, last;
    while (std::getline(in, line)) last = line;
    return std::stod(last.substr(last.rfind(',') + 1));
  };
  EXPECT_GT(pose_column("regressed.pt"), 0.0);
  EXPECT_GT(pose_column("warm.pt"), 0.0);
  EXPECT_EQ(pose_column("plain.pt"), 0.0);
  const auto networks = [&](const std::string& name) { return networks_of(dir + "/" + name); };
  const auto [disp_regressed, pose_regressed] = networks("regressed.pt");
  const auto [disp_warm, pose_warm] = networks("warm.pt");
  const auto [disp_plain, pose_plain] = networks("plain.pt");
  const auto [disp_alone, pose_alone] = networks("alone.pt");
  const auto [disp_only, pose_only] = networks("regression_only.pt");
  EXPECT_FALSE(same(*disp_regressed, *disp_warm)) << "the warp still used the true poses";
  EXPECT_FALSE(same(*pose_regressed, *pose_plain)) << "the regression changed nothing";
  EXPECT_TRUE(same(*pose_alone, *pose_only)) << "the warp's terms reached PoseNet";
  EXPECT_FALSE(same(*pose_regressed, *pose_only)) << "coupled, PoseNet learned from the regression alone too";
  // With every depth term at 0 the depth network keeps its initial weights (Adam moves nothing on zero gradients).
  EXPECT_FALSE(same(*disp_alone, *disp_only)) << "the depth network did not learn from the warp";
  const CommandResult below = run_tool("depth_train", "pretrain --out " + dir + "/below.pt" + common +
                                                          " --set depth.pretrain.pose_warmup=2 --set depth.pretrain.pose_regression=1");
  EXPECT_EQ(below.exit_code, 2);
  EXPECT_NE(below.output.find("depth.pretrain.pose_regression (1) below depth.pretrain.pose_warmup (2)"), std::string::npos) << below.output;
}
