// The episodes format: a round trip, the version check, and joining parts.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "../cli_runner.h"
#include "core/error.h"
#include "core/h5.h"
#include "evaluate/episodes_file.h"

using namespace dcuprl;

namespace {

EpisodeRecord make_record(int64_t k, int64_t steps, bool crashed) {
  EpisodeRecord r;
  r.episode = k;
  r.outcome.seed = 1000 + static_cast<uint64_t>(k);
  r.outcome.steps = steps;
  r.outcome.crashed = crashed;
  r.outcome.success = !crashed;
  r.outcome.episode_return = 0.01 * static_cast<double>(steps);
  r.outcome.path_length_m = 0.5 * static_cast<double>(steps);
  r.crash_obstacle = crashed ? "cylinder_ne" : "";
  for (int64_t t = 0; t <= steps; ++t) {
    r.trace.pose.insert(r.trace.pose.end(), {0.1 * static_cast<double>(t), -1.0, 2.0, 0.3 * static_cast<double>(t) - 1.0});
    r.trace.clearance.push_back(1.5f - 0.1f * static_cast<float>(t));
  }
  for (int64_t t = 0; t < steps; ++t) {
    r.trace.action.insert(r.trace.action.end(), {0.5f, -0.25f});
    r.trace.reward.push_back(0.01f);
  }
  return r;
}

EpisodesHeader make_header() {
  EpisodesHeader h;
  h.world = "stage1";
  h.policy = "circle";
  h.input = "none";
  h.seed = 7;
  h.max_steps = 5;
  h.episodes_total = 3;
  h.dt_s = 0.2;
  return h;
}

}  // namespace

TEST(EpisodesFile, RoundTrip) {
  const std::string dir = dcuprl::testing::fresh_dir("episodes_roundtrip");
  write_episodes(dir + "/e.h5", make_header(), {make_record(0, 5, false), make_record(1, 3, true)});
  EpisodesReader reader(dir + "/e.h5");
  EXPECT_EQ(reader.header().policy, "circle");
  EXPECT_EQ(reader.header().seed, 7u);
  ASSERT_EQ(reader.episode_indices(), (std::vector<int64_t>{0, 1}));
  const EpisodeRecord r = reader.read(1, true);
  EXPECT_TRUE(r.outcome.crashed);
  EXPECT_EQ(r.outcome.steps, 3);
  EXPECT_EQ(r.outcome.seed, 1001u);
  EXPECT_EQ(r.crash_obstacle, "cylinder_ne");
  const EpisodeRecord want = make_record(1, 3, true);
  ASSERT_EQ(r.trace.pose.size(), want.trace.pose.size());
  for (size_t i = 0; i < want.trace.pose.size(); ++i) EXPECT_NEAR(r.trace.pose[i], want.trace.pose[i], 1e-12) << i;
  EXPECT_EQ(r.trace.action, want.trace.action);
  EXPECT_EQ(r.trace.clearance, want.trace.clearance);
}

// The precision the networks ran in is stored; a file without it (before bf16 existed) reads as fp32.
TEST(EpisodesFile, ThePrecisionIsStoredAndOlderFilesReadAsFp32) {
  const std::string dir = dcuprl::testing::fresh_dir("episodes_precision");
  EpisodesHeader h = make_header();
  h.precision = "bf16";
  write_episodes(dir + "/bf16.h5", h, {make_record(0, 2, false)});
  EXPECT_EQ(EpisodesReader(dir + "/bf16.h5").header().precision, "bf16");
  write_episodes(dir + "/old.h5", make_header(), {make_record(0, 2, false)});
  {
    hid_t f = H5Fopen((dir + "/old.h5").c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    ASSERT_GE(H5Adelete(f, "precision"), 0);
    H5Fclose(f);
  }
  EXPECT_EQ(EpisodesReader(dir + "/old.h5").header().precision, "fp32");
}

TEST(EpisodesFile, AnotherVersionIsNamed) {
  const std::string dir = dcuprl::testing::fresh_dir("episodes_version");
  const std::string path = dir + "/e.h5";
  write_episodes(path, make_header(), {make_record(0, 2, false)});
  {
    hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    H5Adelete(f, "version");
    h5::write_attr(f, "version", int64_t{2});
    H5Fclose(f);
  }
  try {
    EpisodesReader reader(path);
    FAIL() << "a version-2 file was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("version is 2, expected 1"), std::string::npos) << e.what();
  }
}

TEST(EpisodesFile, JoinRefusesOverlapsAndOtherEvaluations) {
  const std::string dir = dcuprl::testing::fresh_dir("episodes_join");
  write_episodes(dir + "/a.h5", make_header(), {make_record(0, 2, false), make_record(1, 2, false)});
  write_episodes(dir + "/b.h5", make_header(), {make_record(2, 4, true)});
  join_episodes({dir + "/a.h5", dir + "/b.h5"}, dir + "/ab.h5");
  EXPECT_EQ(EpisodesReader(dir + "/ab.h5").episode_indices(), (std::vector<int64_t>{0, 1, 2}));
  EXPECT_THROW(join_episodes({dir + "/a.h5", dir + "/ab.h5"}, dir + "/x.h5"), InputError);
  EpisodesHeader other = make_header();
  other.seed = 8;
  write_episodes(dir + "/c.h5", other, {make_record(3, 2, false)});
  EXPECT_THROW(join_episodes({dir + "/a.h5", dir + "/c.h5"}, dir + "/y.h5"), InputError);
  EXPECT_FALSE(std::filesystem::exists(dir + "/y.h5"));
  EpisodesHeader bf16 = make_header();  // the same evaluation's episodes, but the networks ran in bf16
  bf16.precision = "bf16";
  write_episodes(dir + "/d.h5", bf16, {make_record(3, 2, false)});
  EXPECT_THROW(join_episodes({dir + "/a.h5", dir + "/d.h5"}, dir + "/z.h5"), InputError);
  EXPECT_FALSE(std::filesystem::exists(dir + "/z.h5"));
}
