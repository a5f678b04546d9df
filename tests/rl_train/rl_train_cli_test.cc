// rl_train end to end: bad input, bit-exact resume, and a bounded learning check against a random policy.
#include <gtest/gtest.h>

#include <signal.h>

#include <chrono>
#include <filesystem>
#include <thread>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "../cli_runner.h"
#include "../kill_resume.h"
#include "core/sha256.h"
#include "core/tensorboard_events.h"
#include "collect/vector_env.h"
#include "collect/world.h"
#include "core/rng.h"
#include "rl_train/agent.h"
#include "rl_train/episode_runner.h"
#include "rl_train/observation_source.h"
#include "rl_train/replay_buffer.h"
#include "rl_train/rl_trainer.h"

namespace fs = std::filesystem;
using namespace dcuprl;
using namespace dcuprl::testing;

namespace {

// A small ground-truth-depth setting: 24 x 24 observations, 20 x 20 crops, short episodes.
const std::string kTiny =
    " --depth-source groundtruth --threads 1 --set rl.obs_size=24 --set rl.crop=20 --set rl.hidden=32"
    " --set rl.batch_size=8 --set rl.init_random_steps=10 --set rl.eval_every=20 --set rl.eval_episodes=2"
    " --set rl.max_episode_steps=15 --set rl.replay_capacity=100 --set rl.checkpoint_every=1000 --quiet"
    // Fixed: derived from the steps (the default), beta's schedule would differ between a run of 40 steps and
    // one of 20 extended to 40, which the resume test compares.
    " --set rl.per.beta_samplings=30";

// eval.csv without its last column (steps/s, a timing).
std::string eval_rows_without_timing(const std::string& path) {
  std::stringstream in(read_text(path));
  std::string line, out;
  while (std::getline(in, line)) out += line.substr(0, line.rfind(',')) + "\n";
  return out;
}

// The TensorBoard stream of a run, timing left out: a resumed run must give the uninterrupted run's, with
// no step logged twice.
std::string event_scalars_without_timing(const std::string& run) {
  std::string out;
  for (const EventRecord& e : read_event_file(run + "/tensorboard/" + kEventFileName)) {
    if (e.tag == "eval/steps_per_s") continue;
    char line[160];
    std::snprintf(line, sizeof(line), "%lld %s %.9g\n", static_cast<long long>(e.step), e.tag.c_str(), e.value);
    out += line;
  }
  return out;
}

AgentOptions tiny_agent() {
  AgentOptions o;
  o.in_channels = 3;
  o.obs_size = 24;
  o.crop = 20;
  o.hidden = 32;
  return o;
}

}  // namespace

TEST(RlTrainCli, BadInputIsNamed) {
  const std::string dir = fresh_dir("rl_bad");
  CommandResult r = run_tool("rl_train", "--out " + dir + "/x --method nope --depth-source groundtruth");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--method nope"), std::string::npos) << r.output;
  r = run_tool("rl_train", "--out " + dir + "/x");  // no depth model, no ground truth
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--depth-model"), std::string::npos) << r.output;
  r = run_tool("rl_train", "--out " + dir + "/x --depth-source groundtruth --set rl.crop=200");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("rl.crop"), std::string::npos) << r.output;
  r = run_tool("rl_train", "--out " + dir + "/x --depth-model " + dir + "/missing.pt");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("missing.pt"), std::string::npos) << r.output;
  for (const char* bad : {"rl.discount=1.5", "rl.per.alpha=-0.1", "rl.critic_tau=0", "rl.action_repeat=0"}) {
    r = run_tool("rl_train", "--out " + dir + "/x --depth-source groundtruth --set " + bad);
    EXPECT_EQ(r.exit_code, 2) << bad;
    EXPECT_NE(r.output.find(std::string(bad).substr(0, std::string(bad).find('=')) + ": must be in"), std::string::npos) << r.output;
  }
  std::ofstream(dir + "/bad.pt") << "not a model";
  r = run_tool("rl_train", "--out " + dir + "/x --depth-model " + dir + "/bad.pt");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("bad.pt"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir + "/x")) << "a run refused for its input leaves no folder";
}

