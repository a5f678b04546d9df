// A run kept as result parts: the report of the parts present, the missing ones named, rliable's IQM over
// the seeds the parts hold, and bad part files named by file and field.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "../cli_runner.h"
#include "../input_error.h"
#include "evaluate/eval_summary.h"
#include "evaluate/report_model.h"
#include "evaluate/report_render.h"
#include "evaluate/results_parts.h"

namespace fs = std::filesystem;
using namespace dcuprl;
using nlohmann::json;

namespace {

void write(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path) << text;
}

// An evaluation summary of `moving` moving successes (and as many successes) out of 10 episodes.
json summary(const std::string& policy, const std::string& input, int moving, const json& training) {
  EvalStats s;
  s.episodes = 10, s.successes = moving, s.moving_successes = moving, s.crashes = 10 - moving;
  s.success_rate = s.moving_success_rate = moving / 10.0, s.crash_rate = 1 - s.success_rate;
  s.mean_path_m = moving, s.mean_speed_m_s = 0.1;
  return json{{"format", kEvalSummaryFormat}, {"version", 1}, {"policy", policy}, {"input", input}, {"world", "stage1"},
              {"agent", "a"}, {"checkpoint", "best (step 3000)"}, {"seed", 7}, {"training", training}, {"stats", stats_json(s)}};
}

// Part `part` of a two-part plan (stage1 seeds 1 and 2, then 3): depth_cuprl of each seed with `moving`
// moving successes and its learning curve, and a random baseline with the first seed.
void write_part(const fs::path& dir, int part, const std::vector<std::pair<int, int>>& seeds_moving) {
  json agents = json::object(), evaluations = json::array();
  json jobs_s = {{"depth_finetune", 50.0}};  // shared by the parts: in every manifest
  for (const auto& [seed, moving] : seeds_moving) {
    const std::string name = seed == 1 ? "depth_cuprl" : "depth_cuprl_seed" + std::to_string(seed);
    jobs_s["rl_train_stage1_" + name] = 100.0 * seed;
    const json training{{"method", "depth_cuprl"}, {"depth_source", "model"}, {"world", "stage1"}, {"seed", seed}, {"step", 3000}};
    write(dir / "eval/stage1" / name / "summary.json", summary("depth_cuprl", "predicted depth", moving, training).dump());
    write(dir / "rl/stage1" / name / "eval.csv", "step,eval_mean_return,eval_best_return,eval_successes,eval_episodes,"
          "train_mean_return,train_episodes\n1000,0.5,1,4,20,0.1,3\n2000,0.7,1," + std::to_string(2 * moving) + ",20,0.2,3\n");
    write(dir / "rl/stage1" / name / "episodes.csv", "step,episode,return,steps,crashed,path_length_m\n400,0,0.25,40,1,2\n");
    agents["stage1/" + name] = {{"method", "depth_cuprl"}, {"depth_source", "model"}, {"seed", seed}, {"world", "stage1"}};
    evaluations.push_back("stage1/" + name);
  }
  if (part == 1) {
    write(dir / "eval/stage1/random/summary.json", summary("random", "none", 0, json()).dump());
    evaluations.push_back("stage1/random");
  }
  const json manifest{{"format", kResultsPartFormat}, {"version", 1}, {"profile", "compare"}, {"part", part},
                      {"plan", json::array({{{"stage1", {1, 2}}}, {{"stage1", {3}}}})}, {"revision", "abc123"},
                      {"machine", "a CPU, 2 cores, 24 GiB"}, {"started", "2026-12-23T00:00:00Z"},
                      {"finished", "2026-12-23T02:00:00Z"}, {"wall_s", 7200.0}, {"job_s", 7000.0}, {"jobs_s", jobs_s}, {"depth_model_sha256", "d1"},
                      {"agents", agents}, {"evaluations", evaluations}};
  write(dir / "manifest.json", manifest.dump());
  write(dir / "depth/eval.txt", "predictor pixels     scaling   AbsRel    SqRel     RMSE  RMSE log  d<1.25 d<1.25^2 d<1.25^3\n"
        "model     all_valid  metric    0.0982   0.0638   0.3244    0.1293   0.946    0.980    0.991\n"
        "800 frames; agent observation (100 x 100 uint8, metric scale) mean abs error 8.51\n");
}

