#include "core/registry.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/error.h"

using namespace dcuprl;

namespace {
std::string fresh_path(const std::string& name) {
  std::string path = ::testing::TempDir() + "/" + name;
  std::filesystem::remove(path);
  std::filesystem::remove(path + "-wal");
  std::filesystem::remove(path + "-shm");
  return path;
}
}  // namespace

TEST(Registry, CreatesSchemaV1InWalMode) {
  const std::string path = fresh_path("reg_schema.sqlite");
  Registry reg(path);
  EXPECT_EQ(reg.schema_version(), kRegistrySchemaVersion);
  // All tables of the design exist.
  for (const char* table : {"runs", "run_inputs", "metrics", "artifacts", "episodes", "depth_metrics"}) {
    EXPECT_NO_THROW(reg.exec(std::string("SELECT count(*) FROM ") + table + ";")) << table;
  }
}

TEST(Registry, ResumeContinuesTheSameRow) {
  const std::string path = fresh_path("reg_resume.sqlite");
  int64_t first;
  {
    Registry reg(path);
    first = reg.start_run("collect", "runs/a.h5", "{}", false);
    reg.finish_run(first, "interrupted");
    EXPECT_EQ(reg.run(first).status, "interrupted");
  }
  Registry reg(path);  // reopened: the schema is not recreated
  const int64_t resumed = reg.start_run("collect", "runs/a.h5", "{}", true);
  EXPECT_EQ(resumed, first);
  EXPECT_EQ(reg.run(resumed).status, "running");
  const int64_t other = reg.start_run("collect", "runs/a.h5", "{}", false);
  EXPECT_NE(other, first);
  reg.add_artifact(resumed, {"sequences", "runs/a.h5", "abc", 10});
  reg.add_artifact(resumed, {"sequences", "runs/a.h5", "def", 11});  // replaced, not duplicated
  ASSERT_EQ(reg.artifacts(resumed).size(), 1u);
  EXPECT_EQ(reg.artifacts(resumed)[0].sha256, "def");
  EXPECT_EQ(reg.run_of_artifact("runs/a.h5"), resumed);
  EXPECT_EQ(reg.runs("collect").size(), 2u);
}

TEST(Registry, NotADatabaseIsAnInputErrorNamingTheFile) {
  const std::string path = fresh_path("reg_garbage.sqlite");
  std::ofstream(path) << std::string(4096, 'x');
  try {
    Registry reg(path);
    FAIL() << "opened a garbage file";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

TEST(Registry, ARunKilledAfterItsFinalRenameIsSettledFromItsOutput) {
  const std::string path = fresh_path("reg_settle.sqlite");
  const std::string output = ::testing::TempDir() + "/settled.h5";
  std::ofstream(output) << "complete output";
  Registry reg(path);
  EXPECT_EQ(reg.settle_completed_run("collect", output, "sequences", output), 0) << "no row to settle";
  const int64_t id = reg.start_run("collect", output, "{}", false);  // killed: never finished
  EXPECT_EQ(reg.settle_completed_run("collect", output, "sequences", output), id);
  EXPECT_EQ(reg.run(id).status, "finished");
  ASSERT_EQ(reg.artifacts(id).size(), 1u);
  EXPECT_EQ(reg.artifacts(id)[0].kind, "sequences");
  EXPECT_EQ(reg.artifacts(id)[0].bytes, 15);
  // Settling again changes nothing: still one artifact, one finished row.
  reg.settle_completed_run("collect", output, "sequences", output);
  EXPECT_EQ(reg.artifacts(id).size(), 1u);
  EXPECT_EQ(reg.runs("collect").size(), 1u);
}

TEST(Registry, DepthMetricsWithAQuoteInThePathAreStoredAndReadBack) {
  const std::string path = fresh_path("reg_depth_quote.sqlite");
  Registry reg(path);
  const int64_t id = reg.start_run("depth_eval", "runs/o'brien/depth.pt on runs/o'brien/heldout.h5", "{}", false);
  const DepthMetricsRow first{"runs/o'brien/heldout.h5", "model", "all_valid", "median", 0.125, 0.5, 1.75, 0.25, 0.8, 0.9, 0.95};
  DepthMetricsRow second = first;
  second.predictor = "constant";
  second.abs_rel = 1.0 / 3.0;  // full precision, not the nine digits of a formatted SQL literal
  reg.add_depth_metrics(id, first);
  reg.add_depth_metrics(id, second);
  const std::vector<DepthMetricsRow> rows = reg.depth_metrics(id);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].data, "runs/o'brien/heldout.h5");
  EXPECT_EQ(rows[0].predictor, "model");
  EXPECT_EQ(rows[0].split, "all_valid");
  EXPECT_EQ(rows[0].scaling, "median");
  EXPECT_EQ(rows[0].rmse, 1.75);
  EXPECT_EQ(rows[0].a3, 0.95);
  EXPECT_EQ(rows[1].predictor, "constant");
  EXPECT_EQ(rows[1].abs_rel, 1.0 / 3.0);
  EXPECT_TRUE(reg.depth_metrics(id + 1).empty());
}