TEST(RlTrainCli, ResumeContinuesExactly) {
  const std::string dir = fresh_dir("rl_resume");
  // With resets of the heads at updates 8, 16 and 24 (rl.reset_every): one before the resume's update 10,
  // two after it, drawn the same in the resumed run; the other resume tests run without them.
  const std::string reg = " --registry " + dir + "/registry.sqlite --set rl.reset_every=8";
  CommandResult straight = run_tool("rl_train", "--out " + dir + "/a --steps 40" + kTiny + reg);
  ASSERT_EQ(straight.exit_code, 0) << straight.output;
  CommandResult half = run_tool("rl_train", "--out " + dir + "/b --steps 20" + kTiny + reg);
  ASSERT_EQ(half.exit_code, 0) << half.output;
  // Step 20 is inside the second 15-step episode: the resumed run must re-fly it.
  const auto mid = nlohmann::json::parse(read_text(dir + "/b/checkpoint/state.json"));
  ASSERT_TRUE(mid.at("state").at("episode_open").get<bool>());
  CommandResult again = run_tool("rl_train", "--out " + dir + "/b --steps 40" + kTiny + reg);
  EXPECT_EQ(again.exit_code, 2) << again.output;  // an existing run is protected without --resume
  // What a kill just after a save's second rename leaves: checkpoint/ beside the previous checkpoint.old/
  // (every later save's rename failed with "Directory not empty").
  std::filesystem::copy(dir + "/b/checkpoint", dir + "/b/checkpoint.old", std::filesystem::copy_options::recursive);
  CommandResult rest = run_tool("rl_train", "--out " + dir + "/b --steps 40 --resume" + kTiny + reg);
  ASSERT_EQ(rest.exit_code, 0) << rest.output;
  EXPECT_FALSE(std::filesystem::exists(dir + "/b/checkpoint.old"));
  // The log says where the resumed part's time went, phase by phase.
  const size_t phases = rest.output.find("wall time of this run's 20 steps by phase: ");
  ASSERT_NE(phases, std::string::npos) << rest.output;
  for (const char* phase : {"env steps ", "observations ", "acting ", "updates ", "evaluations ", "checkpoints "}) {
    EXPECT_NE(rest.output.find(phase, phases), std::string::npos) << phase << " missing: " << rest.output.substr(phases);
  }

  const auto a = nlohmann::json::parse(read_text(dir + "/a/checkpoint/state.json"));
  const auto b = nlohmann::json::parse(read_text(dir + "/b/checkpoint/state.json"));
  EXPECT_EQ(a.at("state"), b.at("state"));
  EXPECT_EQ(eval_rows_without_timing(dir + "/a/eval.csv"), eval_rows_without_timing(dir + "/b/eval.csv"));
  EXPECT_EQ(read_text(dir + "/a/episodes.csv"), read_text(dir + "/b/episodes.csv"));
  const std::string events = event_scalars_without_timing(dir + "/a");
  EXPECT_NE(events.find(" episodes/return "), std::string::npos) << events;
  EXPECT_NE(events.find("40 eval/eval_mean_return "), std::string::npos) << events;
  EXPECT_EQ(events, event_scalars_without_timing(dir + "/b"));
  // Same networks: identical actions on the same observations; same replay contents and priorities.
  Agent agent_a(tiny_agent(), 99), agent_b(tiny_agent(), 98);
  agent_a.load(dir + "/a/checkpoint");
  agent_b.load(dir + "/b/checkpoint");
  std::vector<uint8_t> obs(5 * 3 * 24 * 24);
  Rng rng(3);
  for (auto& v : obs) v = static_cast<uint8_t>(rng.uniform_int(256));
  std::vector<float> act_a(10), act_b(10);
  agent_a.act(obs.data(), 5, true, act_a.data());
  agent_b.act(obs.data(), 5, true, act_b.data());
  EXPECT_EQ(act_a, act_b);
  ReplayOptions ro;
  ro.capacity = 100;
  ro.frame_size = 24;
  ReplayBuffer ra(ro), rb(ro);
  ra.load(dir + "/a/checkpoint/replay.h5");
  rb.load(dir + "/b/checkpoint/replay.h5");
  Rng sa(5), sb(5);
  const ReplayBatch x = ra.sample(16, sa), y = rb.sample(16, sb);
  EXPECT_EQ(x.slot, y.slot);
  EXPECT_EQ(x.obs, y.obs);
  EXPECT_EQ(x.weight, y.weight);
}

