#include "evaluate/episode_video.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <spdlog/spdlog.h>

#include "collect/world.h"
#include "core/error.h"
#include "evaluate/episodes_file.h"
#include "evaluate/world_outline.h"

namespace dcuprl {
namespace fs = std::filesystem;

namespace {

constexpr int kPanel = 256;     // camera, observation and map panels beside each other
constexpr int kMapAlone = 480;  // the map when there is nothing else to show
constexpr int kTitle = 20, kBar = 28, kBarMapAlone = 46;  // the map alone is narrow: two lines
constexpr double kMarginM = 1.0;  // room for the scale bar outside the walls

const cv::Scalar kWhite(255, 255, 255), kText(30, 30, 30), kWall(40, 40, 40), kPath(180, 119, 31), kStart(44, 160, 44),
    kVehicle(40, 39, 214), kClearance(14, 127, 255);

int even(int v) { return v + (v & 1); }  // H.264 wants even frame sizes

// Sub-pixel points for OpenCV's drawing calls (shift 4: 1/16 px).
constexpr int kShift = 4;
cv::Point fixed_point(const std::array<double, 2>& p) {
  return {static_cast<int>(std::lround(p[0] * (1 << kShift))), static_cast<int>(std::lround(p[1] * (1 << kShift)))};
}

void text(cv::Mat& img, const std::string& s, int x, int y, double scale = 0.42) {
  cv::putText(img, s, {x, y}, cv::FONT_HERSHEY_SIMPLEX, scale, kText, 1, cv::LINE_AA);
}

std::string fixed(double v, int digits) {
  char b[64];
  std::snprintf(b, sizeof(b), "%.*f", digits, v);
  return b;
}

int rgb_panel_width(int image_width, int image_height) { return image_height > 0 ? even(image_width * kPanel / image_height) : 0; }

struct FrameSource {
  const EpisodesHeader* header = nullptr;
  const EpisodeRecord* record = nullptr;
  bool camera = false;
  int rgb_width = 0;  // of the RGB panel
};

class FramePainter {
 public:
  FramePainter(const FrameSource& src, const std::vector<std::array<double, 4>>& walls) : src_(src) {
    view_ = episode_map_view(walls, src.record->trace.pose, src.camera ? src.header->image_width : 0,
                             src.camera ? src.header->image_height : 0);
    width_ = even(view_.left + view_.size);
    height_ = even(kTitle + view_.size + (src.camera ? kBar : kBarMapAlone));
    map_base_ = cv::Mat(view_.size, view_.size, CV_8UC3, cv::Scalar(250, 250, 250));
    for (const auto& w : walls) {
      cv::line(map_base_, fixed_point(local(w[0], w[1])), fixed_point(local(w[2], w[3])), kWall, 2, cv::LINE_AA, kShift);
    }
    // A 1 m scale bar in the map's corner.
    const int bar = static_cast<int>(std::lround(view_.pixels_per_m));
    cv::line(map_base_, {8, view_.size - 7}, {8 + bar, view_.size - 7}, kText, 2);
    text(map_base_, "1 m", 12 + bar, view_.size - 3, 0.38);
  }

  int width() const { return width_; }
  int height() const { return height_; }
  const EpisodeMapView& view() const { return view_; }

  cv::Mat frame(int64_t t) const {
    const EpisodeRecord& r = *src_.record;
    const EpisodesHeader& h = *src_.header;
    cv::Mat img(height_, width_, CV_8UC3, kWhite);
    int x = 0;
    if (src_.camera) {
      text(img, "camera", 4, 15);
      const int H = h.image_height, W = h.image_width;
      const cv::Mat rgb(H, W, CV_8UC3, const_cast<uint8_t*>(r.trace.rgb.data()) + t * H * W * 3);
      cv::Mat bgr, big;
      cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
      cv::resize(bgr, big, {src_.rgb_width, kPanel}, 0, 0, cv::INTER_LINEAR);
      big.copyTo(img(cv::Rect(0, kTitle, src_.rgb_width, kPanel)));
      x = src_.rgb_width;
      observation_panel(t).copyTo(img(cv::Rect(x, kTitle, kPanel, kPanel)));
      text(img, h.obs_channels == 1 ? "agent's depth (near bright)" : "agent's observation", x + 4, 15);
      x += kPanel;
    }
    text(img, "top-down at flight altitude", x + 4, 15);
    map_panel(t).copyTo(img(cv::Rect(x, kTitle, view_.size, view_.size)));

    double ret = 0;
    for (int64_t k = 0; k < t && k < static_cast<int64_t>(r.trace.reward.size()); ++k) ret += r.trace.reward[static_cast<size_t>(k)];
    const float clearance = t < static_cast<int64_t>(r.trace.clearance.size()) ? r.trace.clearance[static_cast<size_t>(t)] : NAN;
    const std::string end = r.outcome.crashed ? "crash after " + std::to_string(r.outcome.steps) + " steps"
                                              : (r.outcome.success ? "success" : "unfinished");
    const std::string where = "episode " + std::to_string(r.episode) + "  step " + std::to_string(t) + "/" +
                              std::to_string(r.outcome.steps) + "  t " + fixed(static_cast<double>(t) * h.dt_s, 1) + " s";
    const std::string how = "return " + fixed(ret, 2) + "  clearance " + fixed(clearance, 2) + " m  (" + end + ")";
    if (src_.camera) {
      text(img, where + "  " + how, 4, kTitle + view_.size + 19, 0.45);
    } else {
      text(img, where, 4, kTitle + view_.size + 18, 0.45);
      text(img, how, 4, kTitle + view_.size + 38, 0.45);
    }
    return img;
  }

