// The report's model: what gather_report reads from a small registry and its episode files.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "../cli_runner.h"
#include "episode_record.h"
#include "core/registry.h"
#include "evaluate/episodes_file.h"
#include "evaluate/report.h"
#include "evaluate/report_model.h"
#include "evaluate/report_render.h"
#include "evaluate/report_seeds.h"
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
    for (auto [key, value] : {std::pair<const char*, double>{"pose_snippets", 18}, {"pose_stride", 4}, {"pose_ate_mean", 0.01234},
                              {"pose_ate_std", 0.005}, {"pose_re_deg_mean", 0.5678}, {"pose_re_deg_std", 0.25}}) {
      reg.add_metric(depth, 0, key, value);
    }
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

// A runs folder as the workflow leaves it with three training seeds on stage1: depth_cuprl and curl_depth
// (folders <agent>, <agent>_seed2, <agent>_seed3), curl_rgb of one seed, a baseline, and an evaluation of
// an agent the registry does not know. Every evaluation has 4 episodes of 10 steps (dt 0.2 s).
struct SeedRunsFolder {
  struct Episode {
    bool success;
    double path_m;
  };
  std::string dir, registry_path;
  int64_t orphan = 0;

  SeedRunsFolder() : dir(dcuprl::testing::fresh_dir("report_seeds")), registry_path(dir + "/registry.sqlite") {
    Registry reg(registry_path);
    const Episode moving{true, 12}, short_success{true, 3}, crash{false, 2};
    // depth_cuprl: success 3/4, 2/4, 4/4; moving success 2/4, 1/4, 4/4; mean path 7.25, 4.75, 12 m.
    agent(reg, "depth_cuprl", "depth_cuprl", 1, {{10, 0}, {20, 1}});
    agent(reg, "depth_cuprl_seed2", "depth_cuprl", 2, {{10, 0}, {20, 2}});
    agent(reg, "depth_cuprl_seed3", "depth_cuprl", 3, {{10, 0}, {20, 4}, {30, 4}});
    evaluation(reg, "depth_cuprl", "depth_cuprl", "depth_cuprl", {moving, moving, short_success, crash});
    evaluation(reg, "depth_cuprl_seed2", "depth_cuprl", "depth_cuprl_seed2", {moving, short_success, crash, crash});
    evaluation(reg, "depth_cuprl_seed3", "depth_cuprl", "depth_cuprl_seed3", {moving, moving, moving, moving});
    // curl_depth: (moving) success 0/4, 1/4, 2/4; mean path 2, 4.5, 7 m.
    for (int seed : {1, 2, 3}) {
      const std::string name = seed == 1 ? "curl_depth" : "curl_depth_seed" + std::to_string(seed);
      agent(reg, name, "curl_depth", seed, {});
      std::vector<Episode> episodes(4, crash);
      for (int k = 1; k < seed; ++k) episodes[static_cast<size_t>(k)] = moving;
      evaluation(reg, name, "curl_depth", name, episodes);
    }
    agent(reg, "curl_rgb", "curl_rgb", 1, {});
    evaluation(reg, "curl_rgb", "curl_rgb", "curl_rgb", {moving, crash, crash, crash}, "RGB");
    evaluation(reg, "circle", "circle", "", {moving, moving, moving, moving}, "none");
    orphan = evaluation(reg, "depth_cuprl_elsewhere", "depth_cuprl", "not_registered", {crash, crash, crash, crash});
  }

