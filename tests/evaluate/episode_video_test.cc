// evaluate render: videos of stored episodes read back with OpenCV, the map checked at known poses, the map
// alone without frames, frames taken from a replay beside the file, and a missing episode named.
#include <gtest/gtest.h>

#include <filesystem>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "../cli_runner.h"
#include "episode_record.h"
#include "collect/world.h"
#include "core/error.h"
#include "evaluate/episode_video.h"
#include "evaluate/episodes_file.h"
#include "evaluate/world_outline.h"

using namespace dcuprl;
namespace fs = std::filesystem;

namespace {

constexpr int kW = 160, kH = 128, kS = 48;

EpisodesHeader stage1_header() {
  EpisodesHeader h;
  h.world = "stage1";
  h.world_sha256 = World::load("stage1")->sha256();
  h.policy = "depth_cuprl";
  h.input = "predicted depth";
  h.seed = 7;
  h.max_steps = 20;
  h.episodes_total = 2;
  h.dt_s = 0.2;
  h.image_width = kW;
  h.image_height = kH;
  h.obs_channels = 1;
  h.obs_size = kS;
  return h;
}

// From the paper's start (3.6, -2.6) towards -x at 0.1 m a step; frames when asked.
EpisodeRecord flight(int64_t k, int64_t steps, bool crashed, bool frames) {
  EpisodeRecord r = dcuprl::testing::episode_record(k, steps, crashed, "cylinder_se");
  for (int64_t t = 0; t <= steps; ++t) {
    r.trace.pose.insert(r.trace.pose.end(), {3.6 - 0.1 * static_cast<double>(t), -2.6, 2.0, M_PI});
    r.trace.clearance.push_back(1.0f);
  }
  for (int64_t t = 0; t < steps; ++t) {
    r.trace.action.insert(r.trace.action.end(), {1.0f, 0.0f});
    r.trace.reward.push_back(0.01f);
  }
  if (frames) {
    r.trace.rgb.assign(static_cast<size_t>(steps) * kW * kH * 3, 90);
    r.trace.observation.assign(static_cast<size_t>(steps) * kS * kS, 40);
  }
  return r;
}

bool is_vehicle_red(const cv::Vec3b& bgr) { return bgr[2] > 150 && bgr[1] < 90 && bgr[0] < 90; }

cv::Vec3b at(const cv::Mat& img, const std::array<double, 2>& p, int row_offset = 0) {
  return img.at<cv::Vec3b>(static_cast<int>(std::lround(p[1])) + row_offset, static_cast<int>(std::lround(p[0])));
}

int frames_of(const std::string& video) {
  cv::VideoCapture cap(video);
  EXPECT_TRUE(cap.isOpened()) << video;
  int n = 0;
  cv::Mat f;
  while (cap.read(f)) ++n;
  return n;
}

}  // namespace

TEST(EpisodeVideo, VideoHasAFramePerStepOfTheStatedSize) {
  const std::string dir = dcuprl::testing::fresh_dir("render_video");
  write_episodes(dir + "/episodes.h5", stage1_header(), {flight(0, 15, false, true), flight(1, 9, true, true)});
  EpisodeRenderRequest req;
  req.episodes = dir;
  req.out_dir = dir + "/videos";
  const std::vector<RenderedEpisode> out = render_episodes(req);
  ASSERT_EQ(out.size(), 2u);  // the first success and the first crash
  EXPECT_EQ(out[0].role, "success");
  EXPECT_EQ(out[1].role, "crash");
  for (const RenderedEpisode& e : out) {
    EXPECT_TRUE(e.camera);
    EXPECT_TRUE(e.codec == "avc1" || e.codec == "mp4v") << e.codec;
    EXPECT_DOUBLE_EQ(e.fps, 5.0);  // the simulation's 0.2 s a step
    cv::VideoCapture cap(e.path);
    ASSERT_TRUE(cap.isOpened()) << e.path;
    EXPECT_EQ(static_cast<int>(cap.get(cv::CAP_PROP_FRAME_WIDTH)), e.width);
    EXPECT_EQ(static_cast<int>(cap.get(cv::CAP_PROP_FRAME_HEIGHT)), e.height);
    EXPECT_NEAR(cap.get(cv::CAP_PROP_FPS), 5.0, 1e-6);
    EXPECT_EQ(frames_of(e.path), e.episode == 0 ? 15 : 9);
    EXPECT_FALSE(cv::imread(e.poster).empty()) << e.poster;
  }
  EXPECT_GT(out[0].width, 3 * 256) << "RGB, observation and map beside each other";
}