 private:
  std::array<double, 2> local(double x, double y) const {
    const auto p = view_.pixel(x, y);
    return {p[0] - view_.left, p[1] - view_.top};
  }

  cv::Mat observation_panel(int64_t t) const {
    const EpisodesHeader& h = *src_.header;
    const auto& obs = src_.record->trace.observation;
    const int S = h.obs_size, C = h.obs_channels;
    cv::Mat panel(kPanel, kPanel, CV_8UC3, cv::Scalar(230, 230, 230));
    if (obs.empty() || S <= 0 || C <= 0) {
      text(panel, "no observation stored", 40, kPanel / 2);
      return panel;
    }
    const uint8_t* p = obs.data() + t * C * S * S;
    cv::Mat colour;
    if (C == 1) {
      cv::Mat near = 255 - cv::Mat(S, S, CV_8UC1, const_cast<uint8_t*>(p));
      cv::applyColorMap(near, colour, cv::COLORMAP_MAGMA);
    } else {
      std::vector<cv::Mat> planes;  // channel-first RGB
      for (int c = 2; c >= 0; --c) planes.emplace_back(S, S, CV_8UC1, const_cast<uint8_t*>(p) + c * S * S);
      cv::merge(planes, colour);
    }
    cv::resize(colour, panel, {kPanel, kPanel}, 0, 0, cv::INTER_NEAREST);  // the agent's own pixels
    return panel;
  }

  cv::Mat map_panel(int64_t t) const {
    const auto& pose = src_.record->trace.pose;
    cv::Mat m = map_base_.clone();
    std::vector<cv::Point> path;
    for (int64_t k = 0; k <= t && 4 * k + 3 < static_cast<int64_t>(pose.size()); ++k) {
      path.push_back(fixed_point(local(pose[4 * k], pose[4 * k + 1])));
    }
    cv::polylines(m, path, false, kPath, 2, cv::LINE_AA, kShift);
    cv::circle(m, fixed_point(local(pose[0], pose[1])), 6 << kShift, kStart, cv::FILLED, cv::LINE_AA, kShift);
    const size_t i = 4 * static_cast<size_t>(t);
    const double x = pose[i], y = pose[i + 1], yaw = pose[i + 3];
    const auto& cl = src_.record->trace.clearance;
    if (static_cast<size_t>(t) < cl.size() && std::isfinite(cl[static_cast<size_t>(t)])) {
      const int radius = static_cast<int>(std::lround(cl[static_cast<size_t>(t)] * view_.pixels_per_m * (1 << kShift)));
      cv::circle(m, fixed_point(local(x, y)), radius, kClearance, 1, cv::LINE_AA, kShift);
    }
    cv::line(m, fixed_point(local(x, y)), fixed_point(local(x + 0.4 * std::cos(yaw), y + 0.4 * std::sin(yaw))), kVehicle, 2,
             cv::LINE_AA, kShift);
    cv::circle(m, fixed_point(local(x, y)), 4 << kShift, kVehicle, cv::FILLED, cv::LINE_AA, kShift);
    if (src_.record->outcome.crashed && t + 1 == src_.record->outcome.steps && pose.size() >= 4 * static_cast<size_t>(t + 2)) {
      // The last frame also marks where the crash came, one step on.
      const auto c = local(pose[i + 4], pose[i + 5]);
      for (const double d : {-1.0, 1.0}) {
        cv::line(m, fixed_point({c[0] - 5, c[1] - 5 * d}), fixed_point({c[0] + 5, c[1] + 5 * d}), kVehicle, 2, cv::LINE_AA, kShift);
      }
    }
    return m;
  }

