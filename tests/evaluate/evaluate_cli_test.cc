// evaluate and the whole pipeline end to end: tools/pipeline.sh smoke once (every stage at tiny sizes), then
// the report's completeness, episode replay alone vs in a batch, shards, resume, and bad input.
#include <gtest/gtest.h>

#include <signal.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "../cli_runner.h"
#include "../kill_resume.h"
#include "core/build_info.h"
#include "core/sha256.h"
#include "core/h5.h"
#include "core/registry.h"
#include "evaluate/episodes_file.h"

namespace fs = std::filesystem;
using namespace dcuprl;
using namespace dcuprl::testing;

namespace {

// One smoke pipeline for the whole suite (about two minutes in Release).
class Pipeline : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    runs_ = fresh_dir("pipeline_smoke");
    result_ = new CommandResult(run_command("DCUPRL_BIN_DIR=" + std::string(DCUPRL_BIN_DIR) + " DCUPRL_RUNS_DIR=" + runs_ +
                                            " " + std::string(DCUPRL_SOURCE_DIR) + "/tools/pipeline.sh smoke"));
  }
  static void TearDownTestSuite() { delete result_; }
  static std::string out() { return runs_ + "/smoke"; }
  static std::string registry() { return runs_ + "/registry.sqlite"; }
  void SetUp() override { ASSERT_EQ(result_->exit_code, 0) << result_->output; }
  static std::string runs_;
  static CommandResult* result_;
};
std::string Pipeline::runs_;
CommandResult* Pipeline::result_ = nullptr;

void expect_same_trajectory(const EpisodeRecord& a, const EpisodeRecord& b) {
  EXPECT_EQ(a.outcome.seed, b.outcome.seed);
  EXPECT_EQ(a.outcome.steps, b.outcome.steps);
  EXPECT_EQ(a.outcome.crashed, b.outcome.crashed);
  EXPECT_EQ(a.outcome.episode_return, b.outcome.episode_return);
  EXPECT_EQ(a.trace.pose, b.trace.pose);  // bit for bit
  EXPECT_EQ(a.trace.action, b.trace.action);
}

}  // namespace

TEST_F(Pipeline, ReportHasEveryRowAndImageAndParses) {
  const std::string report = out() + "/report";
  const std::string html = read_text(report + "/index.html"), md = read_text(report + "/summary.md");
  ASSERT_FALSE(html.empty());
  ASSERT_FALSE(md.empty());
  const CommandResult parse = run_command("xmllint --noout " + report + "/index.html " + report + "/*.svg");
  EXPECT_EQ(parse.exit_code, 0) << parse.output;
  // Every evaluation in the registry is a row of its world's table and has a map of its own: 4 methods,
  // Depth-CUPRL on ground-truth depth, the 3 agents of the network's depth flown on the simulator's, and 3
  // baselines on 2 worlds.
  Registry reg(registry());
  int evaluations = 0;
  const std::string on_groundtruth = "_on_groundtruth";
  for (const RunRecord& r : reg.runs("evaluate")) {
    ++evaluations;
    const std::string world = fs::path(r.name).parent_path().filename().string(), agent = fs::path(r.name).filename().string();
    const bool groundtruth = agent == "depth_cuprl_groundtruth";
    const bool flown_on_groundtruth = agent.size() > on_groundtruth.size() &&
                                      agent.compare(agent.size() - on_groundtruth.size(), on_groundtruth.size(), on_groundtruth) == 0;
    const std::string policy = groundtruth ? "depth_cuprl" : flown_on_groundtruth ? agent.substr(0, agent.size() - on_groundtruth.size()) : agent;
    const std::string input = groundtruth ? "ground-truth depth |" : flown_on_groundtruth ? "ground-truth depth, trained on predicted depth |" : "";
    const size_t table = md.find("## Results on " + world);
    ASSERT_NE(table, std::string::npos) << world;
    EXPECT_NE(md.find("| " + policy + " | " + input, table), std::string::npos) << agent << " on " << world;
    EXPECT_NE(html.find("<td>" + policy + "</td>"), std::string::npos) << policy;
    EXPECT_TRUE(fs::exists(report + "/map_" + world + "_" + agent + ".svg")) << agent << " on " << world;
  }
  EXPECT_EQ(evaluations, 22);
  EXPECT_NE(md.find("Profile: smoke"), std::string::npos);
  EXPECT_NE(md.find("## Depth quality"), std::string::npos);
  EXPECT_NE(md.find("constant"), std::string::npos);  // the depth table's baseline rows
  // Every file the HTML refers to is there.
  const std::regex ref("(src|href)=\"([^\"]+)\"");
  int refs = 0;
  for (auto it = std::sregex_iterator(html.begin(), html.end(), ref); it != std::sregex_iterator(); ++it, ++refs) {
    EXPECT_TRUE(fs::exists(report + "/" + (*it)[2].str())) << (*it)[2].str();
  }
  EXPECT_GE(refs, 22 + 2 + 1);  // maps, curves, depth samples
  EXPECT_TRUE(fs::exists(out() + "/timings.csv"));
  EXPECT_EQ(html.find("class=\"problem\""), std::string::npos) << "a clean pipeline reported a problem";
}

