// The registry in records mode (a network file system's): every process's writes in a file of its own,
// read back through the view and folded into the registry file once however often the fold runs.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "core/file_system_kind.h"
#include "core/registry.h"
#include "core/registry_records.h"

using namespace dcuprl;
namespace fs = std::filesystem;

namespace {

// A fresh folder for one test's registry, and records mode for the test's duration.
class RecordsMode : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) / ("records_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    setenv("DCUPRL_REGISTRY_MODE", "records", 1);
  }
  void TearDown() override { unsetenv("DCUPRL_REGISTRY_MODE"); }
  std::string path() const { return (dir_ / "registry.sqlite").string(); }
  std::vector<RecordFile> files() const { return list_record_files(registry_records_dir(path())); }
  int64_t count(const std::string& table) {
    Registry reg(path());
    return std::stoll(reg.query("SELECT count(*) FROM " + table + ";")[0][0]);
  }
  fs::path dir_;
};

// The rows of the registry file itself, read as the file (never through the records).
int64_t rows_in_file(const std::string& path, const std::string& table) {
  unsetenv("DCUPRL_REGISTRY_MODE");
  fs::path copy = path + ".copy";
  fs::copy_file(path, copy, fs::copy_options::overwrite_existing);
  int64_t n;
  {
    Registry direct(copy.string());
    n = std::stoll(direct.query("SELECT count(*) FROM " + table + ";")[0][0]);
  }
  fs::remove(copy);
  setenv("DCUPRL_REGISTRY_MODE", "records", 1);
  return n;
}

}  // namespace

TEST_F(RecordsMode, EachProcessWritesItsOwnFileAndReadersSeeThemAll) {
  {
    Registry a(path());
    EXPECT_EQ(a.mode(), RegistryMode::records);
    const int64_t id = a.start_run("collect", "runs/a.h5", "{}", false);
    a.add_metric(id, 3, "frames", 300);
    a.add_artifact(id, {"sequences", "runs/a.h5", "aa", 10});
    a.finish_run(id, "finished");
  }
  {
    Registry b(path());
    const int64_t id = b.start_run("depth_pretrain", "runs/d.pt", "{}", false);
    b.add_input(id, b.run_of_artifact("runs/a.h5"), "runs/a.h5", "aa");
    b.add_episodes(id, {{0, 11, 500, true, false, 1.5, 12.0, 0.7}, {1, 12, 40, false, true, -3.0, 1.0, 0.2}});
    b.add_depth_metrics(id, {"runs/h.h5", "model", "all", "median", 0.1, 0.2, 0.3, 0.4, 0.9, 0.95, 1.0 / 3.0});
    b.finish_run(id, "finished");
  }
  EXPECT_FALSE(fs::exists(path())) << "records mode never writes the registry file itself";
  ASSERT_EQ(files().size(), 2u);
  EXPECT_TRUE(files()[0].complete && files()[1].complete) << "renamed when their registries closed";
  Registry reader(path());
  ASSERT_EQ(reader.runs().size(), 2u);
  const RunRecord collect = reader.runs("collect").at(0), depth = reader.runs("depth_pretrain").at(0);
  EXPECT_EQ(collect.status, "finished");
  EXPECT_EQ(reader.metric_series(collect.id, "frames").at(0).value, 300);
  EXPECT_EQ(reader.run_of_artifact("runs/a.h5"), collect.id);
  EXPECT_EQ(reader.query("SELECT input_run_id FROM run_inputs;")[0][0], std::to_string(collect.id))
      << "the input is found again by its path";
  const std::vector<EpisodeRow> episodes = reader.episodes(depth.id);
  ASSERT_EQ(episodes.size(), 2u);
  EXPECT_TRUE(episodes[1].crashed);
  EXPECT_EQ(episodes[1].episode_return, -3.0);
  EXPECT_EQ(reader.depth_metrics(depth.id).at(0).a3, 1.0 / 3.0) << "doubles travel exactly";
}

TEST_F(RecordsMode, FoldingTwiceAddsNothingAndTheFileHoldsEveryRecord) {
  {
    Registry a(path());
    const int64_t id = a.start_run("rl_train", "runs/agent", "{}", false);
    for (int k = 0; k < 5; ++k) a.add_metric(id, k, "train_return", k * 0.5);
    a.finish_run(id, "finished");
  }
  {
    Registry folder(path());
    EXPECT_EQ(folder.unfolded_lines(), 8) << "header, start, five metrics, finish";
    const FoldSummary s = folder.fold_into_file();
    EXPECT_EQ(s.lines_folded, 8);
    EXPECT_EQ(s.runs, 1);
  }
  ASSERT_TRUE(fs::exists(path()));
  {
    Registry again(path());
    EXPECT_EQ(again.unfolded_lines(), 0);
    again.fold_into_file();
  }
  EXPECT_EQ(rows_in_file(path(), "runs"), 1);
  EXPECT_EQ(rows_in_file(path(), "metrics"), 5);
  EXPECT_EQ(count("metrics"), 5) << "the view of file and records together: each once";
  Registry check(path());
  EXPECT_EQ(check.query("PRAGMA integrity_check;")[0][0], "ok");
}