  FrameSource src_;
  EpisodeMapView view_;
  int width_ = 0, height_ = 0;
  cv::Mat map_base_;
};

// Written beside the target and renamed, so an interrupted render leaves no half file under the real name.
void write_png(const fs::path& path, const cv::Mat& img) {
  const fs::path partial = fs::path(path).replace_extension(".partial.png");
  if (!cv::imwrite(partial.string(), img)) throw RunError(path.string() + ": cannot write the image");
  fs::rename(partial, path);
}

std::string write_video(const fs::path& path, const FramePainter& painter, int64_t frames, double fps) {
  const fs::path partial = fs::path(path).replace_extension(".partial.mp4");
  cv::VideoWriter writer;
  std::string codec;
  for (const char* c : {"avc1", "mp4v"}) {
    if (writer.open(partial.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc(c[0], c[1], c[2], c[3]), fps,
                    {painter.width(), painter.height()})) {
      codec = c;
      break;
    }
  }
  if (codec.empty()) throw RunError(path.string() + ": OpenCV's FFmpeg backend can open neither an H.264 nor an MPEG-4 writer");
  for (int64_t t = 0; t < frames; ++t) writer.write(painter.frame(t));
  writer.release();
  fs::rename(partial, path);
  return codec;
}

struct Chosen {
  int64_t episode;
  std::string role;
};

std::vector<Chosen> choose(const EpisodesReader& reader, const EpisodeRenderRequest& req, const std::string& path) {
  const auto& have = reader.episode_indices();
  std::vector<Chosen> out;
  for (int64_t k : req.select) {
    if (std::find(have.begin(), have.end(), k) == have.end()) {
      throw InputError(path + ": --episode " + std::to_string(k) + ": no such episode; the file holds " +
                       (have.empty() ? std::string("none")
                                     : std::to_string(have.size()) + " episodes, " + std::to_string(*std::min_element(have.begin(), have.end())) +
                                           ".." + std::to_string(*std::max_element(have.begin(), have.end()))));
    }
    out.push_back({k, "episode"});
  }
  if (!req.select.empty()) return out;
  bool success = false, crash = false;
  for (int64_t k : have) {
    const EpisodeOutcome o = reader.read(k, false).outcome;
    if (o.crashed && !crash) out.push_back({k, "crash"}), crash = true;
    if (o.success && !success) out.push_back({k, "success"}), success = true;
    if (success && crash) break;
  }
  if (out.empty() && !have.empty()) out.push_back({have.front(), "episode"});
  std::sort(out.begin(), out.end(), [](const Chosen& a, const Chosen& b) { return a.episode < b.episode; });
  return out;
}

// The frames of an episode stored without them may be in its replay beside the file (`evaluate run
// --episode K`): the same seed, but the same episode only where its trajectory is, bit for bit.
void frames_from_replay(const fs::path& dir, EpisodeRecord& r) {
  const fs::path replay = dir / ("episode_" + std::to_string(r.episode) + ".h5");
  if (!r.trace.rgb.empty() || !fs::exists(replay)) return;
  EpisodesReader reader(replay.string());
  const auto& have = reader.episode_indices();
  if (std::find(have.begin(), have.end(), r.episode) == have.end()) return;
  EpisodeRecord again = reader.read(r.episode, true, true);
  if (again.outcome.steps != r.outcome.steps || again.outcome.crashed != r.outcome.crashed || again.trace.pose != r.trace.pose) {
    spdlog::warn("{}: not the same episode as the evaluation's (steps {} vs {}, or other poses: an episode alone can differ in the "
                 "last bits from the same episode in a batch); its frames are not used", replay.string(),
                 again.outcome.steps, r.outcome.steps);
    return;
  }
  r.trace.rgb = std::move(again.trace.rgb);
  r.trace.observation = std::move(again.trace.observation);
}

}  // namespace

EpisodeMapView episode_map_view(const std::vector<std::array<double, 4>>& walls, const std::vector<double>& pose, int image_width,
                                int image_height) {
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  auto grow = [&](double x, double y) { x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y); };
  for (const auto& w : walls) grow(w[0], w[1]), grow(w[2], w[3]);
  for (size_t k = 0; k + 4 <= pose.size(); k += 4) grow(pose[k], pose[k + 1]);
  if (!std::isfinite(x0)) x0 = y0 = -1, x1 = y1 = 1;
  EpisodeMapView v;
  const bool camera = image_width > 0 && image_height > 0;
  v.size = camera ? kPanel : kMapAlone;
  v.left = camera ? rgb_panel_width(image_width, image_height) + kPanel : 0;
  v.top = kTitle;
  v.centre_x = (x0 + x1) / 2;
  v.centre_y = (y0 + y1) / 2;
  v.pixels_per_m = v.size / (std::max(x1 - x0, y1 - y0) + 2 * kMarginM);
  return v;
}