// Every stage's row and the workflow's own record the revision the executables print with --version (the
// workflow asks collect for it), which is the one they were built from.
TEST_F(Pipeline, EveryRunRecordsTheExecutablesRevision) {
  for (const char* program : {"collect", "depth_train", "rl_train", "evaluate"}) {
    const CommandResult version = run_tool(program, "--version");
    EXPECT_EQ(version.exit_code, 0) << program << ": " << version.output;
    EXPECT_EQ(version.output, git_revision() + "\n") << program;
  }
  Registry reg(registry());
  const std::vector<RunRecord> runs = reg.runs();
  ASSERT_FALSE(reg.runs("pipeline").empty());
  for (const RunRecord& run : runs) EXPECT_EQ(run.git_rev, git_revision()) << run.stage << " " << run.name;
}

TEST_F(Pipeline, EpisodeAloneEqualsEpisodeInABatch) {
  const std::string dir = fresh_dir("eval_alone");
  for (const std::string& who : {"--agent " + out() + "/rl/stage1/depth_cuprl", std::string("--policy random")}) {
    const std::string name = who.find("random") != std::string::npos ? "random" : "depth_cuprl";
    const CommandResult r = run_tool("evaluate", "run " + who + " --config " + std::string(DCUPRL_SOURCE_DIR) +
                                                     "/assets/configs/smoke.yaml --world stage1 --seed 7 --episode 3 --out " +
                                                     dir + "/" + name + " --registry " + dir + "/registry.sqlite");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const EpisodeRecord alone = EpisodesReader(dir + "/" + name + "/episode_3.h5").read(3, true, true);
    const EpisodeRecord batch = EpisodesReader(out() + "/eval/stage1/" + name + "/episodes.h5").read(3, true);
    expect_same_trajectory(alone, batch);
    if (name == "depth_cuprl") {
      EXPECT_EQ(alone.trace.rgb.size(), static_cast<size_t>(alone.outcome.steps) * 160 * 128 * 3) << "--episode stores the frames";
      EXPECT_EQ(alone.trace.observation.size(), static_cast<size_t>(alone.outcome.steps) * 100 * 100);  // one depth frame each
    }
  }
}