TEST_F(RecordsMode, AKillLeavesItsFinishedLinesAndResumeContinuesTheSameRow) {
  {
    Registry a(path());
    const int64_t id = a.start_run("rl_train", "runs/agent", "{}", false);
    a.add_metric(id, 1000, "eval_successes", 4);
    a.add_metric(id, 2000, "eval_successes", 6);
  }
  // Killed: its file keeps the .partial name, and its last line was cut short.
  const RecordFile f = files().at(0);
  const std::string killed = registry_records_dir(path()) + "/" + f.key + ".jsonl.partial";
  fs::rename(f.path, killed);
  std::ofstream(killed, std::ios::app) << R"({"op":"metric","r":1,"step":3000,"key":"eval_succ)";
  {
    Registry folder(path());  // a fold while the killed run's file is still .partial
    folder.fold_into_file();
  }
  {
    Registry resumed(path());
    const int64_t id = resumed.start_run("rl_train", "runs/agent", "{}", true);
    EXPECT_EQ(resumed.run(id).status, "running");
    resumed.remove_metrics_after(id, 1000);  // from its checkpoint at 1000
    resumed.add_metric(id, 2000, "eval_successes", 7);
    resumed.finish_run(id, "finished");
  }
  Registry reader(path());
  ASSERT_EQ(reader.runs().size(), 1u) << "one row: the resumed run continued it";
  const RunRecord run = reader.runs()[0];
  EXPECT_EQ(run.status, "finished");
  const std::vector<MetricPoint> series = reader.metric_series(run.id, "eval_successes");
  ASSERT_EQ(series.size(), 2u);
  EXPECT_EQ(series[0].value, 4);
  EXPECT_EQ(series[1].value, 7);
  reader.fold_into_file();
  EXPECT_EQ(rows_in_file(path(), "metrics"), 2);
}

TEST_F(RecordsMode, AFoldingProcessesOwnWritesAreFoldedOnce) {
  {
    Registry reg(path());
    const int64_t id = reg.start_run("pipeline", "quick", "{}", false);
    reg.fold_into_file();  // its own lines so far
    reg.add_metric(id, 0, "wall_s", 12.5);
    reg.finish_run(id, "finished");
  }
  Registry reader(path());
  ASSERT_EQ(reader.runs().size(), 1u);
  EXPECT_EQ(reader.runs()[0].status, "finished");
  EXPECT_EQ(reader.metric_series(reader.runs()[0].id, "wall_s").size(), 1u);
  reader.fold_into_file();
  EXPECT_EQ(rows_in_file(path(), "runs"), 1);
  EXPECT_EQ(rows_in_file(path(), "metrics"), 1);
}

TEST_F(RecordsMode, ARegistryWrittenDirectlyIsReadAndExtended) {
  unsetenv("DCUPRL_REGISTRY_MODE");
  {
    Registry direct(path());
    EXPECT_EQ(direct.mode(), RegistryMode::direct) << "a local disk";
    direct.finish_run(direct.start_run("collect", "runs/old.h5", "{}", false), "finished");
  }
  setenv("DCUPRL_REGISTRY_MODE", "records", 1);
  {
    Registry moved(path());
    EXPECT_EQ(moved.runs().size(), 1u);
    moved.finish_run(moved.start_run("collect", "runs/new.h5", "{}", false), "finished");
    moved.fold_into_file();
  }
  unsetenv("DCUPRL_REGISTRY_MODE");
  Registry later(path());
  EXPECT_EQ(later.mode(), RegistryMode::records) << "its record folder exists: recorded that way from now on";
  EXPECT_EQ(later.runs().size(), 2u);
  EXPECT_EQ(later.runs()[0].name, "runs/old.h5");
}

TEST_F(RecordsMode, ALineThatIsNotARecordIsAnErrorNamingTheFileAndLine) {
  {
    Registry a(path());
    a.start_run("collect", "runs/a.h5", "{}", false);
  }
  const RecordFile f = files().at(0);
  std::ofstream(f.path, std::ios::app) << "not json\n";
  try {
    Registry reader(path());
    FAIL() << "read a damaged record file";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(f.path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("line 3"), std::string::npos) << e.what();
  }
}

TEST(FileSystemKind, TheTestFolderIsLocalAndAMissingPathIsItsParentsFileSystem) {
  const FileSystemKind here = file_system_of(::testing::TempDir());
  EXPECT_FALSE(here.network) << here.name;
  EXPECT_EQ(file_system_of(::testing::TempDir() + "/no/such/folder").name, here.name);
  EXPECT_EQ(file_system_of("/proc").name, "0x9FA0") << "procfs: a magic number the table does not name";
}

TEST(RegistryMode, AnUnknownModeIsAnInputError) {
  setenv("DCUPRL_REGISTRY_MODE", "sometimes", 1);
  EXPECT_THROW(choose_registry_mode(::testing::TempDir() + "/r.sqlite"), InputError);
  unsetenv("DCUPRL_REGISTRY_MODE");
}