TEST(RlTrainCli, SigintCheckpointsAndResumeFinishes) {
  const std::string dir = fresh_dir("rl_sigint");
  const std::string args = "--out " + dir + "/run --steps 100000" + kTiny + " --registry " + dir + "/registry.sqlite";
  const pid_t pid = start_tool("rl_train", args, dir + "/log.txt");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (std::chrono::steady_clock::now() < deadline && read_text(dir + "/run/eval.csv").find("\n40,") == std::string::npos) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ::kill(pid, SIGINT);
  ASSERT_EQ(wait_tool(pid), 130) << read_text(dir + "/log.txt");
  const auto state = nlohmann::json::parse(read_text(dir + "/run/checkpoint/state.json"));
  const int64_t stopped_at = state.at("state").at("step").get<int64_t>();
  EXPECT_GE(stopped_at, 40);
  CommandResult rest = run_tool("rl_train", "--out " + dir + "/run --steps " + std::to_string(stopped_at + 5) + " --resume" +
                                                kTiny + " --registry " + dir + "/registry.sqlite");
  ASSERT_EQ(rest.exit_code, 0) << rest.output;
  EXPECT_EQ(nlohmann::json::parse(read_text(dir + "/run/checkpoint/state.json")).at("state").at("step"), stopped_at + 5);
}

// Killed at its commits in turn (every 5th, and the last), resumed: the run an uninterrupted one makes.
// Checkpoints every 10 steps and evaluations every 20 put the checkpoint of step 30 between two evaluations
// (a kill in the save of step 40 resumes from it, and the row of step 40 averages updates and episodes from
// both sides), and a kill before a checkpoint's rename leaves registry metrics past the checkpoint that
// the resumed run must not record twice.
static KillResumeStage rl_stage() {
  KillResumeStage stage;
  stage.program = "rl_train";
  stage.args = [](const std::string& dir) {
    return "--out " + dir + "/run --steps 40" + kTiny + " --set rl.checkpoint_every=10";
  };
  stage.outputs = [](const std::string& dir) {
    const std::string run = dir + "/run";
    std::string out = eval_rows_without_timing(run + "/eval.csv") + read_text(run + "/episodes.csv") +
                      nlohmann::json::parse(read_text(run + "/checkpoint/state.json")).at("state").dump() + "\n" +
                      read_text(run + "/best/step.txt") + event_scalars_without_timing(run);
    for (const char* f : {"actor.pt", "critic.pt", "critic_target.pt", "scalars.pt"}) {
      out += std::string(f) + " " + sha256_file(run + "/checkpoint/" + f) + " " + sha256_file(run + "/best/" + f) + "\n";
    }
    out += folder_listing(run);  // no leftovers
    return out;
  };
  stage.timing_keys = {"steps_per_s"};
  return stage;
}

TEST(RlTrainCli, KilledAtEveryCommitResumesToTheUninterruptedRun) {
  EXPECT_GT(check_kill_at_every_rename("rl_kill", rl_stage(), 5), 40);
}

// A disk that fills in a checkpoint (LibTorch's own writer would end in std::terminate), a read-only folder.
TEST(RlTrainCli, FullDiskFailsCleanlyAndResumesOnceThereIsSpace) { check_full_disk("rl_full", rl_stage(), 3 << 20, {}); }
TEST(RlTrainCli, ReadOnlyFolderFailsCleanly) { check_full_disk("rl_ro", rl_stage(), 1 << 20, {"run/checkpoint"}, true); }

TEST(RlTrainCli, NonFiniteLossStopsAndKeepsTheLastGoodCheckpoint) {
  const std::string dir = fresh_dir("rl_nan");
  CommandResult r = run_tool("rl_train", "--out " + dir + "/run --steps 200" + kTiny + " --registry " + dir +
                                             "/registry.sqlite --set rl.checkpoint_every=10 --set rl.critic_lr=1e30"
                                             " --set rl.actor_lr=1e30 --set rl.encoder_lr=1e30");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("non-finite loss"), std::string::npos) << r.output;
  const auto state = nlohmann::json::parse(read_text(dir + "/run/checkpoint/state.json"));
  EXPECT_GE(state.at("state").at("step").get<int64_t>(), 10);  // written before the first update, intact
}