TEST(EpisodeVideo, TheMapShowsTheVehicleWhereTheEpisodeFileSaysItIs) {
  const std::string dir = dcuprl::testing::fresh_dir("render_map");
  const EpisodeRecord r = flight(0, 20, false, true);
  write_episodes(dir + "/episodes.h5", stage1_header(), {r});
  EpisodeRenderRequest req;
  req.episodes = dir + "/episodes.h5";
  req.out_dir = dir;
  req.format = "png";
  req.strip_frames = 2;  // the first frame and the last, one above the other
  const std::vector<RenderedEpisode> out = render_episodes(req);
  ASSERT_EQ(out.size(), 1u);
  const cv::Mat strip = cv::imread(out[0].path);
  ASSERT_EQ(strip.rows, 2 * out[0].height);
  const std::shared_ptr<const World> world = World::load("stage1");
  const EpisodeMapView view = episode_map_view(obstacle_outline(*world, 2.0), r.trace.pose, kW, kH);
  // stage1's walls stand at +-5 m around the origin: the map is centred on it.
  const auto centre = view.pixel(0, 0);
  EXPECT_NEAR(centre[0], view.left + view.size / 2.0, 1.0);
  EXPECT_NEAR(centre[1], view.top + view.size / 2.0, 1.0);
  EXPECT_GT(view.pixel(0, 1)[1], 0);
  EXPECT_LT(view.pixel(0, 1)[1], centre[1]) << "+y is up";
  const auto start = view.pixel(3.6, -2.6), end = view.pixel(3.6 - 1.9, -2.6);  // frame t shows pose t, the last frame pose T-1
  ASSERT_GT(std::abs(start[0] - end[0]), 20) << "the two poses are apart on the map";
  EXPECT_TRUE(is_vehicle_red(at(strip, start))) << at(strip, start);
  EXPECT_FALSE(is_vehicle_red(at(strip, end))) << "frame 0: not yet at the end";
  EXPECT_TRUE(is_vehicle_red(at(strip, end, out[0].height))) << "the last frame: at the end";
  EXPECT_FALSE(is_vehicle_red(at(strip, start, out[0].height)));
}

TEST(EpisodeVideo, WithoutFramesTheMapAloneAndFramesComeFromAReplay) {
  const std::string dir = dcuprl::testing::fresh_dir("render_map_only");
  write_episodes(dir + "/episodes.h5", stage1_header(), {flight(0, 12, false, false), flight(1, 8, true, false)});
  EpisodeRenderRequest req;
  req.episodes = dir;
  req.out_dir = dir + "/videos";
  std::vector<RenderedEpisode> out = render_episodes(req);
  ASSERT_EQ(out.size(), 2u);
  for (const RenderedEpisode& e : out) {
    EXPECT_FALSE(e.camera);
    EXPECT_LT(e.width, 2 * 256) << "the map alone";
    EXPECT_EQ(frames_of(e.path), e.episode == 0 ? 12 : 8);
  }
  // The replay of episode 1 (evaluate run --episode 1) holds its frames: they are used.
  write_episodes(dir + "/episode_1.h5", stage1_header(), {flight(1, 8, true, true)});
  out = render_episodes(req);
  EXPECT_FALSE(out[0].camera);
  EXPECT_TRUE(out[1].camera);
  EXPECT_EQ(frames_of(out[1].path), 8);
}

TEST(EpisodeVideo, BadRequestsAreNamed) {
  const std::string dir = dcuprl::testing::fresh_dir("render_bad");
  write_episodes(dir + "/episodes.h5", stage1_header(), {flight(0, 5, false, false), flight(1, 5, true, false)});
  EpisodeRenderRequest req;
  req.episodes = dir;
  req.out_dir = dir + "/videos";
  req.select = {7};
  try {
    render_episodes(req);
    FAIL() << "episode 7 does not exist";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--episode 7"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("episodes.h5"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("0..1"), std::string::npos) << e.what();
  }
  req.select = {};
  req.format = "gif";
  EXPECT_THROW(render_episodes(req), InputError);
  req.format = "mp4";
  req.speed = 0;
  EXPECT_THROW(render_episodes(req), InputError);
  EXPECT_FALSE(fs::exists(dir + "/videos")) << "nothing written for a bad request";
  req.episodes = dir + "/missing.h5";
  req.speed = 1;
  EXPECT_THROW(render_episodes(req), InputError);
}
