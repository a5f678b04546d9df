// The report's model: what gather_report reads from a small registry and its episode files.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "../cli_runner.h"
#include "episode_record.h"
#include "core/registry.h"
#include "evaluate/episodes_file.h"
#include "evaluate/report.h"
#include "evaluate/report_model.h"
#include "evaluate/statistics.h"

using namespace dcuprl;

namespace {

EpisodeRecord make_record(int64_t k, int64_t steps, bool crashed) {
  EpisodeRecord r = dcuprl::testing::episode_record(k, steps, crashed, "pillar");
  r.outcome.path_length_m = crashed ? 2.0 : 12.0;  // the success flies far enough to count as moving
  for (int64_t t = 0; t <= steps; ++t) r.trace.pose.insert(r.trace.pose.end(), {static_cast<double>(t), 0.0, 2.0, 0.0});
  for (int64_t t = 0; t < steps; ++t) {
    r.trace.action.insert(r.trace.action.end(), {0.5f, 0.0f});
    r.trace.reward.push_back(0.01f);
    r.trace.clearance.push_back(1.0f);
  }
  r.trace.clearance.push_back(1.0f);
  return r;
}

bool contains(const std::vector<std::string>& lines, const std::string& part) {
  return std::any_of(lines.begin(), lines.end(), [&](const std::string& l) { return l.find(part) != std::string::npos; });
}

// A runs folder with one agent, its evaluation (two episodes), two shards merged into a second evaluation,
// a depth evaluation, a failed collect run and a run of another folder.
struct SmallRunsFolder {
  std::string dir, registry_path;
  int64_t agent = 0, evaluation = 0, shard = 0, merged = 0, depth = 0, failed = 0;

  SmallRunsFolder() : dir(dcuprl::testing::fresh_dir("report_model")), registry_path(dir + "/registry.sqlite") {
    Registry reg(registry_path);
    agent = reg.start_run("rl_train", dir + "/rl/stage1/curl_depth",
                          R"j({"profile":"unit","rl":{"steps":40,"eval_episodes":3},"run":{"method":"curl_depth","world":"stage1","seed":5}})j",
                          false);
    reg.add_metric(agent, 20, "train_return", 0.5);
    reg.add_metric(agent, 10, "train_return", 0.25);
    reg.add_metric(agent, 20, "eval_mean_return", 0.2);
    reg.finish_run(agent, "finished");

    EpisodesHeader header;
    header.world = "stage1";
    header.policy = "curl_depth";
    header.input = "predicted depth";
    header.max_steps = 10;
    header.episodes_total = 2;
    header.dt_s = 0.2;
    const std::string episodes = dir + "/eval/stage1/curl_depth/episodes.h5";
    std::filesystem::create_directories(dir + "/eval/stage1/curl_depth");
    write_episodes(episodes, header, {make_record(0, 10, false), make_record(1, 4, true)});
    evaluation = reg.start_run("evaluate", dir + "/eval/stage1/curl_depth",
                               R"j({"run":{"policy":"curl_depth","world":"stage1","input":"predicted depth","agent":")j" + dir +
                                   R"j(/rl/stage1/curl_depth","checkpoint":"last (step 40)","shard":"0/1"}})j",
                               false);
    reg.add_file_artifact(evaluation, "episodes", episodes);
    reg.add_episodes(evaluation, {{0, 100, 10, true, false, 0.1, 12.0, 1.0}, {1, 101, 4, false, true, -1, 2.0, 0.0}});
    reg.finish_run(evaluation, "finished");

    // A shard without its file: were it not merged, it would be an evaluation and a problem of its own.
    shard = reg.start_run("evaluate", dir + "/eval/stage2/circle/shard_0", R"j({"run":{"policy":"circle","world":"stage2"}})j", false);
    reg.finish_run(shard, "finished");
    merged = reg.start_run("evaluate", dir + "/eval/stage2/circle", R"j({"run":{"policy":"circle","world":"stage2"}})j", false);
    reg.add_input(merged, shard, dir + "/eval/stage2/circle/shard_0/episodes.h5", "");
    reg.finish_run(merged, "finished");

    depth = reg.start_run("depth_eval", dir + "/depth/finetune.pt on " + dir + "/heldout.h5", "{}", false);
    reg.add_depth_metrics(depth, {dir + "/heldout.h5", "model", "all_valid", "median", 0.12345, 1.5, 2.0, 0.5, 0.25, 0.5, 0.75});
    reg.finish_run(depth, "finished");

    failed = reg.start_run("collect", dir + "/sequences.h5", "{}", false);
    reg.finish_run(failed, "failed");
    const int64_t elsewhere = reg.start_run("collect", "/somewhere/else/sequences.h5", "{}", false);
    reg.finish_run(elsewhere, "finished");
  }

  ReportModel gather() const {
    ReportRequest request;
    request.runs_dir = dir;
    request.out = dir + "/report";
    request.registry_path = registry_path;
    request.map_episodes = 1;
    const Registry reg(registry_path);
    return gather_report(reg, request);
  }
};

}  // namespace