TEST(RlTrainCli, BestHoldsTheEvaluationTheRuleChooses) {
  const std::string dir = fresh_dir("rl_best");
  CommandResult r = run_tool("rl_train", "--out " + dir + "/run --steps 60" + kTiny + " --registry " + dir +
                                             "/registry.sqlite --set rl.eval_every=5 --set rl.best_by=moving_success");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // eval.csv's columns: step (0), eval_mean_return (1), ..., eval_moving_successes (13), eval_mean_path_m (14).
  std::stringstream in(read_text(dir + "/run/eval.csv"));
  std::string line;
  std::getline(in, line);
  ASSERT_NE(line.find("q_mean,eval_moving_successes,eval_mean_path_m,steps_per_s"), std::string::npos) << line;
  int64_t chosen = -1, rows = 0;
  EvalPoint best;
  best.moving_successes = -1;
  best.mean_return = -1e300;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
    ASSERT_EQ(cells.size(), 16u) << line;
    EvalPoint p;
    p.step = std::stoll(cells[0]);
    p.mean_return = std::stod(cells[1]);
    p.moving_successes = std::stoi(cells[13]);
    EXPECT_GE(std::stod(cells[14]), 0.0);
    EXPECT_LE(p.moving_successes, std::stoi(cells[3]));  // a moving success is a success
    if (better_evaluation(BestBy::moving_success, p, best)) best = p, chosen = p.step;
    ++rows;
  }
  EXPECT_EQ(rows, 12);
  EXPECT_EQ(std::stoll(read_text(dir + "/run/best/step.txt")), chosen);
}

TEST(RlTrainLearning, TrainedPolicyBeatsRandomActions) {
  // stage1, ground-truth depth, 32 x 32 observations, 60-step episodes: the random policy crashes often
  // from the start pose; the trained one must do clearly better on the same 10 evaluation seeds.
  const std::string dir = fresh_dir("rl_learning");
  const int64_t max_steps = 60;
  const std::string args =
      "--out " + dir + "/run --steps 2100 --seed 3 --depth-source groundtruth --registry " + dir + "/registry.sqlite" +
      " --set rl.obs_size=32 --set rl.crop=28 --set rl.hidden=128 --set rl.batch_size=64 --set rl.init_random_steps=300"
      " --set rl.eval_every=300 --set rl.eval_episodes=10 --set rl.max_episode_steps=" + std::to_string(max_steps) +
      // A lower initial temperature than CURL's 0.1: at +0.01 a step the entropy bonus would otherwise drown
      // the reward for the first few thousand steps, longer than a test may take.
      " --set rl.replay_capacity=5000 --set rl.init_temperature=0.01 --quiet"
      // Pinned: the float reduction order follows the thread count, and at this budget so does the run (at
      // 1 thread the same seed learned less: 5/10 episodes without a crash against 10/10 at 2, issue 11).
      // Pinned, the verdict no longer depends on the machine's core count (2 threads on 1 core only run slower).
      " --threads 2";
  CommandResult r = run_tool("rl_train", args);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto curve = read_learning_curve(dir + "/run/eval.csv");
  ASSERT_EQ(curve.size(), 7u);
  const double untrained = curve.front().mean_return;  // step 300: no update yet

  // The random policy (i.i.d. uniform actions) on the rl_train evaluation seeds.
  auto world = World::load("stage1");
  VectorEnv env(world, 10, 1);
  ObservationSource source(FrameKind::groundtruth_depth, "", 32, 10, "cpu");
  const std::vector<uint64_t> seeds = validation_episode_seeds(3, 10);
  Rng rng(17);
  double random_return = 0;
  for (int rep = 0; rep < 3; ++rep) {
    for (const auto& e : run_episodes(env, source, seeds, max_steps, 3, [&](const uint8_t*, int64_t n, float* a) {
           for (int64_t i = 0; i < 2 * n; ++i) a[i] = static_cast<float>(rng.uniform(-1, 1));
         })) {
      random_return += e.episode_return / 30.0;
    }
  }
  // The best of the evaluations in the second half of training: a single final evaluation depends on the
  // float reduction order (thread count, the CPU's kernels; issue 11), the policy having learned does not.
  double trained = -1e9;
  for (const auto& point : curve) {
    if (point.step >= 1200) trained = std::max(trained, point.mean_return);
  }
  // A margin of 0.3 return (3 of 10 more episodes without a crash, at -1 each, plus the step rewards) over
  // both the random policy and the same network before training. Measured on the 2026-12-14 machine: random
  // -0.23, untrained -0.26, trained 0.60 (10 of 10 episodes reach the limit).
  EXPECT_GT(trained, random_return + 0.3) << "trained " << trained << ", random " << random_return;
  EXPECT_GT(trained, untrained + 0.3) << "trained " << trained << ", untrained " << untrained;
}