  void agent(Registry& reg, const std::string& name, const std::string& method, int seed,
             const std::vector<std::pair<int64_t, int>>& eval_successes) const {
    const int64_t id = reg.start_run("rl_train", dir + "/rl/stage1/" + name,
                                     R"j({"rl":{"steps":30,"eval_episodes":4},"run":{"method":")j" + method +
                                         R"j(","world":"stage1","depth_source":"model","seed":)j" + std::to_string(seed) + "}}",
                                     false);
    for (const auto& [step, successes] : eval_successes) reg.add_metric(id, step, "eval_successes", successes);
    reg.finish_run(id, "finished");
  }

  int64_t evaluation(Registry& reg, const std::string& name, const std::string& policy, const std::string& agent_folder,
                     const std::vector<Episode>& episodes, const std::string& input = "predicted depth") const {
    EpisodesHeader header;
    header.world = "stage1";
    header.policy = policy;
    header.input = input;
    header.max_steps = 10;
    header.episodes_total = static_cast<int64_t>(episodes.size());
    header.dt_s = 0.2;
    std::vector<EpisodeRecord> records;
    std::vector<EpisodeRow> rows;
    for (size_t k = 0; k < episodes.size(); ++k) {
      records.push_back(make_record(static_cast<int64_t>(k), 10, !episodes[k].success));
      records.back().outcome.path_length_m = episodes[k].path_m;
      rows.push_back({static_cast<int64_t>(k), 100 + static_cast<int64_t>(k), 10, episodes[k].success, !episodes[k].success, 0.1,
                      episodes[k].path_m, 1.0});
    }
    const std::string folder = dir + "/eval/stage1/" + name;
    std::filesystem::create_directories(folder);
    write_episodes(folder + "/episodes.h5", header, records);
    const std::string agent = agent_folder.empty() ? "" : dir + "/rl/stage1/" + agent_folder;
    const int64_t id = reg.start_run("evaluate", folder,
                                     R"j({"run":{"policy":")j" + policy + R"j(","world":"stage1","input":")j" + input +
                                         R"j(","agent":")j" + agent + R"j(","shard":"0/1"}})j",
                                     false);
    reg.add_file_artifact(id, "episodes", folder + "/episodes.h5");
    reg.add_episodes(id, rows);
    reg.finish_run(id, "finished");
    return id;
  }

  ReportModel gather() const {
    ReportRequest request;
    request.runs_dir = dir;
    request.out = dir + "/report";
    request.registry_path = registry_path;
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
  ASSERT_EQ(m.depth_notes.size(), 1u);
  EXPECT_NE(m.depth_notes[0].find("over 18 5-frame snippets, frames 4 apart"), std::string::npos) << m.depth_notes[0];
  EXPECT_NE(m.depth_notes[0].find("ATE 0.0123 ± 0.0050 m, rotation error 0.568 ± 0.250°"), std::string::npos) << m.depth_notes[0];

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

// Three seeds a method, 3 values an IQM: nothing cut, the mean. The bootstrap interval of the mean of three
// is [smallest, largest]: all three draws land on one seed with probability 1/27 > 2.5%.
TEST(ReportModel, OverSeedsRowsHoldTheIqmOfEverySeedsEvaluation) {
  const SeedRunsFolder folder;
  const ReportModel m = folder.gather();
  EXPECT_TRUE(m.problems.empty()) << ::testing::PrintToString(m.problems);
  ASSERT_EQ(m.results.size(), 1u);
  EXPECT_EQ(m.results[0].table.rows.size(), 9u) << "every evaluation keeps its own row";
  ASSERT_EQ(m.over_seeds.size(), 1u);
  const WorldSeeds& w = m.over_seeds[0];
  EXPECT_EQ(w.world, "stage1");
  ASSERT_EQ(w.groups.size(), 3u) << "depth_cuprl, curl_depth, curl_rgb; the baseline has no training seed";
  EXPECT_EQ(w.groups[0].label, "depth_cuprl");
  EXPECT_EQ(w.groups[2].label, "curl_rgb");
  ASSERT_EQ(w.groups[0].seeds.size(), 3u);
  EXPECT_EQ(w.groups[0].seeds[1].seed, "2") << "from the rl_train run's run.seed";
  EXPECT_DOUBLE_EQ(w.groups[0].moving_success.estimate, (0.5 + 0.25 + 1.0) / 3);
  EXPECT_DOUBLE_EQ(w.groups[0].moving_success.ci.lo, 0.25);
  EXPECT_DOUBLE_EQ(w.groups[0].moving_success.ci.hi, 1.0);
  EXPECT_DOUBLE_EQ(w.groups[0].path_m.estimate, (7.25 + 4.75 + 12) / 3);

  ASSERT_EQ(w.table.rows.size(), 2u) << "curl_rgb has one seed";
  ASSERT_EQ(w.table.rows[0].size(), w.table.header.size());
  // Speed: path / (10 steps x 0.2 s).
  EXPECT_EQ(w.table.rows[0], (std::vector<std::string>{"depth_cuprl", "predicted depth", "3", "75.0 [50.0, 100.0]", "58.3 [25.0, 100.0]",
                                                        "4.000 [2.375, 6.000]", "8.00 [4.75, 12.00]", "1: 50.0, 2: 25.0, 3: 100.0", "-"}));
  // P(depth_cuprl > curl_depth): {0.5, 0.25, 1} against {0, 0.25, 0.5}: 2.5 + 1.5 + 3 of 9 pairs = 0.78.
  // Enumerating the 27 x 27 resamples: below 1/3 with probability 0.010, at most 1/3 with 0.038, 1 with 0.14.
  EXPECT_EQ(w.table.rows[1], (std::vector<std::string>{"curl_depth", "predicted depth", "3", "25.0 [0.0, 50.0]", "25.0 [0.0, 50.0]",
                                                        "2.250 [1.000, 3.500]", "4.50 [2.00, 7.00]", "1: 0.0, 2: 25.0, 3: 50.0",
                                                        "0.78 [0.33, 1.00]"}));
  EXPECT_TRUE(contains(w.notes, "curl_rgb (RGB): one training seed (1)")) << ::testing::PrintToString(w.notes);
  EXPECT_TRUE(contains(w.notes, "evaluate run #" + std::to_string(folder.orphan) + "): its agent has no rl_train run"));

  // The periodic evaluation's success over seeds, at the steps all three have.
  ASSERT_EQ(w.curves.size(), 1u);
  EXPECT_EQ(w.curves[0].label, "depth_cuprl");
  EXPECT_EQ(w.curves[0].band.steps, (std::vector<int64_t>{10, 20}));
  EXPECT_EQ(w.curves[0].band.iqm[0].estimate, 0.0);
  EXPECT_DOUBLE_EQ(w.curves[0].band.iqm[1].estimate, (0.25 + 0.5 + 1.0) / 3);
  EXPECT_DOUBLE_EQ(w.curves[0].band.iqm[1].ci.lo, 0.25);

  const std::string md = render_markdown(m), html = render_html(m);
  EXPECT_NE(md.find("## Over training seeds (rliable) on stage1"), std::string::npos);
  EXPECT_NE(md.find("| depth_cuprl | predicted depth | 3 | 75.0 [50.0, 100.0] | 58.3 [25.0, 100.0] |"), std::string::npos) << md;
  EXPECT_NE(md.find("bootstrap seed " + std::to_string(kReportBootstrapSeed)), std::string::npos);
  EXPECT_NE(html.find("<h2>Over training seeds (rliable) on stage1</h2>"), std::string::npos);
  EXPECT_NE(html.find("<td>0.78 [0.33, 1.00]</td>"), std::string::npos);
}

TEST(ReportModel, ResultsJsonHoldsEveryGroupsSeedsAndAggregates) {
  const ReportModel m = SeedRunsFolder().gather();
  const nlohmann::json j = nlohmann::json::parse(results_json(m));
  EXPECT_EQ(j["revision"], m.revision);
  EXPECT_EQ(j["runs_dir"], m.runs_dir);
  EXPECT_EQ(j["written_at"], m.written_at);
  EXPECT_EQ(j["statistics"]["seed"], kReportBootstrapSeed);
  EXPECT_EQ(j["statistics"]["replicates"], kBootstrapReplicates);
  EXPECT_EQ(j["statistics"]["confidence"], 0.95);
  ASSERT_EQ(j["worlds"].size(), 1u);
  const nlohmann::json& w = j["worlds"][0];
  EXPECT_EQ(w["world"], "stage1");
  ASSERT_EQ(w["groups"].size(), 3u);
  const nlohmann::json& d = w["groups"][0];
  EXPECT_EQ(d["label"], "depth_cuprl");
  EXPECT_EQ(d["input"], "predicted depth");
  EXPECT_EQ(d["seeds"], 3);
  ASSERT_EQ(d["per_seed"].size(), 3u);
  EXPECT_EQ(d["per_seed"][2]["seed"], 3) << "a number, as the configuration holds it";
  EXPECT_EQ(d["per_seed"][2]["episodes"], 4);
  EXPECT_EQ(d["per_seed"][1]["moving_success_rate"], 0.25);
  EXPECT_EQ(d["per_seed"][0]["success_rate"], 0.75);
  EXPECT_EQ(d["per_seed"][0]["mean_path_m"], 7.25);
  EXPECT_DOUBLE_EQ(d["iqm"]["moving_success_rate"]["estimate"].get<double>(), 1.75 / 3);
  EXPECT_DOUBLE_EQ(d["iqm"]["moving_success_rate"]["lo"].get<double>(), 0.25);
  EXPECT_DOUBLE_EQ(d["iqm"]["moving_success_rate"]["hi"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(d["iqm"]["success_rate"]["estimate"].get<double>(), 0.75);
  EXPECT_TRUE(d["probability_of_improvement"].is_null());
  const nlohmann::json& c = w["groups"][1];
  EXPECT_EQ(c["label"], "curl_depth");
  EXPECT_DOUBLE_EQ(c["probability_of_improvement"]["estimate"].get<double>(), 7.0 / 9);
  EXPECT_DOUBLE_EQ(c["probability_of_improvement"]["lo"].get<double>(), 1.0 / 3);
  EXPECT_DOUBLE_EQ(c["probability_of_improvement"]["hi"].get<double>(), 1.0);
  EXPECT_EQ(c["probability_of_improvement"]["x"], "depth_cuprl");
  EXPECT_EQ(w["groups"][2]["seeds"], 1);
  EXPECT_TRUE(w["groups"][2]["iqm"].is_null()) << "one seed: no statistics over seeds";
  ASSERT_EQ(w["learning_curves"].size(), 1u);
  EXPECT_EQ(w["learning_curves"][0]["steps"], (std::vector<int64_t>{10, 20}));
  EXPECT_EQ(w["learning_curves"][0]["seeds"], (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(w["notes"].size(), 2u);
}

TEST(ReportModel, OneSeedAMethodGivesNoOverSeedsSection) {
  const ReportModel m = SmallRunsFolder().gather();
  ASSERT_EQ(m.over_seeds.size(), 1u);
  ASSERT_EQ(m.over_seeds[0].groups.size(), 1u);
  EXPECT_EQ(m.over_seeds[0].groups[0].seeds.size(), 1u);
  EXPECT_TRUE(m.over_seeds[0].table.rows.empty());
  EXPECT_TRUE(m.over_seeds[0].curves.empty());
  for (const std::string& text : {render_markdown(m), render_html(m)}) {
    EXPECT_EQ(text.find("Over training seeds"), std::string::npos);
    EXPECT_EQ(text.find("results.json"), std::string::npos);
  }
  EXPECT_TRUE(nlohmann::json::parse(results_json(m))["worlds"][0]["groups"][0]["iqm"].is_null());
}
