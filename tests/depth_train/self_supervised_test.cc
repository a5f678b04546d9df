// Learning check of the paper's self-supervised objective: a short training on a small collected set, with
// no depth labels, beats the constant-depth baseline on held-out frames. Declared: the quick profile's pose
// warm start (the true relative poses drive the warp, PoseNet regresses them), since from scratch PoseNet
// does not find the motion within a few hundred iterations (README, depth_train). A small network input
// (64 x 64, resized from stage1's 160 x 128 frames) keeps it within minutes; it runs at 1 and at 2 threads,
// since float reduction order changes with the thread count.
#include <gtest/gtest.h>

#include <cstdio>
#include <sstream>

#include "../cli_runner.h"

using namespace dcuprl::testing;

namespace {

// AbsRel of a row of depth_train eval's table, e.g. ("model", "all_valid", "median").
double abs_rel(const std::string& table, const std::string& predictor, const std::string& pixels, const std::string& scaling) {
  std::istringstream in(table);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream row(line);
    std::string p, px, sc;
    double value = 0;
    if (row >> p >> px >> sc >> value && p == predictor && px == pixels && sc == scaling) return value;
  }
  ADD_FAILURE() << "no row " << predictor << " " << pixels << " " << scaling << " in\n" << table;
  return 0;
}

double spread_ratio(const std::string& table) {
  const size_t at = table.find("(ratio ");
  return at == std::string::npos ? 0.0 : std::stod(table.substr(at + 7));
}

constexpr int kIterations = 80, kWarmup = 80;  // as the quick profile's finetune: the warm start throughout

class SelfSupervisedDepth : public ::testing::TestWithParam<int> {};

}  // namespace

TEST_P(SelfSupervisedDepth, BeatsTheConstantBaselineOnHeldOutFramesWithoutLabels) {
  const int threads = GetParam();
  const std::string dir = fresh_dir("self_supervised_" + std::to_string(threads));
  const std::string common = " --config " + std::string(DCUPRL_SOURCE_DIR) + "/assets/configs/quick.yaml --registry " + dir +
                             "/registry.sqlite --threads " + std::to_string(threads);
  ASSERT_EQ(run_tool("collect", "--world stage1 --sequences 8 --length 100 --seed 5 --out " + dir + "/train.h5" + common).exit_code, 0);
  ASSERT_EQ(run_tool("collect", "--world stage1 --sequences 2 --length 60 --seed 1005 --out " + dir + "/held.h5" + common).exit_code, 0);
  // The quick profile's objective (no depth labels) with its pose warm start.
  const CommandResult train = run_tool(
      "depth_train", "pretrain --data " + dir + "/train.h5 --out " + dir + "/m.pt --seed 1" + common +
                         " --set depth.width=64 --set depth.height=64 --set depth.pretrain.iterations=" +
                         std::to_string(kIterations) + " --set depth.pretrain.pose_warmup=" + std::to_string(kWarmup) +
                         " --set depth.pretrain.supervision=0 --set depth.scale=none");
  ASSERT_EQ(train.exit_code, 0) << train.output;
  EXPECT_EQ(train.output.find("supervision, weight"), std::string::npos) << "no depth labels";
  const CommandResult eval = run_tool("depth_train", "eval --model " + dir + "/m.pt --data " + dir + "/held.h5" + common);
  ASSERT_EQ(eval.exit_code, 0) << eval.output;
  std::printf("%s", eval.output.c_str());
  // Median-scaled AbsRel over all valid pixels, the literature's protocol: at most 0.8 x the constant's.
  const double model = abs_rel(eval.output, "model", "all_valid", "median");
  const double constant = abs_rel(eval.output, "constant", "all_valid", "median");
  EXPECT_LT(model, 0.8 * constant) << "model " << model << ", constant " << constant;
  // And not a near-constant map: the spread of log depth within a frame at least 0.4 of the truth's.
  EXPECT_GT(spread_ratio(eval.output), 0.4) << eval.output;
}

INSTANTIATE_TEST_SUITE_P(Threads, SelfSupervisedDepth, ::testing::Values(1, 2));
