// dataset_inspect, dataset_export and world_check on real collect output.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>

#include "../cli_runner.h"
#include "../motion_sequences.h"
#include "core/h5.h"
#include "core/sequences_io.h"

namespace fs = std::filesystem;
using namespace dcuprl;
using namespace dcuprl::testing;

namespace {

std::string collected(const std::string& dir) {
  const std::string out = dir + "/seq.h5";
  CommandResult r = run_tool("collect", "--world stage1 --sequences 2 --length 6 --seed 1 --out " + out +
                                            " --registry " + dir + "/registry.sqlite");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return out;
}

}  // namespace

TEST(DatasetTools, InspectSummarisesACollectedFile) {
  const std::string dir = fresh_dir("inspect");
  CommandResult r = run_tool("dataset_inspect", collected(dir) + " --full");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("2 sequences, 12 frames"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("world stage1"), std::string::npos) << r.output;
}

TEST(DatasetTools, InspectMotionMeasuresAKnownTranslationAndRotation) {
  const std::string path = fresh_dir("inspect_motion") + "/known.h5";
  // 0.1 m and 0.02 rad a frame at a constant 2 m depth, fx = 16: at stride 4, 0.4 m and 0.08 rad; the
  // rotation moves the image 1.28 px, the translation 3.2 px at the median depth: ratio 0.4.
  write_known_motion(path, {{0.1, 0.02}, {0.1, 0.02}}, 10);
  CommandResult r = run_tool("dataset_inspect", path + " --motion --stride 4");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("t + 4 (0.80 s), 12 pairs"), std::string::npos) << r.output;
  auto row = [&](const std::string& label) {
    const size_t at = r.output.find(label);
    EXPECT_NE(at, std::string::npos) << r.output;
    return at == std::string::npos ? std::string() : r.output.substr(at, r.output.find('\n', at) - at);
  };
  EXPECT_NE(row("translation m").find("0.4000    0.4000    0.4000"), std::string::npos) << r.output;
  EXPECT_NE(row("rotation rad").find("0.0800    0.0800    0.0800"), std::string::npos) << r.output;
  EXPECT_NE(row("rotation flow px").find("1.2800    1.2800    1.2800"), std::string::npos) << r.output;
  EXPECT_NE(row("parallax px").find("3.2000    3.2000    3.2000"), std::string::npos) << r.output;
  EXPECT_NE(row("rotation flow / parallax").find("0.4000    0.4000    0.4000"), std::string::npos) << r.output;
  EXPECT_EQ(run_tool("dataset_inspect", path + " --motion --stride 0").exit_code, 2);
  // --out keeps the same numbers as a results table under the line that names the command and revision.
  const std::string out = fresh_dir("inspect_motion_out");
  r = run_tool("dataset_inspect", path + " --motion --stride 4 --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string table = read_text(out + "/table.md");
  EXPECT_NE(table.find("by `dataset_inspect " + path + " --motion --stride 4 --out " + out + "` at revision "), std::string::npos) << table;
  EXPECT_NE(table.find("12 pairs of frames t and t + 4 (0.80 s)"), std::string::npos) << table;
  EXPECT_NE(table.find("| parallax px (fx x \\|t\\| / median depth) | 3.2000 | 3.2000 | 3.2000 |"), std::string::npos) << table;
  EXPECT_EQ(run_tool("dataset_inspect", path + " --out " + out).exit_code, 2);  // --out without --motion
}

TEST(DatasetTools, InspectRejectsOtherFormatsVersionsAndTruncatedFiles) {
  const std::string dir = fresh_dir("inspect_bad");
  {
    h5::File f = h5::File::create(dir + "/episodes.h5");
    h5::write_attr(f.id(), "format", std::string("dcuprl.episodes"));
    h5::write_attr(f.id(), "version", int64_t{1});
  }
  CommandResult r = run_tool("dataset_inspect", dir + "/episodes.h5");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find(dir + "/episodes.h5"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("dcuprl.episodes"), std::string::npos) << r.output;
  {
    h5::File f = h5::File::create(dir + "/v9.h5");
    h5::write_attr(f.id(), "format", std::string(kSequencesFormat));
    h5::write_attr(f.id(), "version", int64_t{9});
  }
  r = run_tool("dataset_inspect", dir + "/v9.h5");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("version is 9"), std::string::npos) << r.output;

  const std::string seq = collected(dir);
  fs::copy_file(seq, dir + "/cut.h5");
  fs::resize_file(dir + "/cut.h5", fs::file_size(seq) * 2 / 3);
  r = run_tool("dataset_inspect", dir + "/cut.h5 --full");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(dir + "/cut.h5"), std::string::npos) << r.output;
}