TEST(Registry, MetricSeriesIsOneKeyOfOneRunInStepOrder) {
  const std::string path = fresh_path("reg_series.sqlite");
  Registry reg(path);
  const int64_t a = reg.start_run("rl_train", "runs/a", "{}", false), b = reg.start_run("rl_train", "runs/b", "{}", false);
  reg.add_metric(a, 30, "train_return", 0.5);
  reg.add_metric(a, 10, "train_return", 0.25);
  reg.add_metric(a, 20, "eval_mean_return", 9.0);
  reg.add_metric(b, 5, "train_return", 7.0);
  const std::vector<MetricPoint> series = reg.metric_series(a, "train_return");
  ASSERT_EQ(series.size(), 2u);
  EXPECT_EQ(series[0].step, 10);
  EXPECT_EQ(series[0].value, 0.25);
  EXPECT_EQ(series[1].step, 30);
  EXPECT_EQ(series[1].value, 0.5);
  EXPECT_TRUE(reg.metric_series(b, "eval_mean_return").empty());
  // A key with a quote is a value like any other, not SQL.
  reg.add_metric(b, 1, "it's", 2.0);
  ASSERT_EQ(reg.metric_series(b, "it's").size(), 1u);
}

TEST(Registry, InputsWithinAStageAreTheMergedShards) {
  const std::string path = fresh_path("reg_merged.sqlite");
  Registry reg(path);
  const int64_t agent = reg.start_run("rl_train", "runs/agent", "{}", false);
  const int64_t shard0 = reg.start_run("evaluate", "runs/eval/shard0", "{}", false);
  const int64_t shard1 = reg.start_run("evaluate", "runs/eval/shard1", "{}", false);
  const int64_t merged = reg.start_run("evaluate", "runs/eval", "{}", false);
  reg.add_input(shard0, agent, "runs/agent", "");
  reg.add_input(shard1, agent, "runs/agent", "");
  reg.add_input(merged, shard1, "runs/eval/shard1/episodes.h5", "");
  reg.add_input(merged, shard0, "runs/eval/shard0/episodes.h5", "");
  reg.add_input(merged, 0, "runs/unknown.h5", "");  // an input no run produced
  EXPECT_EQ(reg.inputs_within_stage("evaluate"), (std::vector<int64_t>{shard0, shard1}));
  EXPECT_TRUE(reg.inputs_within_stage("rl_train").empty()) << "the agent is an input of evaluate runs only";
}

TEST(Registry, RealTextIsSqlitesOwn) {
  const std::string path = fresh_path("reg_real_text.sqlite");
  Registry reg(path);
  const int64_t id = reg.start_run("rl_train", "runs/a", "{}", false);
  const std::vector<double> values = {0.2, 1.0, 0.0, -3.5, 1.0 / 3.0, 123456.789, 1e-7, 2.5e20};
  for (size_t k = 0; k < values.size(); ++k) reg.add_metric(id, static_cast<int64_t>(k), "v", values[k]);
  const auto rows = reg.query("SELECT value FROM metrics WHERE key = 'v' ORDER BY step;");  // SQLite's text
  ASSERT_EQ(rows.size(), values.size());
  for (size_t k = 0; k < values.size(); ++k) EXPECT_EQ(rows[k][0], sqlite_real_text(values[k])) << values[k];
  EXPECT_EQ(sqlite_real_text(0.2), "0.2");
  EXPECT_EQ(sqlite_real_text(1.0), "1.0");
}