// --actions sampled flies the actions the agent trained with (tanh of a draw from its Gaussian), the noise
// from (episode seed, step): the same episode alone and in a batch, other actions than the mean's, and a
// row of its own ("..., sampled actions"); a baseline has no Gaussian to sample.
TEST_F(Pipeline, SampledActionsAreReproducibleAndNotTheMean) {
  const std::string dir = fresh_dir("eval_sampled");
  const std::string common = " --actions sampled --config " + std::string(DCUPRL_SOURCE_DIR) +
                             "/assets/configs/smoke.yaml --world stage1 --seed 7 --registry " + dir + "/registry.sqlite";
  const std::string agent = "run --agent " + out() + "/rl/stage1/depth_cuprl";
  CommandResult r = run_tool("evaluate", agent + common + " --episodes 4 --out " + dir + "/batch");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("depth_cuprl (predicted depth, sampled actions)"), std::string::npos) << r.output;
  r = run_tool("evaluate", agent + common + " --episode 3 --out " + dir + "/alone");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const EpisodeRecord alone = EpisodesReader(dir + "/alone/episode_3.h5").read(3, true, true);
  const EpisodeRecord batch = EpisodesReader(dir + "/batch/episodes.h5").read(3, true);
  expect_same_trajectory(alone, batch);
  const EpisodeRecord mean = EpisodesReader(out() + "/eval/stage1/depth_cuprl/episodes.h5").read(3, true);
  ASSERT_FALSE(batch.trace.action.empty());
  EXPECT_NE(batch.trace.action[0], mean.trace.action[0]) << "the first action is a draw, not the mean";
  EXPECT_EQ(batch.trace.pose[0], mean.trace.pose[0]) << "the same start";
  r = run_tool("evaluate", "run --policy random" + common + " --episodes 2 --out " + dir + "/random");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("evaluate.actions: sampled is for agents"), std::string::npos) << r.output;
  r = run_tool("evaluate", agent + " --set evaluate.actions=mode" + common.substr(std::string(" --actions sampled").size()) +
                               " --episodes 2 --out " + dir + "/bad");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("evaluate.actions: expected mean or sampled, found mode"), std::string::npos) << r.output;
}

// evaluate.overlap (two waves of `batch` instances, one rendering while the other's networks run) flies the
// same episodes as the sequential evaluation, bit for bit, frames included: 7 episodes over 2 x 2
// instances, so instances start new episodes in both waves and the last wave runs alone.
TEST_F(Pipeline, OverlappedEvaluationEqualsSequential) {
  const std::string dir = fresh_dir("eval_overlap");
  for (const std::string& who : {"--agent " + out() + "/rl/stage1/depth_cuprl", std::string("--policy random")}) {
    const std::string name = who.find("random") != std::string::npos ? "random" : "depth_cuprl";
    std::map<std::string, std::string> episodes;
    for (const std::string overlap : {"false", "true"}) {
      const std::string at = dir + "/" + name + "_" + overlap;
      const CommandResult r = run_tool("evaluate", "run " + who + " --config " + std::string(DCUPRL_SOURCE_DIR) +
                                                       "/assets/configs/smoke.yaml --set evaluate.overlap=" + overlap +
                                                       " --world stage1 --seed 7 --episodes 7 --out " + at +
                                                       " --registry " + dir + "/registry.sqlite");
      ASSERT_EQ(r.exit_code, 0) << r.output;
      // The switch reached the run (else the comparison below would be of two sequential runs).
      EXPECT_EQ(r.output.find("4 env instances in 2 waves of 2") != std::string::npos, overlap == "true") << r.output;
      episodes[overlap] = at + "/episodes.h5";
    }
    const EpisodesReader sequential(episodes["false"]), overlapped(episodes["true"]);
    ASSERT_EQ(sequential.episode_indices(), overlapped.episode_indices());
    ASSERT_EQ(sequential.episode_indices().size(), 7u);
    for (int64_t k : sequential.episode_indices()) {
      SCOPED_TRACE(name + " episode " + std::to_string(k));
      const EpisodeRecord a = sequential.read(k, true, true), b = overlapped.read(k, true, true);
      expect_same_trajectory(a, b);
      EXPECT_EQ(a.trace.observation, b.trace.observation);
      EXPECT_EQ(a.trace.rgb, b.trace.rgb);
      EXPECT_EQ(a.trace.clearance, b.trace.clearance);
    }
  }
}

