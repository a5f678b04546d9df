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
