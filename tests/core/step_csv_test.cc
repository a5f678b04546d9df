// Step-keyed CSV logs on resume: rows after the checkpoint go, the header is the current one.
#include "core/step_csv.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

using namespace dcuprl;

namespace {
std::string read_all(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
}  // namespace

TEST(StepCsv, KeepsRowsThroughTheCheckpointAndTheNewHeader) {
  const std::string dir = std::filesystem::temp_directory_path() / "dcuprl_step_csv";
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/log.csv";
  std::filesystem::remove(path);
  keep_csv_rows_through(path, "step,a,b", 0);
  EXPECT_EQ(read_all(path), "step,a,b\n");
  std::ofstream(path) << "step,a\n10,1\n20,2\n30,3\n";
  keep_csv_rows_through(path, "step,a,b", 20);
  EXPECT_EQ(read_all(path), "step,a,b\n10,1\n20,2\n");
  std::ofstream(path) << "step,a\nbad,row\n";
  EXPECT_THROW(keep_csv_rows_through(path, "step,a", 5), std::exception);
}