// The event files decoded by an independent reader (Python's protobuf on the same .proto, CRCs recomputed)
// hold exactly the CSVs' values: the agent's two logs, each depth stage's metrics and its sample images.
TEST_F(Pipeline, TensorBoardEventsHoldTheCsvValues) {
  // Debian's interpreter, which has python3-protobuf (a python3 earlier in PATH may not).
  const std::string check = "/usr/bin/python3 " + std::string(DCUPRL_SOURCE_DIR) + "/tests/tools/tensorboard_events_check.py --proto " +
                            std::string(DCUPRL_SOURCE_DIR) + "/core/tensorboard_event.proto";
  const std::string agent = out() + "/rl/stage1/depth_cuprl";
  CommandResult r = run_command(check + " --events " + agent + "/tensorboard/events.out.tfevents.dcuprl --csv eval=" + agent +
                                "/eval.csv --csv episodes=" + agent + "/episodes.csv");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  for (const char* stage : {"pretrain", "finetune"}) {
    r = run_command(check + " --events " + out() + "/depth/tensorboard/" + stage + "/events.out.tfevents.dcuprl --csv metrics=" +
                    out() + "/depth/" + stage + ".pt.metrics.csv --images samples/rgb_groundtruth_prediction=1");
    EXPECT_EQ(r.exit_code, 0) << r.output;
  }
}

// The first success and the first crash of each evaluation as videos in the report (the map alone for
// baselines, which keep no frames), with the agents' camera frames from the evaluation or its replay.
TEST_F(Pipeline, ReportLinksAVideoPerEvaluation) {
  const std::string report = out() + "/report";
  const std::string html = read_text(report + "/index.html");
  Registry reg(registry());
  for (const RunRecord& r : reg.runs("evaluate")) {
    const std::string world = fs::path(r.name).parent_path().filename().string(), agent = fs::path(r.name).filename().string();
    const std::string folder = "videos/" + world + "_" + agent;
    EXPECT_NE(html.find("href=\"" + folder + "/episode_"), std::string::npos) << folder;
    int videos = 0;
    for (const auto& f : fs::directory_iterator(report + "/" + folder)) videos += f.path().extension() == ".mp4";
    EXPECT_GE(videos, 1) << folder;
  }
  // An agent's videos show its camera (the map-only layout is narrower than the three panels).
  const std::string still = report + "/videos/stage1_depth_cuprl";
  int with_camera = 0;
  for (const auto& f : fs::directory_iterator(still)) {
    if (f.path().extension() == ".png") with_camera += cv::imread(f.path().string()).cols > 3 * 256;
  }
  EXPECT_GE(with_camera, 1) << still;
}