std::vector<RenderedEpisode> render_episodes(const EpisodeRenderRequest& req) {
  if (req.format != "mp4" && req.format != "png") throw InputError("--format " + req.format + ": expected mp4 or png");
  if (!(req.speed > 0) || !std::isfinite(req.speed)) throw InputError("--speed " + fixed(req.speed, 3) + ": expected a positive factor");
  if (req.strip_frames < 1) throw InputError("--strip-frames " + std::to_string(req.strip_frames) + ": expected at least 1");
  fs::path file = req.episodes;
  if (fs::is_directory(file)) file /= "episodes.h5";
  if (!fs::exists(file)) throw InputError(file.string() + ": no such episodes file");
  const EpisodesReader reader(file.string());
  const EpisodesHeader& h = reader.header();
  const std::vector<Chosen> chosen = choose(reader, req, file.string());

  const std::shared_ptr<const World> world = World::load(h.world);
  if (!h.world_sha256.empty() && world->sha256() != h.world_sha256) {
    spdlog::warn("{}: world {} has changed since this evaluation (sha256 {} vs {}); the map shows today's", file.string(), h.world,
                 world->sha256().substr(0, 12), h.world_sha256.substr(0, 12));
  }
  const auto walls = obstacle_outline(*world, world->spec().vehicle.altitude_m);
  fs::create_directories(req.out_dir);
  const double fps = req.speed / (h.dt_s > 0 ? h.dt_s : 0.2);

  std::vector<RenderedEpisode> out;
  for (const Chosen& c : chosen) {
    EpisodeRecord r = reader.read(c.episode, true, true);
    frames_from_replay(file.parent_path(), r);
    const int64_t T = r.outcome.steps;
    FrameSource src{&h, &r, false, 0};
    const size_t rgb_bytes = static_cast<size_t>(h.image_width) * static_cast<size_t>(h.image_height) * 3;
    src.camera = rgb_bytes > 0 && T > 0 && r.trace.rgb.size() == rgb_bytes * static_cast<size_t>(T);
    if (!src.camera && !r.trace.rgb.empty()) spdlog::warn("{}: episode {}: frames of unexpected size; the map alone", file.string(), c.episode);
    if (h.obs_size > 0 && r.trace.observation.size() != static_cast<size_t>(h.obs_channels * h.obs_size * h.obs_size * T)) {
      r.trace.observation.clear();
    }
    if (src.camera) src.rgb_width = rgb_panel_width(h.image_width, h.image_height);
    const FramePainter painter(src, walls);
    const int64_t frames = std::max<int64_t>(T, 1);

    RenderedEpisode e;
    e.episode = c.episode;
    e.role = c.role;
    e.camera = src.camera;
    e.width = painter.width();
    e.height = painter.height();
    e.fps = fps;
    const std::string base = "episode_" + std::to_string(c.episode) + "_" + c.role;
    if (req.format == "mp4") {
      e.path = (fs::path(req.out_dir) / (base + ".mp4")).string();
      e.codec = write_video(e.path, painter, frames, fps);
      e.frames = static_cast<int>(frames);
    } else {
      const int n = static_cast<int>(std::min<int64_t>(req.strip_frames, frames));
      std::vector<cv::Mat> tiles;
      for (int i = 0; i < n; ++i) tiles.push_back(painter.frame(n == 1 ? 0 : i * (frames - 1) / (n - 1)));
      cv::Mat strip;
      cv::vconcat(tiles, strip);
      e.path = (fs::path(req.out_dir) / (base + "_strip.png")).string();
      write_png(e.path, strip);
      e.codec = "png";
      e.frames = n;
    }
    e.poster = (fs::path(req.out_dir) / (base + ".png")).string();
    write_png(e.poster, painter.frame(frames - 1));
    spdlog::info("episode {} ({}, {} steps{}): {} ({} frames, {}x{}, {})", c.episode, c.role, T, src.camera ? "" : ", map only", e.path,
                 e.frames, e.width, e.height, e.codec);
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace dcuprl