const std::vector<std::string>* row_of(const ReportTable& t, const std::string& first) {
  for (const auto& r : t.rows) {
    if (!r.empty() && r[0] == first) return &r;
  }
  return nullptr;
}

}  // namespace

TEST(ResultsParts, AMissingPartIsNamedAndThePresentOnesReported) {
  const fs::path dir = dcuprl::testing::fresh_dir("parts_missing");
  write_part(dir / "part1", 1, {{1, 9}, {2, 5}});
  const ReportModel m = gather_parts({(dir / "part1").string()});
  ASSERT_EQ(m.problems.size(), 1u);
  EXPECT_NE(m.problems[0].find("part 2 of 2 (stage1 seed 3) is missing"), std::string::npos) << m.problems[0];
  ASSERT_EQ(m.results.size(), 1u);
  EXPECT_EQ(m.results[0].table.rows.size(), 3u);  // two agents and the baseline
  EXPECT_NE(m.scale.find("Parts present: 1 of 2"), std::string::npos) << m.scale;
  ASSERT_EQ(m.runs.rows.size(), 1u);
  EXPECT_EQ(m.runs.rows[0][6], "2.00 h");
}

TEST(ResultsParts, APartResumedInALaterSittingSaysSo) {
  const fs::path dir = dcuprl::testing::fresh_dir("parts_sittings");
  write_part(dir / "part1", 1, {{1, 9}, {2, 5}});
  json m = json::parse(dcuprl::testing::read_text((dir / "part1/manifest.json").string()));
  m["sittings"] = json::array({{{"started", "2026-12-23T00:00:00Z"}, {"finished", "2026-12-23T00:30:00Z"}},
                               {{"started", "2026-12-24T01:30:00Z"}, {"finished", "2026-12-24T03:00:00Z"}}});
  m["finished"] = "2026-12-24T03:00:00Z";
  m["wall_s"] = 7200.0;
  write(dir / "part1/manifest.json", m.dump());
  const ReportModel r = gather_parts({(dir / "part1").string()});
  ASSERT_EQ(r.runs.rows.size(), 1u);
  EXPECT_EQ(r.runs.rows[0][6], "2.00 h in 2 sittings");  // the sum, not the 27 h from the first start to the end
}

TEST(ResultsParts, SeedsOfAllPartsMeetInOneGroup) {
  const fs::path dir = dcuprl::testing::fresh_dir("parts_all");
  write_part(dir / "part1", 1, {{1, 9}, {2, 5}});
  write_part(dir / "part2", 2, {{3, 7}});
  const ReportModel m = gather_parts({(dir / "part2").string(), (dir / "part1").string()});  // any order
  EXPECT_TRUE(m.problems.empty());
  ASSERT_EQ(m.over_seeds.size(), 1u);
  const std::vector<std::string>* row = row_of(m.over_seeds[0].table, "depth_cuprl");
  ASSERT_NE(row, nullptr);
  // Three seeds: no cut, the IQM is the mean of 90, 50 and 70 % moving success.
  bool found = false;
  for (const SeedGroup& g : m.over_seeds[0].groups) {
    if (g.label != "depth_cuprl") continue;
    found = true;
    EXPECT_EQ(g.seeds.size(), 3u);
    EXPECT_NEAR(g.moving_success.estimate, 0.7, 1e-12);
  }
  EXPECT_TRUE(found);
  // The learning curves: eval_successes of each seed's eval.csv, 3 seeds in the band.
  ASSERT_EQ(m.curves.size(), 1u);
  EXPECT_EQ(m.curves[0].agents.size(), 3u);
  ASSERT_FALSE(m.over_seeds[0].curves.empty());
  EXPECT_EQ(m.over_seeds[0].curves[0].band.steps, (std::vector<int64_t>{1000, 2000}));
  EXPECT_NE(render_markdown(m).find("The paper's Table I"), std::string::npos);
}