TEST(DatasetTools, ExportWritesFramesDepthInMillimetresAndKittiLayout) {
  const std::string dir = fresh_dir("export");
  const std::string seq = collected(dir);
  ASSERT_EQ(run_tool("dataset_export", seq + " --out " + dir + "/png").exit_code, 0);
  const cv::Mat rgb = cv::imread(dir + "/png/seq_000000/rgb/000003.png", cv::IMREAD_UNCHANGED);
  const cv::Mat depth = cv::imread(dir + "/png/seq_000000/depth/000003.png", cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(rgb.empty());
  ASSERT_FALSE(depth.empty());
  EXPECT_EQ(rgb.cols, 160);
  EXPECT_EQ(depth.type(), CV_16U);
  // The 16-bit depth is the stored depth in millimetres (0 where the sky is).
  SequencesReader reader(seq);
  const Sequence s = reader.read("seq_000000");
  for (auto [i, j] : {std::pair{64, 80}, {120, 10}, {0, 0}}) {
    const float d = s.depth[3 * 160 * 128 + static_cast<size_t>(i) * 160 + j];
    const int expected = d < 100.0f ? static_cast<int>(std::lround(d * 1000)) : 0;
    EXPECT_EQ(depth.at<uint16_t>(i, j), expected) << i << "," << j;
  }

  // Killed half way, an export leaves nothing under its name; the next one starts afresh and completes.
  EXPECT_EQ(run_tool_killed_at("dataset_export", seq + " --out " + dir + "/kitti --format kitti", "rename", 3).exit_code, 137);
  EXPECT_FALSE(fs::exists(dir + "/kitti"));
  ASSERT_EQ(run_tool("dataset_export", seq + " --out " + dir + "/kitti --format kitti").exit_code, 0);
  EXPECT_FALSE(fs::exists(dir + "/kitti.partial"));
  EXPECT_EQ(run_tool("dataset_export", seq + " --out " + dir + "/kitti --format kitti").exit_code, 2);  // not over an export
  EXPECT_TRUE(fs::exists(dir + "/kitti/seq_000001/0000000005.jpg"));
  std::ifstream cam(dir + "/kitti/seq_000000/cam.txt");
  double k[9];
  for (double& v : k) cam >> v;
  EXPECT_DOUBLE_EQ(k[0], 80.0);
  EXPECT_DOUBLE_EQ(k[2], 79.5);  // SC-SfMLearner's convention: pixel j at u = j (ours: j + 0.5)
  EXPECT_DOUBLE_EQ(k[5], 63.5);
  std::ifstream train(dir + "/kitti/train.txt"), val(dir + "/kitti/val.txt");
  std::string a, b;
  train >> a;
  val >> b;
  EXPECT_FALSE(a.empty());
  EXPECT_FALSE(b.empty());
}

// A spawn disc inside a cylinder: world_check says so and exits 2, the world file being at fault, as
// collect, rl_train and evaluate do with it (env would fail every reset).
TEST(DatasetTools, WorldCheckFailsOnASpawnThatIsNotClear) {
  const std::string dir = fresh_dir("world_check_spawn");
  fs::copy(std::string(DCUPRL_SOURCE_DIR) + "/assets/worlds/stage1", dir + "/w", fs::copy_options::recursive);
  std::string yaml = read_text(dir + "/w/world.yaml");
  const std::string start = "position: [3.6, -2.6, 2.0]";
  ASSERT_NE(yaml.find(start), std::string::npos);
  yaml.replace(yaml.find(start), start.size(), "position: [2.0, 2.0, 2.0]");  // cylinder_ne's axis
  std::ofstream(dir + "/w/world.yaml") << yaml;
  const CommandResult r = run_tool("world_check", dir + "/w");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("spawn: no point of the spawn disc is clear"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("NOT clear"), std::string::npos) << r.output;
}

TEST(DatasetTools, WorldCheckReportsStage2Passages) {
  const std::string dir = fresh_dir("world_check");
  CommandResult r = run_tool("world_check", "stage2 --min-passage 1.6 --preview " + dir + "/p.png");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("narrowest passage"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir + "/p.png"));
}