// An evaluation keeps the frames of its first crash beside those of its first evaluate.frames_episodes, and
// of no other episode, whatever the batch or the shards: 8 episodes of 40 steps of the smoke agent in one
// block, where episode 0 succeeds and 1, 2 and 5 crash (3 as well before the cylinders' texture of
// 2026-12-22). The crash's video then shows the camera.
TEST_F(Pipeline, TheFirstCrashKeepsItsFrames) {
  const std::string dir = fresh_dir("eval_first_crash");
  const std::string common = "run --agent " + out() + "/rl/stage1/depth_cuprl --config " + std::string(DCUPRL_SOURCE_DIR) +
                             "/assets/configs/smoke.yaml --world stage1 --seed 7 --episodes 8 --set evaluate.max_episode_steps=40"
                             " --set evaluate.frames_episodes=1 --set evaluate.batch=3 --set evaluate.block_episodes=50 --registry " + dir +
                             "/registry.sqlite";
  ASSERT_EQ(run_tool("evaluate", common + " --out " + dir + "/all").exit_code, 0);
  ASSERT_EQ(run_tool("evaluate", common + " --shard 0/2 --out " + dir + "/s0").exit_code, 0);
  ASSERT_EQ(run_tool("evaluate", common + " --shard 1/2 --out " + dir + "/s1").exit_code, 0);
  ASSERT_EQ(run_tool("evaluate", "merge " + dir + "/s0 " + dir + "/s1 --out " + dir + "/merged --registry " + dir + "/registry.sqlite")
                .exit_code, 0);
  EXPECT_FALSE(EpisodesReader(dir + "/s1/episodes.h5").read(5, true, true).trace.rgb.empty()) << "the shard's own first crash";
  for (const std::string which : {"all", "merged"}) {
    EpisodesReader reader(dir + "/" + which + "/episodes.h5");
    std::vector<int64_t> with_frames, crashed;
    for (int64_t k : reader.episode_indices()) {
      const EpisodeRecord r = reader.read(k, true, true);
      if (!r.trace.rgb.empty()) {
        with_frames.push_back(k);
        EXPECT_EQ(r.trace.rgb.size(), static_cast<size_t>(r.outcome.steps) * 160 * 128 * 3) << which << " " << k;
      }
      if (r.outcome.crashed) crashed.push_back(k);
    }
    EXPECT_EQ(crashed, (std::vector<int64_t>{1, 2, 5})) << which;
    EXPECT_EQ(with_frames, (std::vector<int64_t>{0, 1})) << which << ": episode 0 (frames_episodes) and the first crash";
  }
  const CommandResult video = run_tool("evaluate", "render " + dir + "/all");
  ASSERT_EQ(video.exit_code, 0) << video.output;
  EXPECT_NE(video.output.find("episode 1 (crash): " + dir + "/all/videos/episode_1_crash.mp4"), std::string::npos) << video.output;
  EXPECT_EQ(video.output.find("map only"), std::string::npos) << video.output;
  // OpenCV's reader opens it: a frame per decision of the episode (31), at the size the command stated.
  const EpisodeRecord crash = EpisodesReader(dir + "/all/episodes.h5").read(1, false);
  cv::VideoCapture cap(dir + "/all/videos/episode_1_crash.mp4");
  ASSERT_TRUE(cap.isOpened());
  EXPECT_NE(video.output.find(std::to_string(crash.outcome.steps) + " frames " + std::to_string(static_cast<int>(cap.get(cv::CAP_PROP_FRAME_WIDTH))) +
                              "x" + std::to_string(static_cast<int>(cap.get(cv::CAP_PROP_FRAME_HEIGHT)))),
            std::string::npos) << video.output;
  int frames = 0;
  for (cv::Mat f; cap.read(f);) ++frames;
  EXPECT_EQ(frames, crash.outcome.steps);
}

// The report as a reader sees it: headless Chromium loads every image and linked file, logs nothing to the
// console, needs no horizontal scrolling at 1366 px, and leaves a full-page screenshot.
TEST_F(Pipeline, ReportRendersInABrowser) {
  const std::string shot = out() + "/report_screenshot.png";
  const CommandResult r = run_command("bash " + std::string(DCUPRL_SOURCE_DIR) + "/tests/tools/report_browser_check.sh " + out() +
                                      "/report " + shot);
  if (r.exit_code == 77) GTEST_SKIP() << r.output;
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const cv::Mat img = cv::imread(shot);
  EXPECT_EQ(img.cols, 1366) << shot;
  EXPECT_GT(img.rows, 900) << "the whole page, not one window";
}