TEST(ResultsParts, JobTimesSpanTheSeedsAndCountASharedJobOnce) {
  const fs::path dir = dcuprl::testing::fresh_dir("parts_job_times");
  write_part(dir / "part1", 1, {{1, 9}, {2, 5}});
  write_part(dir / "part2", 2, {{3, 7}});
  const ReportModel m = gather_parts({(dir / "part1").string(), (dir / "part2").string()});
  ASSERT_EQ(m.job_times.rows.size(), 2u);
  // The depth job first (stage order), once although both manifests list it.
  EXPECT_EQ(m.job_times.rows[0], (std::vector<std::string>{"depth_finetune", "1", "50", "50", "50", "50"}));
  // Seeds 1, 2 and 3 at 100, 200 and 300 s in one row.
  EXPECT_EQ(m.job_times.rows[1], (std::vector<std::string>{"rl_train_stage1_depth_cuprl", "3", "200", "100", "300", "600"}));
  EXPECT_NE(render_markdown(m).find("### Time per job"), std::string::npos);
}

TEST(ResultsParts, TheDepthModelsHeldOutMetricsOnceAModel) {
  const fs::path dir = dcuprl::testing::fresh_dir("parts_depth");
  write_part(dir / "part1", 1, {{1, 9}, {2, 5}});
  write_part(dir / "part2", 2, {{3, 7}});  // the same depth model (sha256 d1)
  const ReportModel m = gather_parts({(dir / "part1").string(), (dir / "part2").string()});
  ASSERT_EQ(m.depth.rows.size(), 1u);
  EXPECT_EQ(m.depth.rows[0], (std::vector<std::string>{"part 1", "held-out", "model", "all_valid", "metric", "0.098", "0.064", "0.324",
                                                        "0.129", "0.946", "0.980", "0.991"}));
  ASSERT_EQ(m.depth_notes.size(), 1u);
  EXPECT_EQ(m.depth_notes[0].rfind("part 1: 800 frames;", 0), 0u) << m.depth_notes[0];
}

// A lever's run (the workflow's `set`): its settings in the report's header, and parts with other settings
// are not its parts.
TEST(ResultsParts, TheSettingsOnTopOfTheProfileAreNamedAndMustAgree) {
  const fs::path dir = dcuprl::testing::fresh_dir("parts_rl_set");
  write_part(dir / "part1", 1, {{1, 9}, {2, 5}});
  write_part(dir / "part2", 2, {{3, 7}});
  const auto set_rl_set = [&](const std::string& part, const json& rl_set) {
    json m = json::parse(std::ifstream(dir / part / "manifest.json"));
    m["rl_set"] = rl_set;
    write(dir / part / "manifest.json", m.dump());
  };
  set_rl_set("part1", {"rl.critic_layernorm=true", "rl.reset_every=4000"});
  set_rl_set("part2", {"rl.critic_layernorm=true", "rl.reset_every=4000"});
  const ReportModel m = gather_parts({(dir / "part1").string(), (dir / "part2").string()});
  EXPECT_NE(m.scale.find("On top of the profile, every agent's rl_train: rl.critic_layernorm=true, rl.reset_every=4000."),
            std::string::npos) << m.scale;
  set_rl_set("part2", json::array());
  const std::string message = dcuprl::testing::input_error_of([&] { gather_parts({(dir / "part1").string(), (dir / "part2").string()}); });
  EXPECT_NE(message.find("part2/manifest.json: rl_set: not the settings of"), std::string::npos) << message;
}

TEST(ResultsParts, BadPartFilesAreNamed) {
  const fs::path dir = dcuprl::testing::fresh_dir("parts_bad");
  write_part(dir / "part1", 1, {{1, 9}, {2, 5}});
  write_part(dir / "again", 1, {{1, 9}, {2, 5}});
  std::string msg = dcuprl::testing::input_error_of([&] { gather_parts({(dir / "part1").string(), (dir / "again").string()}); });
  EXPECT_NE(msg.find("part 1 given twice"), std::string::npos) << msg;
  write(dir / "part1/eval/stage1/depth_cuprl_seed2/summary.json", R"({"format":"dcuprl.eval_summary","version":1,"policy":"x"})");
  msg = dcuprl::testing::input_error_of([&] { gather_parts({(dir / "part1").string()}); });
  EXPECT_NE(msg.find("depth_cuprl_seed2/summary.json: input"), std::string::npos) << msg;
  write(dir / "part1/manifest.json", R"({"format":"dcuprl.results_part","version":1,"profile":"compare"})");
  msg = dcuprl::testing::input_error_of([&] { gather_parts({(dir / "part1").string()}); });
  EXPECT_NE(msg.find("manifest.json: part: missing"), std::string::npos) << msg;
}
