// Sequences files with motion known by construction, for the motion statistics and the snippet selection:
// each sequence moves a fixed step along the body's x axis and turns a fixed yaw step every frame, looking at
// a scene at a constant depth. Written with the project's own SequencesWriter (a real HDF5 file).
#pragma once
#include <cmath>
#include <string>
#include <vector>

#include "core/sequences_io.h"

namespace dcuprl::testing {

struct KnownMotion {
  double step_m = 0, yaw_step_rad = 0;
};

inline void write_known_motion(const std::string& path, const std::vector<KnownMotion>& sequences, int frames,
                               int width = 32, int height = 32, float depth_m = 2.0f) {
  SequencesHeader h;
  const double f = width / 2.0;  // 90 degrees of horizontal field of view
  h.camera_K = {f, 0, width / 2.0, 0, f, height / 2.0, 0, 0, 1};
  h.image_width = width;
  h.image_height = height;
  h.dt_s = 0.2;
  h.far_m = 100;
  h.config_json = "{}";
  h.created_by = "test";
  SequencesWriter writer(path, h, 1);
  const size_t px = static_cast<size_t>(width) * static_cast<size_t>(height);
  for (size_t k = 0; k < sequences.size(); ++k) {
    Sequence s;
    s.name = sequence_name(k);
    s.world = "known_motion";
    s.world_sha256 = "00";
    s.terminated_by = "length";
    s.camera_K = h.camera_K;
    s.width = width;
    s.height = height;
    for (int t = 0; t < frames; ++t) {
      // Straight along x while the heading turns: the translation between frames t and t + s is s * step_m.
      const double x = t * sequences[k].step_m, yaw = t * sequences[k].yaw_step_rad;
      for (double v : {x, 0.0, 2.0, std::cos(yaw / 2), 0.0, 0.0, std::sin(yaw / 2)}) s.pose.push_back(v);
      for (size_t i = 0; i < px * 3; ++i) s.rgb.push_back(static_cast<uint8_t>((i * 31 + static_cast<size_t>(t)) % 251));
      s.depth.insert(s.depth.end(), px, depth_m);
      s.action.push_back(0.0f);
      s.action.push_back(0.0f);
      s.clearance.push_back(2.0f);
    }
    writer.write(s);
  }
  writer.close();
}

}  // namespace dcuprl::testing