TEST(ReportModel, EvaluationsCountMergedShardsOnceAndReadTheirEpisodes) {
  const SmallRunsFolder folder;
  const ReportModel m = folder.gather();
  ASSERT_EQ(m.evaluations.size(), 2u) << "the merged shard is not an evaluation of its own";
  const ReportEvaluation& e = m.evaluations[0];  // stage1 sorts before stage2
  EXPECT_EQ(e.run_id, folder.evaluation);
  EXPECT_EQ(e.label, "curl_depth");
  ASSERT_EQ(e.records.size(), 2u);
  EXPECT_FALSE(e.records[0].trace.pose.empty()) << "within map_episodes: its trajectory";
  EXPECT_FALSE(e.records[1].trace.pose.empty()) << "a crash: its trajectory";
  EXPECT_EQ(e.stats.episodes, 2);
  EXPECT_EQ(e.stats.crashes, 1);
  EXPECT_EQ(e.stats.moving_successes, 1);
  EXPECT_EQ(m.evaluations[1].run_id, folder.merged);
  EXPECT_TRUE(m.evaluations[1].records.empty());
  EXPECT_TRUE(e.map_svg.empty()) << "file names are report_figures' to fill in";
}

TEST(ReportModel, ResultsTablesHoldOneRowAnEvaluationWithItsTrainingSeed) {
  const ReportModel m = SmallRunsFolder().gather();
  ASSERT_EQ(m.results.size(), 2u);
  EXPECT_EQ(m.results[0].world, "stage1");
  ASSERT_EQ(m.results[0].table.rows.size(), 1u);
  const std::vector<std::string>& row = m.results[0].table.rows[0];
  ASSERT_EQ(row.size(), m.results[0].table.header.size());
  EXPECT_EQ(row[0], "curl_depth");
  EXPECT_EQ(row[2], "5") << "the agent's rl_train seed";
  EXPECT_EQ(row[3], "last (step 40)");
  EXPECT_EQ(row[4], "2");
  EXPECT_EQ(row[5], "1");
  EXPECT_EQ(row[6], "1");
  EXPECT_EQ(row[8], "1") << "moving successes";
  EXPECT_EQ(row.back(), "");
  const std::vector<std::string>& baseline = m.results[1].table.rows.at(0);
  EXPECT_EQ(baseline[2], "-");
  EXPECT_EQ(baseline.back(), "baseline, no training; no episodes");
}

TEST(ReportModel, ProblemsNameUnfinishedRunsAndMissingFiles) {
  const SmallRunsFolder folder;
  const ReportModel m = folder.gather();
  EXPECT_TRUE(contains(m.problems, "collect run #" + std::to_string(folder.failed))) << ::testing::PrintToString(m.problems);
  EXPECT_TRUE(contains(m.problems, "evaluate run #" + std::to_string(folder.merged) + " ")) << ::testing::PrintToString(m.problems);
  EXPECT_FALSE(contains(m.problems, "evaluate run #" + std::to_string(folder.shard) + " "));
  EXPECT_FALSE(contains(m.problems, "/somewhere/else"));
}

TEST(ReportModel, CurvesDepthAndRunsComeFromTheRegistry) {
  const SmallRunsFolder folder;
  const ReportModel m = folder.gather();
  ASSERT_EQ(m.curves.size(), 1u);
  EXPECT_EQ(m.curves[0].world, "stage1");
  ASSERT_EQ(m.curves[0].agents.size(), 1u);
  const AgentCurve& c = m.curves[0].agents[0];
  EXPECT_EQ(c.label, "curl_depth");
  EXPECT_EQ(c.seed, "5");
  ASSERT_EQ(c.train_return.size(), 2u);
  EXPECT_EQ(c.train_return[0].step, 10);
  EXPECT_EQ(c.train_return[1].value, 0.5);
  ASSERT_EQ(c.eval_mean_return.size(), 1u);
  EXPECT_EQ(m.curves[0].eval_episodes, (std::vector<int64_t>{3}));

  ASSERT_EQ(m.depth.rows.size(), 1u);
  const std::vector<std::string>& d = m.depth.rows[0];
  EXPECT_EQ(d[0], "#" + std::to_string(folder.depth));
  EXPECT_EQ(d[2], "model");
  EXPECT_EQ(d[5], "0.123");
  EXPECT_EQ(d.back(), "0.750");

  EXPECT_EQ(m.runs.rows.size(), 6u) << "every run of the folder, not the one elsewhere";
  EXPECT_EQ(m.configurations.size(), m.runs.rows.size());
  EXPECT_NE(m.scale.find("Profile: unit."), std::string::npos) << m.scale;
  EXPECT_NE(m.scale.find("Training steps per agent: 40 decisions"), std::string::npos) << m.scale;
  EXPECT_NE(m.scale.find("evaluation episodes per method and world: 2 "), std::string::npos) << m.scale;
}

TEST(ReportModel, EvaluationLabelsSayWhatTheAgentTrainedOnAndWhatItFlew) {
  EXPECT_EQ(evaluation_label("depth_cuprl", "predicted depth"), "depth_cuprl");
  EXPECT_EQ(evaluation_label("depth_cuprl", "ground-truth depth"), "depth_cuprl_groundtruth");
  EXPECT_EQ(evaluation_label("depth_cuprl", "ground-truth depth, sampled actions"), "depth_cuprl_groundtruth");
  EXPECT_EQ(evaluation_label("depth_cuprl", "ground-truth depth, trained on predicted depth"), "depth_cuprl_on_groundtruth");
  EXPECT_EQ(evaluation_label("curl_depth", "predicted depth, trained on ground-truth depth, sampled actions"),
            "curl_depth_groundtruth_on_predicted");
  EXPECT_EQ(evaluation_label("random", "none"), "random");
}