TEST_F(Pipeline, BadInputIsNamed) {
  const std::string dir = fresh_dir("eval_bad");
  const std::string reg = " --registry " + dir + "/registry.sqlite";
  // An agent folder without a checkpoint.
  fs::create_directories(dir + "/empty_agent");
  CommandResult r = run_tool("evaluate", "run --agent " + dir + "/empty_agent --out " + dir + "/o1" + reg);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("empty_agent: no checkpoint"), std::string::npos) << r.output;
  // A depth model other than the one the agent was trained on.
  fs::copy(out() + "/rl/stage1/depth_cuprl", dir + "/agent", fs::copy_options::recursive);
  std::string state = read_text(dir + "/agent/checkpoint/state.json");
  const std::regex model_field("\"depth_model\": *\"[^\"]*\"");
  state = std::regex_replace(state, model_field, "\"depth_model\": \"" + fs::absolute(out() + "/depth/pretrain.pt").string() + "\"");
  std::ofstream(dir + "/agent/checkpoint/state.json") << state;
  r = run_tool("evaluate", "run --agent " + dir + "/agent --out " + dir + "/o2" + reg);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("pretrain.pt: sha256"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("does not match"), std::string::npos) << r.output;
  // An episodes file of another version.
  fs::create_directories(dir + "/shard");
  fs::copy_file(out() + "/eval/stage1/circle/episodes.h5", dir + "/shard/episodes.h5");
  hid_t f = H5Fopen((dir + "/shard/episodes.h5").c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  H5Adelete(f, "version");
  h5::write_attr(f, "version", int64_t{3});
  H5Fclose(f);
  r = run_tool("evaluate", "merge " + dir + "/shard --out " + dir + "/merged" + reg);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("shard/episodes.h5: dcuprl.episodes version is 3, expected 1"), std::string::npos) << r.output;
  // Both or neither of --agent and --policy; an unknown baseline.
  r = run_tool("evaluate", "run --out " + dir + "/o3" + reg);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("exactly one of --agent"), std::string::npos) << r.output;
  r = run_tool("evaluate", "run --policy spin --out " + dir + "/o4" + reg);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--policy spin"), std::string::npos) << r.output;
}

TEST_F(Pipeline, ReportNamesAFailedRun) {
  const std::string dir = fresh_dir("report_failed");
  fs::copy_file(registry(), dir + "/registry.sqlite");
  {
    Registry reg(dir + "/registry.sqlite");
    const int64_t id = reg.start_run("rl_train", out() + "/rl/stage1/broken", "{}", false);
    reg.finish_run(id, "failed");
  }
  const CommandResult r =
      run_tool("evaluate", "report --runs " + out() + " --out " + dir + "/report --registry " + dir + "/registry.sqlite");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("problem: rl_train run"), std::string::npos) << r.output;
  const std::string md = read_text(dir + "/report/summary.md"), html = read_text(dir + "/report/index.html");
  EXPECT_NE(md.find("rl/stage1/broken) is failed"), std::string::npos) << md.substr(0, 2000);
  EXPECT_NE(html.find("class=\"problem\""), std::string::npos);
}

TEST(EvaluateCli, ShardsMergeToTheUnshardedEpisodes) {
  const std::string dir = fresh_dir("eval_shards");
  const std::string common = " --policy random --world stage1 --episodes 7 --seed 3 --set evaluate.max_episode_steps=40"
                             " --set evaluate.block_episodes=2 --set evaluate.batch=3 --registry " + dir + "/registry.sqlite";
  ASSERT_EQ(run_tool("evaluate", "run" + common + " --out " + dir + "/all").exit_code, 0);
  ASSERT_EQ(run_tool("evaluate", "run" + common + " --shard 0/2 --out " + dir + "/s0").exit_code, 0);
  ASSERT_EQ(run_tool("evaluate", "run" + common + " --shard 1/2 --out " + dir + "/s1").exit_code, 0);
  const CommandResult m = run_tool("evaluate", "merge " + dir + "/s0 " + dir + "/s1 --out " + dir + "/merged --registry " + dir +
                                                   "/registry.sqlite");
  ASSERT_EQ(m.exit_code, 0) << m.output;
  EpisodesReader all(dir + "/all/episodes.h5"), merged(dir + "/merged/episodes.h5");
  ASSERT_EQ(all.episode_indices(), merged.episode_indices());
  ASSERT_EQ(all.episode_indices().size(), 7u);
  for (int64_t k : all.episode_indices()) expect_same_trajectory(all.read(k, true), merged.read(k, true));
  // A second merge over the same output is refused: no rewrite, no second registry row.
  const CommandResult twice = run_tool("evaluate", "merge " + dir + "/s0 " + dir + "/s1 --out " + dir + "/merged --registry " +
                                                       dir + "/registry.sqlite");
  EXPECT_EQ(twice.exit_code, 2) << twice.output;
  EXPECT_NE(twice.output.find("already exists"), std::string::npos) << twice.output;
  Registry reg(dir + "/registry.sqlite");
  int merged_rows = 0;
  for (const RunRecord& r : reg.runs("evaluate")) {
    if (r.name == dir + "/merged") {
      ++merged_rows;
      EXPECT_EQ(reg.episodes(r.id).size(), 7u);
    }
  }
  EXPECT_EQ(merged_rows, 1);
}

