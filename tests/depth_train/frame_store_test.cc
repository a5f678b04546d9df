// The KITTI-layout frame store that dataset_export writes, and its bad inputs.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <vector>

#include "../cli_runner.h"
#include "../input_error.h"
#include "collected_stage1.h"
#include "core/error.h"
#include "depth_train/frame_store.h"
#include "depth_train/snippet_dataset.h"

namespace fs = std::filesystem;
using namespace dcuprl;
using namespace dcuprl::testing;

TEST(FrameStore, ReadsTheKittiLayoutThatDatasetExportWrites) {
  const std::string dir = fresh_dir("kitti_layout");
  ASSERT_EQ(run_tool("dataset_export", collected_stage1() + " --out " + dir + " --format kitti --val-fraction 0.34").exit_code, 0);
  auto kitti = open_frame_store(dir);
  auto h5 = open_frame_store(collected_stage1());
  ASSERT_EQ(kitti->sequences().size(), 3u);
  int val = 0;
  for (size_t i = 0; i < kitti->sequences().size(); ++i) {
    const StoredSequence& s = kitti->sequences()[i];
    EXPECT_EQ(s.frames, 14);
    EXPECT_EQ(s.width, 160);
    // Read back, the intrinsics are the sequences file's, so both give the same warp.
    for (size_t k = 0; k < 9; ++k) EXPECT_NEAR(s.K[k], h5->sequences()[i].K[k], 1e-6) << "K[" << k << "]";
    EXPECT_FALSE(s.has_depth);
    val += s.split == "val";
  }
  // cam.txt holds SC-SfMLearner's convention (pixel j at u = j): the principal point half a pixel lower.
  std::ifstream cam(dir + "/seq_000000/cam.txt");
  std::array<double, 9> K{};
  for (double& k : K) cam >> k;
  EXPECT_NEAR(K[0], 80.0, 1e-6);
  EXPECT_NEAR(K[2], 79.5, 1e-6);
  EXPECT_NEAR(K[5], 63.5, 1e-6);
  EXPECT_GE(val, 1);
  // The JPEG frames are the HDF5 frames up to compression.
  std::vector<uint8_t> a(160 * 128 * 3), b(160 * 128 * 3);
  kitti->read_rgb(1, 5, a.data());
  h5->read_rgb(1, 5, b.data());
  double diff = 0;
  for (size_t i = 0; i < a.size(); ++i) diff += std::abs(int(a[i]) - int(b[i]));
  EXPECT_LT(diff / static_cast<double>(a.size()), 6.0);
  // A training set over both sources.
  SnippetDataset data({collected_stage1(), dir}, 4, 160, 128, 0.0, 1);
  EXPECT_GT(data.train().size(), 0u);
}

TEST(FrameStore, MissingIntrinsicsAreAnErrorNamingTheFile) {
  const std::string dir = fresh_dir("kitti_no_cam");
  ASSERT_EQ(run_tool("dataset_export", collected_stage1() + " --out " + dir + " --format kitti").exit_code, 0);
  fs::remove(dir + "/seq_000001/cam.txt");
  const std::string msg = input_error_of([&] { open_frame_store(dir); });
  EXPECT_NE(msg.find("seq_000001/cam.txt"), std::string::npos) << msg;
  EXPECT_NE(msg.find("intrinsics"), std::string::npos) << msg;
}
