// `evaluate render`: an episode of a stored evaluation as a video (or a PNG strip), from its episodes file
// alone, without simulating again. Each frame shows the camera's RGB, the observation the agent acted on
// (depth colour-mapped, near bright), and a top-down map with the obstacles at flight altitude, the path so
// far, the vehicle and its clearance; episodes stored without frames show the map alone.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace dcuprl {

struct EpisodeRenderRequest {
  std::string episodes;            // an episodes.h5, an episode_K.h5 or an evaluation folder holding episodes.h5
  std::vector<int64_t> select;     // global episode indices; empty: the first success and the first crash
  std::string out_dir;
  std::string format = "mp4";      // mp4 (H.264 where the encoder exists, else MPEG-4) | png (a strip of frames)
  double speed = 1.0;              // playback rate over the simulation's real time (1 / dt_s frames a second)
  int strip_frames = 8;            // png: evenly spaced frames, the first and the last included
};

struct RenderedEpisode {
  int64_t episode = 0;
  std::string role;           // success | crash | episode (asked for by index)
  std::string path, poster;   // the video or strip, and a still of its last frame (PNG)
  std::string codec;          // avc1 | mp4v | png
  int frames = 0, width = 0, height = 0;
  bool camera = false;        // false: the episode had no stored frames, the map alone
  double fps = 0;
};

// InputError for an index the file does not hold (naming it and the range it has), a bad format or speed.
std::vector<RenderedEpisode> render_episodes(const EpisodeRenderRequest& request);

// Where the map sits in a frame and how it maps metres to pixels (+y up), so a frame can be checked.
struct EpisodeMapView {
  int left = 0, top = 0, size = 0;  // the map panel within the frame
  double centre_x = 0, centre_y = 0, pixels_per_m = 1;
  std::array<double, 2> pixel(double x, double y) const {
    return {left + size / 2.0 + (x - centre_x) * pixels_per_m, top + size / 2.0 - (y - centre_y) * pixels_per_m};
  }
};

// The view a frame of this episode uses: a square around the obstacles and the whole path, with a margin.
// pose: [T+1, 4] x y z yaw; image_width/height: the camera's frames beside the map, 0 when there are none.
EpisodeMapView episode_map_view(const std::vector<std::array<double, 4>>& walls, const std::vector<double>& pose,
                                int image_width, int image_height);

}  // namespace dcuprl