TEST(EvaluateCli, AResumeAfterAKillPastTheEpisodesRenameRecordsTheMetricsOnce) {
  const std::string dir = fresh_dir("eval_settle");
  const std::string common = " --policy random --world stage1 --episodes 4 --seed 3 --set evaluate.max_episode_steps=30"
                             " --registry " + dir + "/registry.sqlite --out " + dir + "/run";
  ASSERT_EQ(run_tool("evaluate", "run" + common).exit_code, 0);
  {  // what a kill just after episodes.h5's rename leaves: no summary, no metric rows, the blocks
    Registry reg(dir + "/registry.sqlite");
    reg.exec("DELETE FROM metrics; UPDATE runs SET status='running';");
  }
  fs::remove(dir + "/run/summary.json");
  fs::create_directories(dir + "/run/episodes.h5.d");
  const CommandResult again = run_tool("evaluate", "run" + common + " --resume");
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_TRUE(fs::exists(dir + "/run/summary.json"));
  EXPECT_FALSE(fs::exists(dir + "/run/episodes.h5.d"));
  ASSERT_EQ(run_tool("evaluate", "run" + common + " --resume").exit_code, 0);  // and once more: nothing added
  Registry reg(dir + "/registry.sqlite");
  const auto rows = reg.query("SELECT key, count(*) FROM metrics GROUP BY key ORDER BY key;");
  ASSERT_FALSE(rows.empty());
  for (const auto& row : rows) EXPECT_EQ(row[1], "1") << row[0];
  EXPECT_EQ(reg.runs("evaluate").back().status, "finished");
}

// Killed at each of its commits (every block, episodes.h5, summary.json), resumed: the same files and
// registry rows (episodes once each) as an uninterrupted run.
static KillResumeStage evaluate_stage() {
  KillResumeStage stage;
  stage.program = "evaluate";
  stage.args = [](const std::string& dir) {
    return "run --policy random --world stage1 --episodes 7 --seed 3 --set evaluate.max_episode_steps=40"
           " --set evaluate.block_episodes=2 --set evaluate.batch=3 --out " + dir + "/run";
  };
  stage.outputs = [](const std::string& dir) {
    nlohmann::json summary = nlohmann::json::parse(read_text(dir + "/run/summary.json"));
    for (const char* timing : {"seconds", "agent_steps_per_s", "created_by"}) summary.erase(timing);
    std::string out = sha256_file(dir + "/run/episodes.h5") + "\n" + summary.dump() + "\n";
    out += folder_listing(dir + "/run");  // no leftovers
    return out;
  };
  stage.timing_keys = {"agent_steps_per_s", "seconds", "eval_summary"};
  return stage;
}

TEST(EvaluateCli, KilledAtEveryCommitResumesToTheUninterruptedRun) {
  EXPECT_GE(check_kill_at_every_rename("eval_kill", evaluate_stage()), 6);  // 4 blocks, episodes.h5, summary.json
}

TEST(EvaluateCli, FullDiskFailsCleanlyAndResumesOnceThereIsSpace) {
  check_full_disk("eval_full", evaluate_stage(), 64 * 1024, {"run/episodes.h5", "run/summary.json"});
}
TEST(EvaluateCli, ReadOnlyFolderFailsCleanly) {
  check_full_disk("eval_ro", evaluate_stage(), 1 << 20, {"run/episodes.h5", "run/summary.json"}, true);
}

TEST(EvaluateCli, InterruptedEvaluationResumes) {
  const std::string dir = fresh_dir("eval_resume");
  const std::string common = " --policy random --world stage1 --episodes 1500 --seed 5 --set evaluate.max_episode_steps=200"
                             " --set evaluate.block_episodes=50 --set evaluate.batch=25 --registry " + dir + "/registry.sqlite";
  const pid_t pid = start_tool("evaluate", "run" + common + " --out " + dir + "/run", dir + "/log.txt");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!fs::exists(dir + "/run/episodes.h5.d/block_0001.h5") && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ::kill(pid, SIGINT);
  const int code = wait_tool(pid);
  ASSERT_EQ(code, 130) << "1,500 episodes must outlast the wait for block 1: " << read_text(dir + "/log.txt");
  EXPECT_FALSE(fs::exists(dir + "/run/episodes.h5"));
  {
    Registry reg(dir + "/registry.sqlite");
    EXPECT_EQ(reg.runs("evaluate").back().status, "interrupted");
  }
  const CommandResult again = run_tool("evaluate", "run" + common + " --out " + dir + "/run");
  EXPECT_EQ(again.exit_code, 2) << "an unfinished evaluation without --resume must be refused: " << again.output;
  const CommandResult resumed = run_tool("evaluate", "run" + common + " --out " + dir + "/run --resume");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  ASSERT_EQ(run_tool("evaluate", "run" + common + " --out " + dir + "/straight").exit_code, 0);
  EpisodesReader a(dir + "/run/episodes.h5"), b(dir + "/straight/episodes.h5");
  ASSERT_EQ(a.episode_indices().size(), 1500u);
  ASSERT_EQ(a.episode_indices(), b.episode_indices());
  for (int64_t k : a.episode_indices()) expect_same_trajectory(a.read(k, true), b.read(k, true));
  Registry reg(dir + "/registry.sqlite");
  const std::vector<RunRecord> runs = reg.runs("evaluate");
  ASSERT_EQ(runs.size(), 2u);  // the resumed run continued its own row
  EXPECT_EQ(reg.episodes(runs[0].id).size(), 1500u);
  EXPECT_EQ(runs[0].status, "finished");
}

// Every shipped profile with every executable's documented flags: each flag and the profile's keys are
// known together, and the settings read are in their ranges (--print-config reads them all, then exits).
TEST(EvaluateCli, EveryProfileTakesTheDocumentedFlags) {
  const std::string dir = fresh_dir("profiles_flags");
  const std::string out = " --registry " + dir + "/registry.sqlite --print-config --threads 1 --seed 3";
  const std::vector<std::string> commands = {
      "collect --world stage1 --sequences 2 --length 5 --out " + dir + "/s.h5",
      "depth_train pretrain --data " + dir + "/s.h5 --out " + dir + "/p.pt --iterations 5 --batch-size 2",
      "depth_train finetune --data " + dir + "/s.h5 --init " + dir + "/p.pt --out " + dir + "/f.pt --iterations 5",
      "rl_train --method depth_cuprl --world stage1 --depth-source groundtruth --steps 10 --out " + dir + "/rl",
      "evaluate run --policy random --world stage1 --episodes 3 --out " + dir + "/ev",
  };
  for (const std::string profile : {"quick", "compare", "paper", "smoke"}) {
    const std::string config = " --config " + std::string(DCUPRL_SOURCE_DIR) + "/assets/configs/" + profile + ".yaml";
    for (const std::string& command : commands) {
      const size_t space = command.find(' ');
      const CommandResult r = run_tool(command.substr(0, space), command.substr(space + 1) + config + out);
      EXPECT_EQ(r.exit_code, 0) << profile << ": " << command << "\n" << r.output;
      EXPECT_NE(r.output.find("profile: " + profile), std::string::npos) << profile << ": " << command << "\n" << r.output;
    }
  }
  EXPECT_FALSE(fs::exists(dir + "/s.h5")) << "--print-config writes nothing";
}
